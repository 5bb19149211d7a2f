#include "core/plant/human_arm_plant.h"

#include <cmath>
#include <stdexcept>

#include "core/muscle/haeufle_mtu.h"
#include "core/muscle/hatze_activation.h"
#include "core/plant/arm2_dynamics.h"

namespace eq {

HumanArmPlant::HumanArmPlant(HumanArmParams params) : params_(std::move(params)) {
  validateHumanArmParams(params_);
  for (ArmMuscle& m : params_.muscles) deriveMtuConstants(m.mtu);
  const int n = muscleCount();
  control_ = Eigen::VectorXd::Zero(n);

  // rest: hold u = 0 from the hanging posture (inside the joint range), then polish statically;
  // a simulation finds the stable equilibrium the static solve alone might miss (§15.2 e)
  const Eigen::Vector2d hanging = Eigen::Vector2d::Zero()
                                      .cwiseMax(params_.skeleton.joint_min_rad)
                                      .cwiseMin(params_.skeleton.joint_max_rad) +
                                  Eigen::Vector2d(0.0, 0.1);
  state_ = consistentState(hanging, control_);
  needs_restart_ = true;
  time_s_ = 0.0;
  double below_s = 0.0;
  for (int k = 0; k < 20000 && below_s < 0.5; ++k) {
    const StepResult r = advance(control_, 1e-3);
    if (!r.ok()) throw std::runtime_error("rest posture: simulation failed (" + r.message + ")");
    below_s = handSpeed_m_per_s() < 1e-5 ? below_s + 1e-3 : 0.0;
  }
  rest_ = staticEquilibrium(control_, state_.head<2>());
  if (!rest_.converged)
    throw std::runtime_error("rest posture: no static equilibrium found for u = 0 (residual " +
                             std::to_string(rest_.residual_Nm) + " N m)");
  rest_state_ = consistentState(rest_.q_rad, control_);
  reset();
}

HumanArmPlant::~HumanArmPlant() = default;

PlantInfo HumanArmPlant::info() const {
  PlantInfo info;
  info.kind = "human_arm";
  for (const ArmMuscle& m : params_.muscles) info.control_names.push_back(m.name);
  info.observation_names = {"hand_x_m", "hand_y_m"};
  info.control_min = Eigen::VectorXd::Zero(muscleCount());
  info.control_max = Eigen::VectorXd::Ones(muscleCount());
  info.antagonist_pairs = params_.antagonist_pairs;
  std::vector<bool> paired(muscleCount(), false);
  for (const auto& [a, b] : params_.antagonist_pairs) paired[a] = paired[b] = true;
  for (int i = 0; i < muscleCount(); ++i)
    if (!paired[i]) info.unpaired_controls.push_back(i);
  info.has_exact_state = true;
  info.is_deterministic = true;
  return info;
}

void HumanArmPlant::reset(std::uint64_t) {
  state_ = rest_state_;
  control_.setZero();
  hand_force_N_.setZero();
  time_s_ = 0.0;
  needs_restart_ = true;
}

Eigen::VectorXd HumanArmPlant::clampControl(const Eigen::VectorXd& control) const {
  if (control.size() != muscleCount())
    throw std::invalid_argument("control: expected " + std::to_string(muscleCount()) +
                                " stimulations, got " + std::to_string(control.size()));
  return control.cwiseMax(0.0).cwiseMin(1.0);
}

void HumanArmPlant::restartIntegrator() {
  if (!integrator_) {
    const IntegratorParams& ig = params_.integrator;
    CvodeOptions o;
    o.relative_tolerance = ig.relative_tolerance;
    o.absolute_tolerance.resize(stateSize());
    o.absolute_tolerance.head<2>().setConstant(ig.absolute_tolerance_angle_rad);
    o.absolute_tolerance.segment<2>(2).setConstant(ig.absolute_tolerance_velocity_rad_per_s);
    o.absolute_tolerance.segment(4, muscleCount()).setConstant(ig.absolute_tolerance_fiber_m);
    o.absolute_tolerance.tail(muscleCount()).setConstant(ig.absolute_tolerance_calcium);
    o.max_step_s = ig.max_step_s;
    o.max_steps = ig.max_steps_per_advance;
    // the integrator reads the plant's current control and force through `this`
    integrator_ = std::make_unique<CvodeIntegrator>(
        stateSize(),
        [this](double, const double* y, double* ydot) {
          const Eigen::Map<const Eigen::VectorXd> ys(y, stateSize());
          rightHandSide(ys, control_, hand_force_N_, ydot);
          for (int i = 0; i < stateSize(); ++i)
            if (!std::isfinite(ydot[i])) return 1;  // recoverable: CVODE retries smaller
          return 0;
        },
        o);
  }
  integrator_->reinitialise(time_s_, state_);
  needs_restart_ = false;
}

StepResult HumanArmPlant::advance(const Eigen::VectorXd& control, double dt_s) {
  StepResult result;
  const Eigen::VectorXd u = clampControl(control);
  if (!(dt_s >= 0.0)) throw std::invalid_argument("advance: dt_s must be >= 0");
  if (u != control_) {
    control_ = u;
    needs_restart_ = true;  // a new stimulation is a discontinuity of the right-hand side
  }
  if (needs_restart_) restartIntegrator();
  Eigen::VectorXd y = state_;
  std::string message;
  const int flag = integrator_->integrateTo(time_s_ + dt_s, y, &message);
  if (flag < 0) {
    result.status = StepStatus::SolverFailed;
    result.message = "CVODE " + message + " at t = " + std::to_string(integrator_->time_s()) + " s";
    needs_restart_ = true;
  } else if (!y.allFinite() || y.head<2>().cwiseAbs().maxCoeff() > 20.0) {
    result.status = StepStatus::Diverged;
    result.message = "state diverged at t = " + std::to_string(time_s_ + dt_s) + " s";
    needs_restart_ = true;
  }
  if (result.ok()) {
    state_ = y;
    time_s_ += dt_s;
  }
  result.time_s = time_s_;
  return result;
}

Eigen::VectorXd HumanArmPlant::observe() const {
  return arm2HandPosition_m(params_.skeleton, state_.head<2>());
}

double HumanArmPlant::handSpeed_m_per_s() const {
  return (arm2HandJacobian(params_.skeleton, state_.head<2>()) * state_.segment<2>(2)).norm();
}

void HumanArmPlant::setExternalHandForce(const Eigen::Vector2d& force_N) {
  if (force_N != hand_force_N_) needs_restart_ = true;
  hand_force_N_ = force_N;
}

Eigen::VectorXd HumanArmPlant::saveState() const {
  Eigen::VectorXd s(stateSize() + 1 + muscleCount() + 2);
  s << state_, time_s_, control_, hand_force_N_;
  return s;
}

void HumanArmPlant::restoreState(const Eigen::VectorXd& s) {
  if (s.size() != stateSize() + 1 + muscleCount() + 2)
    throw std::invalid_argument("restoreState: state vector has the wrong size");
  state_ = s.head(stateSize());
  time_s_ = s[stateSize()];
  control_ = s.segment(stateSize() + 1, muscleCount());
  hand_force_N_ = s.tail<2>();
  needs_restart_ = true;
}

void HumanArmPlant::setState(const Eigen::VectorXd& state) {
  if (state.size() != stateSize()) throw std::invalid_argument("setState: wrong size");
  state_ = state;
  needs_restart_ = true;
}

void HumanArmPlant::rightHandSide(const Eigen::VectorXd& y, const Eigen::VectorXd& u,
                                  const Eigen::Vector2d& hand_force_N, double* ydot,
                                  ArmMuscleState* out) const {
  const int n = muscleCount();
  const Arm2Params& sk = params_.skeleton;
  const Eigen::Vector2d q = y.head<2>(), qd = y.segment<2>(2);
  Eigen::Vector2d tau_muscle = Eigen::Vector2d::Zero();
  if (out) {
    for (Eigen::VectorXd* v : {&out->mtu_length_m, &out->mtu_velocity_m_per_s, &out->fiber_length_m,
                               &out->fiber_velocity_m_per_s, &out->activity, &out->force_N})
      v->resize(n);
  }
  for (int i = 0; i < n; ++i) {
    const ArmMuscle& m = params_.muscles[i];
    const double l_opt = m.mtu.optimal_fiber_length_m;
    const double l_mtu = musclePathLength_m(m.path, q);
    const Eigen::Vector2d grad = musclePathGradient_m_per_rad(m.path, q);
    const double v_mtu = grad.dot(qd);
    // CE length floor (arm-model.md §10, §15.2 f): evaluate at the floor, stop shortening there
    const double floor_m = params_.min_fiber_length_rel * l_opt;
    const double l_ce = std::max(y[4 + i], floor_m);
    const double gamma = y[4 + n + i];
    const double activity = hatzeActivity(params_.activation, gamma, l_ce, l_opt);
    const MtuResult r = evaluateMtu(m.mtu, l_ce, l_mtu, v_mtu, activity, true);
    double v_ce = r.fiber_velocity_m_per_s;
    if (y[4 + i] <= floor_m && v_ce < 0.0) v_ce = 0.0;
    ydot[4 + i] = v_ce;
    ydot[4 + n + i] = hatzeCalciumRate_per_s(params_.activation, u[i], gamma);
    tau_muscle -= grad * r.mtu_force_N;  // tau = R^T F with R = -dl/dq
    if (out) {
      out->mtu_length_m[i] = l_mtu;
      out->mtu_velocity_m_per_s[i] = v_mtu;
      out->fiber_length_m[i] = y[4 + i];
      out->fiber_velocity_m_per_s[i] = v_ce;
      out->activity[i] = activity;
      out->force_N[i] = r.mtu_force_N;
    }
  }
  if (out) out->muscle_torque_Nm = tau_muscle;
  const Eigen::Vector2d tau = tau_muscle + arm2LimitTorque_Nm(sk, q, qd) +
                              arm2HandJacobian(sk, q).transpose() * hand_force_N;
  const Eigen::Vector2d qdd = arm2Acceleration_rad_per_s2(sk, q, qd, tau);
  ydot[0] = qd[0];
  ydot[1] = qd[1];
  ydot[2] = qdd[0];
  ydot[3] = qdd[1];
}

CvodeStats HumanArmPlant::integratorStats() const {
  return integrator_ ? integrator_->stats() : CvodeStats{};
}

}  // namespace eq
