#include "core/learn/babbler.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace eq {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int Dataset::usableCount() const {
  int n = 0;
  for (const Sample& s : samples) n += s.usable ? 1 : 0;
  return n;
}

void Dataset::usableMatrices(Eigen::MatrixXd* inputs, Eigen::MatrixXd* targets) const {
  const int n = usableCount();
  const int m = samples.empty() ? 0 : static_cast<int>(samples.front().u.size());
  const int d = samples.empty() ? 0 : static_cast<int>(samples.front().x.size());
  inputs->resize(n, m);
  targets->resize(n, d);
  int row = 0;
  for (const Sample& s : samples) {
    if (!s.usable) continue;
    inputs->row(row) = s.u.transpose();
    targets->row(row) = s.x.transpose();
    ++row;
  }
}

ForwardModel makeForwardModel(int controls, const Eigen::Vector2d& x0, const ModelSettings& s,
                              std::uint64_t seed) {
  Normalisation norm;
  norm.input_offset = Eigen::VectorXd::Constant(controls, 0.5);
  norm.input_scale = Eigen::VectorXd::Constant(controls, 0.5);
  norm.output_offset = x0;
  norm.output_scale = Eigen::VectorXd::Constant(2, s.output_scale_m);
  return ForwardModel(controls, 2, s.mlp, norm,
                      Rng::deriveSeed(seed, RandomStream::kNetworkWeights));
}

Babbler::Babbler(Plant& plant, BabblingConfig config)
    : plant_(plant),
      config_(std::move(config)),
      noise_rng_(Rng::deriveSeed(config_.seed, RandomStream::kExplorationNoise)),
      train_rng_(Rng::deriveSeed(config_.seed, RandomStream::kTraining)) {
  setConfig(config_);
}

void Babbler::setConfig(const BabblingConfig& c) {
  const PlantInfo info = plant_.info();
  const int m = info.controlCount();
  validatePolicyConfig(c.policy, m);
  validateNoiseConfig(c.noise);
  checkFields(babblingFields(), c, "babbling");
  checkFields(modelFields(), c.model, "model");
  if (info.observation_names.size() != 2)
    throw std::invalid_argument("plant: babbling needs a 2-D hand observation");
  noise_factor_ = covarianceFactor(noiseCovariance(m, info.antagonist_pairs, c.noise));
  // the path is centred on x0 and follows the config; rebuilt when either changes
  const bool path_changed =
      initialised_ &&
      (c.targets.shape != config_.targets.shape ||
       c.targets.targets_per_pass != config_.targets.targets_per_pass ||
       c.targets.step_m != config_.targets.step_m || c.targets.rays != config_.targets.rays);
  config_ = c;
  if (path_changed) path_ = trainingPath(x0_, config_.targets);
}

void Babbler::buildModel() {
  model_ = std::make_unique<ForwardModel>(
      makeForwardModel(plant_.info().controlCount(), x0_, config_.model, config_.seed));
}

bool Babbler::initialise(std::string* failure) {
  const auto t0 = std::chrono::steady_clock::now();
  RecordedMeasurement recorded;
  Equilibrium e;
  if (replay_ && replay_(0, config_.policy.u0, &recorded)) {
    e.x = recorded.x;
    e.time_s = recorded.settle_time_s;
    e.settled = recorded.usable;
  } else {
    plant_.reset(config_.seed);
    e = settle(plant_, config_.policy.u0, config_.settle);
  }
  timings_.simulate_s += secondsSince(t0);
  if (!e.usable()) {
    if (failure)
      *failure =
          "u0 did not settle (" +
          (e.step.ok() ? std::string("timeout")
                       : std::string(stepStatusName(e.step.status)) + ": " + e.step.message) +
          ")";
    return false;
  }
  x0_ = e.x.head<2>();
  path_ = trainingPath(x0_, config_.targets);
  buildModel();
  Sample s;
  s.u = s.u_policy = config_.policy.u0;
  s.x = e.x;
  s.x_ref = e.x;
  s.settle_time_s = e.time_s;
  dataset_.samples.push_back(s);
  initialised_ = true;
  if (observer_) observer_(0, s);
  retrain();
  return true;
}

