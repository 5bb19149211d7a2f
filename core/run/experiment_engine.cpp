#include "core/run/experiment_engine.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace eq {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TrainingCostModel fitTrainingCost(double count, double sum_k, double sum_kk, double sum_t,
                                  double sum_kt) {
  TrainingCostModel m;
  if (count <= 0) return m;
  const double det = count * sum_kk - sum_k * sum_k;
  if (det > 0) m.per_sample_s = (count * sum_kt - sum_k * sum_t) / det;
  if (m.per_sample_s < 0) m.per_sample_s = 0.0;
  m.fixed_s = (sum_t - m.per_sample_s * sum_k) / count;
  if (m.fixed_s < 0) {  // all of it in the growing part: t(k) = b k through the origin
    m.fixed_s = 0.0;
    m.per_sample_s = sum_kk > 0 ? sum_kt / sum_kk : 0.0;
  }
  return m;
}

double estimateRemaining_s(int n_done, int budget, const TrainingCostModel& training,
                           double other_per_step_s) {
  if (n_done >= budget) return 0.0;
  const double steps = budget - n_done;
  // sum of k over k = n_done + 1 .. budget
  const double sum_k = (double(budget) * (budget + 1) - double(n_done) * (n_done + 1)) / 2.0;
  return training.fixed_s * steps + training.per_sample_s * sum_k +
         std::max(0.0, other_per_step_s) * steps;
}

ExperimentEngine::ExperimentEngine(Plant& plant, const Project& project, Method method)
    : plant_(plant),
      learner_(plant, project.babbling, method),
      evaluation_(project.evaluation),
      seed_(project.seed) {}

bool ExperimentEngine::initialise(std::string* failure) {
  if (!learner_.initialise(failure)) return false;
  grid_ = projectEvaluationGrid(evaluation_, babbler().x0(), babbler().trainingTargets());
  return true;
}

void ExperimentEngine::restore(Dataset dataset, ForwardModel model, const Eigen::Vector2d& x0_m) {
  babbler().restore(std::move(dataset), std::move(model), x0_m);
  grid_ = projectEvaluationGrid(evaluation_, babbler().x0(), babbler().trainingTargets());
}

void ExperimentEngine::setEvaluationConfig(const EvaluationConfig& config) {
  evaluation_ = config;
  if (initialised())
    grid_ = projectEvaluationGrid(evaluation_, babbler().x0(), babbler().trainingTargets());
}

void ExperimentEngine::attachJournal(JournalWriter* journal) {
  journal_ = journal;
  if (!journal_) {
    babbler().setSampleObserver(nullptr);
    return;
  }
  babbler().setSampleObserver([this](int index, const Sample& sample) {
    if (replay_in_journal_ && index < static_cast<int>(replay_samples_.size())) return;
    journal_->appendSample(index, sample);
  });
}

void ExperimentEngine::replay(const JournalContents& recorded, bool strict, bool in_journal) {
  if (!babbler().config().reach_from_rest && recorded.samples.size() > 1)
    throw std::invalid_argument(
        "babbling.reach_from_rest: false; resuming needs every reach from rest (true)");
  replay_samples_ = recorded.samples;
  replay_curve_ = recorded.curve;
  replay_strict_ = strict;
  replay_in_journal_ = in_journal;
  replayed_count_ = 0;
  babbler().setMeasurementReplay([this](int index, const Eigen::VectorXd& u,
                                        RecordedMeasurement* m) {
    if (index < 0 || index >= static_cast<int>(replay_samples_.size())) return false;
    const Sample& s = replay_samples_[static_cast<std::size_t>(index)];
    const bool same_u =
        s.u.size() == u.size() && std::memcmp(s.u.data(), u.data(), sizeof(double) * u.size()) == 0;
    if (!same_u) {
      if (replay_strict_)
        throw std::runtime_error("the journal diverges at sample " + std::to_string(index) +
                                 ": this run computes another stimulation than the recorded one "
                                 "(another build or other settings)");
      ++diverged_samples_;
    }
    m->x = s.x;
    m->settle_time_s = s.settle_time_s;
    m->usable = s.usable;
    m->failure = s.failure;
    ++replayed_count_;
    return true;
  });
}

void ExperimentEngine::attachCheckpoints(CheckpointWriter* writer, int every_samples) {
  if (writer && every_samples > 0 && !checkpointable())
    throw std::invalid_argument("checkpoints: method " + describeMethod(learner_.method()).name +
                                " keeps state of its own that a checkpoint does not hold");
  checkpoints_ = every_samples > 0 ? writer : nullptr;
  checkpoint_every_ = every_samples;
}

