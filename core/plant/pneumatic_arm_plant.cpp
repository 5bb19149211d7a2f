// Simulated pneumatic arm (spec = shared/reference/pneumatic-robot.md, with its [R] revision).
#include "core/plant/pneumatic_arm_plant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/plant/pam_force.h"
#include "core/plant/settle.h"

namespace eq {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kStateSize = 47;

void checkOrdered(const std::string& lo_field, double lo, const std::string& hi_field, double hi) {
  if (lo < hi) return;
  std::ostringstream msg;
  msg << "PneumaticArmParams." << hi_field << " = " << hi << " must exceed " << lo_field << " = "
      << lo;
  throw std::invalid_argument(msg.str());
}

// the links of the arm as the two-link model of arm2_dynamics sees them (spec §4). Its joint
// limit and damping terms are not used: the stops and the friction are the robot's own (§5).
Arm2Params twoLinkParams(const PneumaticArmParams& p) {
  Arm2Params a;
  a.upper_arm_length_m = p.upper_arm_length_m;
  a.forearm_length_m = p.forearm_length_m;
  a.upper_arm_mass_kg = p.upper_arm_mass_kg;
  a.forearm_mass_kg = p.forearm_mass_kg;
  a.upper_arm_com_m = p.upper_arm_com_m;
  a.forearm_com_m = p.forearm_com_m;
  a.upper_arm_inertia_kg_m2 = p.upper_arm_inertia_kg_m2;  // both about the segment's COM
  a.forearm_inertia_kg_m2 = p.forearm_inertia_kg_m2;
  a.gravity_m_per_s2 = p.gravity_m_per_s2;
  a.joint_min_rad << p.shoulder_min_rad, p.elbow_min_rad;
  a.joint_max_rad << p.shoulder_max_rad, p.elbow_max_rad;
  a.joint_damping_Nms_per_rad = 0.0;
  return a;
}

}  // namespace

