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

double estimateRemaining_s(int n_start, int n_done, int budget, double train_s, double other_s) {
  if (n_done <= n_start) return -1.0;
  if (n_done >= budget) return 0.0;
  const double n0 = n_start, n = n_done, total = budget;
  const double train_left_s = train_s * (total * total - n * n) / (n * n - n0 * n0);
  const double other_left_s = other_s * (total - n) / (n - n0);
  return std::max(0.0, train_left_s) + std::max(0.0, other_left_s);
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
    const bool same_u = s.u.size() == u.size() &&
                        std::memcmp(s.u.data(), u.data(), sizeof(double) * u.size()) == 0;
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

int ExperimentEngine::pendingReplay() const {
  return std::max(0, static_cast<int>(replay_samples_.size()) - replayed_count_);
}

void ExperimentEngine::markRunStart() {
  start_samples_ = static_cast<int>(babbler().dataset().samples.size());
  start_train_s_ = babbler().timings().train_s;
  start_wall_s_ = step_wall_s_;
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

GridEvaluation ExperimentEngine::evaluateGridNow() {
  const int n = static_cast<int>(babbler().dataset().samples.size());
  if (n == last_grid_samples_) return last_grid_;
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
  const double train_s = babbler().timings().train_s - start_train_s_;
  p.eta_s = estimateRemaining_s(p.start_samples, p.samples, p.budget, train_s,
                                std::max(0.0, p.elapsed_s - train_s));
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
    f.beyond = evaluateBeyondThePaper(plant_, babbler().model(), c.policy, c.settle, circle,
                                      evaluation_.circle_enabled, evaluation_.stiffness,
                                      evaluation_.stiffness_enabled &&
                                          evaluation_.drift_free_enabled,
                                      evaluation_.tracking);
  }
  f.evaluation_s = secondsSince(t0);
  return f;
}

}  // namespace eq
