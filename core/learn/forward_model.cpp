// ForwardModel: an MLP trained in float32 by minibatch SGD / momentum / Adam, evaluated in
// float64 with the exact input Jacobian (paper eq. 5).
//
// Training layout: a minibatch is stored feature-major with the samples contiguous (feature f of
// sample j at f * P + j, P = batch capacity rounded up to 32), all buffers preallocated. Per layer
// and step three products run, each register-blocked over 12 x 32 values:
//   forward   Y  = act(W X + b)              (bias and ReLU fused)
//   backward  dX = [X > 0] .* (W^T D)        (ReLU mask fused)
//   gradient  W <- optimiser(W, D X^T)       (optimiser update fused, no gradient buffer)
// With AVX-512 (checked at run time) these are intrinsics kernels (layers narrower than 16 take
// dot products for the gradient); otherwise the same layout goes through Eigen. Both are
// deterministic; they round differently from each other. Denormals are flushed while training.
// GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics headers (their
// _mm512_undefined_*() placeholders, GCC bug 105593); the state at the header lines decides.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "core/learn/forward_model.h"
#include "core/learn/mlp_evaluation.h"
#include "core/learn/rng.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <atomic>
#include <thread>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define EQ_FM_HAVE_AVX512 1
#define EQ_AVX512 __attribute__((target("avx512f,fma")))
#else
#define EQ_FM_HAVE_AVX512 0
#endif
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace eq {
namespace {

using MatF = Eigen::MatrixXf;
using VecF = Eigen::VectorXf;
using Eigen::Index;
using MapF = Eigen::Map<MatF, 0, Eigen::OuterStride<>>;

constexpr int kChunk = 32;  // samples per register tile (two 16-lane vectors)

// --- bit-reproducible random numbers from the 64-bit engine (no std:: distributions) ---

/// Uniform in the open interval (0, 1) from the top 53 bits.
double uniformOpen01(std::mt19937_64& g) {
  return (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53;
}

/// Fills `m` with N(0, stddev^2) draws by Box-Muller (both values of each pair used).
void fillNormal(MatF& m, double stddev, std::mt19937_64& g) {
  const double two_pi = 6.283185307179586476925286766559;
  float* v = m.data();
  for (Index i = 0; i < m.size(); i += 2) {
    const double r = std::sqrt(-2.0 * std::log(uniformOpen01(g)));
    const double t = two_pi * uniformOpen01(g);
    v[i] = static_cast<float>(stddev * r * std::cos(t));
    if (i + 1 < m.size()) v[i + 1] = static_cast<float>(stddev * r * std::sin(t));
  }
}

/// Checks one normalisation pair; an empty pair becomes identity.
void checkAffine(Eigen::VectorXd& offset, Eigen::VectorXd& scale, int n, const char* what) {
  if (offset.size() == 0) offset = Eigen::VectorXd::Zero(n);
  if (scale.size() == 0) scale = Eigen::VectorXd::Ones(n);
  if (offset.size() != n || scale.size() != n)
    throw std::invalid_argument(std::string("ForwardModel: ") + what + " normalisation has size " +
                                std::to_string(offset.size()) + "/" +
                                std::to_string(scale.size()) + ", expected " + std::to_string(n));
  if (!offset.allFinite() || !scale.allFinite() || (scale.array() == 0.0).any())
    throw std::invalid_argument(std::string("ForwardModel: ") + what +
                                " normalisation must be finite with non-zero scales");
}

// --- optimiser update, shared by both kernel sets ---

/// One step's optimiser constants. SGD: w = decay w - lr g; momentum (PyTorch, no dampening):
/// m = mu m + g + wd w, w -= lr m; Adam (PyTorch, L2 decay): g += wd w, moments m, v,
/// w -= step_size m / (sqrt(v) inv_sqrt_bc2 + eps).
struct OptStep {
  OptimizerKind kind{OptimizerKind::Sgd};
  float lr{0}, decay{1}, mu{0}, wd{0}, b1{0}, b2{0}, step_size{0}, inv_sqrt_bc2{1}, eps{0};
};

void applyUpdate(float* w, float* m, float* v, const float* g, Index n, const OptStep& o) {
  using Arr = Eigen::Map<Eigen::ArrayXf>;
  Arr W(w, n), Mo(m, m ? n : 0), Vo(v, v ? n : 0);
  const Eigen::Map<const Eigen::ArrayXf> G(g, n);
  switch (o.kind) {
    case OptimizerKind::Sgd:
      W = W * o.decay - o.lr * G;
      break;
    case OptimizerKind::Momentum:
      Mo = o.mu * Mo + (G + o.wd * W);
      W -= o.lr * Mo;
      break;
    case OptimizerKind::Adam:
      Mo = o.b1 * Mo + (1.0f - o.b1) * (G + o.wd * W);
      Vo = o.b2 * Vo + (1.0f - o.b2) * (G + o.wd * W).square();
      W -= o.step_size * Mo / (Vo.sqrt() * o.inv_sqrt_bc2 + o.eps);
      break;
  }
}

#if EQ_FM_HAVE_AVX512
// --- AVX-512 kernels: a tile is C outputs x 32 samples (forward, backward) or 32 rows x C
// columns of W (gradient), i.e. 2C accumulators in registers ---

EQ_AVX512 inline __mmask16 laneMask(int remaining) {
  return remaining >= 16 ? static_cast<__mmask16>(0xFFFF)
                         : static_cast<__mmask16>(remaining <= 0 ? 0u : (1u << remaining) - 1u);
}

/// Optimiser update of 16 (masked) weights from their gradient g; same formulas as applyUpdate.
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
    const __m512 vv = _mm512_fmadd_ps(_mm512_set1_ps(o.b2), _mm512_maskz_loadu_ps(k, v),
                                      _mm512_mul_ps(_mm512_set1_ps(1.0f - o.b2),
                                                    _mm512_mul_ps(gi, gi)));
    _mm512_mask_storeu_ps(m, k, mv);
    _mm512_mask_storeu_ps(v, k, vv);
    const __m512 den = _mm512_fmadd_ps(_mm512_sqrt_ps(vv), _mm512_set1_ps(o.inv_sqrt_bc2),
                                       _mm512_set1_ps(o.eps));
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

struct BackwardTile {  // dX[k, 0:32] = [X[k, :] > 0] .* sum_i W(i, k) D[i, 0:32], k = k0 .. k0 + C
  template <int C>
  EQ_AVX512 static inline void run(int k0, const float* W, int M, const float* D, int P,
                                   const float* X, float* dX) {
    __m512 acc[C][2];
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] =
        _mm512_setzero_ps();
    for (int i = 0; i < M; ++i) {
      const __m512 d0 = _mm512_loadu_ps(D + i * P), d1 = _mm512_loadu_ps(D + i * P + 16);
      const float* wi = W + static_cast<std::size_t>(k0) * M + i;
      _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
        const __m512 wc = _mm512_set1_ps(wi[static_cast<std::size_t>(c) * M]);
        acc[c][0] = _mm512_fmadd_ps(wc, d0, acc[c][0]);
        acc[c][1] = _mm512_fmadd_ps(wc, d1, acc[c][1]);
      }
    }
    const __m512 zero = _mm512_setzero_ps();
    _Pragma("GCC unroll 12") for (int c = 0; c < C; ++c) {
      const float* x = X + static_cast<std::size_t>(k0 + c) * P;
      float* o = dX + static_cast<std::size_t>(k0 + c) * P;
      const __mmask16 m0 = _mm512_cmp_ps_mask(_mm512_loadu_ps(x), zero, _CMP_GT_OQ);
      const __mmask16 m1 = _mm512_cmp_ps_mask(_mm512_loadu_ps(x + 16), zero, _CMP_GT_OQ);
      _mm512_storeu_ps(o, _mm512_maskz_mov_ps(m0, acc[c][0]));
      _mm512_storeu_ps(o + 16, _mm512_maskz_mov_ps(m1, acc[c][1]));
    }
  }
};

struct GradientTile {  // g = sum_{j<B} DT[j, i0:i0+32] X[k, j], k = k0 .. k0 + C; update W(:, k)
  template <int C>
  EQ_AVX512 static inline void run(int k0, int i0, float* W, float* m, float* v, int M,
                                   const float* DT, int B, const float* X, int P,
                                   const OptStep& o) {
    const __mmask16 r0 = laneMask(M - i0), r1 = laneMask(M - i0 - 16);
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
      if (r1) updateLanes(W + at + 16, mc ? mc + 16 : nullptr, vc ? vc + 16 : nullptr, acc[c][1],
                          r1, o);
    }
  }
};

