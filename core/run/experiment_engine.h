// The one experiment engine (issue 10): babble one sample at a time, evaluate the grid every
// `evaluation.evaluate_every` samples, keep the error curve, summarise by one rule, time the
// phases, estimate the time left, and run the final evaluations the project asks for.
// `equilibria run`, `equilibria compare`, the workbench's babbling and its method comparison all
// drive this class; they keep only presentation. QtCore at most (no widgets).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/eval/tracking.h"
#include "core/learn/babbler.h"
#include "core/learn/baselines.h"
#include "core/project/project.h"
#include "core/run/run_checkpoint.h"
#include "core/run/run_journal.h"

namespace eq {

/// One point of the error-vs-samples curve.
struct CurvePoint {
  int samples{0};
  ReachSummary grid;  ///< GridEvaluation::summary (the one rule) at that dataset size
};

/// The training time of the step that brings the dataset to k samples, t(k) = fixed_s +
/// per_sample_s * k: every retrain passes over the whole dataset (the O(n^2) growth of a run's
/// training cost), plus a fixed cost per call. Fitted by least squares to a run's steps.
struct TrainingCostModel {
  double fixed_s{0.0};
  double per_sample_s{0.0};
};

/// Least-squares fit of t(k) to `count` steps given the sums of k, k^2, t and k t (a negative
/// slope, from noise, becomes a constant cost).
TrainingCostModel fitTrainingCost(double count, double sum_k, double sum_kk, double sum_t,
                                  double sum_kt);

/// Time left of a babbling run at dataset size n_done of `budget` [s]: the training of the
/// steps n_done + 1 .. budget by `training`, and everything else (simulation, policy, grid
/// evaluations every K samples) at `other_per_step_s` per step. Returns 0 at the budget.
double estimateRemaining_s(int n_done, int budget, const TrainingCostModel& training,
                           double other_per_step_s);

/// Progress of a run, for every front end.
struct RunProgress {
  int samples{0};         ///< dataset size now
  int budget{0};          ///< dataset size at the end
  int start_samples{0};   ///< dataset size at markRunStart()
  double elapsed_s{0.0};  ///< wall time of the steps and evaluations since markRunStart()
  double eta_s{-1.0};     ///< estimateRemaining_s (-1: unknown, no step since markRunStart)
};

/// What one stepOnce() did.
struct EngineStep {
  StepReport report;      ///< the babbling step (report.fatal: the plant ended the run)
  bool evaluated{false};  ///< the grid was evaluated after this sample
  GridEvaluation grid;    ///< that evaluation (when evaluated)
  ReachSummary summary;   ///< grid.summary (when evaluated)
  RunProgress progress;
};

/// The final evaluations a project asks for (evaluation.circle_enabled, stiffness_enabled).
/// Add a new final evaluation as a member here and a stage in evaluateFinal().
struct FinalEvaluations {
  GridEvaluation grid;
  ReachSummary grid_summary;  ///< grid.summary
  bool circle_run{false};
  CircleEvaluation circle;
  bool stiffness_run{false};
  StiffnessRun stiffness_with_feedback, stiffness_without_feedback;
  /// Beyond the paper (core/eval/tracking.h), method `ours` only: the drift-free nullspace run,
  /// the tracking circle and the circle error vs duration of both modes.
  BeyondThePaper beyond;
  double evaluation_s{0.0};  ///< wall time of the circle and stiffness evaluations [s]
};

/// One learner (a MethodLearner: `ours` is the plain Babbler) on one plant, with the project's
/// evaluation schedule. The plant is the caller's (CLI: its own; workbench: the guarded one) and
/// must outlive the engine. Not thread-safe: one thread drives it.
class ExperimentEngine {
 public:
  /// Throws std::invalid_argument (naming the field) for settings that do not fit the plant.
  ExperimentEngine(Plant& plant, const Project& project, Method method = Method::Ours);

  /// Settles u0 and stores the first sample (Babbler::initialise); builds the grid.
  bool initialise(std::string* failure = nullptr);
  /// Continues a saved dataset and network instead of initialise(); builds the grid.
  void restore(Dataset dataset, ForwardModel model, const Eigen::Vector2d& x0_m);
  bool initialised() const { return learner_.babbler().initialised(); }

  /// One babbling sample, then the grid evaluation when the dataset size is a multiple of
  /// evaluate_every (and the plant has no fault): sampleOnce() + evaluateIfDue(). Requires
  /// initialise() or restore().
  EngineStep stepOnce();
  /// The two halves of stepOnce(), for a caller that treats the evaluation as a cancellable job
  /// (the workbench): the sample, and then the grid if one is due after it.
  EngineStep sampleOnce();
  bool evaluationDue() const;
  void evaluateIfDue(EngineStep* step);
  /// Checked after every grid evaluation: when it returns true the evaluation was cut short
  /// (the workbench's cancel) and is neither returned as evaluated nor added to the curve.
  void setAbortCheck(std::function<bool()> aborted) { aborted_ = std::move(aborted); }
  /// True when the budget is used or a step was fatal.
  bool finished() const { return fatal_ || learner_.babbler().budgetReached(); }
  bool fatal() const { return fatal_; }
  const std::string& fatalMessage() const { return fatal_message_; }
  /// stepOnce() until finished(), `progress` returns false or `cancel` becomes true.
  /// Returns the number of steps taken.
  int runToEnd(const std::function<bool(const EngineStep&)>& progress = {},
               const std::atomic<bool>* cancel = nullptr);

