// ForwardModel::train and one minibatch step (Impl::step) on the feature-major layout and the
// kernel sets of mlp_kernels.h (same bits whichever set runs), on one or two threads (same bits
// whatever the team size). Denormals are flushed while training.
#include "core/learn/forward_model.h"
#include "core/learn/forward_model_impl.h"
#include "core/learn/mlp_kernels.h"
#include "core/learn/rng.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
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
#if EQ_MLP_X86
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
  auto take = [&](std::size_t n) {
    const std::size_t a = at;
    at += (n + 15) / 16 * 16;
    return a;
  };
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
  grad_at = take(largest);         // gradient of a narrow layer
  for (auto& parity : partial_at)  // dX partial products of two blocks, two layers in flight
    for (std::size_t& at : parity) at = take(widest * P);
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

namespace {

/// The first row of block 1 of a layer with M outputs: layers of 32 outputs and more are two
/// blocks (cut at a multiple of 16 near M / 2), narrower ones a single block (cut = M). A block
/// is the unit of ownership with two threads, and the unit of summation of dX = W^T D always.
int blockCut(int M) { return M < 32 ? M : (M / 2 + 8) / 16 * 16; }

/// The blocks [first, last) of a layer with M outputs that a team member owns (see Impl::step).
std::pair<int, int> ownedBlocks(const TeamShare& share, int M) {
  const int blocks = blockCut(M) < M ? 2 : 1;
  if (share.parts == 1) return {0, blocks};
  return share.part == 0 ? std::pair<int, int>(0, 1) : std::pair<int, int>(1, blocks);
}

/// The rows [first, last) of block `block` of a layer with M outputs.
std::pair<int, int> blockRows(int M, int block) {
  return block == 0 ? std::pair<int, int>(0, blockCut(M)) : std::pair<int, int>(blockCut(M), M);
}

void teamSync(const TeamShare& share) {
  if (share.barrier) share.barrier->arriveAndWait();
}

}  // namespace

/// One minibatch step on samples idx[0..B). Returns sum_j w_j ||e_j||^2 before the update.
/// Owner computes: the output units of every layer are cut in blocks (blockCut); with a team of
/// two, thread t owns block t of every wide layer (part 0 also every single-block layer and the
/// serial pieces: gather, loss) and is the only one to read or write those rows of W, their
/// moments and biases, in forward, gradient and update. Only activations and deltas cross: the
/// forward pass needs all of the layer below, and dX = W^T D is the sum of the blocks' partial
/// products, added by the owner of each row of dX. One thread performs the same blocks in the
/// same order, so the result does not depend on the team size. part 0 returns the loss.
double ForwardModel::Impl::step(const int* idx, int B, const OptStep& o, float loss_scale,
                                const Kernels& kern, TeamShare share) {
  const int m = inDim(), d = outDim();
  const int padded = (B + kChunk - 1) / kChunk * kChunk;
  const bool lead = share.part == 0;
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
  teamSync(share);
  forwardLayers(B, kern, share);
  float* y = buf(act_at[layers()]);
  float* dl = buf(delta_at[layers()]);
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
  teamSync(share);
  backwardLayers(B, &o, kern, share, nullptr);
  return sse;
}

void ForwardModel::Impl::forwardLayers(int B, const Kernels& kern, const TeamShare& share) {
  // fused bias + ReLU on hidden layers, linear output (the caller applies a sigmoid)
  const int L = layers();
  for (int l = 0; l < L; ++l) {
    const int M = sizes[l + 1], K = sizes[l];
    const auto [b0, b1] = ownedBlocks(share, M);
    for (int blk = b0; blk < b1; ++blk) {
      const auto [i0, i1] = blockRows(M, blk);
      kern.forward(w.W[l].data(), w.b[l].data(), M, K, buf(act_at[l]), P, B, buf(act_at[l + 1]),
                   l + 1 < L, i0, i1);
    }
    teamSync(share);  // the next layer needs every row
  }
}

