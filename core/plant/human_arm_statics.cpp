// Static analysis of the human arm: consistent initial states, the exact static equilibrium
// (arm-model.md §10-§11), static hand stiffness (§12.5) and the snapshot for views.
#include <Eigen/Dense>
#include <cmath>

#include "core/muscle/haeufle_mtu.h"
#include "core/muscle/hatze_activation.h"
#include "core/plant/arm2_dynamics.h"
#include "core/plant/human_arm_plant.h"

namespace eq {
namespace {

// isometric state of one muscle at MTU length l_mtu with gamma = u (arm-model.md §10 step 2);
// a slack MTU (l_MTU <= l_SEE,0) carries no force: its CE sits where the PEE would start
struct IsometricMuscle {
  double fiber_length_m, force_N, activity;
};
IsometricMuscle isometricMuscle(const ArmMuscle& m, const HatzeParams& h, double l_mtu, double u) {
  const double l_opt = m.mtu.optimal_fiber_length_m;
  const double l_ce =
      isometricFiberLength_m(m.mtu, l_mtu, [&](double l) { return hatzeActivity(h, u, l, l_opt); });
  if (l_ce <= 0.0) {
    const double l_slack = std::max(0.05 * l_opt, std::min(l_mtu - 1e-4, m.mtu.pee_rest_length_m));
    return {l_slack, 0.0, hatzeActivity(h, u, l_slack, l_opt)};
  }
  return {l_ce, serialElasticForce_N(m.mtu, l_mtu - l_ce), hatzeActivity(h, u, l_ce, l_opt)};
}

}  // namespace

Eigen::VectorXd HumanArmPlant::consistentState(const Eigen::Vector2d& q,
                                               const Eigen::VectorXd& u) const {
  const int n = muscleCount();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(stateSize());
  y.head<2>() = q;
  for (int i = 0; i < n; ++i) {
    const ArmMuscle& m = params_.muscles[i];
    y[4 + i] =
        isometricMuscle(m, params_.activation, musclePathLength_m(m.path, q), u[i]).fiber_length_m;
    y[4 + n + i] = u[i];
  }
  return y;
}

ArmStaticEquilibrium HumanArmPlant::staticEquilibrium(const Eigen::VectorXd& u_in,
                                                      const Eigen::Vector2d& q_guess,
                                                      const Eigen::Vector2d& hand_force) const {
  const Eigen::VectorXd u = clampControl(u_in);
  const Arm2Params& sk = params_.skeleton;
  const int n = muscleCount();
  // net static joint torque: muscles - gravity + limits + external force
  auto residual = [&](const Eigen::Vector2d& q) {
    Eigen::Vector2d tau = -arm2GravityTorque_Nm(sk, q) +
                          arm2LimitTorque_Nm(sk, q, Eigen::Vector2d::Zero()) +
                          arm2HandJacobian(sk, q).transpose() * hand_force;
    for (int i = 0; i < n; ++i) {
      const ArmMuscle& m = params_.muscles[i];
      const IsometricMuscle s =
          isometricMuscle(m, params_.activation, musclePathLength_m(m.path, q), u[i]);
      tau -= musclePathGradient_m_per_rad(m.path, q) * s.force_N;
    }
    return tau;
  };

  // damped Newton with a central-difference Jacobian and backtracking
  ArmStaticEquilibrium eq;
  Eigen::Vector2d q = q_guess;
  Eigen::Vector2d r = residual(q);
  const double h = 1e-7;
  for (eq.iterations = 0; eq.iterations < 60 && r.norm() > 1e-10; ++eq.iterations) {
    Eigen::Matrix2d Jr;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq[j] = h;
      Jr.col(j) = (residual(q + dq) - residual(q - dq)) / (2.0 * h);
    }
    Eigen::Vector2d step = -Jr.fullPivLu().solve(r);
    if (!step.allFinite()) break;
    const double max_step = 0.2;  // rad: keep Newton inside the basin
    if (step.cwiseAbs().maxCoeff() > max_step) step *= max_step / step.cwiseAbs().maxCoeff();
    double alpha = 1.0;
    Eigen::Vector2d r_new = residual(q + step);
    while (r_new.norm() > r.norm() && alpha > 1e-4) {
      alpha *= 0.5;
      r_new = residual(q + alpha * step);
    }
    q += alpha * step;
    r = r_new;
  }
  eq.residual_Nm = r.norm();
  eq.converged = r.norm() <= 1e-8;
  eq.q_rad = q;
  eq.hand_m = arm2HandPosition_m(sk, q);
  eq.fiber_length_m.resize(n);
  eq.force_N.resize(n);
  eq.activity.resize(n);
  for (int i = 0; i < n; ++i) {
    const ArmMuscle& m = params_.muscles[i];
    const IsometricMuscle s =
        isometricMuscle(m, params_.activation, musclePathLength_m(m.path, q), u[i]);
    eq.fiber_length_m[i] = s.fiber_length_m;
    eq.force_N[i] = s.force_N;
    eq.activity[i] = s.activity;
  }
  return eq;
}

