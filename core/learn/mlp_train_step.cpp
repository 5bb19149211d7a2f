// ForwardModel::train and one minibatch step (Impl::step) on the feature-major layout of
// mlp_kernels.h: the AVX-512 kernels when the CPU has them (optionally with a helper thread that
// takes half of every wide layer), otherwise the same layout through Eigen. Both are
// deterministic; they round differently from each other. Denormals are flushed while training.
#include "core/learn/forward_model.h"
#include "core/learn/forward_model_impl.h"
#include "core/learn/mlp_kernels.h"
#include "core/learn/rng.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace eq {
namespace mlp {

using Eigen::Index;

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
/// so members spin (then yield, should the machine be oversubscribed) rather than sleep. Once
/// cancelled (a member failed or the team is shutting down), every wait returns at once.
class SpinBarrier {
 public:
  explicit SpinBarrier(int members) : members_(members) {}
  void arriveAndWait() {
    if (cancelled()) return;
    const int generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == members_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    for (int spins = 0; generation_.load(std::memory_order_acquire) == generation; ++spins) {
      if (cancelled()) return;
      if (spins < 4000) {
#if EQ_FM_HAVE_AVX512
        _mm_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }
  void cancel() { cancelled_.store(true, std::memory_order_release); }
  bool cancelled() const { return cancelled_.load(std::memory_order_acquire); }

 private:
  const int members_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<int> generation_{0};
  std::atomic<bool> cancelled_{false};
};

/// The helper member of a two-thread team: it runs `work` (its share of each step) every time
/// the lead posts a step, until destroyed. The destructor cancels the barrier and joins, on
/// every exit from train(), so an exception in a step cannot leave a joinable std::thread
/// (std::terminate); an exception in the helper's share is kept and rethrown by the lead.
class TeamHelper {
 public:
  template <class Work>
  TeamHelper(SpinBarrier& barrier, Work work) : barrier_(barrier) {
    thread_ = std::thread([this, work] {
      try {
        [[maybe_unused]] const FlushDenormals helper_flush{};  // MXCSR is per thread
        for (;;) {
          barrier_.arriveAndWait();  // the lead has posted the next step (or shuts down)
          if (barrier_.cancelled()) return;
          work();
        }
      } catch (...) {
        error_ = std::current_exception();
        barrier_.cancel();  // releases the lead from any barrier of this step
      }
    });
  }
  TeamHelper(const TeamHelper&) = delete;
  TeamHelper& operator=(const TeamHelper&) = delete;
  ~TeamHelper() {
    barrier_.cancel();
    if (thread_.joinable()) thread_.join();
  }
  /// Called by the lead after each step: rethrows the helper's exception, if any.
  void check() {
    if (!barrier_.cancelled()) return;
    thread_.join();
    if (error_) std::rethrow_exception(error_);
    throw std::runtime_error("ForwardModel::train: the training helper thread stopped");
  }

 private:
  SpinBarrier& barrier_;
  std::thread thread_;
  std::exception_ptr error_;
};

}  // namespace mlp

using namespace mlp;  // this file is the training side of the kernels

void ForwardModel::Impl::ensureCapacity(int batch) {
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

void ForwardModel::Impl::ensureState(OptimizerKind kind) {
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
  } order;
  std::unique_ptr<TeamHelper> helper;
  if (team == 2)
    helper = std::make_unique<TeamHelper>(barrier, [&] {
      s.step(order.idx, order.B, order.o, wscale, simd, TeamShare{1, 2, &barrier});
    });
  auto runStep = [&](const int* idx, int b) {
    if (team == 1) return s.step(idx, b, o, wscale, simd);
    order.idx = idx, order.B = b, order.o = o;
    barrier.arriveAndWait();
    const double sse = s.step(idx, b, o, wscale, simd, TeamShare{0, 2, &barrier});
    helper->check();
    return sse;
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
  helper.reset();  // joins the helper thread
  s.refreshMirror();
  stats.sample_epochs = static_cast<long long>(n) * cfg.epochs;
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace eq