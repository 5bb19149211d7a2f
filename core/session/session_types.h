// Values that cross the line between the GUI thread and the SessionWorker (DESIGN.md §5,
// STYLE.md §8): small copyable structs, registered with Qt's meta-type system so that queued
// signals can carry them.
#pragma once

#include <Eigen/Core>
#include <QMetaType>
#include <QString>
#include <memory>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"
#include "core/plant/plant.h"
#include "core/plant/settle.h"
#include "core/project/project.h"

namespace eq {

/// Everything the views need after a project was opened or the learner was reset: the settings
/// (a Project without dataset and network), the plant's description, the learner's targets, the
/// dataset so far, and reference postures.
struct SessionSnapshot {
  Project settings;         ///< dataset and network stripped; history kept
  QString file_path;        ///< empty for an unsaved project
  bool after_reset{false};  ///< a learner reset (the dataset differs from the file)
  bool recovered{false};    ///< rebuilt from the journal of an interrupted session
  PlantInfo info;
  bool initialised{false};  ///< the learner has x0 and a model
  Eigen::Vector2d x0_m{Eigen::Vector2d::Zero()};
  TargetList training_targets;
  TargetList grid_targets;
  std::vector<Sample> samples;  ///< the dataset
  PlantSnapshot rest;           ///< rest posture (u = 0)
  PlantSnapshot u0_posture;     ///< equilibrium of u0
  PlantSnapshot current;        ///< the plant now
};

/// One babbling step as the views see it.
struct StepSnapshot {
  StepReport report;          ///< target, u before/after noise, reached x, model error, timings
  Sample sample;              ///< the stored sample
  PlantSnapshot plant;        ///< the settled posture
  int samples{0};             ///< dataset size after the step
  int budget{0};              ///< babbling.samples
  int run_done{0};            ///< steps done in the current run
  int run_total{0};           ///< steps requested in the current run
  double run_elapsed_s{0.0};  ///< wall time since the run started
  double eta_s{-1.0};         ///< estimated wall time left in the run (< 0: unknown)
};

/// What the worker is doing (status bar, run controls).
struct RunStatus {
  enum class Activity { Idle, Loading, Babbling, Paused, Evaluating, Reaching, Nullspace, Saving };
  Activity activity{Activity::Idle};
  QString text;           ///< human-readable, e.g. "babbling 12 / 50"
  int done{0}, total{0};  ///< progress of the current job (total 0: indeterminate)
  double eta_s{-1.0};
  bool busy() const { return activity != Activity::Idle && activity != Activity::Paused; }
};

/// A request to reach one target: the policy (eq. 4), then `feedback_steps` steps of eq. 8.
struct ReachRequest {
  Eigen::Vector2d x_ref_m{Eigen::Vector2d::Zero()};
  int feedback_steps{3};
  double feedback_gain{0.8};          ///< alpha of eq. 8
  double frame_interval_s{1.0 / 60};  ///< simulated time between animation frames
};

/// One phase of a reach: the policy's stimulation (index 0) or feedback step `index` (eq. 8),
/// with the simulated transient as animation frames.
struct ReachPhase {
  int index{0};
  int total_phases{1};
  Eigen::Vector2d x_ref_m{Eigen::Vector2d::Zero()};
  Eigen::VectorXd u;
  Eigen::Vector2d x_m{Eigen::Vector2d::Zero()};
  double error_m{0.0};
  bool reachable{true};     ///< the policy met eq. 4b on the model
  double model_gap_m{0.0};  ///< |phi(u) - x_ref| of the policy's answer
  bool settled{false};
  /// A simulated plant with sensor noise: the true hand's distance from x_ref (error_m is the
  /// measured one, as on a robot). -1 where the plant has no noise or no truth to tell.
  double true_error_m{-1.0};
  bool from_rest{false};  ///< this phase started from rest (a history-dependent plant)
  std::vector<PlantSnapshot> frames;
  double frame_interval_s{1.0 / 60};
  bool last{false};
};

/// Co-contraction request (eq. 14): `projections` projections of delta_a from the current
/// reach's stimulation, with or without the feedback term.
struct NullspaceRequest {
  Eigen::VectorXd delta_a;
  int projections{0};
  bool feedback{true};
  double feedback_gain{0.5};
  double nullspace_step{0.01};
  bool measure_stiffness{true};
  /// > 0: stiffness on command (core/eval/tracking.h) instead of `projections`: the drift-free
  /// walk until the measured minor eigenvalue reaches this [N/m] or the stimulation bound.
  double min_stiffness_N_per_m{0.0};
  /// > 0 (and min_stiffness_N_per_m 0): stiffness on command as this times the minor eigenvalue
  /// measured at the walk's start (a scale of today's ellipse).
  double stiffen_scale{0.0};
  bool stiffen() const { return min_stiffness_N_per_m > 0.0 || stiffen_scale > 0.0; }
};

/// State of the co-contraction update.
struct NullspaceState {
  int projections{0};  ///< done so far
  int requested{0};
  Eigen::Vector2d x_ref_m{Eigen::Vector2d::Zero()};
  Eigen::Vector2d x_m{Eigen::Vector2d::Zero()};
  Eigen::VectorXd u;
  double drift_mm{0.0};  ///< |x - x_ref|
  PlantSnapshot plant;
  /// Measured at the end of a request (null while it runs). On the heap: Qt allocates queued
  /// signal arguments with plain operator new (16-byte aligned), too little for the Matrix2d in
  /// StiffnessResult under AVX.
  std::shared_ptr<const StiffnessResult> stiffness;
  bool hasStiffness() const { return stiffness && stiffness->ok; }
  bool done{false};  ///< the request is complete
  /// Stiffness on command: "reached", "stimulation bound", "max projections" or the failure.
  std::string stiffen_outcome;
  double stiffen_requested_N_per_m{0.0};  ///< the minor eigenvalue asked for (scale: resolved)
  bool stiffen_failed{false};             ///< stiffen_outcome is the failure's message
};

/// One method of the comparison (paper Fig. 6): babbled from u0 with the project's budget on a
/// fresh plant, then evaluated on the grid.
struct MethodResult {
  std::string name, label;  ///< "ours" / "goal-directed babbling + eq. 4", ...
  bool ok{false};
  std::string message;  ///< why it failed
  int samples{0};
  ReachSummary grid;  ///< unsettled reaches counted where the timeout left the hand
  double wall_s{0.0};
};

/// Result of an evaluation run from the GUI (or every K samples while babbling).
struct EvaluationSnapshot {
  enum class Kind { Grid, Circle, Stiffness, Compare };
  Kind kind{Kind::Grid};
  int samples{0};
  bool during_babbling{false};
  GridEvaluation grid;
  CircleEvaluation circle;
  /// The arm during the circle's moving part, every 1/30 s of circle time (for the replay).
  std::vector<PlantSnapshot> circle_frames;
  std::vector<double> circle_frame_times_s;
  StiffnessRun with_feedback, without_feedback;
  std::vector<MethodResult> methods;
  bool ok{true};
  QString message;
};

/// An interrupted session found when a project was opened: its journal holds more samples than
/// the saved project and was written after it (SessionWorker::recoveryAvailable).
struct RecoveryOffer {
  QString project_path;
  QString journal_path;
  int journal_samples{0};  ///< samples in the journal
  int project_samples{0};  ///< samples in the saved project
  QString journal_time;    ///< when the journal was last written (local time, ISO 8601)
};

/// Where the workbench journals a session (docs/journal-format.md): beside its project file,
/// `DIR/NAME.journal.eqj` for `DIR/NAME.json`; for an untitled project (empty path) in the
/// application's data directory, `<AppDataLocation>/journals/untitled-<pid>.journal.eqj`.
QString workbenchJournalPath(const QString& project_path);

/// Registers the types above for queued connections. Idempotent. Each type is at most 16-byte
/// aligned (checked at compile time), as Qt's queued connections require.
void registerSessionTypes();

/// The settings part of a project (dataset and network removed).
Project settingsOnly(const Project& p);

}  // namespace eq

Q_DECLARE_METATYPE(eq::Project)
Q_DECLARE_METATYPE(eq::SessionSnapshot)
Q_DECLARE_METATYPE(eq::StepSnapshot)
Q_DECLARE_METATYPE(eq::RunStatus)
Q_DECLARE_METATYPE(eq::ReachRequest)
Q_DECLARE_METATYPE(eq::ReachPhase)
Q_DECLARE_METATYPE(eq::NullspaceRequest)
Q_DECLARE_METATYPE(eq::NullspaceState)
Q_DECLARE_METATYPE(eq::EvaluationSnapshot)
Q_DECLARE_METATYPE(eq::PlantSnapshot)
Q_DECLARE_METATYPE(eq::HistoryEntry)
Q_DECLARE_METATYPE(eq::RecoveryOffer)
