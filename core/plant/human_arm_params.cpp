#include "core/plant/human_arm_params.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace eq {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

ArmMuscle makeMuscle(const char* name, double f_max_N, double l_opt_m, double l_see0_m,
                     Eigen::Vector2d a1, Eigen::Vector2d a2, Eigen::Vector2d optimum_deg) {
  ArmMuscle m;
  m.name = name;
  m.mtu = haeufleGenericMuscle2019(f_max_N, l_opt_m, l_see0_m);
  m.path.linear_m_per_rad = a1;
  m.path.quadratic_m_per_rad2 = a2;
  m.optimum_posture_rad = optimum_deg * kDeg;
  return m;
}

}  // namespace

// arm-model.md §3, §6.2, §9 (Arm26 muscles, generic 2019 MTU set, a0 from the §6.3 rule)
HumanArmParams defaultHumanArmParams() {
  HumanArmParams p;
  // the "any" joint of a mono-articular muscle's optimum posture does not enter its path
  p.muscles = {
      makeMuscle("EF", 1422, 0.092, 0.172, {0, -0.014}, {0, -0.0040}, {90, 0}),
      makeMuscle("EE", 1549, 0.093, 0.187, {0, 0.025}, {0, -0.0022}, {90, 90}),
      makeMuscle("BiF", 414, 0.137, 0.204, {-0.03, -0.016}, {0, -0.0057}, {20, 45}),
      makeMuscle("BiE", 603, 0.127, 0.217, {0.03, 0.030}, {0, -0.0032}, {45, 80}),
      makeMuscle("SF", 838, 0.134, 0.039, {-0.03, 0}, {0, 0}, {10, 0}),
      makeMuscle("SE", 1207, 0.140, 0.066, {0.03, 0}, {0, 0}, {110, 0}),
  };
  calibratePathOffsets(p);
  return p;
}

double musclePathLength_m(const MusclePath& path, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - path.reference_rad;
  return path.offset_m + path.linear_m_per_rad.dot(d) +
         path.quadratic_m_per_rad2.dot(d.cwiseProduct(d));
}

Eigen::Vector2d musclePathGradient_m_per_rad(const MusclePath& path, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - path.reference_rad;
  return path.linear_m_per_rad + 2.0 * path.quadratic_m_per_rad2.cwiseProduct(d);
}

void calibratePathOffsets(HumanArmParams& p) {
  for (ArmMuscle& m : p.muscles) {
    m.path.offset_m = 0.0;
    m.path.offset_m = m.mtu.optimal_fiber_length_m + m.mtu.tendon_slack_length_m -
                      musclePathLength_m(m.path, m.optimum_posture_rad);
  }
}

const std::vector<Field<HatzeParams>>& hatzeFields() {
  using H = HatzeParams;
  static const std::vector<Field<H>> table{
      field("rate_per_s", &H::rate_per_s, 1e-3, 1e4, "1/s", "m: d(gamma)/dt = m (u - gamma)"),
      field("calcium_c_mol_per_l", &H::calcium_c_mol_per_l, 1e-12, 1.0, "mol/l", "c"),
      field("eta_l_per_mol", &H::eta_l_per_mol, 1e-3, 1e12, "l/mol", "eta"),
      field("length_pole_k", &H::length_pole_k, 1.0001, 100.0, "", "k (pole of rho)"),
      field("activity_min", &H::activity_min, 1e-6, 0.5, "", "q0, activity at gamma = 0"),
      field("exponent_nu", &H::exponent_nu, 0.1, 20.0, "", "nu"),
  };
  return table;
}

