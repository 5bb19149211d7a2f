// bench_policy: wall time of solvePolicy (paper eq. 4, NLopt LD_SLSQP) on a 6-300-300-2 ReLU
// ForwardModel, W = I, lambda = 1. Mirrors shared/peers/slsqp_bench.py: targets
// x_ref = phi(clip(u0 + U(-spread, spread)^6, 0, 1)) are reachable by construction, each solve
// starts at u0, a solve succeeds when ||phi(u*) - x_ref|| < 1e-4 m. --net random keeps the He
// initialisation; --net trained first fits the peer's arm-like map (Adam, not timed).
//
//   bench_policy [--net random|trained] [--targets 300] [--repeats 3] [--spread 0.1]
//                [--lambda 1] [--tol 1e-6] [--xtol 1e-8] [--max-iterations 200]
//                [--train-epochs 60] [--seed 1] [--json bench_policy.json]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/bench_problem.h"
#include "core/learn/forward_model.h"
#include "core/learn/policy.h"
#include "core/base/rng.h"

namespace {

struct Args {
  std::string net{"random"}, json{"bench_policy.json"};
  int targets{300}, repeats{3}, train_epochs{60}, max_iterations{200};
  double spread{0.1}, lambda{1.0}, tol_m{1e-6}, xtol_rel{1e-8};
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
    if (k == "--net")
      a.net = next();
    else if (k == "--json")
      a.json = next();
    else if (k == "--targets")
      a.targets = std::stoi(next());
    else if (k == "--repeats")
      a.repeats = std::stoi(next());
    else if (k == "--train-epochs")
      a.train_epochs = std::stoi(next());
    else if (k == "--spread")
      a.spread = std::stod(next());
    else if (k == "--lambda")
      a.lambda = std::stod(next());
    else if (k == "--tol")
      a.tol_m = std::stod(next());
    else if (k == "--xtol")
      a.xtol_rel = std::stod(next());
    else if (k == "--max-iterations")
      a.max_iterations = std::stoi(next());
    else if (k == "--seed")
      a.seed = std::stoull(next());
    else
      throw std::invalid_argument("unknown option " + k + " (see the header of bench_policy.cpp)");
  }
  if (a.net != "random" && a.net != "trained")
    throw std::invalid_argument("--net must be random or trained");
  if (a.targets < 1 || a.repeats < 1) throw std::invalid_argument("--targets, --repeats >= 1");
  return a;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(std::ceil(p / 100.0 * v.size())) - 1;
  return v[std::min(k, v.size() - 1)];
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

// microseconds per call of f, after a warm-up
template <class F>
double microseconds(F&& f, int n = 2000) {
  for (int i = 0; i < 50; ++i) f();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f();
  return 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
}

}  // namespace