const std::vector<FieldGroup<PneumaticArmParams>>& pneumaticArmFieldGroups() {
  using P = PneumaticArmParams;
  constexpr double kTiny = 1e-9;  // lower bound of quantities that must be > 0
  static const std::vector<FieldGroup<P>> groups{
      {"links",  // spec §4
       {field("upper_arm_length_m", &P::upper_arm_length_m, kTiny, 10.0, "m", "l1"),
        field("forearm_length_m", &P::forearm_length_m, kTiny, 10.0, "m", "l2"),
        field("upper_arm_mass_kg", &P::upper_arm_mass_kg, kTiny, 1e3, "kg", "m1"),
        field("upper_arm_com_m", &P::upper_arm_com_m, 0.0, 10.0, "m", "lc1"),
        field("upper_arm_inertia_kg_m2", &P::upper_arm_inertia_kg_m2, 0.0, 1e3, "kg m^2", "I1"),
        field("forearm_mass_kg", &P::forearm_mass_kg, kTiny, 1e3, "kg", "m2"),
        field("forearm_com_m", &P::forearm_com_m, 0.0, 10.0, "m", "lc2"),
        field("forearm_inertia_kg_m2", &P::forearm_inertia_kg_m2, 0.0, 1e3, "kg m^2", "I2"),
        field("gravity_m_per_s2", &P::gravity_m_per_s2, 0.0, 100.0, "m/s^2", "g")}},
      {"joints",  // spec §5
       {field("shoulder_min_deg", &P::shoulder_min_rad, -180.0, 180.0, "deg", "lower shoulder stop")
            .inDegrees(),
        field("shoulder_max_deg", &P::shoulder_max_rad, -180.0, 180.0, "deg", "upper shoulder stop")
            .inDegrees(),
        field("elbow_min_deg", &P::elbow_min_rad, -180.0, 180.0, "deg", "lower elbow stop")
            .inDegrees(),
        field("elbow_max_deg", &P::elbow_max_rad, -180.0, 180.0, "deg", "upper elbow stop")
            .inDegrees(),
        field("stop_stiffness_Nm_per_rad", &P::stop_stiffness_Nm_per_rad, kTiny, 1e6, "Nm/rad",
              "K_stop of the one-sided penalty stops"),
        field("stop_damping_Nm_s_per_rad", &P::stop_damping_Nm_s_per_rad, 0.0, 1e4, "Nm s/rad",
              "D_stop, only while moving into a stop"),
        field("shoulder_viscous_Nm_s_per_rad", &P::shoulder_viscous_Nm_s_per_rad, 0.0, 1e3,
              "Nm s/rad", "b_1, viscous joint friction"),
        field("elbow_viscous_Nm_s_per_rad", &P::elbow_viscous_Nm_s_per_rad, 0.0, 1e3, "Nm s/rad",
              "b_2"),
        field("shoulder_coulomb_Nm", &P::shoulder_coulomb_Nm, 0.0, 1e3, "Nm", "tau_c,1"),
        field("elbow_coulomb_Nm", &P::elbow_coulomb_Nm, 0.0, 1e3, "Nm", "tau_c,2"),
        field("friction_element_stiffness_Nm_per_rad", &P::friction_element_stiffness_Nm_per_rad,
              kTiny, 1e5, "Nm/rad", "k_b of both friction elements")}},
      {"pam",  // spec §7.2, §8
       {field("pressure_slope_N_per_bar", &P::pam_pressure_slope_N_per_bar, 0.0, 1e5, "N/bar",
              "A0"),
        field("membrane_offset_N", &P::pam_membrane_offset_N, 0.0, 1e5, "N", "B_m"),
        field("membrane_contraction", &P::pam_membrane_contraction, kTiny, 1.0, "", "eps_B"),
        field("zero_slope_contraction", &P::pam_zero_slope_contraction, kTiny, 1.0, "", "eps_A"),
        field("stretch_linear_N", &P::pam_stretch_linear_N, 0.0, 1e8, "N", "k_1"),
        field("stretch_quadratic_N", &P::pam_stretch_quadratic_N, 0.0, 1e9, "N", "k_2"),
        field("contraction_min", &P::pam_contraction_min, -0.5, 0.0, "", "lower guard on eps"),
        field("contraction_max", &P::pam_contraction_max, kTiny, 0.9, "", "upper guard on eps"),
        field("damping_N_s_per_m", &P::pam_damping_N_s_per_m, kTiny, 1e6, "N s/m",
              "internal damper")}},
      {"hysteresis",  // spec §9
       {field("friction_ratio", &P::hysteresis_friction_ratio, 0.0, 1.0, "", "mu_h"),
        field("presliding_ratios", &P::hysteresis_presliding_ratios, kTiny, 1.0, "", "d_j"),
        field("weights", &P::hysteresis_weights, 0.0, 1.0, "", "w_j")}},
      {"valves",  // spec §10
       {field("max_pressure_bar", &P::max_pressure_bar, kTiny, 100.0, "bar", "set point at u = 1"),
        field("fill_time_constant_s", &P::valve_fill_time_constant_s, kTiny, 100.0, "s", "tau_in"),
        field("vent_time_constant_s", &P::valve_vent_time_constant_s, kTiny, 100.0, "s", "tau_out"),
        field("dead_band_bar", &P::valve_dead_band_bar, kTiny, 10.0, "bar", "delta_p")}},
      {"sensor",  // spec §11
       {field("noise_sd_m", &P::sensor_noise_sd_m, 0.0, 1.0, "m", "sd per axis of the hand"),
        field("temperature_drift_sd", &P::temperature_drift_sd, 0.0, 0.5, "",
              "sd of the A0 drift per reset")}},
      {"integration",  // spec §12
       {field("time_step_s", &P::time_step_s, 1e-7, 0.001, "s", "semi-implicit Euler step")}},
  };
  return groups;
}

const std::vector<Field<PneumaticMsuParams>>& pneumaticMsuFields() {
  using U = PneumaticMsuParams;
  constexpr double kTiny = 1e-9;
  static const std::vector<Field<U>> table{
      field("force_scale", &U::force_scale, kTiny, 10.0, "", "s_i"),
      field("rest_length_m", &U::rest_length_m, kTiny, 10.0, "m", "L0_i"),
      field("spring_stiffness_N_per_m", &U::spring_stiffness_N_per_m, kTiny, 1e7, "N/m", "k_s,i"),
      field("shoulder_moment_arm_m", &U::shoulder_moment_arm_m, -1.0, 1.0, "m", "R_i1"),
      field("elbow_moment_arm_m", &U::elbow_moment_arm_m, -1.0, 1.0, "m", "R_i2"),
      field("shoulder_anchor_deg", &U::shoulder_anchor_rad, -180.0, 180.0, "deg",
            "q1 at which the path is longest")
          .inDegrees(),
      field("elbow_anchor_deg", &U::elbow_anchor_rad, -180.0, 180.0, "deg",
            "q2 at which the path is longest")
          .inDegrees(),
  };
  return table;
}