void ExperimentEngine::resumeFromCheckpoint(const RunCheckpoint& c) {
  if (!checkpointable())
    throw std::invalid_argument("checkpoint: method " + describeMethod(learner_.method()).name +
                                " cannot resume from a checkpoint");
  if (c.samples < 1 || c.samples > static_cast<int>(replay_samples_.size()) ||
      c.curve_points > static_cast<int>(replay_curve_.size()))
    throw std::invalid_argument("checkpoint: " + std::to_string(c.samples) + " samples and " +
                                std::to_string(c.curve_points) +
                                " curve points, more than the journal holds");
  Dataset dataset;
  dataset.samples.assign(replay_samples_.begin(), replay_samples_.begin() + c.samples);
  babbler().resumeFrom(std::move(dataset), c.babbler);
  grid_ = projectEvaluationGrid(evaluation_, babbler().x0(), babbler().trainingTargets());
  curve_.clear();
  for (int i = 0; i < c.curve_points; ++i) {
    const auto& [samples, summary] = replay_curve_[static_cast<std::size_t>(i)];
    curve_.push_back({samples, summary});
  }
  evaluation_s_ = c.evaluation_s;
  replayed_count_ = c.samples;  // taken, not replayed: the replay goes on at this index
  resumed_from_checkpoint_ = c.samples;
}

void ExperimentEngine::checkpointIfDue() {
  if (!checkpoints_ || !journal_ || fatal_ || !plant_.fault().ok()) return;
  const int n = static_cast<int>(babbler().dataset().samples.size());
  if (n % checkpoint_every_ != 0) return;
  // the grid due at n is in the curve (and the journal) first: the checkpoint covers it
  const int every = evaluation_.evaluate_every;
  if (every > 0 && n % every == 0 && (curve_.empty() || curve_.back().samples != n)) return;
  RunCheckpoint c;
  c.samples = n;
  c.curve_points = static_cast<int>(curve_.size());
  c.journal_bytes = journal_->fileSize();
  c.journal_crc = journal_->fileCrc();
  c.babbler = babbler().state();
  c.evaluation_s = evaluation_s_;
  checkpoints_->write(std::move(c));
}

int ExperimentEngine::pendingReplay() const {
  return std::max(0, static_cast<int>(replay_samples_.size()) - replayed_count_);
}

void ExperimentEngine::markRunStart() {
  start_samples_ = static_cast<int>(babbler().dataset().samples.size());
  start_wall_s_ = step_wall_s_;
  fit_count_ = fit_sum_k_ = fit_sum_kk_ = fit_sum_t_ = fit_sum_kt_ = 0.0;
  steps_since_start_ = 0;
}

PolicyFn ExperimentEngine::policy() const {
  return [this](const Eigen::Vector2d& x_ref) { return learner_.policy(x_ref); };
}

GridEvaluation ExperimentEngine::runGrid() {
  const auto t0 = std::chrono::steady_clock::now();
  GridEvaluation g = eq::evaluateGrid(plant_, policy(), grid_, babbler().config().settle,
                                      evaluation_.grid_from_rest,
                                      Rng::deriveSeed(seed_, RandomStream::kGridEvaluation));
  evaluation_s_ += secondsSince(t0);
  return g;
}

GridEvaluation ExperimentEngine::evaluateGridNow(bool reuse_last) {
  const int n = static_cast<int>(babbler().dataset().samples.size());
  if (reuse_last && n == last_grid_samples_) return last_grid_;
  GridEvaluation g = runGrid();
  if (aborted_ && aborted_()) return g;  // cut short: not a point of the curve
  last_grid_ = std::move(g);
  last_grid_samples_ = n;
  // a resumed run may have this point from its journal already (same model, same result)
  if (curve_.empty() || curve_.back().samples != n) {
    curve_.push_back({n, last_grid_.summary});
    if (journal_) journal_->appendCurvePoint(n, last_grid_.summary);
  }
  return last_grid_;
}

EngineStep ExperimentEngine::sampleOnce() {
  if (start_samples_ < 0) markRunStart();
  const auto t0 = std::chrono::steady_clock::now();
  // the last sample's record is on disk before the next one is measured (it was synced while
  // the model trained on it)
  if (journal_) journal_->waitDurable();
  EngineStep step;
  step.report = babbler().step();
  ++steps_since_start_;
  if (step.report.train_s > 0.0) {
    const double k = step.report.n, t = step.report.train_s;
    fit_count_ += 1.0;
    fit_sum_k_ += k;
    fit_sum_kk_ += k * k;
    fit_sum_t_ += t;
    fit_sum_kt_ += k * t;
  }
  if (step.report.fatal) {
    fatal_ = true;
    fatal_message_ = step.report.failure;
  }
  step_wall_s_ += secondsSince(t0);
  step.progress = progress();
  return step;
}

