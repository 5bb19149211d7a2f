// AVX-512 training kernels of ForwardModel (see mlp_kernels.h for the arithmetic), register-
// blocked over 12 x 32 values per tile:
//   forward   Y  = act(W X + b)              (bias and ReLU fused)
//   backward  one block's part of W^T D
//   gradient  W <- optimiser(W, D X^T)       (optimiser update fused, no gradient buffer)
// Compiled for any x86-64 (target attributes), used only when the CPU has AVX-512F.
// GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics headers (their
// _mm512_undefined_*() placeholders, GCC bug 105593); the state at the header lines decides.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "core/learn/mlp_kernels.h"

#include <cstddef>

#if EQ_MLP_X86
#include <immintrin.h>
#endif
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace eq::mlp {

#if EQ_MLP_X86
namespace {

// --- AVX-512 kernels: a tile is C outputs x 32 samples (forward, backward) or 32 rows x C
// columns of W (gradient), i.e. 2C accumulators in registers ---

EQ_AVX512 inline __mmask16 laneMask(int remaining) {
  return remaining >= 16 ? static_cast<__mmask16>(0xFFFF)
                         : static_cast<__mmask16>(remaining <= 0 ? 0u : (1u << remaining) - 1u);
}

/// updateOne on 16 (masked) weights from their gradient g.
EQ_AVX512 inline void updateLanes(float* w, float* m, float* v, __m512 g, __mmask16 k,
                                  const OptStep& o) {
  __m512 wv = _mm512_maskz_loadu_ps(k, w);
  if (o.kind == OptimizerKind::Sgd) {
    wv = _mm512_fnmadd_ps(_mm512_set1_ps(o.lr), g, _mm512_mul_ps(wv, _mm512_set1_ps(o.decay)));
  } else if (o.kind == OptimizerKind::Momentum) {
    const __m512 mv = _mm512_fmadd_ps(_mm512_set1_ps(o.mu), _mm512_maskz_loadu_ps(k, m),
                                      _mm512_fmadd_ps(_mm512_set1_ps(o.wd), wv, g));
    _mm512_mask_storeu_ps(m, k, mv);
    wv = _mm512_fnmadd_ps(_mm512_set1_ps(o.lr), mv, wv);
  } else {
    const __m512 gi = _mm512_fmadd_ps(_mm512_set1_ps(o.wd), wv, g);
    const __m512 mv = _mm512_fmadd_ps(_mm512_set1_ps(o.b1), _mm512_maskz_loadu_ps(k, m),
                                      _mm512_mul_ps(_mm512_set1_ps(1.0f - o.b1), gi));
    const __m512 vv =
        _mm512_fmadd_ps(_mm512_set1_ps(o.b2), _mm512_maskz_loadu_ps(k, v),
                        _mm512_mul_ps(_mm512_set1_ps(1.0f - o.b2), _mm512_mul_ps(gi, gi)));
    _mm512_mask_storeu_ps(m, k, mv);
    _mm512_mask_storeu_ps(v, k, vv);
    const __m512 den =
        _mm512_fmadd_ps(_mm512_sqrt_ps(vv), _mm512_set1_ps(o.inv_sqrt_bc2), _mm512_set1_ps(o.eps));
    wv = _mm512_fnmadd_ps(_mm512_set1_ps(o.step_size), _mm512_div_ps(mv, den), wv);
  }
  _mm512_mask_storeu_ps(w, k, wv);
}

struct ForwardTile {  // Y[i, 0:32] = act(b[i] + sum_k W(i, k) X[k, 0:32]), i = i0 .. i0 + C
  template <int C>
  EQ_AVX512 static inline void run(int i0, const float* W, int M, int K, const float* X, int P,
                                   const float* b, float* Y, bool relu) {
    __m512 acc[C][2];
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] =
        _mm512_set1_ps(b[i0 + c]);
    for (int k = 0; k < K; ++k) {
      const __m512 x0 = _mm512_loadu_ps(X + k * P), x1 = _mm512_loadu_ps(X + k * P + 16);
      const float* wk = W + static_cast<std::size_t>(k) * M + i0;
      _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
        const __m512 wc = _mm512_set1_ps(wk[c]);
        acc[c][0] = _mm512_fmadd_ps(wc, x0, acc[c][0]);
        acc[c][1] = _mm512_fmadd_ps(wc, x1, acc[c][1]);
      }
    }
    const __m512 zero = _mm512_setzero_ps();
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
      float* y = Y + static_cast<std::size_t>(i0 + c) * P;
      const __mmask16 m0 = relu ? _mm512_cmp_ps_mask(acc[c][0], zero, _CMP_GT_OQ) : 0xFFFF;
      const __mmask16 m1 = relu ? _mm512_cmp_ps_mask(acc[c][1], zero, _CMP_GT_OQ) : 0xFFFF;
      _mm512_storeu_ps(y, _mm512_maskz_mov_ps(m0, acc[c][0]));
      _mm512_storeu_ps(y + 16, _mm512_maskz_mov_ps(m1, acc[c][1]));
    }
  }
};

