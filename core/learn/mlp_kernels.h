// Training kernels of ForwardModel, internal to eq_learn: the optimiser step constants, the
// denormal guard, the kernel choice, and the AVX-512 kernels (mlp_kernels_avx512.cpp). Layout:
// a minibatch is feature-major with the samples contiguous (feature f of sample j at f * P + j,
// P = batch capacity rounded up to kChunk).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "core/learn/forward_model.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <xmmintrin.h>
#define EQ_FM_HAVE_AVX512 1
#define EQ_AVX512 __attribute__((target("avx512f,fma")))
#else
#define EQ_FM_HAVE_AVX512 0
#endif

namespace eq::mlp {

constexpr int kChunk = 32;  // samples per register tile (two 16-lane vectors)

// --- optimiser update, shared by both kernel sets ---

/// One step's optimiser constants. SGD: w = decay w - lr g; momentum (PyTorch, no dampening):
/// m = mu m + g + wd w, w -= lr m; Adam (PyTorch, L2 decay): g += wd w, moments m, v,
/// w -= step_size m / (sqrt(v) inv_sqrt_bc2 + eps).
struct OptStep {
  OptimizerKind kind{OptimizerKind::Sgd};
  float lr{0}, decay{1}, mu{0}, wd{0}, b1{0}, b2{0}, step_size{0}, inv_sqrt_bc2{1}, eps{0};
};

/// The optimiser update of n weights w (moments m, v; null when the optimiser has none) from
/// their gradient g.
void applyUpdate(float* w, float* m, float* v, const float* g, Eigen::Index n, const OptStep& o);

/// Flush-to-zero and denormals-are-zero for this thread while training, restored on exit.
/// Adam's second moments decay by beta2 per step into the denormal range, which made the paper's
/// schedule 1.5-1.8x slower (Zen 5); flushing changes values below 1.2e-38 only.
struct FlushDenormals {
#if EQ_FM_HAVE_AVX512
  const unsigned saved = _mm_getcsr();
  FlushDenormals() { _mm_setcsr(saved | 0x8040u); }
  ~FlushDenormals() { _mm_setcsr(saved); }
#endif
};

/// AVX-512 kernels unless the CPU lacks them or EQ_LEARN_KERNELS=portable is set.
bool useAvx512();

#if EQ_FM_HAVE_AVX512
/// DT[j M + i] = D[i P + j] (i < M, j < B) and db[i] = sum_j D[i P + j], rows
/// [i_begin, i_end), multiples of 16.
EQ_AVX512 void transposeAvx512(const float* D, int M, int P, int B, float* DT, float* db,
                               int i_begin, int i_end);
/// Narrow layers (M < 16): G(i, k) = sum_j D[i P + j] X[k P + j] for k in [k_begin, k_end), and
/// db[i] = sum_j D[i P + j] unless db is null.
EQ_AVX512 void narrowGradientAvx512(const float* D, int M, const float* X, int P, int B,
                                    float* G, float* db, int k_begin, int k_end);
// The ranges are the share of one thread: output rows (forward), input columns (backward and
// gradient: thread t reads and updates only the columns W(:, k) of its range).
EQ_AVX512 void forwardAvx512(const float* W, const float* b, int M, int K, const float* X, int P,
                             int B, float* Y, bool relu, int i_begin, int i_end);
EQ_AVX512 void backwardAvx512(const float* W, int M, const float* D, int P, int B, const float* X,
                              float* dX, int k_begin, int k_end);
EQ_AVX512 void gradientAvx512(float* W, float* m, float* v, int M, const float* DT, int B,
                              const float* X, int P, const OptStep& o, int k_begin, int k_end);
#endif  // EQ_FM_HAVE_AVX512

}  // namespace eq::mlp
