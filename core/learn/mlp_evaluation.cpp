// Float64 MLP inference with a fixed summation order (see mlp_evaluation.h). Compiled with
// -ffp-contract=off: a * b + c stays two roundings on every CPU, so FMA hardware cannot change
// the bits. The loops vectorise over independent outputs or lanes only, never over one sum.
#include "core/learn/mlp_evaluation.h"

#include <cmath>
#include <cstring>
#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace eq {

namespace {

constexpr int kLanes = 8;

int padTo8(int n) { return (n + kLanes - 1) / kLanes * kLanes; }

// Four float64 lanes as a GCC/Clang vector: elementwise arithmetic only (each lane rounds as
// the scalar code would), lowered to SSE2, AVX2 or AVX-512 by the compiler. Written out because
// GCC 12 left the plain loops below scalar. The weights are float (training's precision) and
// float -> double is exact, so widening them at use gives the bits of a float64 copy from half
// the memory traffic.
typedef double V4d __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));

inline V4d load4(const double* p) {
  V4d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
#if defined(__AVX__)
// one vcvtps2pd (GCC 12 splits __builtin_convertvector into two halves and an insert)
inline V4d widen4(const float* p) {
  return reinterpret_cast<V4d>(_mm256_cvtps_pd(_mm_loadu_ps(p)));
}
#else
inline V4d widen4(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, V4d);
}
#endif
inline void store4(double* p, V4d v) { std::memcpy(p, &v, sizeof v); }
inline V4d splat(double a) { return V4d{a, a, a, a}; }

// y[0..n) = bias + sum_j a[j] * column_j over the listed j (ascending), n a multiple of 8. The
// outputs are summed in register blocks (32, then 8 at the end): each y_i still sees j in
// ascending order, one product and one sum rounded at a time.
void layerForward(const float* w, int stride, const double* bias, const int* active, int count,
                  const double* a, double* y, int n) {
  int i0 = 0;
  for (; i0 + 32 <= n; i0 += 32) {
    V4d acc[8];
    for (int q = 0; q < 8; ++q) acc[q] = load4(bias + i0 + 4 * q);
    for (int t = 0; t < count; ++t) {
      const int j = active[t];
      const V4d aj = splat(a[j]);
      const float* column = w + static_cast<std::size_t>(j) * stride + i0;
      for (int q = 0; q < 8; ++q) acc[q] += aj * widen4(column + 4 * q);
    }
    for (int q = 0; q < 8; ++q) store4(y + i0 + 4 * q, acc[q]);
  }
  for (; i0 < n; i0 += kLanes) {
    V4d lo = load4(bias + i0), hi = load4(bias + i0 + 4);
    for (int t = 0; t < count; ++t) {
      const int j = active[t];
      const V4d aj = splat(a[j]);
      const float* column = w + static_cast<std::size_t>(j) * stride + i0;
      lo += aj * widen4(column);
      hi += aj * widen4(column + 4);
    }
    store4(y + i0, lo);
    store4(y + i0 + 4, hi);
  }
}

double joinLanes(V4d lo, V4d hi) {
  // lanes 0-3 in lo, 4-7 in hi: ((s0+s1)+(s2+s3))+((s4+s5)+(s6+s7))
  return ((lo[0] + lo[1]) + (lo[2] + lo[3])) + ((hi[0] + hi[1]) + (hi[2] + hi[3]));
}

// out[r] = sum_i R[r][i] column[i] for two rows at once (one read of the column for both), each
// row in 8 interleaved partial sums (i mod 8, i ascending) joined as a fixed tree; n a multiple
// of 8
void dotTwoRows(const double* R0, const double* R1, const float* column, int n, double* out0,
                double* out1) {
  V4d s0lo = splat(0.0), s0hi = splat(0.0), s1lo = splat(0.0), s1hi = splat(0.0);
  for (int i = 0; i < n; i += kLanes) {
    const V4d wlo = widen4(column + i), whi = widen4(column + i + 4);
    s0lo += load4(R0 + i) * wlo;
    s0hi += load4(R0 + i + 4) * whi;
    s1lo += load4(R1 + i) * wlo;
    s1hi += load4(R1 + i + 4) * whi;
  }
  *out0 = joinLanes(s0lo, s0hi);
  *out1 = joinLanes(s1lo, s1hi);
}

double dotOneRow(const double* R0, const float* column, int n) {
  V4d slo = splat(0.0), shi = splat(0.0);
  for (int i = 0; i < n; i += kLanes) {
    slo += load4(R0 + i) * widen4(column + i);
    shi += load4(R0 + i + 4) * widen4(column + i + 4);
  }
  return joinLanes(slo, shi);
}

void dotRowsAny(const double* R, int rows, int width, const float* column, int n, double* out) {
  int r = 0;
  for (; r + 2 <= rows; r += 2)
    dotTwoRows(R + static_cast<std::size_t>(r) * width, R + static_cast<std::size_t>(r + 1) * width,
               column, n, out + r, out + r + 1);
  if (r < rows) out[r] = dotOneRow(R + static_cast<std::size_t>(r) * width, column, n);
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
    w_[l].assign(static_cast<std::size_t>(stride) * cols, 0.0f);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) w_[l][static_cast<std::size_t>(j) * stride + i] = W[l](i, j);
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
  auto& active = pass->active;
  a.resize(L + 1);
  active.resize(L + 1);
  a[0].assign(padded_[0], 0.0);
  for (int j = 0; j < sizes_[0]; ++j) a[0][j] = (u(j) - in_offset_(j)) * in_scale_inv_(j);
  for (int l = 0; l <= L; ++l) {
    // the inputs that contribute to layer l (zeros, e.g. ReLU zeros, are skipped)
    if (l > 0) {
      const int stride = padded_[l];
      std::vector<double>& y = a[l];
      y.resize(stride);
      layerForward(w_[l - 1].data(), stride, b_[l - 1].data(), active[l - 1].data(),
                   static_cast<int>(active[l - 1].size()), a[l - 1].data(), y.data(), stride);
      if (l < L) {
        for (double& v : y) v = v > 0.0 ? v : 0.0;  // ReLU; the padding stays 0
      } else if (sigmoid_output_) {
        for (int i = 0; i < sizes_[l]; ++i) y[i] = 1.0 / (1.0 + std::exp(-y[i]));
      }
    }
    std::vector<int>& nz = active[l];
    nz.clear();
    if (l < L)
      for (int j = 0; j < sizes_[l]; ++j)
        if (a[l][j] != 0.0) nz.push_back(j);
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
  std::vector<double> R(static_cast<std::size_t>(d) * width, 0.0), next, column_out(d);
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
      const float* column = w_[l].data() + static_cast<std::size_t>(j) * stride;
      dotRowsAny(R.data(), d, width, column, stride, column_out.data());
      for (int r = 0; r < d; ++r)
        next[static_cast<std::size_t>(r) * next_width + j] = column_out[r];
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