Eigen::Matrix2d HumanArmPlant::staticHandStiffness_N_per_m(const Eigen::VectorXd& u,
                                                           const Eigen::Vector2d& q_guess,
                                                           double f) const {
  // compliance by central differences of the equilibrium under +-f along x and y
  const ArmStaticEquilibrium base = staticEquilibrium(u, q_guess);
  Eigen::Matrix2d C;
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d df = Eigen::Vector2d::Zero();
    df[j] = f;
    const ArmStaticEquilibrium plus = staticEquilibrium(u, base.q_rad, df);
    const ArmStaticEquilibrium minus = staticEquilibrium(u, base.q_rad, -df);
    C.col(j) = (plus.hand_m - minus.hand_m) / (2.0 * f);
  }
  const Eigen::Matrix2d K = C.inverse();
  return 0.5 * (K + K.transpose());
}

bool HumanArmPlant::polishEquilibrium(const Eigen::VectorXd& control) {
  const Eigen::VectorXd u = clampControl(control);
  const ArmStaticEquilibrium eq = staticEquilibrium(u, state_.head<2>(), hand_force_N_);
  // accept only the equilibrium the dynamics was creeping towards
  if (!eq.converged || (eq.hand_m - observe()).norm() > 5e-3) return false;
  state_ = consistentState(eq.q_rad, u);
  control_ = u;
  needs_restart_ = true;
  return true;
}

PlantSnapshot HumanArmPlant::snapshot() const {
  const Arm2Params& sk = params_.skeleton;
  const int n = muscleCount();
  PlantSnapshot s;
  s.time_s = time_s_;
  const Eigen::Vector2d q = state_.head<2>(), qd = state_.segment<2>(2);
  s.joint_angles_rad = q;
  s.joint_velocities_rad_per_s = qd;
  const Eigen::Vector2d shoulder = Eigen::Vector2d::Zero();
  const Eigen::Vector2d elbow = arm2ElbowPosition_m(sk, q);
  const Eigen::Vector2d hand = arm2HandPosition_m(sk, q);
  s.skeleton_points_m = {shoulder, elbow, hand};
  s.hand_m = hand;
  s.hand_velocity_m_per_s = arm2HandJacobian(sk, q) * qd;
  s.external_hand_force_N = hand_force_N_;

  std::vector<double> ydot(stateSize());
  ArmMuscleState ms;
  rightHandSide(state_, control_, hand_force_N_, ydot.data(), &ms);
  // drawing geometry only: a muscle runs on the side its moment arm says (flexors anterior)
  const Eigen::Vector2d e1 = (elbow - shoulder).normalized(), e2 = (hand - elbow).normalized();
  const Eigen::Vector2d n1(-e1.y(), e1.x()), n2(-e2.y(), e2.x());
  for (int i = 0; i < n; ++i) {
    const ArmMuscle& m = params_.muscles[i];
    const Eigen::Vector2d R = -musclePathGradient_m_per_rad(m.path, q);
    const double side_sh = R[0] > 0 ? 1.0 : -1.0, side_el = R[1] > 0 ? 1.0 : -1.0;
    MusclePathSnapshot mp;
    mp.name = m.name;
    const bool crosses_shoulder = m.path.linear_m_per_rad[0] != 0.0;
    const bool crosses_elbow =
        m.path.linear_m_per_rad[1] != 0.0 || m.path.quadratic_m_per_rad2[1] != 0.0;
    if (crosses_shoulder)
      mp.points_m.push_back(Eigen::Vector2d(0.05 * side_sh, 0.09));
    else
      mp.points_m.push_back(shoulder + 0.35 * (elbow - shoulder) + 0.025 * side_el * n1);
    if (crosses_shoulder && crosses_elbow)
      mp.points_m.push_back(elbow + 0.035 * side_el * n1 - 0.02 * e1);
    if (crosses_elbow)
      mp.points_m.push_back(elbow + 0.06 * e2 + 0.012 * side_el * n2);
    else
      mp.points_m.push_back(shoulder + 0.45 * (elbow - shoulder) + 0.02 * side_sh * n1);
    mp.activation = ms.activity[i];
    mp.force_N = ms.force_N[i];
    mp.length_m = ms.mtu_length_m[i];
    mp.fiber_length_m = ms.fiber_length_m[i];
    mp.stimulation = control_[i];
    s.muscles.push_back(mp);
  }
  return s;
}

}  // namespace eq
