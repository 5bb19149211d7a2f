// Goal-directed muscle babbling (paper Sec. IV-C/D, DESIGN.md §3): target -> policy -> noise ->
// reset to rest -> settle -> append (u, x, x_ref) -> retrain. Sees only the Plant interface.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/exploration_noise.h"
#include "core/learn/forward_model.h"
#include "core/learn/policy.h"
#include "core/base/rng.h"
#include "core/learn/target_paths.h"
#include "core/plant/plant.h"
#include "core/plant/settle.h"

namespace eq {

/// Forward-model architecture, training schedule and normalisation scale.
struct ModelSettings {
  MlpConfig mlp;
  TrainConfig training;
  /// Output normalisation: (x - x0) / output_scale_m, fixed for the life of the model.
  double output_scale_m{0.1};
};

/// Everything one babbling run needs (paper Sec. V defaults in projects/human-arm.json).
struct BabblingConfig {
  int samples{1200};           ///< total budget, the initial u0 sample included
  bool reach_from_rest{true};  ///< reset the plant before every sample (paper: always)
  int retrain_every{1};        ///< retrain after every k-th sample (paper: 1)
  NoiseConfig noise;
  TargetPathConfig targets;
  PolicyConfig policy;  ///< u0, lambda, W, bounds
  ModelSettings model;
  SettleOptions settle;
  std::uint64_t seed{1};
};

/// The settings tables of ModelSettings (section "model", beside mlpFields()) and of
/// BabblingConfig (section "babbling"; its noise and targets have their own tables).
const std::vector<Field<ModelSettings>>& modelFields();
const std::vector<Field<BabblingConfig>>& babblingFields();

/// One stored equilibrium sample.
struct Sample {
  Eigen::VectorXd u;         ///< applied stimulation (policy + noise, clamped)
  Eigen::VectorXd u_policy;  ///< the policy's answer before noise
  Eigen::VectorXd x;         ///< reached equilibrium hand position [m]
  Eigen::VectorXd x_ref;     ///< the target it was meant for [m]
  bool usable{true};         ///< settled without failure; false: excluded from training
  bool noisy{false};         ///< exploration noise was added
  double settle_time_s{0.0};
  std::string failure;  ///< why it is not usable
};

/// The growing dataset D = {(u_i, x_i)}.
struct Dataset {
  std::vector<Sample> samples;
  int usableCount() const;
  /// Usable samples as rows: inputs n x m, targets n x d.
  void usableMatrices(Eigen::MatrixXd* inputs, Eigen::MatrixXd* targets) const;
};

/// What one babbling step did (views, CLI progress, project history).
struct StepReport {
  int n{0};  ///< dataset size after the step
  Eigen::VectorXd x_ref, u_policy, u, x, predicted_x;
  bool usable{true};
  bool policy_constraint_met{false};
  double noise_scale{0.0};    ///< beta(n)
  double reach_error_m{0.0};  ///< |x - x_ref|
  double model_error_m{0.0};  ///< |phi(u) - x| before retraining (prediction error on new data)
  double train_loss{0.0};
  double policy_s{0.0}, simulate_s{0.0}, train_s{0.0};
  std::string failure;
  /// The plant ended the session (isFatalStatus: a robot connection lost or an emergency
  /// stop): no sample was stored and run() stops after this step; `failure` says why.
  bool fatal{false};
};

/// Accumulated wall time by phase [s].
struct BabblingTimings {
  double policy_s{0.0}, simulate_s{0.0}, train_s{0.0};
  long long sample_epochs{0};
  long long minibatch_steps{0};
  std::vector<double> policy_solve_s;  ///< one per policy solve
};

/// Everything step() carries from one sample to the next besides the dataset (the rest is a
/// function of the dataset size: the target on the path, the noise scale beta(n), the plant's
/// reset seed): what a run's checkpoint holds (core/run/run_checkpoint.h).
struct BabblerState {
  ForwardModel::TrainingState model;  ///< weights, optimiser moments, Adam's step count
  std::string noise_rng, train_rng;   ///< Rng::state() of the two streams
  BabblingTimings timings;            ///< so that the report's counters and times add up
};

/// Progress callback: return false to stop after this step.
using BabblingProgressFn = std::function<bool(const StepReport&)>;

/// A measurement taken earlier (a run's journal) that a resumed run uses instead of settling
/// the plant again: on a robot a sample costs seconds.
struct RecordedMeasurement {
  Eigen::VectorXd x;  ///< reached equilibrium hand position [m]
  double settle_time_s{0.0};
  bool usable{true};
  std::string failure;
};
/// Asked before sample `index` (0: the u0 sample) is measured, with the stimulation the run
/// chose: returns true and fills *measurement to use a recorded one, false to settle the plant.
using MeasurementReplay =
    std::function<bool(int index, const Eigen::VectorXd& u, RecordedMeasurement* measurement)>;
/// Called with every new sample (index 0: the u0 sample) before the model trains on it.
using SampleObserver = std::function<void(int index, const Sample& sample)>;

class Babbler;

/// What a strategy proposes for one babbling step (before exploration noise).
struct StimulationProposal {
  Eigen::VectorXd u;           ///< size m, inside the policy box
  bool constraint_met{false};  ///< eq. 4b met on the model (policy-based strategies)
  bool add_noise{true};        ///< false: apply u as proposed (uniform babbling)
};

/// A hook that replaces the eq. 4 policy inside Babbler's loop, so that the baselines of the
/// paper's Sec. IV-E / V-A (distal teacher, weighted inverse regression, uniform babbling) use the
/// same targets, noise, settling, dataset and training schedule. Implementations: baselines.h.
class BabblingStrategy {
 public:
  virtual ~BabblingStrategy() = default;
  /// The stimulation for target x_ref at dataset size n (>= 1); called once per step.
  virtual StimulationProposal propose(const Babbler& babbler, const Eigen::VectorXd& x_ref,
                                      int n) = 0;
  /// Called after every retrain (also the first, in initialise) with the babbler's dataset and
  /// freshly trained forward model: the strategy trains its own model here. Returns its loss.
  virtual double learn(const Babbler& babbler) { return 0.0; }
  /// False: the babbler does not train its forward model (it would be unused).
  virtual bool trainsForwardModel() const { return true; }
};

/// Stateful learner; one instance per run. Not thread-safe; the worker owns it.
class Babbler {
 public:
  /// Validates the config against the plant (std::invalid_argument naming the field).
  Babbler(Plant& plant, BabblingConfig config);