/// Runs Tile::run<C>(t, args...) over t = begin .. end-1 in tiles of 12, then 6, 4, 2, 1.
/// Every output is computed by the same chain of FMAs whatever the tiling, so splitting a range
/// between threads at multiples of 12 changes no bit.
template <class Tile, class... A>
EQ_AVX512 inline void tiles(int begin, int end, A... a) {
  int t = begin;
  for (; t + 12 <= end; t += 12) Tile::template run<12>(t, a...);
  if (end - t >= 6) Tile::template run<6>(t, a...), t += 6;
  if (end - t >= 4) Tile::template run<4>(t, a...), t += 4;
  if (end - t >= 2) Tile::template run<2>(t, a...), t += 2;
  if (end - t >= 1) Tile::template run<1>(t, a...);
}

/// DT[j M + i] = D[i P + j] (i < M, j < B) and db[i] = sum_j D[i P + j], by 16 x 16 blocks
/// transposed in registers (unpack 32-bit, unpack 64-bit, two 128-bit lane shuffles).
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

/// Narrow layers (M < 16, e.g. the output): G(i, k) = sum_j D[i P + j] X[k P + j] as dot
/// products over the (zero-padded) samples, and db[i] = sum_j D[i P + j].
EQ_AVX512 void narrowGradientAvx512(const float* D, int M, const float* X, int P, int B,
                                    float* G, float* db, int k_begin, int k_end) {
  for (int i = 0; db && i < M; ++i) {  // db null: another thread sums the bias gradient
    __m512 s = _mm512_setzero_ps();
    for (int j = 0; j < B; j += 16) s = _mm512_add_ps(s, _mm512_loadu_ps(D + i * P + j));
    db[i] = _mm512_reduce_add_ps(s);
  }
  for (int k = k_begin; k < k_end; ++k)
    for (int i = 0; i < M; ++i) {
      __m512 s = _mm512_setzero_ps();
      for (int j = 0; j < B; j += 16)
        s = _mm512_fmadd_ps(_mm512_loadu_ps(D + i * P + j), _mm512_loadu_ps(X + k * P + j), s);
      G[static_cast<std::size_t>(k) * M + i] = _mm512_reduce_add_ps(s);
    }
}