void ForwardModel::Impl::backwardLayers(int B, const OptStep* o, const Kernels& kern,
                                        const TeamShare& share, float* input_delta) {
  // the partial products with the old weights of layer l, then the update of layer l
  const int L = layers();
  const OptStep ob = [&] {
    OptStep b = o ? *o : OptStep{};
    b.wd = 0.0f;
    b.decay = 1.0f;
    return b;
  }();
  for (int l = L - 1; l >= 0; --l) {
    const int M = sizes[l + 1], K = sizes[l];
    const float* D = buf(delta_at[l + 1]);
    const float* X = buf(act_at[l]);
    const auto [b0, b1] = ownedBlocks(share, M);
    float* partial[2] = {buf(partial_at[l % 2][0]), buf(partial_at[l % 2][1])};
    const bool propagate = l > 0 || input_delta;
    if (o) {
      float* mw = mW[l].size() ? mW[l].data() : nullptr;
      float* vw = vW[l].size() ? vW[l].data() : nullptr;
      float* mbias = mb[l].size() ? mb[l].data() : nullptr;
      float* vbias = vb[l].size() ? vb[l].data() : nullptr;
      float* db = buf(db_at);
      for (int blk = b0; blk < b1; ++blk) {
        const auto [i0, i1] = blockRows(M, blk);
        if (M >= 16) kern.transpose(D, M, P, B, buf(dt_at), db, i0, i1);
        if (propagate) kern.backwardPartial(w.W[l].data(), M, K, D, P, B, partial[blk], i0, i1);
      }
      for (int blk = b0; blk < b1; ++blk) {
        const auto [i0, i1] = blockRows(M, blk);
        if (M >= 16) {
          kern.gradient(w.W[l].data(), mw, vw, M, K, buf(dt_at), B, X, P, *o, i0, i1);
        } else {  // one block: G for all of W, then the update
          float* g = buf(grad_at);
          kern.narrowGradient(D, M, X, P, B, g, db, 0, K);
          applyUpdate(w.W[l].data(), mw, vw, g, Index(M) * K, *o);
        }
        applyUpdate(w.b[l].data() + i0, mbias ? mbias + i0 : nullptr, vbias ? vbias + i0 : nullptr,
                    db + i0, i1 - i0, ob);
      }
    } else if (propagate) {  // frozen: only dX
      for (int blk = b0; blk < b1; ++blk) {
        const auto [i0, i1] = blockRows(M, blk);
        kern.backwardPartial(w.W[l].data(), M, K, D, P, B, partial[blk], i0, i1);
      }
    }
    if (!propagate) break;
    teamSync(share);  // every block's partial product of dX is ready
    const bool two = blockCut(M) < M;
    const auto [k0, k1] = ownedBlocks(share, K);
    for (int blk = k0; blk < k1; ++blk) {
      const auto [r0, r1] = blockRows(K, blk);
      if (l > 0)
        combineDeltas(partial[0], two ? partial[1] : nullptr, X, buf(delta_at[l]), P, B, r0, r1);
      else  // the network's input has no ReLU
        sumPartials(partial[0], two ? partial[1] : nullptr, input_delta, P, B, r0, r1);
    }
  }
}

int trainingThreads(const TrainConfig& c, const std::vector<int>& sizes) {
  // auto: EQ_TRAIN_THREADS=1|2 if set, else two threads when two cores are free (judged once
  // per process from the load average: a second spinning thread on a busy core only waits)
  static const int auto_threads = [] {
    const char* env = std::getenv("EQ_TRAIN_THREADS");
    if (env && (std::strcmp(env, "1") == 0 || std::strcmp(env, "2") == 0)) return *env - '0';
    double load = 0.0;
    if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
      if (std::fscanf(f, "%lf", &load) != 1) load = 1e9;
      std::fclose(f);
    }
    const double cores = std::thread::hardware_concurrency();
    return cores >= 2 && cores - load >= 1.5 ? 2 : 1;  // two cores, at most half a core busy
  }();
  const int wanted = c.threads != 0 ? c.threads : auto_threads;
  // a team needs a layer of two blocks (blockCut) to share
  const bool shareable =
      std::any_of(sizes.begin() + 1, sizes.end(), [](int M) { return blockCut(M) < M; });
  return wanted == 2 && std::thread::hardware_concurrency() >= 2 && shareable ? 2 : 1;
}

double learningRateAt(const TrainConfig& c, int n) {
  if (c.final_learning_rate <= 0.0 || n <= c.decay_from_samples) return c.learning_rate;
  if (n >= c.decay_until_samples) return c.final_learning_rate;
  const double s =
      double(n - c.decay_from_samples) / double(c.decay_until_samples - c.decay_from_samples);
  return c.learning_rate * std::pow(c.final_learning_rate / c.learning_rate, s);
}

