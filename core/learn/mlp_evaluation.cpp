// Float64 MLP inference with a fixed summation order (see mlp_evaluation.h). Compiled with
// -ffp-contract=off: a * b + c stays two roundings on every CPU, so FMA hardware cannot change
// the bits. The loops vectorise over independent outputs or lanes only, never over one sum.
#include "core/learn/mlp_evaluation.h"

#include <cmath>

namespace eq {

namespace {

constexpr int kLanes = 8;

int padTo8(int n) { return (n + kLanes - 1) / kLanes * kLanes; }

// sum_i r_i w_i over n (a multiple of 8) in 8 interleaved partial sums, joined as a fixed tree
double dot8(const double* r, const double* w, int n) {
  double s[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < n; i += kLanes)
    for (int k = 0; k < kLanes; ++k) s[k] += r[i + k] * w[i + k];
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

// y += a * column (n a multiple of 8)
void axpy(double a, const double* column, double* y, int n) {
  for (int i = 0; i < n; ++i) y[i] += a * column[i];
}

}  // namespace

void MlpEvaluator::setWeights(const std::vector<Eigen::MatrixXf>& W,
                              const std::vector<Eigen::VectorXf>& b, bool sigmoid_output) {
  const int L = static_cast<int>(W.size());
  sizes_.assign(1, L > 0 ? static_cast<int>(W[0].cols()) : 0);
  for (int l = 0; l < L; ++l) sizes_.push_back(static_cast<int>(W[l].rows()));
  padded_.clear();
  for (int n : sizes_) padded_.push_back(padTo8(n));
  w_.assign(L, {});
  b_.assign(L, {});
  for (int l = 0; l < L; ++l) {
    const int rows = sizes_[l + 1], stride = padded_[l + 1], cols = sizes_[l];
    w_[l].assign(static_cast<std::size_t>(stride) * cols, 0.0);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i)
        w_[l][static_cast<std::size_t>(j) * stride + i] = static_cast<double>(W[l](i, j));
    b_[l].assign(stride, 0.0);
    for (int i = 0; i < rows; ++i) b_[l][i] = static_cast<double>(b[l](i));
  }
  sigmoid_output_ = sigmoid_output;
}

void MlpEvaluator::setNormalisation(const Eigen::VectorXd& in_offset,
                                    const Eigen::VectorXd& in_scale,
                                    const Eigen::VectorXd& out_offset,
                                    const Eigen::VectorXd& out_scale) {
  in_offset_ = in_offset;
  in_scale_inv_ = in_scale.cwiseInverse();
  out_offset_ = out_offset;
  out_scale_ = out_scale;
}

void MlpEvaluator::forward(const Eigen::VectorXd& u, MlpPass* pass) const {
  const int L = static_cast<int>(w_.size());
  auto& a = pass->activations;
  a.resize(L + 1);
  a[0].assign(padded_[0], 0.0);
  for (int j = 0; j < sizes_[0]; ++j) a[0][j] = (u(j) - in_offset_(j)) * in_scale_inv_(j);
  for (int l = 0; l < L; ++l) {
    const int stride = padded_[l + 1];
    std::vector<double>& y = a[l + 1];
    y = b_[l];
    const double* x = a[l].data();
    for (int j = 0; j < sizes_[l]; ++j)
      if (x[j] != 0.0) axpy(x[j], w_[l].data() + static_cast<std::size_t>(j) * stride, y.data(),
                            stride);
    if (l + 1 < L) {
      for (double& v : y) v = v > 0.0 ? v : 0.0;  // ReLU; the padding stays 0
    } else if (sigmoid_output_) {
      for (int i = 0; i < sizes_[l + 1]; ++i) y[i] = 1.0 / (1.0 + std::exp(-y[i]));
    }
  }
  pass->valid = true;
}

Eigen::VectorXd MlpEvaluator::output(const MlpPass& pass) const {
  const int d = sizes_.back();
  Eigen::VectorXd x(d);
  for (int r = 0; r < d; ++r) x(r) = out_offset_(r) + out_scale_(r) * pass.activations.back()[r];
  return x;
}

Eigen::MatrixXd MlpEvaluator::jacobian(const MlpPass& pass) const {
  const Eigen::VectorXd& row_scale = out_scale_;
  const int L = static_cast<int>(w_.size()), d = sizes_.back();
  // R: d rows over the units of the current layer, row-major with padded rows
  int width = padded_[L];
  std::vector<double> R(static_cast<std::size_t>(d) * width, 0.0), next;
  const std::vector<double>& y = pass.activations[L];
  for (int r = 0; r < d; ++r)
    R[static_cast<std::size_t>(r) * width + r] =
        sigmoid_output_ ? row_scale(r) * (y[r] * (1.0 - y[r])) : row_scale(r);
  for (int l = L - 1; l >= 0; --l) {
    const int stride = padded_[l + 1], cols = sizes_[l], next_width = padded_[l];
    next.assign(static_cast<std::size_t>(d) * next_width, 0.0);
    const double* x = pass.activations[l].data();
    for (int j = 0; j < cols; ++j) {
      if (l > 0 && !(x[j] > 0.0)) continue;  // inactive ReLU: derivative 0 (one-sided at 0)
      const double* column = w_[l].data() + static_cast<std::size_t>(j) * stride;
      for (int r = 0; r < d; ++r)
        next[static_cast<std::size_t>(r) * next_width + j] =
            dot8(R.data() + static_cast<std::size_t>(r) * width, column, stride);
    }
    R.swap(next);
    width = next_width;
  }
  Eigen::MatrixXd J(d, sizes_[0]);
  for (int r = 0; r < d; ++r)
    for (int k = 0; k < sizes_[0]; ++k)
      J(r, k) = R[static_cast<std::size_t>(r) * width + k] * in_scale_inv_(k);
  return J;
}

}  // namespace eq
