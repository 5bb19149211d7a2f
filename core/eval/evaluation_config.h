// What a project evaluates and where (paper Sec. V-A), next to the evaluations themselves, with
// the settings tables of project section "evaluation" (core/base/field_table.h). The JSON of
// these tables is written and read by core/project (evaluation_json.cpp), which sits above.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/base/field_table.h"
#include "core/eval/evaluation.h"
#include "core/eval/tracking.h"
#include "core/learn/target_paths.h"

namespace eq {

/// Where and how the policy is evaluated (paper Sec. V-A).
struct EvaluationConfig {
  Eigen::Vector2d grid_center_offset_m{0.0, 0.0};  ///< grid centre relative to x0
  double grid_half_width_x_m{0.1};
  double grid_half_width_y_m{0.1};
  int grid_nx{6};
  int grid_ny{6};
  bool grid_from_rest{false};  ///< robot: every evaluation reach from rest
  int evaluate_every{100};     ///< grid evaluation during babbling every k samples (0: off)
  double circle_radius_m{0.05};
  int circle_targets{50};
  double circle_duration_s{5.0};
  bool circle_enabled{true};
  StiffnessModulationConfig stiffness;  ///< the paper's rows run with drift_control off
  bool stiffness_enabled{true};
  /// Beyond the paper (issue 13): the drift-free nullspace run beside the paper's two
  /// (stiffness.drift_control), the tracking circle beside the static one, and the request of
  /// stiffness on command (`equilibria stiffen`, the Co-contraction panel).
  bool drift_free_enabled{true};
  TrackingConfig tracking;
  StiffenRequest stiffen;
};

/// The tables of section "evaluation": its own scalars, "evaluation.stiffness" (with the probe
/// of stiffnessProbeFields() in the same object), "evaluation.stiffness.drift_free" (the switch
/// of driftFreeSwitchFields() and driftControlFields()), "evaluation.tracking" and
/// "evaluation.stiffen".
const std::vector<Field<EvaluationConfig>>& evaluationFields();
const std::vector<Field<StiffnessModulationConfig>>& stiffnessModulationFields();
const std::vector<Field<EvaluationConfig>>& driftFreeSwitchFields();
const std::vector<Field<DriftControl>>& driftControlFields();
const std::vector<Field<TrackingConfig>>& trackingFields();
const std::vector<Field<StiffenRequest>>& stiffenFields();

/// The paper's stiffness direction for m controls: 0.1 on every even-indexed muscle
/// (0.1, 0, 0.1, 0, 0.1, 0), the default of evaluation.stiffness.delta_a.
Eigen::VectorXd defaultStiffnessDirection(int m);

/// The evaluation grid of a project around x0, shifted (at most 5 mm) so that no grid target lies
/// within 2 mm of a training target (the grid must test generalisation, paper Sec. V).
TargetList projectEvaluationGrid(const EvaluationConfig& e, const Eigen::Vector2d& x0_m,
                                 const TargetList& training_path);

}  // namespace eq
