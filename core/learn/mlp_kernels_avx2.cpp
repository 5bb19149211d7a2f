// AVX2 training kernels (see mlp_kernels.h): the AVX-512 kernels' arithmetic with two 8-lane
// registers for each 16-lane one. A tile is C outputs x 16 samples (forward, backward) or
// 16 rows x C columns of W (gradient): 2C accumulators of the 16 ymm registers.
// Compiled for any x86-64 (target attributes), used only when the CPU has AVX2 and FMA.
#include "core/learn/mlp_kernels.h"

#include <cstddef>

#if EQ_MLP_X86
#include <immintrin.h>

namespace eq::mlp {
namespace {

using std::size_t;

/// Lanes l < remaining set (all for remaining >= 8).
EQ_AVX2 inline __m256i laneMask8(int remaining) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(remaining),
                            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

/// updateOne on 8 (masked) weights from their gradient g.
EQ_AVX2 inline void updateLanes8(float* w, float* m, float* v, __m256 g, __m256i k,
                                 const OptStep& o) {
  __m256 wv = _mm256_maskload_ps(w, k);
  if (o.kind == OptimizerKind::Sgd) {
    wv = _mm256_fnmadd_ps(_mm256_set1_ps(o.lr), g, _mm256_mul_ps(wv, _mm256_set1_ps(o.decay)));
  } else if (o.kind == OptimizerKind::Momentum) {
    const __m256 mv = _mm256_fmadd_ps(_mm256_set1_ps(o.mu), _mm256_maskload_ps(m, k),
                                      _mm256_fmadd_ps(_mm256_set1_ps(o.wd), wv, g));
    _mm256_maskstore_ps(m, k, mv);
    wv = _mm256_fnmadd_ps(_mm256_set1_ps(o.lr), mv, wv);
  } else {
    const __m256 gi = _mm256_fmadd_ps(_mm256_set1_ps(o.wd), wv, g);
    const __m256 mv = _mm256_fmadd_ps(_mm256_set1_ps(o.b1), _mm256_maskload_ps(m, k),
                                      _mm256_mul_ps(_mm256_set1_ps(1.0f - o.b1), gi));
    const __m256 vv =
        _mm256_fmadd_ps(_mm256_set1_ps(o.b2), _mm256_maskload_ps(v, k),
                        _mm256_mul_ps(_mm256_set1_ps(1.0f - o.b2), _mm256_mul_ps(gi, gi)));
    _mm256_maskstore_ps(m, k, mv);
    _mm256_maskstore_ps(v, k, vv);
    const __m256 den =
        _mm256_fmadd_ps(_mm256_sqrt_ps(vv), _mm256_set1_ps(o.inv_sqrt_bc2), _mm256_set1_ps(o.eps));
    wv = _mm256_fnmadd_ps(_mm256_set1_ps(o.step_size), _mm256_div_ps(mv, den), wv);
  }
  _mm256_maskstore_ps(w, k, wv);
}

struct ForwardTile {  // Y[i, 0:16] = act(b[i] + sum_k W(i, k) X[k, 0:16]), i = i0 .. i0 + C
  template <int C>
  EQ_AVX2 static inline void run(int i0, const float* W, int M, int K, const float* X, int P,
                                 const float* b, float* Y, bool relu) {
    __m256 acc[C][2];
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] =
        _mm256_set1_ps(b[i0 + c]);
    for (int k = 0; k < K; ++k) {
      const __m256 x0 = _mm256_loadu_ps(X + k * P), x1 = _mm256_loadu_ps(X + k * P + 8);
      const float* wk = W + static_cast<size_t>(k) * M + i0;
      _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
        const __m256 wc = _mm256_broadcast_ss(wk + c);
        acc[c][0] = _mm256_fmadd_ps(wc, x0, acc[c][0]);
        acc[c][1] = _mm256_fmadd_ps(wc, x1, acc[c][1]);
      }
    }
    const __m256 zero = _mm256_setzero_ps();
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
      float* y = Y + static_cast<size_t>(i0 + c) * P;
      // max(a, +0) is a for a > 0 and +0 otherwise (also for -0 and NaN: the second operand)
      _mm256_storeu_ps(y, relu ? _mm256_max_ps(acc[c][0], zero) : acc[c][0]);
      _mm256_storeu_ps(y + 8, relu ? _mm256_max_ps(acc[c][1], zero) : acc[c][1]);
    }
  }
};

struct PartialTile {  // out[k, 0:16] = sum_{i in [i0, i1)} W(i, k) D[i, 0:16], k = k0 .. k0 + C
  template <int C>
  EQ_AVX2 static inline void run(int k0, const float* W, int M, const float* D, int P, float* out,
                                 int i_begin, int i_end) {
    __m256 acc[C][2];
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] = _mm256_setzero_ps();
    for (int i = i_begin; i < i_end; ++i) {
      const __m256 d0 = _mm256_loadu_ps(D + i * P), d1 = _mm256_loadu_ps(D + i * P + 8);
      const float* wi = W + static_cast<size_t>(k0) * M + i;
      _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
        const __m256 wc = _mm256_broadcast_ss(wi + static_cast<size_t>(c) * M);
        acc[c][0] = _mm256_fmadd_ps(wc, d0, acc[c][0]);
        acc[c][1] = _mm256_fmadd_ps(wc, d1, acc[c][1]);
      }
    }
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
      float* o = out + static_cast<size_t>(k0 + c) * P;
      _mm256_storeu_ps(o, acc[c][0]);
      _mm256_storeu_ps(o + 8, acc[c][1]);
    }
  }
};