void Babbler::restore(Dataset dataset, ForwardModel model, const Eigen::Vector2d& x0) {
  dataset_ = std::move(dataset);
  model_ = std::make_unique<ForwardModel>(std::move(model));
  x0_ = x0;
  path_ = trainingPath(x0_, config_.targets);
  initialised_ = true;
}

BabblerState Babbler::state() const {
  if (strategy_) throw std::logic_error("Babbler::state: a strategy's state is not captured");
  if (!initialised_) throw std::logic_error("Babbler::state: initialise() first");
  return {model_->trainingState(), noise_rng_.state(), train_rng_.state(), timings_};
}

void Babbler::resumeFrom(Dataset dataset, const BabblerState& state) {
  if (strategy_) throw std::logic_error("Babbler::resumeFrom: a strategy's state is not captured");
  if (dataset.samples.empty() || dataset.samples.front().x.size() < 2)
    throw std::invalid_argument("Babbler::resumeFrom: the dataset has no u0 sample");
  // all or nothing: a state that does not fit leaves the babbler as it was
  // x0 and the path exactly as initialise() derived them from the u0 sample
  const Eigen::Vector2d x0 = dataset.samples.front().x.head<2>();
  auto model = std::make_unique<ForwardModel>(
      makeForwardModel(plant_.info().controlCount(), x0, config_.model, config_.seed));
  model->setTrainingState(state.model);
  Rng noise_rng = noise_rng_, train_rng = train_rng_;
  noise_rng.setState(state.noise_rng);
  train_rng.setState(state.train_rng);
  x0_ = x0;
  path_ = trainingPath(x0_, config_.targets);
  model_ = std::move(model);
  noise_rng_ = noise_rng;
  train_rng_ = train_rng;
  timings_ = state.timings;
  dataset_ = std::move(dataset);
  initialised_ = true;
}

TrainStats Babbler::retrain() {
  Eigen::MatrixXd inputs, targets;
  dataset_.usableMatrices(&inputs, &targets);
  const auto t0 = std::chrono::steady_clock::now();
  TrainStats stats;
  if (!strategy_ || strategy_->trainsForwardModel()) {
    TrainConfig training = config_.model.training;
    training.learning_rate = learningRateAt(training, static_cast<int>(inputs.rows()));
    stats = model_->train(inputs, targets, training, train_rng_.engine());
  }
  if (strategy_) strategy_loss_ = strategy_->learn(*this);
  timings_.train_s += secondsSince(t0);
  timings_.sample_epochs += stats.sample_epochs;
  timings_.minibatch_steps += stats.minibatch_steps;
  return stats;
}

