// ForwardModel::Impl, internal to eq_learn: the state shared by forward_model.cpp (construction,
// float64 inference) and mlp_train_step.cpp (training).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "core/learn/forward_model.h"
#include "core/learn/mlp_evaluation.h"
#include "core/learn/mlp_kernels.h"

namespace eq {
namespace mlp {

class SpinBarrier;

/// Which share of a step a thread does (see Impl::step).
struct TeamShare {
  int part{0}, parts{1};
  SpinBarrier* barrier{nullptr};
};

using MatF = Eigen::MatrixXf;
using VecF = Eigen::VectorXf;
using MapF = Eigen::Map<MatF, 0, Eigen::OuterStride<>>;

}  // namespace mlp

struct ForwardModel::Impl {
  using MatF = mlp::MatF;
  using VecF = mlp::VecF;
  using MapF = mlp::MapF;

  MlpConfig config;
  Normalisation norm;
  std::vector<int> sizes;           // m, hidden..., d
  MlpWeights w;                     // float32, as trained
  std::vector<Eigen::MatrixXd> Wd;  // float64 mirror of w for inference
  std::vector<Eigen::VectorXd> bd;
  MlpEvaluator evaluator;  // float64 in a fixed summation order: evaluate() (mlp_evaluation.h)

  // optimiser state: momentum buffer or Adam first moment (m*), Adam second moment (v*)
  bool has_state{false};
  OptimizerKind state_kind{OptimizerKind::Sgd};
  long long adam_t{0};
  std::vector<MatF> mW, vW;
  std::vector<VecF> mb, vb;

  // work buffers: one 64-byte aligned block, laid out by ensureCapacity; P samples per feature
  int P{0};
  std::vector<float> work;
  std::vector<std::size_t> act_at, delta_at;  // act[0] = inputs, act[l] = output of layer l
  std::size_t target_at{0}, dt_at{0}, db_at{0}, grad_at{0};
  std::size_t partial_at[2][2]{};  // [layer parity][block]: partial products of dX
  MatF data_u, data_x;             // normalised training set, one column per sample
  VecF data_w;
  std::vector<int> perm;

  int layers() const { return static_cast<int>(sizes.size()) - 1; }
  int inDim() const { return sizes.front(); }
  int outDim() const { return sizes.back(); }
  float* buf(std::size_t at) {
    const auto p = reinterpret_cast<std::uintptr_t>(work.data());
    return reinterpret_cast<float*>((p + 63) & ~static_cast<std::uintptr_t>(63)) + at;
  }
  MapF view(std::size_t at, int rows, int cols) {
    return MapF(buf(at), rows, cols, Eigen::OuterStride<>(P));
  }

  void refreshMirror();
  void initialise(std::uint64_t seed);
  void ensureCapacity(int batch);
  void ensureState(OptimizerKind kind);
  /// Float64 forward pass of normalised inputs (columns) to network outputs (columns).
  Eigen::MatrixXd forwardColumns(const Eigen::MatrixXd& z) const;
  double step(const int* idx, int B, const mlp::OptStep& o, float loss_scale,
              const mlp::Kernels& kernels, mlp::TeamShare share = {});
  /// The phases of step(), shared with the distal step (trainThrough): the forward pass from
  /// act[0] to the output layer (pre-sigmoid), and the backward pass from delta[L], updating the
  /// weights with `o` (nullptr: frozen, only the deltas) and, if `input_delta`, writing dX of
  /// the input layer there (feature-major, stride P). Each ends with every member in step.
  void forwardLayers(int B, const mlp::Kernels& kernels, const mlp::TeamShare& share);
  void backwardLayers(int B, const mlp::OptStep* o, const mlp::Kernels& kernels,
                      const mlp::TeamShare& share, float* input_delta);
  /// The epoch loop of train() and trainThrough(): per epoch a shuffle of [0, n) from rng, then
  /// minibatches of cfg.batch_size (Adam's step count and bias corrections per minibatch), each
  /// run by stepFn(idx, b, OptStep, TeamShare) -> loss sum on one or two threads; with
  /// `shuffle_within_batches` each minibatch's b indices are first put in an order drawn from rng.
  template <class StepFn>
  void runEpochs(Eigen::Index n, const TrainConfig& cfg, std::mt19937_64& rng, double loss_norm,
                 bool shuffle_within_batches, TrainStats& stats, StepFn stepFn);
  /// The constants of distalStep (see ForwardModel::trainThrough).
  struct DistalScales {
    Eigen::ArrayXf z_scale, z_offset, q;
  };
  double distalStep(Impl& phi, const int* idx, int B, const mlp::OptStep& o, const DistalScales& c,
                    const mlp::Kernels& kernels, mlp::TeamShare share);
};

}  // namespace eq