namespace {

/// Throws std::invalid_argument (prefixed by `who`) for a schedule train() cannot run.
void checkTrainConfig(const TrainConfig& cfg, const std::string& who) {
  if (cfg.epochs < 0 || cfg.batch_size < 1 || !(cfg.learning_rate > 0.0) ||
      !std::isfinite(cfg.learning_rate) || !(cfg.weight_decay >= 0.0) ||
      !(cfg.momentum >= 0.0 && cfg.momentum < 1.0) ||
      !(cfg.adam_beta1 >= 0.0 && cfg.adam_beta1 < 1.0) ||
      !(cfg.adam_beta2 >= 0.0 && cfg.adam_beta2 < 1.0) || !(cfg.adam_epsilon > 0.0) ||
      cfg.threads < 0 || cfg.threads > 2)
    throw std::invalid_argument(
        who +
        ": need epochs >= 0, batch_size >= 1, learning_rate > 0, "
        "weight_decay >= 0, momentum and Adam betas in [0, 1), adam_epsilon > 0, threads 0..2");
}

/// Rows of A (n x f) as float32 columns (f x n) of (a - offset) ./ scale.
Eigen::MatrixXf normalisedColumns(const Eigen::MatrixXd& A, const Eigen::VectorXd& offset,
                                  const Eigen::VectorXd& scale) {
  return ((A.rowwise() - offset.transpose()).array().rowwise() / scale.transpose().array())
      .matrix()
      .transpose()
      .cast<float>();
}

}  // namespace

template <class StepFn>
void ForwardModel::Impl::runEpochs(Index n, const TrainConfig& cfg, std::mt19937_64& rng,
                                   double loss_norm, bool shuffle_within_batches, TrainStats& stats,
                                   StepFn stepFn) {
  const int B = static_cast<int>(std::min<Index>(cfg.batch_size, n));
  [[maybe_unused]] const FlushDenormals flush{};
  ensureCapacity(B);
  ensureState(cfg.optimizer);
  OptStep o;
  o.kind = cfg.optimizer;
  o.lr = static_cast<float>(cfg.learning_rate);
  o.wd = static_cast<float>(cfg.weight_decay);
  o.decay = static_cast<float>(1.0 - cfg.learning_rate * cfg.weight_decay);
  o.mu = static_cast<float>(cfg.momentum);
  o.b1 = static_cast<float>(cfg.adam_beta1);
  o.b2 = static_cast<float>(cfg.adam_beta2);
  o.eps = static_cast<float>(cfg.adam_epsilon);
  perm.resize(n);
  std::vector<int> within, batch;  // shuffle_within_batches: the order inside one minibatch
  // a second thread owns half of every wide layer (see Impl::step)
  const int team = trainingThreads(cfg, sizes);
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
      // a copy: the lead posts the next step's order while this one may still be running (the
      // lead cannot pass the first barrier of its next step before this copy is taken)
      const Order mine = order;
      stepFn(mine.idx, mine.B, mine.o, TeamShare{1, 2, &barrier});
    });
  auto runStep = [&](const int* idx, int b) {
    if (team == 1) return stepFn(idx, b, o, TeamShare{});
    order.idx = idx, order.B = b, order.o = o;
    barrier.arriveAndWait();
    const double sse = stepFn(idx, b, o, TeamShare{0, 2, &barrier});
    helper->check();
    return sse;
  };
  for (int e = 0; e < cfg.epochs; ++e) {
    // each epoch's order depends only on the rng state: 2 calls of 10 epochs == 1 call of 20
    std::iota(perm.begin(), perm.end(), 0);
    shuffleWithEngine(perm, rng);
    double sse = 0.0;
    for (Index start = 0; start < n; start += B) {
      if (o.kind == OptimizerKind::Adam) {  // bias corrections of step t (PyTorch's form)
        const double t = static_cast<double>(++adam_t);
        o.step_size = static_cast<float>(cfg.learning_rate / (1.0 - std::pow(cfg.adam_beta1, t)));
        o.inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(cfg.adam_beta2, t)));
      }
      const int b = static_cast<int>(std::min<Index>(B, n - start));
      const int* idx = perm.data() + start;
      if (shuffle_within_batches) {
        within.resize(b);
        std::iota(within.begin(), within.end(), 0);
        shuffleWithEngine(within, rng);
        batch.resize(b);
        for (int j = 0; j < b; ++j) batch[j] = idx[within[j]];
        idx = batch.data();
      }
      sse += runStep(idx, b);
      ++stats.minibatch_steps;
    }
    if (e == 0) stats.initial_loss = sse * loss_norm;
    stats.final_loss = sse * loss_norm;
  }
  helper.reset();  // joins the helper thread
  refreshMirror();
  stats.sample_epochs = static_cast<long long>(n) * cfg.epochs;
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
  checkTrainConfig(cfg, "ForwardModel::train");
  if (!inputs.allFinite() || !targets.allFinite())
    throw std::invalid_argument("ForwardModel::train: non-finite training data");
  double weight_sum = static_cast<double>(n);
  if (sample_weights) {
    if (sample_weights->size() != n || !sample_weights->allFinite() ||
        (sample_weights->array() < 0.0).any())
      throw std::invalid_argument(
          "ForwardModel::train: sample_weights must be n finite values >= 0");
    weight_sum = sample_weights->sum();
    if (n > 0 && !(weight_sum > 0.0))
      throw std::invalid_argument("ForwardModel::train: sample_weights are all zero");
  }
  TrainStats stats;
  if (n == 0 || cfg.epochs == 0) return stats;

  // normalised float32 copy of the data, one column per sample
  s.data_u = normalisedColumns(inputs, s.norm.input_offset, s.norm.input_scale);
  s.data_x = normalisedColumns(targets, s.norm.output_offset, s.norm.output_scale);
  if (sample_weights)
    s.data_w = sample_weights->cast<float>();
  else
    s.data_w.resize(0);
  const float wscale = static_cast<float>(static_cast<double>(n) / weight_sum);  // 1 / mean_w
  const Kernels& kernels = selectedKernels();
  const double loss_norm = 1.0 / (weight_sum * s.outDim());
  s.runEpochs(n, cfg, rng, loss_norm, false, stats,
              [&](const int* idx, int b, const OptStep& o, TeamShare share) {
                return s.step(idx, b, o, wscale, kernels, share);
              });
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

