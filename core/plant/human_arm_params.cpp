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

void validateHumanArmParams(const HumanArmParams& p) {
  validateArm2Params(p.skeleton);
  validateHatzeParams(p.activation);
  // an empty muscle list is a bare skeleton (energy checks); project files require muscles
  for (size_t i = 0; i < p.muscles.size(); ++i) {
    const std::string field = "muscles[" + std::to_string(i) + "]";
    if (p.muscles[i].name.empty()) throw std::invalid_argument(field + ".name: must not be empty");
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
      throw std::invalid_argument("antagonist_pairs: (" + std::to_string(a) + ", " +
                                  std::to_string(b) + ") must be two different muscle indices in [0, " +
                                  std::to_string(n - 1) + "]");
  }
  if (!(p.min_fiber_length_rel > 0.0 && p.min_fiber_length_rel < 1.0))
    throw std::invalid_argument("min_fiber_length_rel: " + std::to_string(p.min_fiber_length_rel) +
                                " is out of range (0, 1)");
  const IntegratorParams& ig = p.integrator;
  if (!(ig.relative_tolerance > 0.0 && ig.relative_tolerance < 1e-2))
    throw std::invalid_argument("integrator.relative_tolerance: " +
                                std::to_string(ig.relative_tolerance) +
                                " is out of range (0, 0.01)");
  if (!(ig.absolute_tolerance_angle_rad > 0 && ig.absolute_tolerance_velocity_rad_per_s > 0 &&
        ig.absolute_tolerance_fiber_m > 0 && ig.absolute_tolerance_calcium > 0))
    throw std::invalid_argument("integrator.absolute_tolerance_*: must be > 0");
  if (!(ig.max_step_s > 0.0)) throw std::invalid_argument("integrator.max_step_s: must be > 0");
  const SettleOptions& s = p.settle;
  if (!(s.speed_threshold_m_per_s > 0.0))
    throw std::invalid_argument("settle.speed_threshold_m_per_s: must be > 0");
  if (!(s.hold_time_s > 0.0 && s.hold_time_s < s.timeout_s))
    throw std::invalid_argument("settle.hold_time_s: must be > 0 and below settle.timeout_s");
  if (!(s.sample_interval_s > 0.0 && s.sample_interval_s <= s.hold_time_s))
    throw std::invalid_argument("settle.sample_interval_s: must be > 0 and <= settle.hold_time_s");
}

}  // namespace eq
