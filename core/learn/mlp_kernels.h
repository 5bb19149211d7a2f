// Training kernels of ForwardModel, internal to eq_learn. One arithmetic, three speeds: the
// AVX-512 kernels (mlp_kernels_avx512.cpp), the AVX2 kernels (two 8-lane registers for each
// 16-lane one, mlp_kernels_avx2.cpp) and the portable ones (std::fma, mlp_kernels_portable.cpp)
// perform the same float operations in the same order, so they give the same bits. The order:
//   - every product sum is one chain of fused multiply-adds in index order, started from the
//     bias (forward) or from +0 (wide gradient), one chain per output value; dX = W^T D is one
//     such chain per block of rows of W (blockCut in mlp_train_step.cpp), the blocks added in
//     order (combineDeltas);
//   - the gradient of a narrow layer (M < 16) and its bias gradient sum 16 lanes, lane l taking
//     samples j = l, l + 16, ... (< B rounded up to 16, the padding samples have D = 0), and
//     then the lanes in the tree reduce16() defines;
//   - the bias gradient of a wide layer is a sequential sum over the B samples from +0;
//   - the optimiser update is applyUpdate()'s formulas, FMAs where it writes std::fma.
// Layout: a minibatch is feature-major with the samples contiguous (feature f of sample j at
// f * P + j, P = batch capacity rounded up to kChunk); padding samples are computed like real
// ones. Ranges [begin, end) are one thread's share (the results do not depend on the split).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "core/learn/forward_model.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <xmmintrin.h>
#define EQ_MLP_X86 1
#define EQ_AVX512 __attribute__((target("avx512f,fma")))
#define EQ_AVX2 __attribute__((target("avx2,fma")))
#else
#define EQ_MLP_X86 0
#endif