void validatePneumaticArmParams(const PneumaticArmParams& p) {
  for (const FieldGroup<PneumaticArmParams>& g : pneumaticArmFieldGroups())
    checkFields(g.fields, p, std::string("PneumaticArmParams.") + g.key);
  checkOrdered("shoulder_min_rad", p.shoulder_min_rad, "shoulder_max_rad", p.shoulder_max_rad);
  checkOrdered("elbow_min_rad", p.elbow_min_rad, "elbow_max_rad", p.elbow_max_rad);
  for (int i = 0; i < 5; ++i) {
    const PneumaticMsuParams& m = p.msus[i];
    const std::string f = "PneumaticArmParams.msus[" + std::to_string(i) + "]";
    if (m.name.empty()) throw std::invalid_argument(f + ".name is empty");
    checkFields(pneumaticMsuFields(), m, f);
  }
  // the spec's settle criterion (§13), in the ranges of every settle object
  SettleOptions settle;
  settle.speed_threshold_m_per_s = p.settle_speed_threshold_m_per_s;
  settle.hold_time_s = p.settle_hold_s;
  settle.timeout_s = p.settle_timeout_s;
  checkFields(settleFields(), settle, "PneumaticArmParams.settle");
}

PneumaticArmPlant::PneumaticArmPlant(const PneumaticArmParams& params)
    : params_(params), arm_(twoLinkParams(params)) {
  validatePneumaticArmParams(params_);
  // per-unit constants: moment arms (spec §6), hysteresis stiffness (§9), damper b_m (§8)
  for (int i = 0; i < 5; ++i) {
    const PneumaticMsuParams& m = params_.msus[i];
    moment_arm_m_.row(i) << m.shoulder_moment_arm_m, m.elbow_moment_arm_m;
    for (int j = 0; j < 4; ++j)
      hysteresis_k_N_per_m_(i, j) = hysteresisStiffness_N_per_m(params_, m, j);
    damping_N_s_per_m_[i] = params_.pam_damping_N_s_per_m * m.force_scale;
  }
  // nominal initial state on the lower stops, PAMs at rest length (spec §12) ...
  x_.q_rad << params_.shoulder_min_rad, params_.elbow_min_rad;
  for (int i = 0; i < 5; ++i) x_.pam_length_m[i] = params_.msus[i].rest_length_m;
  // ... settled under u = 0; this settled state is what reset() returns to
  const PneumaticSettleResult r = advanceUntilSettled(Eigen::VectorXd::Zero(5));
  rest_settle_time_s_ = r.elapsed_s;
  rest_ = x_;
  rest_quiet_s_ = quiet_s_;
  reset(1);
}

PlantInfo PneumaticArmPlant::info() const {
  PlantInfo info;
  info.kind = "pneumatic_arm";
  for (const PneumaticMsuParams& m : params_.msus) info.control_names.push_back(m.name);
  info.observation_names = {"hand_x_m", "hand_y_m"};
  info.control_min = Eigen::VectorXd::Zero(5);
  info.control_max = Eigen::VectorXd::Ones(5);
  info.antagonist_pairs = {{0, 1}, {2, 3}};  // (SR, SA), (EE, EF)
  info.unpaired_controls = {4};              // BI
  info.has_exact_state = true;
  info.is_deterministic = params_.sensor_noise_sd_m == 0.0 && params_.temperature_drift_sd == 0.0;
  return info;
}

void PneumaticArmPlant::reset(std::uint64_t seed) {
  x_ = rest_;
  quiet_s_ = rest_quiet_s_;
  time_s_ = 0.0;
  u_.setZero();
  setpoint_bar_.setZero();
  seed_ = seed;
  rng_ = Rng(seed);
  draws_ = 0;
  // temperature drift: one η per episode (spec §11, clarification 8)
  drift_ = params_.temperature_drift_sd > 0.0
               ? params_.temperature_drift_sd * nextStandardNormals()[0]
               : 0.0;
}

void PneumaticArmPlant::checkedSetControl(const Eigen::VectorXd& control) {
  if (control.size() != 5) {
    throw std::invalid_argument("PneumaticArmPlant: control has size " +
                                std::to_string(control.size()) + ", expected 5");
  }
  if (!control.allFinite()) throw std::invalid_argument("PneumaticArmPlant: control is not finite");
  const Vector5d u = control.cwiseMax(0.0).cwiseMin(1.0);
  if (u == u_) return;
  u_ = u;
  for (int i = 0; i < 5; ++i) setpoint_bar_[i] = pressureSetpoint_bar(params_, u_[i]);
  // a new set point restarts the quiet window unless the pressures already sit in its band
  if (!pressuresInBand()) quiet_s_ = 0.0;
}