StepReport Babbler::step() {
  if (!initialised_) throw std::logic_error("Babbler::step: initialise() first");
  StepReport r;
  const int n = static_cast<int>(dataset_.samples.size());
  // next target on the path (the initial u0 sample is n = 0, so the path starts at n - 1)
  r.x_ref = trainingTarget(path_, n - 1);

  // the eq. 4 policy on the current model, or the strategy's choice (baselines)
  auto t0 = std::chrono::steady_clock::now();
  bool add_noise = true;
  if (strategy_) {
    const StimulationProposal proposal = strategy_->propose(*this, r.x_ref, n);
    r.policy_constraint_met = proposal.constraint_met;
    r.u_policy = proposal.u;
    add_noise = proposal.add_noise;
  } else {
    const PolicyResult policy = solvePolicy(*model_, r.x_ref, config_.policy);
    r.policy_constraint_met = policy.constraint_met;
    r.u_policy = policy.u;
  }
  r.policy_s = secondsSince(t0);
  timings_.policy_s += r.policy_s;
  timings_.policy_solve_s.push_back(r.policy_s);

  // exploration noise (eq. 11), then the box; the noise stream advances in either case
  r.noise_scale = add_noise ? noiseScale(n, config_.noise) : 0.0;
  Eigen::VectorXd noise = explorationNoise(noise_factor_, n, config_.noise, noise_rng_);
  if (!add_noise) noise.setZero();
  const Eigen::VectorXd lo = policyLowerBounds(config_.policy, static_cast<int>(r.u_policy.size()));
  const Eigen::VectorXd hi = policyUpperBounds(config_.policy, static_cast<int>(r.u_policy.size()));
  r.u = (r.u_policy + noise).cwiseMax(lo).cwiseMin(hi);
  r.predicted_x = !strategy_ || strategy_->trainsForwardModel()
                      ? model_->evaluate(r.u)
                      : Eigen::VectorXd::Constant(2, std::nan(""));  // no forward model

  t0 = std::chrono::steady_clock::now();
  RecordedMeasurement recorded;
  const bool replayed = replay_ && replay_(n, r.u, &recorded);
  Equilibrium e;
  if (replayed) {
    e.x = recorded.x;
    e.time_s = recorded.settle_time_s;
  } else {
    if (config_.reach_from_rest) plant_.reset(config_.seed + static_cast<std::uint64_t>(n));
    e = settle(plant_, r.u, config_.settle);
  }
  r.simulate_s = secondsSince(t0);
  timings_.simulate_s += r.simulate_s;
  // a lost robot or an emergency stop ends the run: nothing was measured, nothing is stored
  if (!replayed && isFatalStatus(e.step.status)) {
    r.fatal = true;
    r.usable = false;
    r.n = n;
    r.failure = std::string(stepStatusName(e.step.status)) + ": " + e.step.message;
    return r;
  }

  Sample s;
  s.u = r.u;
  s.u_policy = r.u_policy;
  s.x = e.x;
  s.x_ref = r.x_ref;
  s.noisy = r.noise_scale > 0.0;
  s.settle_time_s = e.time_s;
  s.usable = replayed ? recorded.usable : e.usable();
  if (replayed)
    s.failure = recorded.failure;
  else if (!s.usable)
    s.failure = e.step.ok()
                    ? "did not settle within " + std::to_string(config_.settle.timeout_s) + " s"
                    : std::string(stepStatusName(e.step.status)) + ": " + e.step.message;
  dataset_.samples.push_back(s);
  if (observer_) observer_(n, s);
  r.n = static_cast<int>(dataset_.samples.size());
  r.x = e.x;
  r.usable = s.usable;
  r.failure = s.failure;
  r.reach_error_m = (e.x - r.x_ref).norm();
  r.model_error_m = (r.predicted_x - e.x).norm();

  if (s.usable && (r.n % config_.retrain_every == 0 || r.n >= config_.samples)) {
    t0 = std::chrono::steady_clock::now();
    const TrainStats stats = retrain();
    r.train_loss =
        strategy_ && !strategy_->trainsForwardModel() ? strategy_loss_ : stats.final_loss;
    r.train_s = secondsSince(t0);
  }
  return r;
}

int Babbler::run(int max_steps, const BabblingProgressFn& progress,
                 const std::atomic<bool>* cancel) {
  int steps = 0;
  while (steps < max_steps && !budgetReached()) {
    if (cancel && cancel->load()) break;
    const StepReport r = step();
    ++steps;
    if (progress && !progress(r)) break;
    if (r.fatal) break;
  }
  return steps;
}

const std::vector<Field<ModelSettings>>& modelFields() {
  static const std::vector<Field<ModelSettings>> table{
      field("output_scale_m", &ModelSettings::output_scale_m, 1e-6, 100.0, "m",
            "Output normalisation: the network learns (x - x0) / output_scale_m."),
  };
  return table;
}

const std::vector<Field<BabblingConfig>>& babblingFields() {
  using B = BabblingConfig;
  static const std::vector<Field<B>> table{
      field("samples", &B::samples, 1, 1000000, "",
            "Total number of babbling samples (the u0 sample included)."),
      flag("reach_from_rest", &B::reach_from_rest,
           "Reset the plant to rest before every sample (paper: always)."),
      field(
          "retrain_every", &B::retrain_every, 1, 1000000, "",
          "Retrain after every k-th sample only (and after the last). The paper: 1; k > 1 is a "
          "speed option that changes the method (the policy babbles k samples on a stale model)."),
  };
  return table;
}

}  // namespace eq