/// One distal step on samples idx[0..B) of this network pi through the frozen `phi` (its own
/// copy, for the work buffers): pi forward, u -> phi's normalised input z = z_scale u_n +
/// z_offset (u_n = pi's normalised output), phi forward, the loss sum_k q_k e_k^2 of the
/// normalised residual e = phi_n(z) - t and its delta (2 / (d B)) q e (times y (1 - y) for a
/// sigmoid phi), back through phi to dz (frozen), dz z_scale (times y (1 - y) for a sigmoid
/// pi) as pi's output delta, then pi's backward pass and update. Scalar pieces run on the lead
/// in this fixed order (-ffp-contract=off); the layers on the kernels, as step(). Returns the
/// loss sum before the update.
double ForwardModel::Impl::distalStep(Impl& phi, const int* idx, int B, const OptStep& o,
                                      const DistalScales& c, const Kernels& kern, TeamShare share) {
  const int m = inDim(), u_dim = outDim(), d = phi.outDim();
  const int padded = (B + kChunk - 1) / kChunk * kChunk;
  const bool lead = share.part == 0;
  const bool pi_sigmoid = config.output_activation == OutputActivation::Sigmoid;
  const bool phi_sigmoid = phi.config.output_activation == OutputActivation::Sigmoid;
  if (lead) {  // gather pi's inputs and phi's targets, zeroing the padding samples
    float* x0 = buf(act_at[0]);
    float* t = phi.buf(phi.target_at);
    for (int j = 0; j < padded; ++j) {
      const float* x = j < B ? data_u.col(idx[j]).data() : nullptr;
      const float* tx = j < B ? data_x.col(idx[j]).data() : nullptr;
      for (int k = 0; k < m; ++k) x0[k * P + j] = x ? x[k] : 0.0f;
      for (int k = 0; k < d; ++k) t[k * phi.P + j] = tx ? tx[k] : 0.0f;
    }
  }
  teamSync(share);
  forwardLayers(B, kern, share);
  float* y = buf(act_at[layers()]);
  if (lead) {  // pi's output u (normalised), then phi's normalised input
    float* z = phi.buf(phi.act_at[0]);
    for (int k = 0; k < u_dim; ++k)
      for (int j = 0; j < padded; ++j) {
        float& yk = y[k * P + j];
        if (pi_sigmoid && j < B) yk = 1.0f / (1.0f + std::exp(-yk));
        z[k * phi.P + j] = j < B ? c.z_scale[k] * yk + c.z_offset[k] : 0.0f;
      }
  }
  teamSync(share);
  phi.forwardLayers(B, kern, share);
  double sse = 0.0;
  if (lead) {  // the distal loss and its delta at phi's output
    float* yp = phi.buf(phi.act_at[phi.layers()]);
    const float* t = phi.buf(phi.target_at);
    float* dl = phi.buf(phi.delta_at[phi.layers()]);
    const float g = 2.0f / static_cast<float>(d * B);
    for (int j = 0; j < padded; ++j) {
      float s = 0.0f;
      for (int k = 0; k < d; ++k) {
        float& yk = yp[k * phi.P + j];
        if (phi_sigmoid && j < B) yk = 1.0f / (1.0f + std::exp(-yk));
        const float e = j < B ? yk - t[k * phi.P + j] : 0.0f;
        const float qe = c.q[k] * e;
        s += qe * e;
        float delta = g * qe;
        if (phi_sigmoid) delta *= yk * (1.0f - yk);
        dl[k * phi.P + j] = delta;
      }
      sse += static_cast<double>(s);
    }
  }
  teamSync(share);
  float* dz = phi.buf(phi.delta_at[0]);
  phi.backwardLayers(B, nullptr, kern, share, dz);
  teamSync(share);  // every row of dz is summed
  if (lead) {       // dz -> pi's output delta
    float* dl = buf(delta_at[layers()]);
    for (int k = 0; k < u_dim; ++k)
      for (int j = 0; j < padded; ++j) {
        float delta = dz[k * phi.P + j] * c.z_scale[k];
        if (pi_sigmoid) delta *= y[k * P + j] * (1.0f - y[k * P + j]);
        dl[k * P + j] = j < B ? delta : 0.0f;
      }
  }
  teamSync(share);
  backwardLayers(B, &o, kern, share, nullptr);
  return sse;
}