StepResult PneumaticArmPlant::advance(const Eigen::VectorXd& control, double dt_s) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("PneumaticArmPlant::advance: dt_s must be finite and >= 0");
  }
  checkedSetControl(control);
  // whole steps, then one shorter step for the remainder (spec §12 scheme)
  const double h = params_.time_step_s;
  const auto n = static_cast<long long>(std::floor(dt_s / h + 1e-9));
  for (long long k = 0; k < n; ++k) step(h);
  const double rest_s = dt_s - static_cast<double>(n) * h;
  if (rest_s > 1e-9 * h) step(rest_s);
  StepResult r;
  r.time_s = time_s_;
  if (!x_.q_rad.allFinite() || !x_.qdot_rad_per_s.allFinite() || !x_.pam_length_m.allFinite() ||
      x_.q_rad.cwiseAbs().maxCoeff() > 10.0) {
    r.status = StepStatus::Diverged;
    r.message = "pneumatic arm state diverged (non-finite or |q| > 10 rad)";
  }
  return r;
}

PneumaticSettleResult PneumaticArmPlant::advanceUntilSettled(const Eigen::VectorXd& control,
                                                             double timeout_s) {
  checkedSetControl(control);
  if (timeout_s < 0.0) timeout_s = params_.settle_timeout_s;
  const double h = params_.time_step_s;
  // settled when the spec §13 condition has held for the hold time (half a step of slack)
  const double hold_s = params_.settle_hold_s - 0.5 * h;
  PneumaticSettleResult r;
  const auto max_steps = static_cast<long long>(std::ceil(timeout_s / h - 1e-9));
  long long k = 0;
  while (quiet_s_ < hold_s && k < max_steps && x_.q_rad.allFinite()) {
    step(h);
    ++k;
  }
  r.settled = quiet_s_ >= hold_s;
  r.elapsed_s = static_cast<double>(k) * h;
  return r;
}

void PneumaticArmPlant::step(double h) {
  const PneumaticArmParams& P = params_;
  // 1. pressures: valve controller with dead band (spec §10)
  for (int i = 0; i < 5; ++i) {
    x_.pressure_bar[i] += h * valvePressureRate_bar_per_s(P, setpoint_bar_[i], x_.pressure_bar[i]);
  }
  // 2. units: spring force from the current L, PAM length update, hysteresis (spec §6, §8, §9)
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  for (int i = 0; i < 5; ++i) {
    const PneumaticMsuParams& m = P.msus[i];
    const double d = m.rest_length_m - moment_arm_m_(i, 0) * (x_.q_rad[0] - m.shoulder_anchor_rad) -
                     moment_arm_m_(i, 1) * (x_.q_rad[1] - m.elbow_anchor_rad);
    double& L = x_.pam_length_m[i];
    const double spring_N = m.spring_stiffness_N_per_m * std::max(0.0, d - L);
    const double pam_N =
        pamStaticForce_N(P, m, x_.pressure_bar[i], 1.0 - L / m.rest_length_m, drift_);
    const double hyst_N = hysteresis_k_N_per_m_.row(i).dot(x_.hysteresis_m.row(i));
    const double dL = h * (spring_N - pam_N - hyst_N) / damping_N_s_per_m_[i];
    L += dL;
    for (int j = 0; j < 4; ++j) {
      const double delta = hysteresisPresliding_m(P, m, j, x_.pressure_bar[i]);
      x_.hysteresis_m(i, j) = std::clamp(x_.hysteresis_m(i, j) + dL, -delta, delta);
    }
    tau += moment_arm_m_.row(i).transpose() * spring_N;
  }
  // 3. joints: elastoplastic Coulomb element, viscous friction, one-sided stops (spec §5)
  const Eigen::Vector2d qd = x_.qdot_rad_per_s;
  const double kb = P.friction_element_stiffness_Nm_per_rad;
  const double zb_max[2] = {P.shoulder_coulomb_Nm / kb, P.elbow_coulomb_Nm / kb};
  const double visc[2] = {P.shoulder_viscous_Nm_s_per_rad, P.elbow_viscous_Nm_s_per_rad};
  const double q_min[2] = {P.shoulder_min_rad, P.elbow_min_rad};
  const double q_max[2] = {P.shoulder_max_rad, P.elbow_max_rad};
  for (int j = 0; j < 2; ++j) {
    double& zb = x_.joint_friction_rad[j];
    zb = std::clamp(zb + qd[j] * h, -zb_max[j], zb_max[j]);
    tau[j] += -kb * zb - visc[j] * qd[j];
    const double q = x_.q_rad[j];
    if (q < q_min[j]) {
      tau[j] += P.stop_stiffness_Nm_per_rad * (q_min[j] - q) -
                (qd[j] < 0.0 ? P.stop_damping_Nm_s_per_rad * qd[j] : 0.0);
    } else if (q > q_max[j]) {
      tau[j] -= P.stop_stiffness_Nm_per_rad * (q - q_max[j]) +
                (qd[j] > 0.0 ? P.stop_damping_Nm_s_per_rad * qd[j] : 0.0);
    }
  }
  tau += handJacobian().transpose() * external_force_N_;
  // 4. rigid 2-link arm: M q̈ = τ − h − G (spec §4), then q̇ += q̈·dt, q += q̇·dt
  const Eigen::Vector2d qdd = arm2Acceleration_rad_per_s2(arm_, x_.q_rad, qd, tau);
  x_.qdot_rad_per_s += h * qdd;
  x_.q_rad += h * x_.qdot_rad_per_s;
  time_s_ += h;
  // settle bookkeeping: the spec §13 condition, continuously
  const bool quiet = handSpeed_m_per_s() < P.settle_speed_threshold_m_per_s && pressuresInBand();
  quiet_s_ = quiet ? quiet_s_ + h : 0.0;
}

