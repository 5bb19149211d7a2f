// Parameters of the sagittal 2-joint, 6-MTU human arm (arm-model.md). Defaults equal the bundled
// projects/human-arm.json; core/project reads and validates the JSON into these structs.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/muscle/haeufle_mtu.h"
#include "core/muscle/hatze_activation.h"
#include "core/plant/arm2_dynamics.h"
#include "core/plant/settle.h"

namespace eq {

/// Polynomial MTU path (Arm26, arm-model.md §6.1):
/// l_MTU(q) = a0 + sum_j a1_j (q_j - ref_j) + a2_j (q_j - ref_j)^2; moment arm R_j = -dl/dq_j.
struct MusclePath {
  double offset_m{0.0};                                           ///< a0
  Eigen::Vector2d linear_m_per_rad{Eigen::Vector2d::Zero()};      ///< a1 (shoulder, elbow)
  Eigen::Vector2d quadratic_m_per_rad2{Eigen::Vector2d::Zero()};  ///< a2
  Eigen::Vector2d reference_rad{1.5707963267948966, 0.0};         ///< theta_ref
};

/// One muscle of the arm: name, MTU parameters (derived constants filled), path.
struct ArmMuscle {
  std::string name;
  MtuParams mtu;
  MusclePath path;
  /// a0 calibration rule of arm-model.md §6.3: l_MTU(q*) = l_opt + l_SEE,0 at this posture.
  Eigen::Vector2d optimum_posture_rad{Eigen::Vector2d::Zero()};
};

/// Integrator settings for CVODE (BDF, dense direct linear solver).
struct IntegratorParams {
  double relative_tolerance{1e-6};
  double absolute_tolerance_angle_rad{1e-7};
  double absolute_tolerance_velocity_rad_per_s{1e-6};
  double absolute_tolerance_fiber_m{1e-8};
  double absolute_tolerance_calcium{1e-7};
  double max_step_s{0.02};
  int max_steps_per_advance{20000};
};

/// The settings tables of a human arm's project "plant" object beside arm2Fields() and
/// settleFields(): "activation" (HatzeParams), each "muscles[i]" (MtuParams; the primary three
/// are required there), "integrator" and the plant's own scalars. validateHumanArmParams
/// checks these ranges.
const std::vector<Field<HatzeParams>>& hatzeFields();
const std::vector<Field<MtuParams>>& mtuFields();
const std::vector<Field<IntegratorParams>>& integratorFields();

struct HumanArmParams {
  Arm2Params skeleton;
  HatzeParams activation;
  std::vector<ArmMuscle> muscles;  ///< paper order: EF, EE, BiF, BiE, SF, SE
  std::vector<std::pair<int, int>> antagonist_pairs{{0, 1}, {2, 3}, {4, 5}};
  /// CE length floor as a fraction of l_opt (arm-model.md §10, §15.2 f).
  double min_fiber_length_rel{0.05};
  IntegratorParams integrator;
  SettleOptions settle;
};

/// The arm of arm-model.md with the a0 values computed from the §6.3 rule.
HumanArmParams defaultHumanArmParams();
/// Sets each muscle's path offset a0 from its optimum posture (arm-model.md §6.3).
void calibratePathOffsets(HumanArmParams& p);
/// Throws std::invalid_argument naming the field (e.g. "muscles[2].max_isometric_force_N").
void validateHumanArmParams(const HumanArmParams& p);

/// l_MTU [m] and dl_MTU/dq [m/rad] of one path at q.
double musclePathLength_m(const MusclePath& path, const Eigen::Vector2d& q_rad);
Eigen::Vector2d musclePathGradient_m_per_rad(const MusclePath& path, const Eigen::Vector2d& q_rad);

/// The plant-level scalars of a human arm (min_fiber_length_rel).
const std::vector<Field<HumanArmParams>>& humanArmFields();

}  // namespace eq