bool ExperimentEngine::evaluationDue() const {
  const int every = evaluation_.evaluate_every;
  const int n = static_cast<int>(babbler().dataset().samples.size());
  return !fatal_ && every > 0 && n % every == 0 && n != last_grid_samples_ && plant_.fault().ok();
}

void ExperimentEngine::evaluateIfDue(EngineStep* step) {
  if (!evaluationDue()) return;
  const int n = static_cast<int>(babbler().dataset().samples.size());
  for (const auto& [samples, summary] : replay_curve_) {
    if (samples != n) continue;
    // evaluated before the run was stopped: the recorded point, no evaluation again
    if (curve_.empty() || curve_.back().samples != n) curve_.push_back({n, summary});
    step->evaluated = true;
    step->summary = summary;
    step->grid.summary = summary;
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const int curve_size = static_cast<int>(curve_.size());
  step->grid = evaluateGridNow();
  step->evaluated = static_cast<int>(curve_.size()) > curve_size;
  if (step->evaluated) step->summary = curve_.back().grid;
  step_wall_s_ += secondsSince(t0);
  step->progress = progress();
}

EngineStep ExperimentEngine::stepOnce() {
  EngineStep step = sampleOnce();
  evaluateIfDue(&step);
  checkpointIfDue();
  return step;
}

int ExperimentEngine::runToEnd(const std::function<bool(const EngineStep&)>& progress_fn,
                               const std::atomic<bool>* cancel) {
  int steps = 0;
  while (!finished()) {
    if (cancel && cancel->load()) break;
    const EngineStep step = stepOnce();
    ++steps;
    if (progress_fn && !progress_fn(step)) break;
  }
  return steps;
}

RunProgress ExperimentEngine::progress(int target_samples) const {
  RunProgress p;
  p.samples = static_cast<int>(babbler().dataset().samples.size());
  p.budget = target_samples < 0 ? babbler().config().samples : target_samples;
  p.start_samples = start_samples_ < 0 ? p.samples : start_samples_;
  p.elapsed_s = step_wall_s_ - start_wall_s_;
  if (steps_since_start_ == 0) return p;  // nothing measured yet: eta unknown
  const TrainingCostModel training =
      fitTrainingCost(fit_count_, fit_sum_k_, fit_sum_kk_, fit_sum_t_, fit_sum_kt_);
  const double other_per_step_s = (p.elapsed_s - fit_sum_t_) / steps_since_start_;
  p.eta_s = estimateRemaining_s(p.samples, p.budget, training, other_per_step_s);
  return p;
}

FinalEvaluations ExperimentEngine::evaluateFinal() {
  FinalEvaluations f;
  f.grid = evaluateGridNow();
  f.grid_summary = f.grid.summary;
  const auto t0 = std::chrono::steady_clock::now();
  const PolicyFn pi = policy();
  const BabblingConfig& c = babbler().config();
  if (evaluation_.circle_enabled && plant_.fault().ok()) {
    f.circle_run = true;
    f.circle = evaluateCircle(plant_, pi, babbler().x0(), evaluation_.circle_radius_m,
                              evaluation_.circle_targets, evaluation_.circle_duration_s, c.settle);
  }
  if (evaluation_.stiffness_enabled && plant_.fault().ok()) {
    f.stiffness_run = true;
    f.stiffness_with_feedback = evaluateStiffnessModulation(plant_, babbler().model(), c.policy,
                                                            evaluation_.stiffness, c.settle, true);
    f.stiffness_without_feedback = evaluateStiffnessModulation(
        plant_, babbler().model(), c.policy, evaluation_.stiffness, c.settle, false);
  }
  if (learner_.method() == Method::Ours && plant_.fault().ok()) {
    CircleSpec circle;
    circle.center_m = babbler().x0();
    circle.radius_m = evaluation_.circle_radius_m;
    circle.targets = evaluation_.circle_targets;
    circle.duration_s = evaluation_.circle_duration_s;
    f.beyond = evaluateBeyondThePaper(
        plant_, babbler().model(), c.policy, c.settle, circle, evaluation_.circle_enabled,
        evaluation_.stiffness, evaluation_.stiffness_enabled && evaluation_.drift_free_enabled,
        evaluation_.tracking);
  }
  f.evaluation_s = secondsSince(t0);
  return f;
}

}  // namespace eq
