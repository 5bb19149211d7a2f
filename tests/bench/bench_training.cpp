// bench_training: throughput of ForwardModel::train on the paper's workload (Driess et al. 2018):
// 6-300-300-2 ReLU MLP, batch 32, 20 epochs, warm start. Mirrors shared/peers/train_bench.py:
//   (a) single: one train call of 20 epochs on N = 1200 points, repeated (median reported);
//   (b) incremental: after each new sample n = 1..N, 20 epochs over all n points (O(N^2) work);
//   (c) kernels: (a) for every kernel set this CPU runs (EQ_LEARN_KERNELS) x 1 and 2 threads,
//       the repeats interleaved across the variants (the machine's load drifts), with each
//       variant's speed relative to the default set on one thread.
// FLOP accounting as the peer: 3 x forward (2 x 92,400 MAC) = 554,400 FLOP per sample-epoch.
//
//   bench_training [--mode single|incremental|both|kernels] [--opt sgd|momentum|adam] [--n 1200]
//                  [--n-max 1200] [--repeats 5] [--incremental-repeats 1] [--time-limit 300]
//                  [--epochs 20] [--batch 32] [--seed 1] [--threads 1|2] [--kernels NAME]
//                  [--json bench_training.json]
#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/learn/forward_model.h"

namespace {

struct Args {
  std::string mode{"both"}, opt{"momentum"}, json{"bench_training.json"}, kernels;
  int n{1200}, n_max{1200}, repeats{5}, incremental_repeats{1}, epochs{20}, batch{32}, threads{1};
  double time_limit_s{300.0};
  std::uint64_t seed{1};
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("missing value after " + k);
      return argv[++i];
    };
    if (k == "--mode")
      a.mode = next();
    else if (k == "--opt")
      a.opt = next();
    else if (k == "--json")
      a.json = next();
    else if (k == "--n")
      a.n = std::stoi(next());
    else if (k == "--n-max")
      a.n_max = std::stoi(next());
    else if (k == "--repeats")
      a.repeats = std::stoi(next());
    else if (k == "--incremental-repeats")
      a.incremental_repeats = std::stoi(next());
    else if (k == "--epochs")
      a.epochs = std::stoi(next());
    else if (k == "--batch")
      a.batch = std::stoi(next());
    else if (k == "--time-limit")
      a.time_limit_s = std::stod(next());
    else if (k == "--seed")
      a.seed = std::stoull(next());
    else if (k == "--threads")
      a.threads = std::stoi(next());
    else if (k == "--kernels")
      a.kernels = next();
    else
      throw std::invalid_argument("unknown option " + k +
                                  " (see the header of bench_training.cpp)");
  }
  if (a.mode != "single" && a.mode != "incremental" && a.mode != "both" && a.mode != "kernels")
    throw std::invalid_argument("--mode must be single, incremental, both or kernels");
  if (a.threads != 1 && a.threads != 2) throw std::invalid_argument("--threads must be 1 or 2");
  if (a.opt != "sgd" && a.opt != "momentum" && a.opt != "adam")
    throw std::invalid_argument("--opt must be sgd, momentum or adam");
  return a;
}

/// The peer's smooth 2-link-arm-like map R^6 -> R^2 (peer_common.py arm_map), metres.
Eigen::Vector2d armMap(const Eigen::VectorXd& u) {
  const double l1 = 0.31, l2 = 0.34;
  const double ds = u[0] - u[1], de = u[2] - u[3], db = u[4] - u[5], cc = u.sum() / 6.0;
  const double q1 = 0.35 + 1.1 * std::tanh(1.5 * ds + 0.6 * db) + 0.2 * cc;
  const double q2 = 1.30 + 1.0 * std::tanh(1.5 * de + 0.6 * db) - 0.3 * cc * cc;
  return {l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l1 * std::sin(q1) + l2 * std::sin(q1 + q2)};
}