// The ranges are the share of one thread: output rows (forward), input columns (backward and
// gradient: thread t reads and updates only the columns W(:, k) of its range).
EQ_AVX512 void forwardAvx512(const float* W, const float* b, int M, int K, const float* X, int P,
                             int B, float* Y, bool relu, int i_begin, int i_end) {
  for (int c0 = 0; c0 < B; c0 += kChunk)
    tiles<ForwardTile>(i_begin, i_end, W, M, K, X + c0, P, b, Y + c0, relu);
}
EQ_AVX512 void backwardAvx512(const float* W, int M, const float* D, int P, int B, const float* X,
                              float* dX, int k_begin, int k_end) {
  for (int c0 = 0; c0 < B; c0 += kChunk)
    tiles<BackwardTile>(k_begin, k_end, W, M, D + c0, P, X + c0, dX + c0);
}
EQ_AVX512 void gradientAvx512(float* W, float* m, float* v, int M, const float* DT, int B,
                              const float* X, int P, const OptStep& o, int k_begin, int k_end) {
  for (int i0 = 0; i0 < M; i0 += kChunk)
    tiles<GradientTile>(k_begin, k_end, i0, W, m, v, M, DT, B, X, P, o);
}
#endif  // EQ_FM_HAVE_AVX512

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
bool useAvx512() {
  const char* env = std::getenv("EQ_LEARN_KERNELS");
  if (env && std::strcmp(env, "portable") == 0) return false;
#if EQ_FM_HAVE_AVX512
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
#else
  return false;
#endif
}

