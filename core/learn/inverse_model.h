// Inverse networks pi(x) = u for the baselines of Driess et al. 2018, Sec. IV-E: learning with a
// distal teacher (Jordan & Rumelhart 1992, doi:10.1207/s15516709cog1603_1) and direct inverse
// regression weighted towards small stimulations (eq. 13, after D'Souza et al. 2001).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "core/learn/differentiable_map.h"
#include "core/learn/forward_model.h"

namespace eq {

/// pi: R^d -> [u_min, u_max]^m, an MLP with ReLU hidden layers and a sigmoid output layer
/// ("to account for u in [0, 1]^m, pi has a sigmoid output layer"), built on ForwardModel:
/// input (x - x_center) / input_scale_m, output u = u_min + (u_max - u_min) sigmoid(.).
class InverseModel {
 public:
  /// Throws std::invalid_argument for bad sizes, an empty box (u_max <= u_min) or a scale <= 0.
  InverseModel(const Eigen::VectorXd& x_center_m, double input_scale_m,
               const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max,
               std::vector<int> hidden_sizes, std::uint64_t seed);

  int inputDim() const { return net_.inputDim(); }    ///< d (hand position)
  int outputDim() const { return net_.outputDim(); }  ///< m (stimulations)
  /// u = pi(x), inside the box. Throws std::invalid_argument if x has the wrong size.
  Eigen::VectorXd evaluate(const Eigen::VectorXd& x) const { return net_.evaluate(x); }
  /// Rows of X (n x d) -> rows of U (n x m).
  Eigen::MatrixXd predictBatch(const Eigen::MatrixXd& X) const { return net_.predictBatch(X); }

  /// Eq. 13: minimises sum_i w_i ||pi(x_i) - u_i||^2 over rows (X n x d, U n x m) with
  /// w = lowStimulationWeights(U) unless `weights` is given (size n, >= 0, not all 0); `cfg`
  /// epochs of minibatch training, warm-started. Loss in the network's normalised output units.
  TrainStats trainWeighted(const Eigen::MatrixXd& X, const Eigen::MatrixXd& U,
                           const TrainConfig& cfg, std::mt19937_64& rng,
                           const Eigen::VectorXd* weights = nullptr);

  /// Distal teacher: with phi frozen, minimises the mean over rows x_i of X and components k of
  /// ((phi_k(pi(x_i)) - x_ik) / x_scale_k)^2 by minibatch training of pi's weights only, with
  /// the exact gradient of each minibatch (the residual propagated back through phi to u, then
  /// through pi). phi a ForwardModel: one fused step per minibatch on the training kernels
  /// (ForwardModel::trainThrough: same bits with every kernel set and team size). Any other
  /// map: g_i = J(u_i)^T diag(x_scale^-2) r_i row by row, and ForwardModel::train on the target
  /// u_i - c g_i, whose squared-error gradient at the current weights is the distal one; both
  /// draw the same minibatches from rng. x_scale empty: phi's output normalisation scale if phi
  /// is a ForwardModel, else 1. Returns the distal loss (first and last epoch). Throws
  /// std::invalid_argument on mismatched sizes.
  TrainStats trainDistal(const DifferentiableMap& phi, const Eigen::MatrixXd& X,
                         const TrainConfig& cfg, std::mt19937_64& rng,
                         Eigen::VectorXd x_scale = {});

  /// The underlying network (weights for saving or inspection).
  const ForwardModel& network() const { return net_; }

 private:
  ForwardModel net_;
  Eigen::VectorXd u_scale_;  // u_max - u_min
};

/// Eq. 13's weights exp(-||u_i||^2), one per row of U.
Eigen::VectorXd lowStimulationWeights(const Eigen::MatrixXd& U);

/// For rows u_i of U (n x m) and x_i of X (n x d): residuals R = phi(u_i) - x_i (n x d, returned
/// through `residuals` if non-null) and the rows g_i = J(u_i)^T diag(residual_weight) r_i (n x m)
/// of the gradient of 0.5 sum_i r_i^T diag(residual_weight) r_i with respect to u_i. A
/// ForwardModel is run batched in float32 through its weights; any other map row by row.
Eigen::MatrixXd residualGradients(const DifferentiableMap& phi, const Eigen::MatrixXd& U,
                                  const Eigen::MatrixXd& X, const Eigen::VectorXd& residual_weight,
                                  Eigen::MatrixXd* residuals = nullptr);

}  // namespace eq