void makeData(int n, std::uint64_t seed, Eigen::MatrixXd& u, Eigen::MatrixXd& x) {
  std::mt19937_64 g(seed);
  u.resize(n, 6);
  x.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 6; ++k) u(i, k) = static_cast<double>(g() >> 11) * 0x1.0p-53;
    x.row(i) = armMap(u.row(i).transpose()).transpose();
  }
}

eq::ForwardModel makeModel(std::uint64_t seed) {
  const eq::Normalisation norm =
      eq::normalisationFromBounds(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6),
                                  Eigen::Vector2d(-0.65, -0.65), Eigen::Vector2d(0.65, 0.65));
  return eq::ForwardModel(6, 2, eq::MlpConfig{}, norm, seed);
}

eq::TrainConfig trainConfig(const Args& a) {
  eq::TrainConfig c;
  c.epochs = a.epochs;
  c.batch_size = a.batch;
  if (a.opt == "sgd") c.optimizer = eq::OptimizerKind::Sgd, c.learning_rate = 0.01;
  if (a.opt == "momentum") c.optimizer = eq::OptimizerKind::Momentum, c.learning_rate = 0.01;
  if (a.opt == "adam") c.optimizer = eq::OptimizerKind::Adam, c.learning_rate = 1e-3;
  c.threads = a.threads;
  return c;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string list(const std::vector<double>& v) {
  std::ostringstream o;
  for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  return "[" + o.str() + "]";
}

long long stepsFor(long long n, int epochs, int batch) {
  return epochs * ((n + batch - 1) / batch);
}

}  // namespace

/// (c): one train call per variant and repeat, round robin; returns the JSON member.
std::string compareKernels(const Args& a, const eq::TrainConfig& base, double flop_se) {
  struct Variant {
    std::string kernels;
    int threads;
    std::vector<double> times;
  };
  std::vector<Variant> variants;
  for (const std::string& k : eq::ForwardModel::availableTrainingKernels())
    for (int t : {1, 2}) variants.push_back({k, t, {}});
  Eigen::MatrixXd u, x;
  makeData(a.n, a.seed, u, x);
  std::vector<eq::MlpWeights> result(variants.size());
  for (int r = 0; r < a.repeats; ++r)
    for (std::size_t v = 0; v < variants.size(); ++v) {
      setenv("EQ_LEARN_KERNELS", variants[v].kernels.c_str(), 1);
      eq::TrainConfig cfg = base;
      cfg.threads = variants[v].threads;
      eq::ForwardModel model = makeModel(a.seed + r);
      std::mt19937_64 rng(a.seed + r);
      const double t0 = now_s();
      model.train(u, x, cfg, rng);
      variants[v].times.push_back(now_s() - t0);
      if (r == 0) result[v] = model.weights();
    }
  unsetenv("EQ_LEARN_KERNELS");
  const double ref = median(variants.front().times);
  const long long steps = stepsFor(a.n, a.epochs, a.batch);
  std::ostringstream json;
  json << ",\n  \"kernels\": [";
  std::printf("[kernels] N=%d, median of %d interleaved repeats; speed relative to %s, 1 thread\n",
              a.n, a.repeats, variants.front().kernels.c_str());
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const double t = median(variants[v].times);
    bool same = result[v].W.size() == result[0].W.size();
    for (std::size_t l = 0; same && l < result[v].W.size(); ++l)
      same = result[v].W[l] == result[0].W[l] && result[v].b[l] == result[0].b[l];
    std::printf(
        "  %-8s %d thread%s: %.4f s (%.1f us/step, %.1f GFLOP/s), speed x%.2f, weights %s\n",
        variants[v].kernels.c_str(), variants[v].threads, variants[v].threads > 1 ? "s" : " ", t,
        1e6 * t / steps, a.n * double(a.epochs) * flop_se / t / 1e9, ref / t,
        same ? "same bits" : "DIFFERENT");
    json << (v ? ", " : "") << "{\"kernels\": \"" << variants[v].kernels
         << "\", \"threads\": " << variants[v].threads
         << ", \"times_s\": " << list(variants[v].times) << ", \"median_s\": " << t
         << ", \"us_per_step\": " << 1e6 * t / steps << ", \"speed_relative\": " << ref / t
         << ", \"same_bits\": " << (same ? "true" : "false") << "}";
  }
  json << "]";
  return json.str();
}