  /// The grid at the current dataset size, added to the curve if new. `reuse_last`: the last
  /// evaluation when it is at this size (same model, same seed, same result) without moving
  /// the plant; false: evaluated on the plant again (the workbench's Evaluate > Grid, which
  /// leaves the arm at the last grid target).
  GridEvaluation evaluateGridNow(bool reuse_last = true);
  /// The final grid, then the circle and the stiffness modulation if the project enables them.
  FinalEvaluations evaluateFinal();

  /// Appends every new sample (before the model trains on it) and every new curve point to
  /// `journal` (nullptr: none). The journal must outlive the engine's steps.
  void attachJournal(JournalWriter* journal);
  /// Resume: the samples of `recorded` are replayed instead of measured (index 0 by
  /// initialise(), the others by the next steps), and its curve points are taken instead of
  /// evaluating the grid again. `strict`: a replayed stimulation that differs from the one this
  /// run computes is an error (a journal of other settings); not strict (a saved project's
  /// dataset): the recorded sample is kept and divergedSamples() counts it. Call before
  /// initialise(). `in_journal`: the samples are in the attached journal already (a resume);
  /// false (a saved dataset): they are appended to it as they are replayed. Throws
  /// std::invalid_argument if the plant is not reset before every reach
  /// (babbling.reach_from_rest false), as the replay skips the plant.
  void replay(const JournalContents& recorded, bool strict = true, bool in_journal = true);
  /// Checkpoints (core/run/run_checkpoint.h): after every step that brings the dataset to a
  /// multiple of `every_samples` (and after the grid evaluation due then), the learner's state
  /// goes to `writer`, bound to the attached journal's bytes so far (nullptr or 0: none). Needs
  /// a journal and checkpointable(). The writer must outlive the engine's steps.
  void attachCheckpoints(CheckpointWriter* writer, int every_samples);
  /// True when the learner's whole state is in a checkpoint: methods without a strategy of their
  /// own (ours, lambda0, nonoise); the baselines' inverse networks and streams are not.
  bool checkpointable() const { return babbler().strategy() == nullptr; }
  /// Resume from a checkpoint instead of initialise(), after replay(): the journal's first
  /// `checkpoint.samples` samples and its curve up to there are taken as they are, the learner
  /// gets the saved state, and only the later samples of the journal are replayed. Throws
  /// std::invalid_argument (naming what) for a checkpoint that does not fit this run, and then
  /// leaves the engine as it was (initialise() replays the whole journal).
  void resumeFromCheckpoint(const RunCheckpoint& checkpoint);
  /// Dataset size of the checkpoint resumed from (0: none).
  int resumedFromCheckpoint() const { return resumed_from_checkpoint_; }
  /// Samples still to be replayed; replayed samples whose stimulation differed (not strict).
  int pendingReplay() const;
  int divergedSamples() const { return diverged_samples_; }

  /// Settings edits between steps (workbench): babbling from the next step, evaluation from
  /// the next grid.
  void setBabblingConfig(const BabblingConfig& config) { learner_.babbler().setConfig(config); }
  void setEvaluationConfig(const EvaluationConfig& config);

  const std::vector<CurvePoint>& curve() const { return curve_; }
  /// Starts the clock of the ETA at the current dataset size (done by the first step, and by
  /// the workbench at every Run).
  void markRunStart();
  /// Progress towards `target_samples` (-1: the budget) since markRunStart().
  RunProgress progress(int target_samples = -1) const;
  /// Wall time of all grid evaluations so far [s].
  double evaluation_s() const { return evaluation_s_; }
  const TargetList& grid() const { return grid_; }
  const EvaluationConfig& evaluationConfig() const { return evaluation_; }
  MethodLearner& learner() { return learner_; }
  const MethodLearner& learner() const { return learner_; }
  Babbler& babbler() { return learner_.babbler(); }
  const Babbler& babbler() const { return learner_.babbler(); }
  /// The learned policy (eq. 4 on the model, or the method's inverse network).
  PolicyFn policy() const;

 private:
  GridEvaluation runGrid();
  void checkpointIfDue();

  Plant& plant_;
  MethodLearner learner_;
  EvaluationConfig evaluation_;
  std::uint64_t seed_{1};
  TargetList grid_;
  std::vector<CurvePoint> curve_;
  GridEvaluation last_grid_;
  int last_grid_samples_{-1};
  double evaluation_s_{0.0};
  double step_wall_s_{0.0};  ///< wall time inside stepOnce() (steps and their evaluations)
  int start_samples_{-1};
  double start_wall_s_{0.0};  ///< step_wall_s_ at markRunStart()
  // the training time per step since markRunStart(), for the fit of the ETA
  double fit_count_{0}, fit_sum_k_{0}, fit_sum_kk_{0}, fit_sum_t_{0}, fit_sum_kt_{0};
  int steps_since_start_{0};
  std::function<bool()> aborted_;
  JournalWriter* journal_{nullptr};
  std::vector<Sample> replay_samples_;
  std::vector<std::pair<int, ReachSummary>> replay_curve_;
  bool replay_strict_{true};
  bool replay_in_journal_{true};
  int replayed_count_{0};  ///< samples replayed so far (or taken from a checkpoint)
  CheckpointWriter* checkpoints_{nullptr};
  int checkpoint_every_{0};
  int resumed_from_checkpoint_{0};
  int diverged_samples_{0};
  bool fatal_{false};
  std::string fatal_message_;
};

}  // namespace eq