namespace eq::mlp {

constexpr int kChunk = 32;  // samples per register tile (two 16-lane vectors)

/// One step's optimiser constants. SGD: w = decay w - lr g; momentum (PyTorch, no dampening):
/// m = mu m + g + wd w, w -= lr m; Adam (PyTorch, L2 decay): g += wd w, moments m, v,
/// w -= step_size m / (sqrt(v) inv_sqrt_bc2 + eps).
struct OptStep {
  OptimizerKind kind{OptimizerKind::Sgd};
  float lr{0}, decay{1}, mu{0}, wd{0}, b1{0}, b2{0}, step_size{0}, inv_sqrt_bc2{1}, eps{0};
};

/// The optimiser update of one weight w (moments m, v) from its gradient g: the reference of
/// every kernel's fused update (each std::fma is one FMA instruction in the SIMD kernels).
inline void updateOne(float& w, float* m, float* v, float g, const OptStep& o) {
  if (o.kind == OptimizerKind::Sgd) {
    w = std::fma(-o.lr, g, w * o.decay);
  } else if (o.kind == OptimizerKind::Momentum) {
    *m = std::fma(o.mu, *m, std::fma(o.wd, w, g));
    w = std::fma(-o.lr, *m, w);
  } else {
    const float gi = std::fma(o.wd, w, g);
    *m = std::fma(o.b1, *m, (1.0f - o.b1) * gi);
    *v = std::fma(o.b2, *v, (1.0f - o.b2) * (gi * gi));
    const float den = std::fma(std::sqrt(*v), o.inv_sqrt_bc2, o.eps);
    w = std::fma(-o.step_size, *m / den, w);
  }
}

/// updateOne over n weights (m, v null when the optimiser has no such moment).
void applyUpdate(float* w, float* m, float* v, const float* g, Eigen::Index n, const OptStep& o);

/// The sum of 16 lanes: halves (l + l + 8), then quarters (l + l + 4), then l + l + 2, then
/// lane 0 + lane 1.
inline float reduce16(const float* s) {
  float t8[8], t4[4];
  for (int l = 0; l < 8; ++l) t8[l] = s[l + 8] + s[l];
  for (int l = 0; l < 4; ++l) t4[l] = t8[l + 4] + t8[l];
  return (t4[0] + t4[2]) + (t4[1] + t4[3]);
}

/// A kernel set (see the file comment for the arithmetic every set performs).
struct Kernels {
  const char* name;
  /// Y[i P + j] = act(b[i] + sum_k W(i, k) X[k P + j]), i in [i_begin, i_end), j < B rounded
  /// up to kChunk; relu: y > 0 ? y : 0.
  void (*forward)(const float* W, const float* b, int M, int K, const float* X, int P, int B,
                  float* Y, bool relu, int i_begin, int i_end);
  /// out[k P + j] = sum_{i in [i_begin, i_end)} W(i, k) D[i P + j] for every k < K: one
  /// block's partial product of dX = W^T D (combineDeltas adds the blocks).
  void (*backwardPartial)(const float* W, int M, int K, const float* D, int P, int B, float* out,
                          int i_begin, int i_end);
  /// DT[j M + i] = D[i P + j] (j < B) and db[i] = sum_{j<B} D[i P + j], i in [i_begin, i_end).
  void (*transpose)(const float* D, int M, int P, int B, float* DT, float* db, int i_begin,
                    int i_end);
  /// Wide layers (M >= 16): g(i, k) = sum_{j<B} X[k P + j] DT[j M + i], then W(i, :) and its
  /// moments updated by updateOne, rows i in [i_begin, i_end) (i_begin a multiple of 16).
  void (*gradient)(float* W, float* m, float* v, int M, int K, const float* DT, int B,
                   const float* X, int P, const OptStep& o, int i_begin, int i_end);
  /// Narrow layers (M < 16): G(i, k) = sum_j D[i P + j] X[k P + j] for k in [k_begin, k_end)
  /// and db[i] = sum_j D[i P + j] (unless db is null), in 16 lanes + reduce16.
  void (*narrowGradient)(const float* D, int M, const float* X, int P, int B, float* G, float* db,
                         int k_begin, int k_end);
};

/// dX[k P + j] = X[k P + j] > 0 ? p0[k P + j] (+ p1[k P + j] if p1) : 0, k in [k_begin, k_end):
/// the blocks' partial products summed, block 0 first, and the ReLU mask (elementwise, shared
/// by every kernel set).
void combineDeltas(const float* p0, const float* p1, const float* X, float* dX, int P, int B,
                   int k_begin, int k_end);

/// dX[k P + j] = p0[k P + j] (+ p1[k P + j] if p1), k in [k_begin, k_end): combineDeltas without
/// the mask, for the delta at a network's input (the distal teacher's path through phi to u).
void sumPartials(const float* p0, const float* p1, float* dX, int P, int B, int k_begin, int k_end);

extern const Kernels kPortableKernels;
/// The portable transpose (also the AVX2 set's: it is a copy and one sequential sum).
void transposePortable(const float* D, int M, int P, int B, float* DT, float* db, int i_begin,
                       int i_end);
#if EQ_MLP_X86
extern const Kernels kAvx2Kernels;
extern const Kernels kAvx512Kernels;
#endif

/// Names of the kernel sets this CPU can run, fastest first ("avx512", "avx2", "portable").
std::vector<std::string> availableKernels();
/// The set train() uses: the fastest this CPU runs, or EQ_LEARN_KERNELS=avx512|avx2|portable.
/// Throws std::invalid_argument if the variable names an unknown set or one the CPU lacks.
const Kernels& selectedKernels();

/// Flush-to-zero and denormals-are-zero for this thread while training, restored on exit.
/// Adam's second moments decay by beta2 per step into the denormal range, which made the paper's
/// schedule 1.5-1.8x slower (Zen 5); flushing changes values below 1.2e-38 only.
struct FlushDenormals {
#if EQ_MLP_X86
  const unsigned saved = _mm_getcsr();
  FlushDenormals() { _mm_setcsr(saved | 0x8040u); }
  ~FlushDenormals() { _mm_setcsr(saved); }
#endif
};

}  // namespace eq::mlp
