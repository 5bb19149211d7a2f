// Plant-independent equilibrium finding: hold u until the hand stops (DESIGN.md §2).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/base/field_table.h"
#include "core/plant/plant.h"

namespace eq {

/// Settle criterion: hand speed below a threshold for a hold time, within a timeout
/// (arm-model.md §15.3: 1 mm/s for 0.2 s, timeout 5 s).
struct SettleOptions {
  double speed_threshold_m_per_s{1e-3};
  double hold_time_s{0.2};
  double timeout_s{5.0};
  double sample_interval_s{1e-3};
  /// After the criterion holds, let the plant move onto its exact static equilibrium
  /// (Plant::polishEquilibrium) where it has one: removes the <= 0.9 mm residual creep.
  bool polish_static{true};
  /// Keep the hand trajectory (one point per sample) in the result.
  bool record_trajectory{false};
  /// > 0: stop holding as soon as the hand is further than this from guard_center_m (the
  /// result is then not settled and says left_guard): a caller watching the hand while it moves
  /// can correct before it gets far (the drift-free nullspace walk).
  double guard_radius_m{0.0};
  Eigen::Vector2d guard_center_m{Eigen::Vector2d::Zero()};
};

/// Result of holding one stimulation.
struct Equilibrium {
  Eigen::VectorXd x;    ///< observed hand position at the end [m]
  bool settled{false};  ///< criterion met before the timeout
  double time_s{0.0};   ///< time held [s]
  StepResult step;      ///< last step status (a solver failure ends the settle)
  std::vector<Eigen::Vector2d> trajectory_m;  ///< hand samples when recorded
  std::vector<double> trajectory_time_s;
  bool left_guard{false};  ///< stopped by SettleOptions::guard_radius_m
  /// true when the sample may be used for learning: settled and no failure.
  bool usable() const { return settled && step.ok(); }
};

/// Holds `u` on `plant` from its current state until the settle criterion holds or the timeout
/// passes. Does not reset the plant: call plant.reset() first for a reach from rest.
Equilibrium settle(Plant& plant, const Eigen::VectorXd& u, const SettleOptions& options);

/// Static hand stiffness K [N/m] (2x2) measured by probing: at the settled state for `u`, hold
/// small hand forces of `probe_force_N` in `directions` evenly spaced directions for `hold_s`
/// each, from the same saved state, and fit K from the displacements (least squares of
/// dx = C f, K = C^-1, symmetrised). Needs Plant::info().has_exact_state.
struct StiffnessResult {
  Eigen::Matrix2d stiffness_N_per_m{Eigen::Matrix2d::Zero()};      ///< symmetric part of K
  Eigen::Matrix2d raw_stiffness_N_per_m{Eigen::Matrix2d::Zero()};  ///< before symmetrising
  Eigen::Vector2d eigenvalues_N_per_m{Eigen::Vector2d::Zero()};    ///< ascending
  double major_axis_angle_rad{0.0};  ///< direction of the largest eigenvalue from the x axis
  Eigen::Vector2d hand_m{Eigen::Vector2d::Zero()};  ///< equilibrium where it was measured
  bool ok{false};
  std::string message;
};
struct StiffnessOptions {
  double probe_force_N{0.2};
  int directions{8};
  double hold_s{12.0};
  double sample_interval_s{0.01};
};
StiffnessResult measureStiffness(Plant& plant, const Eigen::VectorXd& u,
                                 const StiffnessOptions& options = {});

/// The settings tables of SettleOptions (project "plant.settle"; record_trajectory is not a
/// setting) and of the stiffness probe (keys probe_*, read from "evaluation.stiffness").
const std::vector<Field<SettleOptions>>& settleFields();
const std::vector<Field<StiffnessOptions>>& stiffnessProbeFields();

}  // namespace eq