int main(int argc, char** argv) try {
  const Args a = parse(argc, argv);
  // the model: random He initialisation, or trained on the peer's map (not timed)
  eq::ForwardModel model = eq::bench::benchNetwork(a.seed);
  double train_rmse_m = -1.0;
  if (a.net == "trained") {
    eq::Rng data_rng(eq::Rng::deriveSeed(a.seed, 2));
    Eigen::MatrixXd U, X;
    eq::bench::armMapData(data_rng, &U, &X);
    eq::bench::fitBenchNetwork(model, U, X, a.train_epochs, data_rng);
    train_rmse_m = std::sqrt(model.meanSquaredError(U, X));
  }

  // reachable targets around u0 (peer: u0 + U(-spread, spread), clipped)
  eq::PolicyConfig cfg;
  cfg.lambda = a.lambda;
  cfg.u0 = (Eigen::VectorXd(6) << 0.23, 0.1, 0.1, 0.1, 0.2, 0.1).finished();
  cfg.constraint_tolerance_m = a.tol_m;
  cfg.xtol_rel = a.xtol_rel;
  cfg.max_iterations = a.max_iterations;
  eq::Rng target_rng(eq::Rng::deriveSeed(a.seed, 3));
  const std::vector<Eigen::VectorXd> x_refs =
      eq::bench::benchTargets(model, cfg.u0, a.spread, a.targets, target_rng);

  // timed passes
  eq::solvePolicy(model, x_refs.front(), cfg);  // warm-up
  std::vector<double> times_s, pass_medians_ms, evals, iters, residuals, polish;
  int successes = 0, met = 0;
  for (int rep = 0; rep < a.repeats; ++rep) {
    std::vector<double> pass;
    for (const Eigen::VectorXd& x_ref : x_refs) {
      const auto t0 = std::chrono::steady_clock::now();
      const eq::PolicyResult r = eq::solvePolicy(model, x_ref, cfg);
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      pass.push_back(dt);
      times_s.push_back(dt);
      if (rep == 0) {
        const double err = (r.predicted_x - x_ref).norm();
        evals.push_back(r.evaluations);
        iters.push_back(r.iterations);
        polish.push_back(r.polish_steps > 0 ? 1.0 : 0.0);
        residuals.push_back(err);
        successes += err < 1e-4 ? 1 : 0;
        met += r.constraint_met ? 1 : 0;
      }
    }
    pass_medians_ms.push_back(1e3 * median(pass));
  }
  Eigen::MatrixXd J;
  const double us_phi = microseconds([&] { model.evaluate(cfg.u0); });
  const double us_jac = microseconds([&] { model.evaluate(cfg.u0, &J); });

  // report
  const double med_ms = median(pass_medians_ms);
  const double success_rate = static_cast<double>(successes) / a.targets;
  std::printf(
      "[policy] net=%s targets=%dx%d: median %.3f ms/solve, p90 %.3f ms, p99 %.3f ms, evaluations "
      "median %.0f mean %.1f, success %.1f%% (constraint met %.1f%%), phi %.1f us, "
      "phi+J %.1f us, 1200 solves %.2f s\n",
      a.net.c_str(), a.targets, a.repeats, med_ms, 1e3 * percentile(times_s, 90),
      1e3 * percentile(times_s, 99), median(evals), mean(evals), 100.0 * success_rate,
      100.0 * met / a.targets, us_phi, us_jac, 1.2 * med_ms);
  std::ostringstream json;
  json.precision(6);
  json << "{\n  \"bench\": \"bench_policy\", \"net\": \"" << a.net
       << "\", \"targets\": " << a.targets << ", \"repeats\": " << a.repeats
       << ", \"spread\": " << a.spread << ", \"lambda\": " << a.lambda
       << ", \"constraint_tolerance_m\": " << a.tol_m << ", \"xtol_rel\": " << a.xtol_rel
       << ", \"max_iterations\": " << a.max_iterations << ", \"seed\": " << a.seed
       << ",\n  \"median_ms\": " << med_ms << ", \"p90_ms\": " << 1e3 * percentile(times_s, 90)
       << ", \"p99_ms\": " << 1e3 * percentile(times_s, 99)
       << ", \"mean_ms\": " << 1e3 * mean(times_s) << ", \"median_ms_per_pass\": [";
  for (std::size_t i = 0; i < pass_medians_ms.size(); ++i)
    json << (i ? ", " : "") << pass_medians_ms[i];
  json << "],\n  \"evaluations_median\": " << median(evals)
       << ", \"evaluations_mean\": " << mean(evals) << ", \"iterations_mean\": " << mean(iters)
       << ", \"success_rate\": " << success_rate
       << ", \"constraint_met_rate\": " << static_cast<double>(met) / a.targets
       << ", \"polished_rate\": " << mean(polish)
       << ", \"residual_median_m\": " << median(residuals) << ",\n  \"us_phi\": " << us_phi
       << ", \"us_phi_jacobian\": " << us_jac << ", \"est_1200_solves_s\": " << 1.2 * med_ms
       << ", \"train_rmse_m\": " << train_rmse_m << ", \"loadavg_end\": \"" << loadavg()
       << "\"\n}\n";
  std::ofstream(a.json) << json.str();
  std::printf("wrote %s\n", a.json.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_policy: %s\n", e.what());
  return 2;
}