  /// Settles u0 from rest to find x0 (the centre of the training path), stores (u0, x0) as the
  /// first sample and trains on it. Returns false (with `failure`) if u0 does not settle.
  bool initialise(std::string* failure = nullptr);
  bool initialised() const { return initialised_; }
  /// One babbling step; requires initialise(). The plant is reset first if reach_from_rest.
  StepReport step();
  /// Steps until the budget is used, `progress` returns false, `cancel` becomes true, or a step
  /// is fatal (StepReport::fatal, reported to `progress` first). Returns the number of steps
  /// taken.
  int run(int max_steps, const BabblingProgressFn& progress = {},
          const std::atomic<bool>* cancel = nullptr);

  /// Replaces the settings used from the next step on (mid-run edits); sizes must still fit.
  void setConfig(const BabblingConfig& config);
  const BabblingConfig& config() const { return config_; }
  const Dataset& dataset() const { return dataset_; }
  /// The state after the last step, for a checkpoint. Throws std::logic_error with a strategy
  /// set (a baseline's own state is not part of it) or before initialise().
  BabblerState state() const;
  /// Continues a checkpointed run instead of initialise(): `dataset` is the run's samples up to
  /// the checkpoint (index 0 the u0 sample, whose x is x0), `state` the state() after the last
  /// of them; the next step() is then bit for bit the one the saved run took. Same throws as
  /// state(), and std::invalid_argument (naming what) for a state that does not fit.
  void resumeFrom(Dataset dataset, const BabblerState& state);
  /// Restores a saved session (dataset, model, x0); the next step continues from there.
  void restore(Dataset dataset, ForwardModel model, const Eigen::Vector2d& x0_m);
  const ForwardModel& model() const { return *model_; }
  ForwardModel& model() { return *model_; }
  const Eigen::Vector2d& x0() const { return x0_; }
  const TargetList& trainingTargets() const { return path_; }
  const BabblingTimings& timings() const { return timings_; }
  bool budgetReached() const {
    return static_cast<int>(dataset_.samples.size()) >= config_.samples;
  }
  /// Retrains on the whole usable dataset now (epochs of the config); then lets the strategy
  /// (if any) learn. The stats are the forward model's (empty if the strategy trains none).
  TrainStats retrain();
  /// Replaces the eq. 4 policy of step() by `strategy` (nullptr: back to eq. 4). Set it before
  /// initialise() so that the strategy also learns from the first sample.
  void setStrategy(std::shared_ptr<BabblingStrategy> strategy) { strategy_ = std::move(strategy); }
  const BabblingStrategy* strategy() const { return strategy_.get(); }
  /// Resume: recorded measurements replace settling while `replay` returns true (nullptr: off).
  void setMeasurementReplay(MeasurementReplay replay) { replay_ = std::move(replay); }
  /// The journal: sees every sample before training (nullptr: off).
  void setSampleObserver(SampleObserver observer) { observer_ = std::move(observer); }

 private:
  void buildModel();

  Plant& plant_;
  BabblingConfig config_;
  std::unique_ptr<ForwardModel> model_;
  Dataset dataset_;
  Eigen::Vector2d x0_{Eigen::Vector2d::Zero()};
  TargetList path_;
  Eigen::MatrixXd noise_factor_;
  Rng noise_rng_, train_rng_;
  BabblingTimings timings_;
  bool initialised_{false};
  std::shared_ptr<BabblingStrategy> strategy_;
  double strategy_loss_{0.0};
  MeasurementReplay replay_;
  SampleObserver observer_;
};

/// The forward model a config describes: input box [u_min, u_max] -> [-1, 1], output
/// (x - x0) / output_scale_m; weights from a stream of `seed`.
ForwardModel makeForwardModel(int controls, const Eigen::Vector2d& x0_m, const ModelSettings& s,
                              std::uint64_t seed);

}  // namespace eq
