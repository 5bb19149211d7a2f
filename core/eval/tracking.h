// Beyond the paper's static reaching (issue 13): following a target path in time with the
// tools the method already has, a phase lead measured from the arm's own step response, the
// eq. 8 feedback on the hand at a robot's control rate, and extra co-contraction through the
// nullspace (eq. 10); and stiffness on command, a drift-free eq. 14 walk until the measured
// hand stiffness meets a request.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/differentiable_map.h"
#include "core/learn/policy.h"
#include "core/learn/target_paths.h"
#include "core/plant/plant.h"
#include "core/plant/settle.h"

namespace eq {

/// Settings of the tracking mode; each part can be switched on and off on its own.
struct TrackingConfig {
  bool enabled{true};            ///< run the tracking circle beside the paper's static circle
  double control_rate_hz{50.0};  ///< policy updates and hand measurements per second
  /// Phase lead: command x_ref(t) + T x_ref'(t), the inverse of a first-order lag with time
  /// constants T (per axis x, y), so that the lagging arm lands on x_ref(t).
  bool phase_lead{true};
  /// Lead time constant [s]; < 0: measured from the arm's step response at the path's start.
  double lead_s{-1.0};
  /// Eq. 8 feedback on the measured hand, accumulated every control step (integral action).
  bool feedback{true};
  double feedback_gain{0.05};  ///< alpha per control step, in (0, 1]; 0.3 oscillates
  /// Extra co-contraction: u + level N(J) delta_a (eq. 10) on every command, which stiffens
  /// the arm without moving the hand (to first order); delta_a of the stiffness evaluation.
  bool cocontraction{false};
  double cocontraction_level{0.5};  ///< stimulation along N(J) delta_a / |delta_a|
  /// Circle durations of the error-vs-duration figure (static and tracking mode each).
  std::vector<double> durations_s{1.0, 2.0, 5.0, 10.0, 20.0};
};

/// A target path in time: polyline `points` traversed at constant speed in `duration_s`
/// (closed: back to the first point at the end).
struct TimedPath {
  TargetList points;
  double duration_s{5.0};
  bool closed{true};
  /// Position and velocity at time t in [0, duration_s] (clamped), piecewise linear.
  Eigen::Vector2d at(double t_s) const;
  Eigen::Vector2d velocity(double t_s) const;
  /// Distance of p from the polyline [m].
  double distance(const Eigen::Vector2d& p_m) const;
};
/// The circle of the paper's tracking test (counter-clockwise from angle 0), as a fine polyline.
TimedPath circlePath(const Eigen::Vector2d& center_m, double radius_m, double duration_s,
                     int points = 720);

/// Time constants [s] of the arm's response to a small step of the target along x and along y
/// from the equilibrium at x_m: the time the hand needs for 63 % of its way to the new
/// equilibrium (a first-order lag's tau). Leaves the plant at the equilibrium for x_m.
struct StepResponse {
  Eigen::Vector2d tau_s{Eigen::Vector2d::Zero()};
  bool ok{false};
  std::string message;
};
StepResponse measureStepResponse(Plant& plant, const DifferentiableMap& model,
                                 const PolicyConfig& policy, const Eigen::Vector2d& x_m,
                                 const SettleOptions& settle, double step_m = 0.005,
                                 double sample_interval_s = 0.005);

struct TrackingResult {
  std::vector<double> time_s;
  std::vector<Eigen::Vector2d> hand_m, reference_m;
  std::vector<Eigen::VectorXd> stimulations;        ///< one per control step
  Eigen::Vector2d lead_s{Eigen::Vector2d::Zero()};  ///< used (measured or configured)
  double mean_path_error_mm{0.0};                   ///< mean distance of the hand from the path
  double max_path_error_mm{0.0};
  double mean_target_error_mm{0.0};  ///< mean distance from x_ref(t)
  double mean_stimulation{0.0};
  bool ok{false};
  std::string message;
};
/// Follows `path` from rest on the equilibrium of its first point: every 1 / control_rate_hz
/// the command u = clamp(pi(x_ref + T x_ref') + du + level N delta_a), with du accumulating
/// eq. 8 steps alpha J^+ (x_ref - x_measured). The hand is sampled every sample_interval_s.
TrackingResult evaluateTracking(Plant& plant, const DifferentiableMap& model,
                                const PolicyConfig& policy, const TimedPath& path,
                                const TrackingConfig& cfg, const Eigen::VectorXd& delta_a,
                                const SettleOptions& settle, double sample_interval_s = 0.005);

/// One row of the error-vs-duration figure.
struct DurationErrors {
  double duration_s{0.0};
  double static_mm{0.0};    ///< the paper's static mode (evaluateCircle)
  double tracking_mm{0.0};  ///< evaluateTracking
  bool ok{false};
};
std::vector<DurationErrors> circleErrorVsDuration(Plant& plant, const ForwardModel& model,
                                                  const PolicyConfig& policy,
                                                  const Eigen::Vector2d& center_m, double radius_m,
                                                  int count, const TrackingConfig& cfg,
                                                  const Eigen::VectorXd& delta_a,
                                                  const SettleOptions& settle);

/// Stiffness on command at a target: walk eq. 14 (drift-free, evaluation.h) until the measured
/// minor eigenvalue reaches the request or the stimulation bound stops the walk.
struct StiffenRequest {
  double min_stiffness_N_per_m{0.0};  ///< > 0: minor eigenvalue wanted
  double scale{0.0};                  ///< > 0 (if min_stiffness is 0): times today's minor one
  int measure_every{10};              ///< projections between stiffness measurements
  int max_projections{1000};
};
struct StiffenStep {
  int projections{0};
  StiffnessResult stiffness;
  Eigen::VectorXd u;
  double drift_mm{0.0};
};
struct StiffenResult {
  std::vector<StiffenStep> path;  ///< at 0 projections and every measure_every
  double requested_N_per_m{0.0};
  bool reached{false};
  /// "reached", "stimulation bound" (no change possible inside the box), "max projections",
  /// or the failure
  std::string stop_reason;
  double max_drift_mm{0.0};
  bool ok{false};
  std::string message;
};
StiffenResult stiffenToRequest(Plant& plant, const DifferentiableMap& model,
                               const PolicyConfig& policy, const StiffnessModulationConfig& walk,
                               const StiffenRequest& request, const SettleOptions& settle);

/// The final evaluations beyond the paper, beside its rows (which they leave unchanged): the
/// drift-free nullspace run, the tracking circle of the paper's size and duration, and the
/// error-vs-duration rows of both modes. Each part runs only if enabled.
struct BeyondThePaper {
  bool drift_free_ran{false};
  StiffnessRun drift_free;
  bool tracking_ran{false};
  TrackingResult tracking;
  std::vector<DurationErrors> durations;
};
struct CircleSpec {
  Eigen::Vector2d center_m{Eigen::Vector2d::Zero()};
  double radius_m{0.05};
  int targets{50};
  double duration_s{5.0};
};
BeyondThePaper evaluateBeyondThePaper(Plant& plant, const ForwardModel& model,
                                      const PolicyConfig& policy, const SettleOptions& settle,
                                      const CircleSpec& circle, bool circle_enabled,
                                      const StiffnessModulationConfig& stiffness,
                                      bool drift_free_enabled, const TrackingConfig& tracking);

}  // namespace eq