// g = sum_{j<B} DT[j, i0:i0+16] X[k, j] for rows below i_end, k = k0 .. k0 + C; update W
struct GradientTile {
  template <int C>
  EQ_AVX2 static inline void run(int k0, int i0, int i_end, float* W, float* m, float* v, int M,
                                 const float* DT, int B, const float* X, int P, const OptStep& o) {
    const __m256i r0 = laneMask8(i_end - i0), r1 = laneMask8(i_end - i0 - 8);
    const bool second = i_end - i0 > 8;
    __m256 acc[C][2];
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] = _mm256_setzero_ps();
    for (int j = 0; j < B; ++j) {
      const float* d = DT + static_cast<size_t>(j) * M + i0;
      const __m256 d0 = _mm256_maskload_ps(d, r0), d1 = _mm256_maskload_ps(d + 8, r1);
      _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
        const __m256 xc = _mm256_broadcast_ss(X + static_cast<size_t>(k0 + c) * P + j);
        acc[c][0] = _mm256_fmadd_ps(xc, d0, acc[c][0]);
        acc[c][1] = _mm256_fmadd_ps(xc, d1, acc[c][1]);
      }
    }
    _Pragma("GCC unroll 6") for (int c = 0; c < C; ++c) {
      const size_t at = static_cast<size_t>(k0 + c) * M + i0;
      float* mc = m ? m + at : nullptr;
      float* vc = v ? v + at : nullptr;
      updateLanes8(W + at, mc, vc, acc[c][0], r0, o);
      if (second)
        updateLanes8(W + at + 8, mc ? mc + 8 : nullptr, vc ? vc + 8 : nullptr, acc[c][1], r1, o);
    }
  }
};

/// Runs Tile::run<C>(t, args...) over t = begin .. end-1 in tiles of 6, then 4, 2, 1.
template <class Tile, class... A>
EQ_AVX2 inline void tiles(int begin, int end, A... a) {
  int t = begin;
  for (; t + 6 <= end; t += 6) Tile::template run<6>(t, a...);
  if (end - t >= 4) Tile::template run<4>(t, a...), t += 4;
  if (end - t >= 2) Tile::template run<2>(t, a...), t += 2;
  if (end - t >= 1) Tile::template run<1>(t, a...);
}

EQ_AVX2 void forwardAvx2(const float* W, const float* b, int M, int K, const float* X, int P, int B,
                         float* Y, bool relu, int i_begin, int i_end) {
  const int n = (B + kChunk - 1) / kChunk * kChunk;
  for (int c0 = 0; c0 < n; c0 += 16)
    tiles<ForwardTile>(i_begin, i_end, W, M, K, X + c0, P, b, Y + c0, relu);
}

EQ_AVX2 void backwardPartialAvx2(const float* W, int M, int K, const float* D, int P, int B,
                                 float* out, int i_begin, int i_end) {
  const int n = (B + kChunk - 1) / kChunk * kChunk;
  for (int c0 = 0; c0 < n; c0 += 16)
    tiles<PartialTile>(0, K, W, M, D + c0, P, out + c0, i_begin, i_end);
}

EQ_AVX2 void gradientAvx2(float* W, float* m, float* v, int M, int K, const float* DT, int B,
                          const float* X, int P, const OptStep& o, int i_begin, int i_end) {
  for (int i0 = i_begin; i0 < i_end; i0 += 16)
    tiles<GradientTile>(0, K, i0, i_end, W, m, v, M, DT, B, X, P, o);
}

EQ_AVX2 void narrowGradientAvx2(const float* D, int M, const float* X, int P, int B, float* G,
                                float* db, int k_begin, int k_end) {
  alignas(32) float lanes[16];
  for (int i = 0; db && i < M; ++i) {
    __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
    for (int j = 0; j < B; j += 16) {
      lo = _mm256_add_ps(lo, _mm256_loadu_ps(D + i * P + j));
      hi = _mm256_add_ps(hi, _mm256_loadu_ps(D + i * P + j + 8));
    }
    _mm256_store_ps(lanes, lo);
    _mm256_store_ps(lanes + 8, hi);
    db[i] = reduce16(lanes);
  }
  for (int k = k_begin; k < k_end; ++k)
    for (int i = 0; i < M; ++i) {
      __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
      for (int j = 0; j < B; j += 16) {
        lo = _mm256_fmadd_ps(_mm256_loadu_ps(D + i * P + j), _mm256_loadu_ps(X + k * P + j), lo);
        hi = _mm256_fmadd_ps(_mm256_loadu_ps(D + i * P + j + 8), _mm256_loadu_ps(X + k * P + j + 8),
                             hi);
      }
      _mm256_store_ps(lanes, lo);
      _mm256_store_ps(lanes + 8, hi);
      G[static_cast<size_t>(k) * M + i] = reduce16(lanes);
    }
}

}  // namespace

const Kernels kAvx2Kernels{"avx2",       forwardAvx2,       backwardPartialAvx2, transposePortable,
                           gradientAvx2, narrowGradientAvx2};

}  // namespace eq::mlp
#endif  // EQ_MLP_X86
