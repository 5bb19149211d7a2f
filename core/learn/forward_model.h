// The learned forward model phi(u) = x: an MLP on normalised inputs and outputs, trained by
// minibatch SGD (momentum, Adam as options), with the exact input Jacobian (paper eq. 5).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/base/field_table.h"
#include "core/learn/differentiable_map.h"

namespace eq {

enum class OptimizerKind { Sgd, Momentum, Adam };
enum class OutputActivation { Linear, Sigmoid };  ///< Sigmoid: inverse models with u in [0,1]

/// Architecture. Hidden layers use ReLU.
struct MlpConfig {
  std::vector<int> hidden_sizes{300, 300};
  OutputActivation output_activation{OutputActivation::Linear};
};

/// Training schedule for one call of `train` (paper: 20 epochs, batch 32, warm start).
struct TrainConfig {
  int epochs{20};
  int batch_size{32};
  OptimizerKind optimizer{OptimizerKind::Sgd};
  double learning_rate{0.01};
  double momentum{0.9};  ///< Momentum only
  double adam_beta1{0.9};
  double adam_beta2{0.999};
  double adam_epsilon{1e-8};
  double weight_decay{0.0};
  /// Learning-rate schedule over the dataset size n (the babbler's retraining): learning_rate up
  /// to n = decay_from_samples, then geometric to final_learning_rate at decay_until_samples and
  /// constant after. final_learning_rate <= 0 keeps learning_rate throughout. A larger step
  /// learns the sparse early data faster; a smaller one lowers Adam's noise floor once data is
  /// dense.
  double final_learning_rate{0.0};
  int decay_from_samples{0};
  int decay_until_samples{0};
  /// Threads of one train call: 1, or 2 (each thread owns half of the output units of every
  /// wide layer; the result is bit-identical to one thread's); 0 = auto: EQ_TRAIN_THREADS=1|2
  /// if the environment sets it, else 2 when the machine has two cores free (1-minute load
  /// average <= cores - 1.5, judged once per process), else 1. The workbench and parallel
  /// `compare` workers set 1.
  int threads{0};
};

/// The settings tables of project section "model": MlpConfig (hidden_sizes) and
/// TrainConfig ("model.training"; the optimizer name is a choice, read by the project loader).
const std::vector<Field<MlpConfig>>& mlpFields();
const std::vector<Field<TrainConfig>>& trainFields();

/// The team size train() uses for `config` on a network with layer widths `sizes`.
int trainingThreads(const TrainConfig& config, const std::vector<int>& sizes);

/// The schedule of TrainConfig at dataset size n.
double learningRateAt(const TrainConfig& config, int dataset_size);

/// Affine normalisation: z = (v - offset) ./ scale, for the network input u and output x.
/// Fixed for the life of a model so that warm starts stay meaningful. An empty vector means
/// identity (offset 0, scale 1); scales must be finite and non-zero.
struct Normalisation {
  Eigen::VectorXd input_offset, input_scale;    ///< size m (or empty)
  Eigen::VectorXd output_offset, output_scale;  ///< size d (or empty)
};

/// Normalisation that maps the box [in_min, in_max] (and [out_min, out_max]) to [-1, 1].
/// Throws std::invalid_argument if a box is empty (max <= min) or sizes differ.
Normalisation normalisationFromBounds(const Eigen::VectorXd& in_min, const Eigen::VectorXd& in_max,
                                      const Eigen::VectorXd& out_min,
                                      const Eigen::VectorXd& out_max);

/// Plain weights (float32, as trained), serialisable by core/project.
struct MlpWeights {
  std::vector<Eigen::MatrixXf> W;  ///< layer l: out_l x in_l
  std::vector<Eigen::VectorXf> b;
};

/// What one `train` call did. Losses are (weighted) mean squared errors over samples and output
/// components in normalised output units, i.e. PyTorch's MSELoss; they are accumulated on the
/// fly from each minibatch's forward pass, before that minibatch's update.
struct TrainStats {
  double final_loss{0.0};    ///< over the last epoch
  double initial_loss{0.0};  ///< over the first epoch (first minibatch: exactly before training)
  long long sample_epochs{0};
  long long minibatch_steps{0};
  double wall_s{0.0};
  int threads{1};  ///< threads that trained (TrainConfig::threads)
};

/// Multilayer perceptron forward model. Training runs in float32 (the weights are float32);
/// inference (`evaluate`, `predictBatch`, `meanSquaredError`) runs in float64 on a copy of those
/// weights, so the Jacobian is exact for the function that is evaluated. Const methods may run
/// concurrently with each other, not with `train`/`setWeights`/`reinitialise`. A moved-from
/// model may only be destroyed or assigned to.
class ForwardModel final : public DifferentiableMap {
 public:
  /// He-initialised weights (N(0, 2/fan_in), zero biases) from `seed`, with a bit-reproducible
  /// sampler. Throws std::invalid_argument on bad sizes or a bad normalisation.
  ForwardModel(int input_dim, int output_dim, MlpConfig config, Normalisation norm,
               std::uint64_t seed);
  ForwardModel(const ForwardModel& other);  // deep copy (weights + optimiser state)
  ForwardModel& operator=(const ForwardModel& other);
  ForwardModel(ForwardModel&&) noexcept;
  ForwardModel& operator=(ForwardModel&&) noexcept;
  ~ForwardModel() override;

