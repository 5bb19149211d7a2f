// Evaluations of a learned policy on a plant (paper Sec. V-A): point reaching on a grid, circle
// following, and stiffness modulation through the muscle Jacobian's nullspace (eq. 14).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/learn/forward_model.h"
#include "core/learn/jacobian_tools.h"
#include "core/learn/policy.h"
#include "core/base/rng.h"
#include "core/learn/target_paths.h"
#include "core/plant/plant.h"
#include "core/plant/settle.h"

namespace eq {

/// One reach of an evaluation.
struct ReachResult {
  Eigen::VectorXd x_ref, u, x, predicted_x;
  double error_m{0.0};
  bool settled{false};
  bool policy_constraint_met{false};
  double policy_s{0.0};
};

/// Summary of a set of reaches (errors in mm as the paper reports them).
struct ReachSummary {
  int count{0};
  int failed{0};  ///< reaches that did not settle within the timeout
  double mean_error_mm{0.0}, sd_error_mm{0.0}, max_error_mm{0.0}, median_error_mm{0.0};
  double mean_stimulation{0.0};  ///< mean over reaches and muscles of u
  int zero_component_count{0};   ///< solutions with at least one u_i < zero_threshold
  double zero_threshold{1e-3};
};

struct GridEvaluation {
  std::vector<ReachResult> reaches;  ///< in the order reached
  /// summariseAllReaches: the one summary rule of every grid (run, compare, workbench).
  ReachSummary summary;
};

/// Reaches every target once in an order shuffled with `seed`. from_rest false: each reach starts
/// at the previous equilibrium (paper, simulation); true: from rest (robot).
GridEvaluation evaluateGrid(Plant& plant, const ForwardModel& model, const PolicyConfig& policy,
                            const TargetList& targets, const SettleOptions& settle, bool from_rest,
                            std::uint64_t seed);

/// Any learned policy x_ref -> u (eq. 4 on a model, or a baseline's inverse network, baselines.h);
/// evaluations use its u, predicted_x (may be NaN) and constraint_met.
using PolicyFn = std::function<PolicyResult(const Eigen::Vector2d& x_ref)>;
/// evaluateGrid with any policy; the eq. 4 overload above is this one with solvePolicy.
GridEvaluation evaluateGrid(Plant& plant, const PolicyFn& policy, const TargetList& targets,
                            const SettleOptions& settle, bool from_rest, std::uint64_t seed);
/// Errors over the settled reaches only (`failed` counts the others): a building block, not the
/// summary of a grid.
ReachSummary summariseReaches(const std::vector<ReachResult>& reaches);
/// The summary of a grid over all its reaches: one that did not settle within the timeout counts
/// with the hand where the timeout left it (excluding it would reward a policy for sending the
/// arm where it never comes to rest); `failed` still counts them. evaluateGrid fills
/// GridEvaluation::summary with this, so run, compare and the workbench use this one rule.
ReachSummary summariseAllReaches(const GridEvaluation& grid);

/// Circle following (paper Fig. 4b): the static policy for each target, switched at equal
/// intervals over `duration_s`, integrated dynamically from the equilibrium of the first one.
/// Called after each sample of the circle's moving part with its time [s] from the start of
/// the circle (the workbench records the arm there to replay it; it must not move the plant).
using CircleSampleFn = std::function<void(double time_s)>;
struct CircleEvaluation {
  TargetList targets;
  std::vector<Eigen::VectorXd> stimulations;
  std::vector<double> time_s;
  std::vector<Eigen::Vector2d> hand_m;  ///< sampled path
  double mean_path_error_mm{0.0};       ///< mean distance of the hand path from the circle
  double max_path_error_mm{0.0};
  double mean_target_error_mm{0.0};  ///< mean distance to the target active at that time
  /// The same stimulations held until each settles (from the previous equilibrium): what is
  /// left of the path error without the arm's dynamics, i.e. the policy's static accuracy.
  std::vector<Eigen::Vector2d> static_hand_m;
  double static_path_error_mm{0.0};    ///< mean distance of those equilibria from the circle
  double static_target_error_mm{0.0};  ///< mean distance of those equilibria from their targets
  bool ok{false};
  std::string message;
};
CircleEvaluation evaluateCircle(Plant& plant, const ForwardModel& model, const PolicyConfig& policy,
                                const Eigen::Vector2d& center_m, double radius_m, int count,
                                double duration_s, const SettleOptions& settle,
                                double sample_interval_s = 0.005,
                                const CircleSampleFn& on_sample = {});
/// evaluateCircle with any policy; the overload above is this one with solvePolicy.
CircleEvaluation evaluateCircle(Plant& plant, const PolicyFn& policy,
                                const Eigen::Vector2d& center_m, double radius_m, int count,
                                double duration_s, const SettleOptions& settle,
                                double sample_interval_s = 0.005,
                                const CircleSampleFn& on_sample = {});

/// Drift control of the eq. 14 walk (beyond the paper; off in the paper's rows): after each
/// projection, eq. 8 feedback steps until the hand is back within threshold_m of x_ref, and a
/// nullspace step that shrinks where a projection moved the hand (the learned Jacobian is off
/// there) and grows back, up to the nominal step, where it did not.
struct DriftControl {
  bool enabled{false};
  double threshold_m{0.0005};          ///< inner feedback until |x - x_ref| is below this
  int max_inner_steps{10};             ///< inner feedback steps per projection at most
  double max_move_m{0.0005};           ///< wanted hand move of one projection (sets the step)
  double min_step_fraction{0.02};      ///< the step never falls below this fraction of nominal
  double initial_step_fraction{0.25};  ///< the walk starts careful and grows by 1.25 a step
  /// The hand is watched while each state settles: once it is further than threshold_m +
  /// max_move_m from x_ref (a steep spot of the equilibrium map, where one nominal projection
  /// moved it 3 mm on seed 4), the eq. 8 steps start from where it is, not after it settled.
  double guardRadius_m() const { return threshold_m + max_move_m; }
};

/// Stiffness modulation (eq. 14) at x_ref from u = pi(x_ref).
struct StiffnessModulationConfig {
  Eigen::Vector2d x_ref_m{0.5, 0.0};
  Eigen::VectorXd delta_a;  ///< paper: (0.1, 0, 0.1, 0, 0.1, 0)
  double feedback_gain{0.5};
  double nullspace_step{0.01};
  int projections{200};
  std::vector<int> measure_at{0, 100, 200};  ///< projections at which stiffness is measured
  StiffnessOptions stiffness;
  DriftControl drift_control;
};
struct StiffnessIteration {
  int k{0};
  Eigen::VectorXd u;
  Eigen::VectorXd force_N;  ///< muscle forces at the settled state
  Eigen::Vector2d x_m{Eigen::Vector2d::Zero()};
  Eigen::Vector2d drift_m{Eigen::Vector2d::Zero()};  ///< x - x_ref
};
struct StiffnessRun {
  bool with_feedback{true};
  std::vector<StiffnessIteration> iterations;
  std::vector<std::pair<int, StiffnessResult>> ellipses;
  double max_drift_mm{0.0};  ///< max |x - x_ref| after the first iteration
  Eigen::Vector2d final_drift_mm{Eigen::Vector2d::Zero()};
  /// Drift control only: inner feedback steps taken, and the max drift over every settled
  /// state (also before the inner steps corrected it), which max_drift_mm then equals.
  int inner_steps{0};
  double mean_step_fraction{1.0};  ///< mean nullspace step over the nominal one
  bool ok{false};
  std::string message;
};
StiffnessRun evaluateStiffnessModulation(Plant& plant, const DifferentiableMap& model,
                                         const PolicyConfig& policy,
                                         const StiffnessModulationConfig& cfg,
                                         const SettleOptions& settle, bool with_feedback);

/// The eq. 14 walk one projection at a time (evaluateStiffnessModulation and stiffness on
/// command, tracking.h, share it). start() solves u = pi(x_ref) and settles from rest (with
/// drift control, then corrects the hand onto x_ref by eq. 8 steps).
class NullspaceWalk {
 public:
  NullspaceWalk(Plant& plant, const DifferentiableMap& model, const PolicyConfig& policy,
                const StiffnessModulationConfig& cfg, const SettleOptions& settle,
                bool with_feedback);
  bool start();
  /// One projection (with cfg.drift_control: and its inner feedback steps); false on failure.
  bool project(int k);
  const StiffnessIteration& current() const { return current_; }
  /// Size of the last projection's change of u (0 when the bounds left no room).
  double lastChange() const { return last_change_; }
  int innerSteps() const { return inner_steps_; }
  double stepFraction() const {
    return cfg_.nullspace_step > 0.0 ? step_ / cfg_.nullspace_step : 1.0;
  }
  /// Largest |x - x_ref| [m] over every settled state after start (drift control), or over the
  /// projections' states (paper).
  double maxDrift_m() const { return max_drift_m_; }
  const std::string& message() const { return message_; }

 private:
  /// Holds u until it settles (drift control: or the hand leaves the guard radius).
  bool settleAt(const Eigen::VectorXd& u, int k);
  bool correct(int k);  ///< drift control's inner eq. 8 steps
  Plant& plant_;
  const DifferentiableMap& model_;
  const PolicyConfig& policy_;
  const StiffnessModulationConfig& cfg_;
  const SettleOptions& settle_;
  bool with_feedback_;
  StimulationBounds bounds_;
  Eigen::VectorXd u_;
  Eigen::Vector2d x_m_{Eigen::Vector2d::Zero()};
  StiffnessIteration current_;
  double step_{0.0}, last_change_{0.0}, max_drift_m_{0.0};
  bool left_guard_{false};  ///< the last hold stopped at the guard radius, still moving
  int inner_steps_{0};
  std::string message_;
};

}  // namespace eq