int main(int argc, char** argv) try {
  const Args a = parse(argc, argv);
  if (!a.kernels.empty()) setenv("EQ_LEARN_KERNELS", a.kernels.c_str(), 1);
  const eq::TrainConfig cfg = trainConfig(a);
  const double flop_se = 6.0 * static_cast<double>(makeModel(a.seed).forwardMacsPerSample());
  std::ostringstream json;
  json.precision(6);
  json << "{\n  \"bench\": \"bench_training\", \"opt\": \"" << a.opt
       << "\", \"epochs\": " << a.epochs << ", \"batch\": " << a.batch
       << ", \"threads\": " << a.threads << ", \"kernels\": \""
       << eq::ForwardModel::trainingKernels() << "\", \"flops_per_sample_epoch\": " << flop_se
       << ", \"loadavg_start\": \"" << loadavg() << "\"";
  std::printf(
      "bench_training: 6-300-300-2 ReLU, opt=%s, batch %d, %d epochs, %.0f FLOP/sample-epoch,"
      " %s kernels, %d thread(s) (load %s)\n",
      a.opt.c_str(), a.batch, a.epochs, flop_se, eq::ForwardModel::trainingKernels(), a.threads,
      loadavg().c_str());

  if (a.mode == "kernels") json << compareKernels(a, cfg, flop_se);
  if (a.mode == "single" || a.mode == "both") {
    // (a) one train call of `epochs` epochs on N points, fresh model each repeat
    Eigen::MatrixXd u, x;
    makeData(a.n, a.seed, u, x);
    std::mt19937_64 rng(a.seed);
    {
      eq::ForwardModel warm = makeModel(a.seed);  // warm-up: page in code and buffers
      warm.train(u.topRows(std::min(64, a.n)), x.topRows(std::min(64, a.n)), cfg, rng);
    }
    std::vector<double> times, cpu_ratio;
    double loss = 0.0, rmse_mm = 0.0;
    for (int r = 0; r < a.repeats; ++r) {
      eq::ForwardModel model = makeModel(a.seed + r);
      const double t0 = now_s(), c0 = cpu_s();
      const eq::TrainStats st = model.train(u, x, cfg, rng);
      const double t = now_s() - t0;
      times.push_back(t);
      cpu_ratio.push_back((cpu_s() - c0) / t);
      loss = st.final_loss;
      rmse_mm = 1e3 * std::sqrt(model.meanSquaredError(u, x));
    }
    const double t = median(times);
    const double se = static_cast<double>(a.n) * a.epochs;
    const long long steps = stepsFor(a.n, a.epochs, a.batch);
    std::printf(
        "[single] N=%d: median %.4f s over %d (min %.4f, max %.4f), %.0f sample-epochs/s,"
        " %.1f us/step, %.1f GFLOP/s, final loss %.3e, train RMSE %.2f mm, cpu/wall %.2f\n",
        a.n, t, a.repeats, *std::min_element(times.begin(), times.end()),
        *std::max_element(times.begin(), times.end()), se / t, 1e6 * t / steps,
        se * flop_se / t / 1e9, loss, rmse_mm, median(cpu_ratio));
    // inference cost for the policy solver: phi(u) and phi(u) with its Jacobian (float64)
    eq::ForwardModel model = makeModel(a.seed);
    model.train(u, x, cfg, rng);
    Eigen::MatrixXd J;
    double sink = 0.0, t_phi = 0.0, t_jac = 0.0;
    for (int pass = 0; pass < 2; ++pass) {  // the first pass warms up
      const double t0 = now_s();
      for (int i = 0; i < 2000; ++i) sink += model.evaluate(u.row(i % a.n).transpose())[0];
      const double t1 = now_s();
      for (int i = 0; i < 2000; ++i) sink += model.evaluate(u.row(i % a.n).transpose(), &J)(1);
      t_phi = (t1 - t0) / 2000, t_jac = (now_s() - t1) / 2000;
    }
    std::printf("[evaluate] phi %.1f us, phi + Jacobian %.1f us (float64; checksum %.3f)\n",
                1e6 * t_phi, 1e6 * t_jac, sink);
    json << ",\n  \"evaluate\": {\"phi_us\": " << 1e6 * t_phi
         << ", \"phi_jacobian_us\": " << 1e6 * t_jac << "}";
    json << ",\n  \"single\": {\"n\": " << a.n << ", \"times_s\": " << list(times)
         << ", \"median_s\": " << t << ", \"sample_epochs_per_s\": " << se / t
         << ", \"us_per_step\": " << 1e6 * t / steps << ", \"gflops\": " << se * flop_se / t / 1e9
         << ", \"final_loss\": " << loss << ", \"train_rmse_mm\": " << rmse_mm
         << ", \"cpu_over_wall\": " << median(cpu_ratio) << "}";
  }

  if (a.mode == "incremental" || a.mode == "both") {
    // (b) the babbling schedule: retrain after each new sample, warm-started
    Eigen::MatrixXd u, x;
    makeData(a.n_max, a.seed, u, x);
    std::vector<double> totals, gflops, us_step, cpu_ratio;
    int reached = 0;
    double rmse_mm = 0.0, extrapolated = 0.0;
    for (int r = 0; r < a.incremental_repeats; ++r) {
      eq::ForwardModel model = makeModel(a.seed + r);
      std::mt19937_64 rng(a.seed + r);
      double total = 0.0, se = 0.0;
      long long steps = 0;
      int n = 1;
      const double c0 = cpu_s();
      for (; n <= a.n_max; ++n) {
        const double t0 = now_s();
        model.train(u.topRows(n), x.topRows(n), cfg, rng);
        total += now_s() - t0;
        se += static_cast<double>(n) * a.epochs;
        steps += stepsFor(n, a.epochs, a.batch);
        if (total > a.time_limit_s) break;
      }
      reached = std::min(n, a.n_max);
      const double cpu = cpu_s() - c0;
      rmse_mm = 1e3 * std::sqrt(model.meanSquaredError(u.topRows(reached), x.topRows(reached)));
      const double se_target = a.epochs * 1200.0 * 1201.0 / 2.0;
      extrapolated = total * se_target / se;  // O(n^2) law, as the peer
      totals.push_back(total);
      gflops.push_back(se * flop_se / total / 1e9);
      us_step.push_back(1e6 * total / steps);
      cpu_ratio.push_back(cpu / total);
      std::printf(
          "[incremental] run %d: n=1..%d in %.2f s, %.0f sample-epochs/s, %.1f GFLOP/s,"
          " %.1f us/step, cpu/wall %.2f, RMSE %.2f mm; -> N=1200 by n^2 law: %.1f s\n",
          r + 1, reached, total, se / total, gflops.back(), us_step.back(), cpu / total, rmse_mm,
          extrapolated);
    }
    std::printf("[incremental] median total %.2f s, %.1f GFLOP/s, %.1f us/step (N=%d)\n",
                median(totals), median(gflops), median(us_step), reached);
    json << ",\n  \"incremental\": {\"n_max\": " << a.n_max << ", \"n_reached\": " << reached
         << ", \"totals_s\": " << list(totals) << ", \"median_s\": " << median(totals)
         << ", \"gflops\": " << median(gflops) << ", \"us_per_step\": " << median(us_step)
         << ", \"extrapolated_1200_s\": " << extrapolated << ", \"final_rmse_mm\": " << rmse_mm
         << ", \"cpu_over_wall\": " << median(cpu_ratio) << "}";
  }
  json << ",\n  \"loadavg_end\": \"" << loadavg() << "\"\n}\n";
  std::ofstream(a.json) << json.str();
  std::printf("wrote %s\n", a.json.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_training: %s\n", e.what());
  return 1;
}