struct PartialTile {  // out[k, 0:32] = sum_{i in [i0, i1)} W(i, k) D[i, 0:32], k = k0 .. k0 + C
  template <int C>
  EQ_AVX512 static inline void run(int k0, const float* W, int M, const float* D, int P, float* out,
                                   int i_begin, int i_end) {
    __m512 acc[C][2];
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] =
        _mm512_setzero_ps();
    for (int i = i_begin; i < i_end; ++i) {
      const __m512 d0 = _mm512_loadu_ps(D + i * P), d1 = _mm512_loadu_ps(D + i * P + 16);
      const float* wi = W + static_cast<std::size_t>(k0) * M + i;
      _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
        const __m512 wc = _mm512_set1_ps(wi[static_cast<std::size_t>(c) * M]);
        acc[c][0] = _mm512_fmadd_ps(wc, d0, acc[c][0]);
        acc[c][1] = _mm512_fmadd_ps(wc, d1, acc[c][1]);
      }
    }
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
      float* o = out + static_cast<std::size_t>(k0 + c) * P;
      _mm512_storeu_ps(o, acc[c][0]);
      _mm512_storeu_ps(o + 16, acc[c][1]);
    }
  }
};

// g = sum_{j<B} DT[j, i0:i0+32] X[k, j] for rows below i_end, k = k0 .. k0 + C; update W
struct GradientTile {
  template <int C>
  EQ_AVX512 static inline void run(int k0, int i0, int i_end, float* W, float* m, float* v, int M,
                                   const float* DT, int B, const float* X, int P,
                                   const OptStep& o) {
    const __mmask16 r0 = laneMask(i_end - i0), r1 = laneMask(i_end - i0 - 16);
    __m512 acc[C][2];
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] =
        _mm512_setzero_ps();
    for (int j = 0; j < B; ++j) {
      const float* d = DT + static_cast<std::size_t>(j) * M + i0;
      const __m512 d0 = _mm512_maskz_loadu_ps(r0, d), d1 = _mm512_maskz_loadu_ps(r1, d + 16);
      _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
        const __m512 xc = _mm512_set1_ps(X[static_cast<std::size_t>(k0 + c) * P + j]);
        acc[c][0] = _mm512_fmadd_ps(xc, d0, acc[c][0]);
        acc[c][1] = _mm512_fmadd_ps(xc, d1, acc[c][1]);
      }
    }
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
      const std::size_t at = static_cast<std::size_t>(k0 + c) * M + i0;
      float* mc = m ? m + at : nullptr;
      float* vc = v ? v + at : nullptr;
      updateLanes(W + at, mc, vc, acc[c][0], r0, o);
      if (r1)
        updateLanes(W + at + 16, mc ? mc + 16 : nullptr, vc ? vc + 16 : nullptr, acc[c][1], r1, o);
    }
  }
};

/// Runs Tile::run<C>(t, args...) over t = begin .. end-1 in tiles of 12, then 6, 4, 2, 1
/// (every output is the same chain of FMAs whatever the tiling).
template <class Tile, class... A>
EQ_AVX512 inline void tiles(int begin, int end, A... a) {
  int t = begin;
  for (; t + 12 <= end; t += 12) Tile::template run<12>(t, a...);
  if (end - t >= 6) Tile::template run<6>(t, a...), t += 6;
  if (end - t >= 4) Tile::template run<4>(t, a...), t += 4;
  if (end - t >= 2) Tile::template run<2>(t, a...), t += 2;
  if (end - t >= 1) Tile::template run<1>(t, a...);
}