Eigen::Matrix2d PneumaticArmPlant::handJacobian() const {
  return arm2HandJacobian(arm_, x_.q_rad);  // spec §3
}

Eigen::Vector2d PneumaticArmPlant::trueHand_m() const { return arm2HandPosition_m(arm_, x_.q_rad); }

double PneumaticArmPlant::handSpeed_m_per_s() const {
  return (handJacobian() * x_.qdot_rad_per_s).norm();
}

bool PneumaticArmPlant::pressuresInBand() const {
  for (int i = 0; i < 5; ++i) {
    if (!pressureInBand(params_, setpoint_bar_[i], x_.pressure_bar[i])) return false;
  }
  return true;
}

Eigen::Vector2d PneumaticArmPlant::nextStandardNormals() const {
  draws_ += 2;  // two engine outputs per pair; restoreState() skips them by count
  const auto [first, second] = rng_.boxMullerPair(1.0, BoxMullerUniform::kOpenClosed01);
  return {first, second};
}

Eigen::VectorXd PneumaticArmPlant::observe() const {
  return trueHand_m() + params_.sensor_noise_sd_m * nextStandardNormals();
}

double PneumaticArmPlant::time_s() const { return time_s_; }

void PneumaticArmPlant::setExternalHandForce(const Eigen::Vector2d& force_N) {
  if (!force_N.allFinite()) throw std::invalid_argument("PneumaticArmPlant: force not finite");
  // a new load restarts the quiet window, so a settle afterwards really settles under it
  if (force_N != external_force_N_) quiet_s_ = 0.0;
  external_force_N_ = force_N;
}