// primary MTU parameters with their plausible ranges (muscle-model.md §6)
const std::vector<Field<MtuParams>>& mtuFields() {
  using M = MtuParams;
  static const std::vector<Field<M>> table{
      field("max_isometric_force_N", &M::max_isometric_force_N, 1e-3, 1e5, "N", "F_max"),
      field("optimal_fiber_length_m", &M::optimal_fiber_length_m, 1e-3, 1.0, "m", "l_CE,opt"),
      field("tendon_slack_length_m", &M::tendon_slack_length_m, 1e-4, 2.0, "m", "l_SEE,0"),
      field("width_descending", &M::width_descending, 1e-3, 5.0, "", "Delta W_des"),
      field("width_ascending", &M::width_ascending, 1e-3, 5.0, "", "Delta W_asc"),
      field("exponent_descending", &M::exponent_descending, 1.0, 10.0, "", "nu_CE,des"),
      field("exponent_ascending", &M::exponent_ascending, 1.0, 10.0, "", "nu_CE,asc"),
      field("hill_a_rel0", &M::hill_a_rel0, 1e-3, 10.0, "", "A_rel,0"),
      field("hill_b_rel0_per_s", &M::hill_b_rel0_per_s, 1e-3, 100.0, "1/s", "B_rel,0"),
      field("eccentric_slope_factor", &M::eccentric_slope_factor, 1.0, 10.0, "", "S_e"),
      field("eccentric_force_factor", &M::eccentric_force_factor, 1.0001, 10.0, "", "F_e"),
      field("pee_rest_length_rel", &M::pee_rest_length_rel, 0.1, 3.0, "", "L_PEE,0"),
      field("pee_exponent", &M::pee_exponent, 1.0, 10.0, "", "nu_PEE"),
      field("pee_force_rel", &M::pee_force_rel, 0.0, 100.0, "", "F_PEE / F_max"),
      field("sde_damping_scale", &M::sde_damping_scale, 0.0, 100.0, "", "D_SE"),
      field("sde_min_damping_rel", &M::sde_min_damping_rel, 0.0, 1.0, "", "R_SE"),
      field("see_nonlinear_strain", &M::see_nonlinear_strain, 1e-5, 1.0, "", "Delta U_SEE,nll"),
      field("see_linear_strain", &M::see_linear_strain, 1e-5, 1.0, "", "Delta U_SEE,l"),
      field("see_transition_force_N", &M::see_transition_force_N, 1e-3, 1e5, "N",
            "Delta F_SEE,0 (default 0.4 F_max)"),
  };
  return table;
}

const std::vector<Field<IntegratorParams>>& integratorFields() {
  using I = IntegratorParams;
  static const std::vector<Field<I>> table{
      field("relative_tolerance", &I::relative_tolerance, 1e-13, 1e-2, "", "CVODE rtol"),
      field("absolute_tolerance_angle_rad", &I::absolute_tolerance_angle_rad, 1e-15, 1e-2, "rad",
            "CVODE atol of the joint angles"),
      field("absolute_tolerance_velocity_rad_per_s", &I::absolute_tolerance_velocity_rad_per_s,
            1e-15, 1e-1, "rad/s", "CVODE atol of the joint velocities"),
      field("absolute_tolerance_fiber_m", &I::absolute_tolerance_fiber_m, 1e-16, 1e-3, "m",
            "CVODE atol of the fibre lengths"),
      field("absolute_tolerance_calcium", &I::absolute_tolerance_calcium, 1e-16, 1e-2, "",
            "CVODE atol of the calcium states"),
      field("max_step_s", &I::max_step_s, 1e-6, 1.0, "s", "largest CVODE step"),
      field("max_steps_per_advance", &I::max_steps_per_advance, 10, 100000000, "",
            "CVODE steps per advance() at most"),
  };
  return table;
}

const std::vector<Field<HumanArmParams>>& humanArmFields() {
  static const std::vector<Field<HumanArmParams>> table{
      field("min_fiber_length_rel", &HumanArmParams::min_fiber_length_rel, 1e-3, 0.99, "",
            "lower guard on the fibre length, relative to l_CE,opt"),
  };
  return table;
}

void validateHumanArmParams(const HumanArmParams& p) {
  validateArm2Params(p.skeleton);
  validateHatzeParams(p.activation);  // the model's own preconditions (k > 1, ...)
  checkFields(hatzeFields(), p.activation, "activation");  // the settings' plausible ranges
  // an empty muscle list is a bare skeleton (energy checks); project files require muscles
  for (size_t i = 0; i < p.muscles.size(); ++i) {
    const std::string field = "muscles[" + std::to_string(i) + "]";
    if (p.muscles[i].name.empty()) throw std::invalid_argument(field + ".name: must not be empty");
    checkFields(mtuFields(), p.muscles[i].mtu, field);
    MtuParams copy = p.muscles[i].mtu;
    try {
      deriveMtuConstants(copy);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(field + "." + e.what());
    }
  }
  for (const auto& [a, b] : p.antagonist_pairs) {
    const int n = static_cast<int>(p.muscles.size());
    if (a < 0 || b < 0 || a >= n || b >= n || a == b)
      throw std::invalid_argument(
          "antagonist_pairs: (" + std::to_string(a) + ", " + std::to_string(b) +
          ") must be two different muscle indices in [0, " + std::to_string(n - 1) + "]");
  }
  checkFields(humanArmFields(), p, "plant");
  checkFields(integratorFields(), p.integrator, "integrator");
  const SettleOptions& s = p.settle;
  checkFields(settleFields(), s, "settle");
  if (!(s.hold_time_s < s.timeout_s))
    throw std::invalid_argument("settle.hold_time_s: must be below settle.timeout_s");
  if (!(s.sample_interval_s <= s.hold_time_s))
    throw std::invalid_argument("settle.sample_interval_s: must be <= settle.hold_time_s");
}

}  // namespace eq