/// Two or more threads in lockstep through the phases of a training step. Phases last 2-30 us,
/// so members spin (then yield, should the machine be oversubscribed) rather than sleep.
class SpinBarrier {
 public:
  explicit SpinBarrier(int members) : members_(members) {}
  void arriveAndWait() {
    const int generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == members_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    for (int spins = 0; generation_.load(std::memory_order_acquire) == generation; ++spins) {
      if (spins < 4000) {
#if EQ_FM_HAVE_AVX512
        _mm_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  const int members_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<int> generation_{0};
};

/// Which share of a step a thread does (see Impl::step).
struct TeamShare {
  int part{0}, parts{1};
  SpinBarrier* barrier{nullptr};
};

}  // namespace

Normalisation normalisationFromBounds(const Eigen::VectorXd& in_min, const Eigen::VectorXd& in_max,
                                      const Eigen::VectorXd& out_min,
                                      const Eigen::VectorXd& out_max) {
  auto box = [](const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const char* what,
                Eigen::VectorXd& offset, Eigen::VectorXd& scale) {
    if (lo.size() != hi.size() || !((hi - lo).array() > 0.0).all() || !lo.allFinite() ||
        !hi.allFinite())
      throw std::invalid_argument(std::string("normalisationFromBounds: bad ") + what + " box");
    offset = 0.5 * (lo + hi);
    scale = 0.5 * (hi - lo);
  };
  Normalisation n;
  box(in_min, in_max, "input", n.input_offset, n.input_scale);
  box(out_min, out_max, "output", n.output_offset, n.output_scale);
  return n;
}

struct ForwardModel::Impl {
  MlpConfig config;
  Normalisation norm;
  std::vector<int> sizes;  // m, hidden..., d
  MlpWeights w;            // float32, as trained
  std::vector<Eigen::MatrixXd> Wd;  // float64 mirror of w for inference
  MlpEvaluator evaluator;           // float64, fixed summation order: evaluate()
  std::vector<Eigen::VectorXd> bd;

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
  MatF data_u, data_x;  // normalised training set, one column per sample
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

  void refreshMirror() {
    for (int l = 0; l < layers(); ++l) {
      Wd[l] = w.W[l].cast<double>();
      bd[l] = w.b[l].cast<double>();
    }
    evaluator.setWeights(w.W, w.b, config.output_activation == OutputActivation::Sigmoid);
    evaluator.setNormalisation(norm.input_offset, norm.input_scale, norm.output_offset,
                               norm.output_scale);
  }

  void initialise(std::uint64_t seed) {
    std::mt19937_64 g(seed);
    w.W.resize(layers());
    w.b.resize(layers());
    Wd.resize(layers());
    bd.resize(layers());
    for (int l = 0; l < layers(); ++l) {
      w.W[l].resize(sizes[l + 1], sizes[l]);
      fillNormal(w.W[l], std::sqrt(2.0 / sizes[l]), g);  // He: the inputs are ReLU outputs
      w.b[l] = VecF::Zero(sizes[l + 1]);
    }
    refreshMirror();
    has_state = false;
  }

  void ensureCapacity(int batch) {
    const int p = (batch + kChunk - 1) / kChunk * kChunk;
    if (p <= P) return;
    P = p;
    std::size_t at = 0, widest = 0, largest = 0;
    auto take = [&](std::size_t n) { const std::size_t a = at; at += (n + 15) / 16 * 16; return a; };
    act_at.resize(sizes.size());
    delta_at.resize(sizes.size());
    for (std::size_t l = 0; l < sizes.size(); ++l) {
      act_at[l] = take(static_cast<std::size_t>(sizes[l]) * P);
      delta_at[l] = take(static_cast<std::size_t>(sizes[l]) * P);
      widest = std::max<std::size_t>(widest, sizes[l]);
      if (l > 0) largest = std::max<std::size_t>(largest, std::size_t(sizes[l]) * sizes[l - 1]);
    }
    target_at = take(static_cast<std::size_t>(outDim()) * P);
    dt_at = take(widest * P);
    db_at = take(widest);
    grad_at = take(largest);  // gradient of the portable kernels
    work.assign(at + 16, 0.0f);
  }

  void ensureState(OptimizerKind kind) {
    if (has_state && state_kind == kind) return;
    const int L = layers();
    mW.assign(L, MatF());
    vW.assign(L, MatF());
    mb.assign(L, VecF());
    vb.assign(L, VecF());
    for (int l = 0; l < L && kind != OptimizerKind::Sgd; ++l) {
      mW[l] = MatF::Zero(sizes[l + 1], sizes[l]);
      mb[l] = VecF::Zero(sizes[l + 1]);
      if (kind == OptimizerKind::Adam)
        vW[l] = MatF::Zero(sizes[l + 1], sizes[l]), vb[l] = VecF::Zero(sizes[l + 1]);
    }
    adam_t = 0;
    state_kind = kind;
    has_state = true;
  }

  /// Float64 forward pass of normalised inputs (columns) to network outputs (columns).
  Eigen::MatrixXd forwardColumns(const Eigen::MatrixXd& z) const {
    Eigen::MatrixXd a = z, next;
    for (int l = 0; l < layers(); ++l) {
      next.noalias() = Wd[l] * a;
      next.colwise() += bd[l];
      if (l + 1 < layers())
        next = next.cwiseMax(0.0);
      else if (config.output_activation == OutputActivation::Sigmoid)
        next = (1.0 + (-next.array()).exp()).inverse().matrix();
      a.swap(next);
    }
    return a;
  }

  double step(const int* idx, int B, const OptStep& o, float loss_scale, bool simd,
              TeamShare share = {});
};

/// One minibatch step on samples idx[0..B). Returns sum_j w_j ||e_j||^2 before the update.
/// With a team, every member calls this with its own `part` in lockstep (AVX-512 only): each
/// takes a share of the rows (forward) and weight columns (backward, gradient) of every layer;
/// part 0 also does the small serial pieces (gather, loss, biases). The result is bit-identical
/// to one thread's, and returned by part 0.
double ForwardModel::Impl::step(const int* idx, int B, const OptStep& o, float loss_scale,
                                bool simd, TeamShare share) {
  const int L = layers(), m = inDim(), d = outDim();
  const int padded = (B + kChunk - 1) / kChunk * kChunk;
  const bool lead = share.part == 0;
  auto sync = [&] { if (share.barrier) share.barrier->arriveAndWait(); };
  // this member's share of [0, n) cut at a multiple of `align` (tile and block boundaries)
  auto range = [&](int n, int align) {
    if (share.parts == 1) return std::pair<int, int>(0, n);
    const int cut = std::min(n, (n / 2 + align - 1) / align * align);
    return lead ? std::pair<int, int>(0, cut) : std::pair<int, int>(cut, n);
  };
  float* x0 = buf(act_at[0]);
  float* t = buf(target_at);
  if (lead) {  // gather the minibatch (feature-major), zeroing the padding samples
    for (int j = 0; j < padded; ++j) {
      const float* u = j < B ? data_u.col(idx[j]).data() : nullptr;
      const float* x = j < B ? data_x.col(idx[j]).data() : nullptr;
      for (int k = 0; k < m; ++k) x0[k * P + j] = u ? u[k] : 0.0f;
      for (int k = 0; k < d; ++k) t[k * P + j] = x ? x[k] : 0.0f;
    }
  }
  sync();
  // forward: fused bias + ReLU on hidden layers, linear or sigmoid output
  for (int l = 0; l < L; ++l) {
    const int M = sizes[l + 1], K = sizes[l];
    const bool hidden = l + 1 < L;
#if EQ_FM_HAVE_AVX512
    if (simd) {
      const auto [i0, i1] = M >= 16 ? range(M, 12) : std::pair<int, int>(0, lead ? M : 0);
      forwardAvx512(w.W[l].data(), w.b[l].data(), M, K, buf(act_at[l]), P, B, buf(act_at[l + 1]),
                    hidden, i0, i1);
    }
#endif
    if (!simd) {
      MapF y = view(act_at[l + 1], B, M);
      y.noalias() = view(act_at[l], B, K) * w.W[l].transpose();
      if (hidden)
        y = (y.rowwise() + w.b[l].transpose()).cwiseMax(0.0f);
      else
        y.rowwise() += w.b[l].transpose();
    }
    sync();
  }
  float* y = buf(act_at[L]);
  float* dl = buf(delta_at[L]);
  double sse = 0.0;
  if (lead) {
    if (config.output_activation == OutputActivation::Sigmoid)
      for (int k = 0; k < d; ++k)
        for (int j = 0; j < B; ++j) y[k * P + j] = 1.0f / (1.0f + std::exp(-y[k * P + j]));
    // loss sum_j c w_j ||e_j||^2 with c = 1 / (d B mean_w), and its output delta
    const float c = 2.0f * loss_scale / static_cast<float>(d * B);
    for (int j = 0; j < padded; ++j) {
      const float wj = j >= B ? 0.0f : (data_w.size() ? data_w[idx[j]] : 1.0f);
      float s = 0.0f;
      for (int k = 0; k < d; ++k) {
        const float e = j < B ? y[k * P + j] - t[k * P + j] : 0.0f;
        s += e * e;
        float g = c * wj * e;
        if (config.output_activation == OutputActivation::Sigmoid)
          g *= y[k * P + j] * (1.0f - y[k * P + j]);
        dl[k * P + j] = g;
      }
      sse += static_cast<double>(wj) * s;
    }
  }
  sync();
  // backward: propagate with the old weights of layer l, then update layer l
  const OptStep ob = [&] { OptStep b = o; b.wd = 0.0f; b.decay = 1.0f; return b; }();
  for (int l = L - 1; l >= 0; --l) {
    const int M = sizes[l + 1], K = sizes[l];
    float* mw = mW[l].size() ? mW[l].data() : nullptr;
    float* vw = vW[l].size() ? vW[l].data() : nullptr;
    float* db = buf(db_at);
#if EQ_FM_HAVE_AVX512
    if (simd) {
      const auto [k0, k1] = range(K, 12);
      if (M >= 16) {
        const auto [r0, r1] = range(M, 16);
        transposeAvx512(buf(delta_at[l + 1]), M, P, B, buf(dt_at), db, r0, r1);
        sync();  // the gradient of every column needs all of DT
        if (l > 0) backwardAvx512(w.W[l].data(), M, buf(delta_at[l + 1]), P, B, buf(act_at[l]),
                                  buf(delta_at[l]), k0, k1);
        gradientAvx512(w.W[l].data(), mw, vw, M, buf(dt_at), B, buf(act_at[l]), P, o, k0, k1);
      } else {
        if (l > 0) backwardAvx512(w.W[l].data(), M, buf(delta_at[l + 1]), P, B, buf(act_at[l]),
                                  buf(delta_at[l]), k0, k1);
        float* g = buf(grad_at);
        narrowGradientAvx512(buf(delta_at[l + 1]), M, buf(act_at[l]), P, B, g, lead ? db : nullptr,
                             k0, k1);
        const std::size_t at = static_cast<std::size_t>(k0) * M;
        applyUpdate(w.W[l].data() + at, mw ? mw + at : nullptr, vw ? vw + at : nullptr, g + at,
                    Index(k1 - k0) * M, o);
      }
    }
#endif
    if (!simd) {
      const MapF D = view(delta_at[l + 1], B, M), X = view(act_at[l], B, K);
      if (l > 0) {
        MapF dX = view(delta_at[l], B, K);
        dX.noalias() = D * w.W[l];
        dX = dX.cwiseProduct((X.array() > 0.0f).cast<float>().matrix());
      }
      Eigen::Map<VecF>(db, M) = D.colwise().sum().transpose();
      MatF& W = w.W[l];
      if (o.kind == OptimizerKind::Sgd) {  // the gradient GEMM accumulates into W (or V)
        if (o.decay != 1.0f) W *= o.decay;
        W.noalias() -= (o.lr * D.transpose()) * X;
      } else if (o.kind == OptimizerKind::Momentum) {
        mW[l] = o.mu * mW[l] + o.wd * W;
        mW[l].noalias() += D.transpose() * X;
        W -= o.lr * mW[l];
      } else {
        Eigen::Map<MatF> G(buf(grad_at), M, K);
        G.noalias() = D.transpose() * X;
        applyUpdate(W.data(), mw, vw, G.data(), G.size(), o);
      }
    }
    if (lead)
      applyUpdate(w.b[l].data(), mb[l].size() ? mb[l].data() : nullptr,
                  vb[l].size() ? vb[l].data() : nullptr, db, M, ob);
    sync();  // the next layer down needs all of dX; the next step all of the weights
  }
  return sse;
}

int trainingThreads(const TrainConfig& c, const std::vector<int>& sizes) {
  // auto is one thread: on the 2-vCPU machines measured here two threads took 165 us per
  // paper-sized step against 126 us for one (tests/bench/bench_training, EQ_TRAIN_THREADS=2)
  const char* env = std::getenv("EQ_TRAIN_THREADS");
  const int wanted = c.threads != 0 ? c.threads : (env && std::strcmp(env, "2") == 0 ? 2 : 1);
  const int widest = *std::max_element(sizes.begin(), sizes.end());
  return wanted == 2 && std::thread::hardware_concurrency() >= 2 && widest >= 16 ? 2 : 1;
}

double learningRateAt(const TrainConfig& c, int n) {
  if (c.final_learning_rate <= 0.0 || n <= c.decay_from_samples) return c.learning_rate;
  if (n >= c.decay_until_samples) return c.final_learning_rate;
  const double s = double(n - c.decay_from_samples) / double(c.decay_until_samples - c.decay_from_samples);
  return c.learning_rate * std::pow(c.final_learning_rate / c.learning_rate, s);
}

ForwardModel::ForwardModel(int input_dim, int output_dim, MlpConfig config, Normalisation norm,
                           std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (input_dim < 1 || output_dim < 1)
    throw std::invalid_argument("ForwardModel: input and output dimensions must be >= 1");
  for (std::size_t i = 0; i < config.hidden_sizes.size(); ++i)
    if (config.hidden_sizes[i] < 1)
      throw std::invalid_argument("ForwardModel: hidden layer " + std::to_string(i + 1) +
                                  " has size " + std::to_string(config.hidden_sizes[i]));
  checkAffine(norm.input_offset, norm.input_scale, input_dim, "input");
  checkAffine(norm.output_offset, norm.output_scale, output_dim, "output");
  impl_->sizes.push_back(input_dim);
  for (int h : config.hidden_sizes) impl_->sizes.push_back(h);
  impl_->sizes.push_back(output_dim);
  impl_->config = std::move(config);
  impl_->norm = std::move(norm);
  impl_->initialise(seed);
}

ForwardModel::ForwardModel(const ForwardModel& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}
ForwardModel& ForwardModel::operator=(const ForwardModel& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
ForwardModel::ForwardModel(ForwardModel&&) noexcept = default;
ForwardModel& ForwardModel::operator=(ForwardModel&&) noexcept = default;
ForwardModel::~ForwardModel() = default;

int ForwardModel::inputDim() const { return impl_->inDim(); }
int ForwardModel::outputDim() const { return impl_->outDim(); }
const MlpConfig& ForwardModel::config() const { return impl_->config; }
const Normalisation& ForwardModel::normalisation() const { return impl_->norm; }
const MlpWeights& ForwardModel::weights() const { return impl_->w; }
void ForwardModel::reinitialise(std::uint64_t seed) { impl_->initialise(seed); }

long long ForwardModel::forwardMacsPerSample() const {
  long long macs = 0;
  for (int l = 0; l < impl_->layers(); ++l)
    macs += static_cast<long long>(impl_->sizes[l]) * impl_->sizes[l + 1];
  return macs;
}

const char* ForwardModel::trainingKernels() { return useAvx512() ? "avx512" : "portable"; }

void ForwardModel::setWeights(const MlpWeights& w) {
  const Impl& s = *impl_;
  const int L = s.layers();
  if (static_cast<int>(w.W.size()) != L || static_cast<int>(w.b.size()) != L)
    throw std::invalid_argument("ForwardModel::setWeights: " + std::to_string(w.W.size()) +
                                " weight matrices and " + std::to_string(w.b.size()) +
                                " bias vectors, expected " + std::to_string(L));
  for (int l = 0; l < L; ++l) {
    const std::string layer = "ForwardModel::setWeights: layer " + std::to_string(l + 1) + " ";
    if (w.W[l].rows() != s.sizes[l + 1] || w.W[l].cols() != s.sizes[l])
      throw std::invalid_argument(layer + "weight matrix is " + std::to_string(w.W[l].rows()) +
                                  "x" + std::to_string(w.W[l].cols()) + ", expected " +
                                  std::to_string(s.sizes[l + 1]) + "x" +
                                  std::to_string(s.sizes[l]));
    if (w.b[l].size() != s.sizes[l + 1])
      throw std::invalid_argument(layer + "bias has size " + std::to_string(w.b[l].size()) +
                                  ", expected " + std::to_string(s.sizes[l + 1]));
    if (!w.W[l].allFinite() || !w.b[l].allFinite())
      throw std::invalid_argument(layer + "has non-finite values");
  }
  impl_->w = w;
  impl_->refreshMirror();
  impl_->has_state = false;
}

namespace {
struct ForwardScratch final : EvaluationScratch {
  Eigen::VectorXd u;  // the point of `pass`
  MlpPass pass;
};
}  // namespace

Eigen::VectorXd ForwardModel::evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian) const {
  return evaluateReusing(u, jacobian, nullptr);
}

std::unique_ptr<EvaluationScratch> ForwardModel::makeScratch() const {
  return std::make_unique<ForwardScratch>();
}

Eigen::VectorXd ForwardModel::evaluateReusing(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian,
                                              EvaluationScratch* scratch) const {
  const Impl& s = *impl_;
  if (u.size() != s.inDim())
    throw std::invalid_argument("ForwardModel::evaluate: input has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(s.inDim()));
  ForwardScratch local;
  auto* kept = dynamic_cast<ForwardScratch*>(scratch);
  ForwardScratch& fs = kept ? *kept : local;
  if (!(fs.pass.valid && fs.u.size() == u.size() && fs.u == u)) {
    fs.pass.valid = false;
    s.evaluator.forward(u, &fs.pass);
    fs.u = u;
  }
  // reverse mode: diag(out_scale) [diag(y(1-y))] W_L D_{L-1} ... D_1 W_1 diag(1/in_scale)
  if (jacobian) *jacobian = s.evaluator.jacobian(fs.pass);
  return s.evaluator.output(fs.pass);
}

Eigen::MatrixXd ForwardModel::predictBatch(const Eigen::MatrixXd& inputs) const {
  const Impl& s = *impl_;
  if (inputs.cols() != s.inDim())
    throw std::invalid_argument("ForwardModel::predictBatch: inputs have " +
                                std::to_string(inputs.cols()) + " columns, expected " +
                                std::to_string(s.inDim()));
  Eigen::MatrixXd out(inputs.rows(), s.outDim());
  const Index chunk = 256;  // keeps the hidden activations in cache
  for (Index r0 = 0; r0 < inputs.rows(); r0 += chunk) {
    const Index n = std::min(chunk, inputs.rows() - r0);
    const Eigen::MatrixXd z = ((inputs.middleRows(r0, n).rowwise() -
                                s.norm.input_offset.transpose())
                                   .array()
                                   .rowwise() /
                               s.norm.input_scale.transpose().array())
                                  .matrix()
                                  .transpose();
    const Eigen::MatrixXd y = s.forwardColumns(z);
    out.middleRows(r0, n) = ((y.array().colwise() * s.norm.output_scale.array()).colwise() +
                             s.norm.output_offset.array())
                                .matrix()
                                .transpose();
  }
  return out;
}

double ForwardModel::meanSquaredError(const Eigen::MatrixXd& inputs,
                                      const Eigen::MatrixXd& targets) const {
  if (targets.rows() != inputs.rows() || targets.cols() != outputDim())
    throw std::invalid_argument("ForwardModel::meanSquaredError: targets must be " +
                                std::to_string(inputs.rows()) + "x" +
                                std::to_string(outputDim()));
  if (inputs.rows() == 0) return 0.0;
  return (predictBatch(inputs) - targets).squaredNorm() / static_cast<double>(inputs.rows());
}

TrainStats ForwardModel::train(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& targets,
                               const TrainConfig& cfg, std::mt19937_64& rng,
                               const Eigen::VectorXd* sample_weights) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  const Index n = inputs.rows();
  if (inputs.cols() != s.inDim() || targets.cols() != s.outDim() || targets.rows() != n)
    throw std::invalid_argument("ForwardModel::train: inputs must be n x " +
                                std::to_string(s.inDim()) + " and targets n x " +
                                std::to_string(s.outDim()));
  if (cfg.epochs < 0 || cfg.batch_size < 1 || !(cfg.learning_rate > 0.0) ||
      !std::isfinite(cfg.learning_rate) || !(cfg.weight_decay >= 0.0) ||
      !(cfg.momentum >= 0.0 && cfg.momentum < 1.0) ||
      !(cfg.adam_beta1 >= 0.0 && cfg.adam_beta1 < 1.0) ||
      !(cfg.adam_beta2 >= 0.0 && cfg.adam_beta2 < 1.0) || !(cfg.adam_epsilon > 0.0) ||
      cfg.threads < 0 || cfg.threads > 2)
    throw std::invalid_argument(
        "ForwardModel::train: need epochs >= 0, batch_size >= 1, learning_rate > 0, "
        "weight_decay >= 0, momentum and Adam betas in [0, 1), adam_epsilon > 0, threads 0..2");
  if (!inputs.allFinite() || !targets.allFinite())
    throw std::invalid_argument("ForwardModel::train: non-finite training data");
  double weight_sum = static_cast<double>(n);
  if (sample_weights) {
    if (sample_weights->size() != n || !sample_weights->allFinite() ||
        (sample_weights->array() < 0.0).any())
      throw std::invalid_argument("ForwardModel::train: sample_weights must be n finite values >= 0");
    weight_sum = sample_weights->sum();
    if (n > 0 && !(weight_sum > 0.0))
      throw std::invalid_argument("ForwardModel::train: sample_weights are all zero");
  }
  TrainStats stats;
  if (n == 0 || cfg.epochs == 0) return stats;

  // normalised float32 copy of the data, one column per sample
  s.data_u = ((inputs.rowwise() - s.norm.input_offset.transpose()).array().rowwise() /
              s.norm.input_scale.transpose().array())
                 .matrix()
                 .transpose()
                 .cast<float>();
  s.data_x = ((targets.rowwise() - s.norm.output_offset.transpose()).array().rowwise() /
              s.norm.output_scale.transpose().array())
                 .matrix()
                 .transpose()
                 .cast<float>();
  if (sample_weights)
    s.data_w = sample_weights->cast<float>();
  else
    s.data_w.resize(0);
  const float wscale = static_cast<float>(static_cast<double>(n) / weight_sum);  // 1 / mean_w

  const int B = static_cast<int>(std::min<Index>(cfg.batch_size, n));
  [[maybe_unused]] const FlushDenormals flush{};
  s.ensureCapacity(B);
  s.ensureState(cfg.optimizer);
  const bool simd = useAvx512();
  OptStep o;
  o.kind = cfg.optimizer;
  o.lr = static_cast<float>(cfg.learning_rate);
  o.wd = static_cast<float>(cfg.weight_decay);
  o.decay = static_cast<float>(1.0 - cfg.learning_rate * cfg.weight_decay);
  o.mu = static_cast<float>(cfg.momentum);
  o.b1 = static_cast<float>(cfg.adam_beta1);
  o.b2 = static_cast<float>(cfg.adam_beta2);
  o.eps = static_cast<float>(cfg.adam_epsilon);
  s.perm.resize(n);
  const double loss_norm = 1.0 / (weight_sum * s.outDim());
  // a second thread takes half of every wide layer (AVX-512 kernels only; see Impl::step)
  const int team = simd ? trainingThreads(cfg, s.sizes) : 1;
  stats.threads = team;
  SpinBarrier barrier(team);
  struct Order {
    const int* idx{nullptr};
    int B{0};
    OptStep o;
    bool quit{false};
  } order;
  std::thread helper;
  if (team == 2)
    helper = std::thread([&] {
      [[maybe_unused]] const FlushDenormals helper_flush{};  // MXCSR is per thread
      for (;;) {
        barrier.arriveAndWait();  // the lead has posted the next step (or quit)
        if (order.quit) return;
        s.step(order.idx, order.B, order.o, wscale, simd, TeamShare{1, 2, &barrier});
      }
    });
  auto runStep = [&](const int* idx, int b) {
    if (team == 1) return s.step(idx, b, o, wscale, simd);
    order.idx = idx, order.B = b, order.o = o;
    barrier.arriveAndWait();
    return s.step(idx, b, o, wscale, simd, TeamShare{0, 2, &barrier});
  };
  for (int e = 0; e < cfg.epochs; ++e) {
    // each epoch's order depends only on the rng state: 2 calls of 10 epochs == 1 call of 20
    std::iota(s.perm.begin(), s.perm.end(), 0);
    shuffleWithEngine(s.perm, rng);
    double sse = 0.0;
    for (Index start = 0; start < n; start += B) {
      if (o.kind == OptimizerKind::Adam) {  // bias corrections of step t (PyTorch's form)
        const double t = static_cast<double>(++s.adam_t);
        o.step_size = static_cast<float>(cfg.learning_rate / (1.0 - std::pow(cfg.adam_beta1, t)));
        o.inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(cfg.adam_beta2, t)));
      }
      const int b = static_cast<int>(std::min<Index>(B, n - start));
      sse += runStep(s.perm.data() + start, b);
      ++stats.minibatch_steps;
    }
    if (e == 0) stats.initial_loss = sse * loss_norm;
    stats.final_loss = sse * loss_norm;
  }
  if (helper.joinable()) {
    order.quit = true;
    barrier.arriveAndWait();
    helper.join();
  }
  s.refreshMirror();
  stats.sample_epochs = static_cast<long long>(n) * cfg.epochs;
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace eq