PlantSnapshot PneumaticArmPlant::snapshot() const {
  PlantSnapshot snap;
  snap.time_s = time_s_;
  snap.joint_angles_rad = x_.q_rad;
  snap.joint_velocities_rad_per_s = x_.qdot_rad_per_s;
  // skeleton: shoulder (origin), elbow, hand; x forward, y up (spec §3)
  const double q1 = x_.q_rad[0], q12 = x_.q_rad[0] + x_.q_rad[1];
  const Eigen::Vector2d a1(std::sin(q1), -std::cos(q1)), a2(std::sin(q12), -std::cos(q12));
  const Eigen::Vector2d n1(std::cos(q1), std::sin(q1)), n2(std::cos(q12), std::sin(q12));
  const Eigen::Vector2d shoulder = Eigen::Vector2d::Zero();
  const Eigen::Vector2d elbow = arm2ElbowPosition_m(arm_, x_.q_rad);
  snap.hand_m = trueHand_m();
  snap.skeleton_points_m = {shoulder, elbow, snap.hand_m};
  snap.hand_velocity_m_per_s = handJacobian() * x_.qdot_rad_per_s;
  snap.external_hand_force_N = external_force_N_;
  // units: schematic paths over the pulleys (drawing only), base frame above the shoulder
  const PneumaticMsuOutputs out = msuOutputs();
  for (int i = 0; i < 5; ++i) {
    const double r1 = moment_arm_m_(i, 0), r2 = moment_arm_m_(i, 1);
    MusclePathSnapshot ms;
    ms.name = params_.msus[i].name;
    if (r1 != 0.0) {
      ms.points_m = {Eigen::Vector2d(r1, 0.25), shoulder + r1 * n1};
      if (r2 == 0.0) ms.points_m.push_back(0.10 * a1 + r1 * n1);
    } else {
      ms.points_m = {0.05 * a1 + std::copysign(0.03, r2) * n1};
    }
    if (r2 != 0.0) {
      ms.points_m.push_back(elbow + r2 * n2);
      ms.points_m.push_back(elbow + 0.06 * a2 + r2 * n2);
    }
    ms.activation = x_.pressure_bar[i] / params_.max_pressure_bar;
    ms.force_N = out.force_N[i];
    ms.length_m = x_.pam_length_m[i] + out.spring_stretch_m[i];
    ms.fiber_length_m = x_.pam_length_m[i];
    ms.stimulation = u_[i];
    snap.muscles.push_back(ms);
  }
  return snap;
}

PneumaticMsuOutputs PneumaticArmPlant::msuOutputs() const {
  PneumaticMsuOutputs out;
  for (int i = 0; i < 5; ++i) {
    const PneumaticMsuParams& m = params_.msus[i];
    const double d = m.rest_length_m - moment_arm_m_(i, 0) * (x_.q_rad[0] - m.shoulder_anchor_rad) -
                     moment_arm_m_(i, 1) * (x_.q_rad[1] - m.elbow_anchor_rad);
    out.spring_stretch_m[i] = d - x_.pam_length_m[i];
    out.force_N[i] = m.spring_stiffness_N_per_m * std::max(0.0, out.spring_stretch_m[i]);
    out.contraction[i] = 1.0 - x_.pam_length_m[i] / m.rest_length_m;
  }
  out.setpoint_bar = setpoint_bar_;
  return out;
}

Eigen::VectorXd PneumaticArmPlant::saveState() const {
  Eigen::VectorXd s(kStateSize);
  s << x_.q_rad, x_.qdot_rad_per_s, x_.pressure_bar, x_.pam_length_m,
      Eigen::Map<const Eigen::Matrix<double, 20, 1>>(x_.hysteresis_m.data()), x_.joint_friction_rad,
      u_, time_s_, quiet_s_, drift_, static_cast<double>(seed_ >> 32),
      static_cast<double>(seed_ & 0xffffffffULL), static_cast<double>(draws_);
  return s;
}

void PneumaticArmPlant::restoreState(const Eigen::VectorXd& s) {
  if (s.size() != kStateSize || !s.allFinite()) {
    throw std::invalid_argument("PneumaticArmPlant::restoreState: expected " +
                                std::to_string(kStateSize) + " finite numbers, got " +
                                std::to_string(s.size()));
  }
  const double hi = s[44], lo = s[45], n = s[46];
  const auto isCount = [](double v, double max) { return v >= 0 && v < max && v == std::floor(v); };
  if (!isCount(hi, 4294967296.0) || !isCount(lo, 4294967296.0) || !isCount(n, 9007199254740992.0)) {
    throw std::invalid_argument("PneumaticArmPlant::restoreState: bad noise-stream entries");
  }
  x_.q_rad = s.segment<2>(0);
  x_.qdot_rad_per_s = s.segment<2>(2);
  x_.pressure_bar = s.segment<5>(4);
  x_.pam_length_m = s.segment<5>(9);
  Eigen::Map<Eigen::Matrix<double, 20, 1>>(x_.hysteresis_m.data()) = s.segment<20>(14);
  x_.joint_friction_rad = s.segment<2>(34);
  u_ = s.segment<5>(36);
  for (int i = 0; i < 5; ++i) setpoint_bar_[i] = pressureSetpoint_bar(params_, u_[i]);
  time_s_ = s[41];
  quiet_s_ = s[42];
  drift_ = s[43];
  seed_ = (static_cast<std::uint64_t>(hi) << 32) | static_cast<std::uint64_t>(lo);
  draws_ = static_cast<std::uint64_t>(n);
  rng_ = Rng(seed_);
  rng_.discard(draws_);
}

}  // namespace eq