/// The transpose by 16 x 16 blocks in registers (unpack 32-bit, unpack 64-bit, two 128-bit lane
/// shuffles).
EQ_AVX512 void transposeAvx512(const float* D, int M, int P, int B, float* DT, float* db,
                               int i_begin, int i_end) {  // rows [i_begin, i_end), multiples of 16
  for (int i0 = i_begin; i0 < i_end; i0 += 16) {
    const __mmask16 k = laneMask(M - i0);
    __m512 sum = _mm512_setzero_ps();
    for (int j0 = 0; j0 < B; j0 += 16) {
      __m512 r[16], t[16];
      _Pragma("GCC unroll 16") for (int q = 0; q < 16; ++q) r[q] =
          i0 + q < M ? _mm512_loadu_ps(D + static_cast<std::size_t>(i0 + q) * P + j0)
                     : _mm512_setzero_ps();
      _Pragma("GCC unroll 8") for (int q = 0; q < 8; ++q) {
        t[2 * q] = _mm512_unpacklo_ps(r[2 * q], r[2 * q + 1]);
        t[2 * q + 1] = _mm512_unpackhi_ps(r[2 * q], r[2 * q + 1]);
      }
      _Pragma("GCC unroll 4") for (int q = 0; q < 4; ++q) {
        const __m512d a = _mm512_castps_pd(t[4 * q]), b = _mm512_castps_pd(t[4 * q + 1]);
        const __m512d c = _mm512_castps_pd(t[4 * q + 2]), d = _mm512_castps_pd(t[4 * q + 3]);
        r[4 * q] = _mm512_castpd_ps(_mm512_unpacklo_pd(a, c));
        r[4 * q + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(a, c));
        r[4 * q + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(b, d));
        r[4 * q + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(b, d));
      }
      _Pragma("GCC unroll 8") for (int q = 0; q < 8; ++q) {
        const int a = 8 * (q / 4) + q % 4;
        t[a] = _mm512_shuffle_f32x4(r[a], r[a + 4], 0x88);
        t[a + 4] = _mm512_shuffle_f32x4(r[a], r[a + 4], 0xdd);
      }
      _Pragma("GCC unroll 8") for (int q = 0; q < 8; ++q) {
        r[q] = _mm512_shuffle_f32x4(t[q], t[q + 8], 0x88);
        r[q + 8] = _mm512_shuffle_f32x4(t[q], t[q + 8], 0xdd);
      }
      _Pragma("GCC unroll 16") for (int q = 0; q < 16; ++q) if (j0 + q < B) {
        sum = _mm512_add_ps(sum, r[q]);
        _mm512_mask_storeu_ps(DT + static_cast<std::size_t>(j0 + q) * M + i0, k, r[q]);
      }
    }
    _mm512_mask_storeu_ps(db + i0, k, sum);
  }
}

EQ_AVX512 void narrowGradientAvx512(const float* D, int M, const float* X, int P, int B, float* G,
                                    float* db, int k_begin, int k_end) {
  alignas(64) float lanes[16];
  for (int i = 0; db && i < M; ++i) {
    __m512 s = _mm512_setzero_ps();
    for (int j = 0; j < B; j += 16) s = _mm512_add_ps(s, _mm512_loadu_ps(D + i * P + j));
    _mm512_store_ps(lanes, s);
    db[i] = reduce16(lanes);
  }
  for (int k = k_begin; k < k_end; ++k)
    for (int i = 0; i < M; ++i) {
      __m512 s = _mm512_setzero_ps();
      for (int j = 0; j < B; j += 16)
        s = _mm512_fmadd_ps(_mm512_loadu_ps(D + i * P + j), _mm512_loadu_ps(X + k * P + j), s);
      _mm512_store_ps(lanes, s);
      G[static_cast<std::size_t>(k) * M + i] = reduce16(lanes);
    }
}

EQ_AVX512 void forwardAvx512(const float* W, const float* b, int M, int K, const float* X, int P,
                             int B, float* Y, bool relu, int i_begin, int i_end) {
  for (int c0 = 0; c0 < B; c0 += kChunk)
    tiles<ForwardTile>(i_begin, i_end, W, M, K, X + c0, P, b, Y + c0, relu);
}
EQ_AVX512 void backwardPartialAvx512(const float* W, int M, int K, const float* D, int P, int B,
                                     float* out, int i_begin, int i_end) {
  for (int c0 = 0; c0 < B; c0 += kChunk)
    tiles<PartialTile>(0, K, W, M, D + c0, P, out + c0, i_begin, i_end);
}
EQ_AVX512 void gradientAvx512(float* W, float* m, float* v, int M, int K, const float* DT, int B,
                              const float* X, int P, const OptStep& o, int i_begin, int i_end) {
  for (int i0 = i_begin; i0 < i_end; i0 += kChunk)
    tiles<GradientTile>(0, K, i0, i_end, W, m, v, M, DT, B, X, P, o);
}

}  // namespace

const Kernels kAvx512Kernels{"avx512",        forwardAvx512,  backwardPartialAvx512,
                             transposeAvx512, gradientAvx512, narrowGradientAvx512};
#endif  // EQ_MLP_X86

}  // namespace eq::mlp
