// Float64 inference of the forward model's MLP (ReLU hidden layers, linear or sigmoid output):
// phi on normalised inputs and the exact input Jacobian, with the order of every sum fixed so
// that SSE2, AVX2 and AVX-512 builds, with or without FMA, give the same bits (this file's
// .cpp is compiled with -ffp-contract=off). Internal to core/learn (ForwardModel uses it).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace eq {

/// Activations of one pass, kept so that the Jacobian at the same point needs no second
/// forward pass. Owned by one caller (not shared between threads).
struct MlpPass {
  std::vector<std::vector<double>> activations;  ///< layer l output (padded); [0] = input
  std::vector<std::vector<int>> active;          ///< indices j of the non-zero activations[l][j]
  bool valid{false};
};

/// Layers in column-major float (the training's weights, widened to float64 exactly at use)
/// with each column padded to a multiple of 8 rows by zeros; all arithmetic is float64.
///   forward:  y_i = b_i + sum_j a_j W_ij over j ascending, skipping a_j == 0 (ReLU zeros)
///   Jacobian: reverse mode, each entry a dot product over 8 interleaved partial sums
///             (i = k mod 8, i ascending) joined as ((s0+s1)+(s2+s3))+((s4+s5)+(s6+s7)),
///             computed only for units that are active (pre-activation > 0)
class MlpEvaluator {
 public:
  /// Copies float weights W[l] (out_l x in_l) and biases b[l]; sigmoid: output activation.
  /// The map is x = out_offset + out_scale .* net((u - in_offset) ./ in_scale).
  void setWeights(const std::vector<Eigen::MatrixXf>& W, const std::vector<Eigen::VectorXf>& b,
                  bool sigmoid_output);
  void setNormalisation(const Eigen::VectorXd& in_offset, const Eigen::VectorXd& in_scale,
                        const Eigen::VectorXd& out_offset, const Eigen::VectorXd& out_scale);
  int inputDim() const { return sizes_.empty() ? 0 : sizes_.front(); }
  int outputDim() const { return sizes_.empty() ? 0 : sizes_.back(); }

  /// The pass at u (size inputDim(), not checked).
  void forward(const Eigen::VectorXd& u, MlpPass* pass) const;
  /// x at the point of `pass` (physical units).
  Eigen::VectorXd output(const MlpPass& pass) const;
  /// dx/du (outputDim() x inputDim()) at the point of `pass`.
  Eigen::MatrixXd jacobian(const MlpPass& pass) const;

 private:
  std::vector<int> sizes_;              // in, hidden..., out
  std::vector<int> padded_;             // sizes rounded up to a multiple of 8
  std::vector<std::vector<float>> w_;   // layer l: column j at j * padded_[l + 1], widened at use
  std::vector<std::vector<double>> b_;  // padded
  bool sigmoid_output_{false};
  Eigen::VectorXd in_offset_, in_scale_inv_, out_offset_, out_scale_;
};

}  // namespace eq