TrainStats ForwardModel::trainThrough(const ForwardModel& outer, const Eigen::MatrixXd& inputs,
                                      const Eigen::MatrixXd& targets,
                                      const Eigen::VectorXd& residual_weight,
                                      const TrainConfig& cfg, std::mt19937_64& rng) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& s = *impl_;
  const Impl& f = *outer.impl_;
  const Index n = inputs.rows();
  const int d = f.outDim();
  if (f.inDim() != s.outDim() || inputs.cols() != s.inDim() || targets.cols() != d ||
      targets.rows() != n || residual_weight.size() != d)
    throw std::invalid_argument(
        "ForwardModel::trainThrough: the outer network must take this network's " +
        std::to_string(s.outDim()) + " outputs; inputs must be n x " + std::to_string(s.inDim()) +
        ", targets n x " + std::to_string(d) + " and residual weights of size " +
        std::to_string(d));
  checkTrainConfig(cfg, "ForwardModel::trainThrough");
  if (!inputs.allFinite() || !targets.allFinite())
    throw std::invalid_argument("ForwardModel::trainThrough: non-finite training data");
  if (!residual_weight.allFinite() || (residual_weight.array() < 0.0).any())
    throw std::invalid_argument(
        "ForwardModel::trainThrough: residual weights must be finite, >= 0");
  TrainStats stats;
  if (n == 0 || cfg.epochs == 0) return stats;

  // phi frozen: its weights and shape only, with work buffers of its own
  Impl phi;
  phi.config = f.config;
  phi.norm = f.norm;
  phi.sizes = f.sizes;
  phi.w = f.w;
  phi.ensureCapacity(static_cast<int>(std::min<Index>(cfg.batch_size, n)));
  s.data_u = normalisedColumns(inputs, s.norm.input_offset, s.norm.input_scale);
  s.data_x = normalisedColumns(targets, f.norm.output_offset, f.norm.output_scale);
  s.data_w.resize(0);
  // u = pi_off + pi_s u_n, z = (u - phi_off) / phi_s; the residual in physical units is
  // phi_s_out e, so weight_k r_k^2 = q_k e_k^2 with q = weight phi_s_out^2
  Impl::DistalScales c;
  c.z_scale = (s.norm.output_scale.array() / f.norm.input_scale.array()).cast<float>();
  c.z_offset = ((s.norm.output_offset - f.norm.input_offset).array() / f.norm.input_scale.array())
                   .cast<float>();
  c.q = (residual_weight.array() * f.norm.output_scale.array().square()).cast<float>();
  const Kernels& kernels = selectedKernels();
  const double loss_norm = 1.0 / (static_cast<double>(n) * d);
  s.runEpochs(n, cfg, rng, loss_norm, true, stats,
              [&](const int* idx, int b, const OptStep& o, TeamShare share) {
                return s.distalStep(phi, idx, b, o, c, kernels, share);
              });
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace eq