  int inputDim() const override;
  int outputDim() const override;
  /// x = phi(u) in physical units; exact Jacobian dphi/du (d x m) if requested (at a ReLU kink,
  /// pre-activation exactly 0, the one-sided derivative of the inactive side, 0, is used).
  /// Throws std::invalid_argument if u has the wrong size.
  Eigen::VectorXd evaluate(const Eigen::VectorXd& u,
                           Eigen::MatrixXd* jacobian = nullptr) const override;
  /// Keeps the activations of the last point (see DifferentiableMap::evaluateReusing). The
  /// evaluation sums in a fixed order (core/learn/mlp_evaluation.h): same bits on any x86-64.
  std::unique_ptr<EvaluationScratch> makeScratch() const override;
  Eigen::VectorXd evaluateReusing(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian,
                                  EvaluationScratch* scratch) const override;
  /// Batched prediction: rows of `inputs` (n x m) -> rows (n x d).
  Eigen::MatrixXd predictBatch(const Eigen::MatrixXd& inputs) const;

  /// `epochs` passes of minibatch training over all rows of (inputs n x m, targets n x d),
  /// warm-started from the current weights and optimiser state (the state is reset if the
  /// optimiser kind changes). Each epoch is a fresh Fisher-Yates shuffle drawn from `rng`; the
  /// last minibatch of an epoch may be short. Optional per-sample weights (size n, >= 0, not all
  /// 0): loss = sum w_i ||.||^2 / sum w_i; each minibatch's gradient is scaled by the dataset's
  /// mean weight, so zero-weight samples contribute nothing. n = 0 is a no-op. Throws
  /// std::invalid_argument on mismatched sizes or bad settings. One or two threads
  /// (TrainConfig::threads, same bits); on x86 it
  /// flushes float denormals to zero while it runs and restores the caller's mode.
  TrainStats train(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
                   const TrainConfig& config, std::mt19937_64& rng,
                   const Eigen::VectorXd* sample_weights = nullptr);

  /// Trains this network pi through the frozen network `outer` (phi: pi's outputs in physical
  /// units are phi's inputs): minimises the mean over rows i and components k of
  /// residual_weight_k (phi(pi(x_i))_k - t_ik)^2, x_i the rows of `inputs` (n x pi's inputs),
  /// t_i of `targets` (n x phi's outputs), in physical units; phi is not changed. The distal
  /// teacher's training (InverseModel::trainDistal), on the same kernels and threads as train()
  /// (same bits with every kernel set and team size), with train()'s schedule, warm start and
  /// optimiser state; each minibatch's samples are also put in an order drawn from rng (so the
  /// rng advances as the former one-minibatch train() calls made it). Throws
  /// std::invalid_argument on mismatched sizes, bad settings, non-finite data or weights < 0.
  TrainStats trainThrough(const ForwardModel& outer, const Eigen::MatrixXd& inputs,
                          const Eigen::MatrixXd& targets, const Eigen::VectorXd& residual_weight,
                          const TrainConfig& config, std::mt19937_64& rng);

  /// Mean over the rows of ||phi(u_i) - x_i||^2 in physical units (sqrt: RMS distance error).
  double meanSquaredError(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets) const;

  const MlpConfig& config() const;
  const Normalisation& normalisation() const;
  const MlpWeights& weights() const;
  /// Replaces the weights and drops the optimiser state (shapes and finiteness checked; throws
  /// std::invalid_argument naming the layer).
  void setWeights(const MlpWeights& w);
  /// What train() carries from one call to the next besides the weights: enough to continue a
  /// run exactly from a checkpoint (core/run/run_checkpoint.h).
  struct TrainingState {
    MlpWeights weights;
    bool has_optimizer_state{false};  ///< false: the next train() starts with zero moments
    OptimizerKind optimizer{OptimizerKind::Sgd};
    long long adam_steps{0};   ///< t of Adam's bias corrections
    MlpWeights first_moment;   ///< momentum buffer or Adam m (W and b per layer; empty if unused)
    MlpWeights second_moment;  ///< Adam v (empty unless Adam)
  };
  TrainingState trainingState() const;
  /// Restores a trainingState() of a model of the same shape: the next train() continues as the
  /// saved model's would have. Throws std::invalid_argument naming the layer on a shape mismatch.
  void setTrainingState(const TrainingState& state);
  /// Drops optimiser state (momentum / Adam moments) and re-initialises weights from `seed`.
  void reinitialise(std::uint64_t seed);
  /// Multiply-accumulate count of one forward pass (for throughput figures).
  long long forwardMacsPerSample() const;
  /// Training kernels `train` uses: the fastest set this CPU runs ("avx512", "avx2" or
  /// "portable"), or the one the environment variable EQ_LEARN_KERNELS names. Every set gives
  /// the same bits (core/learn/mlp_kernels.h); they differ in speed only. Throws
  /// std::invalid_argument if EQ_LEARN_KERNELS names an unknown set or one this CPU lacks
  /// (train() throws the same).
  static const char* trainingKernels();
  /// The kernel sets this CPU can run, fastest first (always ends with "portable").
  static std::vector<std::string> availableTrainingKernels();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eq
