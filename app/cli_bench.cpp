// `equilibria bench`: one table of the speed figures of issue 11, each beside the peer's figure
// measured in the same run (tests/bench/peer_sqp.py: SciPy SLSQP, numpy, PyTorch) and the ratio.
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "app/bench_problem.h"
#include "app/cli.h"
#include "core/project/atomic_file.h"
#include "core/learn/policy.h"
#include "core/project/project.h"

#ifndef EQ_SOURCE_DIR
#define EQ_SOURCE_DIR "."
#endif

namespace eq::cli {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * v.size()));
  return v[std::min(v.size() - 1, k > 0 ? k - 1 : 0)];
}

// microseconds per call of f after a warm-up
template <class F>
double microseconds(F&& f, int n) {
  for (int i = 0; i < 50; ++i) f();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f();
  return 1e6 * secondsSince(t0) / n;
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

// the peer's figures, or an empty object with the reason in "missing"
QJsonObject runPeer(int targets, int repeats, int fit_epochs, std::uint64_t seed) {
  const QString script = QString(EQ_SOURCE_DIR) + "/tests/bench/peer_sqp.py";
  const QString python = "/usr/bin/python3";  // Debian's torch; a pyenv python3 cannot see it
  if (!QFileInfo::exists(script) || !QFileInfo::exists(python))
    return {{"missing", "no " + (QFileInfo::exists(script) ? python : script)}};
  // the peer's fastest documented BLAS when installed (shared/peers/README.md), else the system's
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  const QString openblas = "/usr/lib/x86_64-linux-gnu/openblas-openmp";
  const bool have_openblas = QFileInfo::exists(openblas);
  if (have_openblas) env.insert("LD_LIBRARY_PATH", openblas);
  p.setProcessEnvironment(env);
  p.start(python,
          {script, "--targets", QString::number(targets), "--repeats", QString::number(repeats),
           "--fit-epochs", QString::number(fit_epochs), "--seed", QString::number(seed)});
  if (!p.waitForFinished(900000)) {
    p.kill();
    p.waitForFinished();
    return {{"missing", "peer timed out"}};
  }
  const QByteArray out = p.readAllStandardOutput();
  const QJsonObject o = QJsonDocument::fromJson(out.trimmed().split('\n').last()).object();
  if (p.exitCode() != 0 || o.isEmpty()) {
    const QByteArray err = p.readAllStandardError().trimmed();
    return {{"missing", "peer failed (numpy/scipy/torch installed?): " +
                            QString::fromUtf8(err.split('\n').last())}};
  }
  QJsonObject with_blas = o;
  with_blas.insert("blas", have_openblas ? "OpenBLAS-OpenMP" : "system libblas (Debian default)");
  return with_blas;
}

// The whole run of `equilibria run PROJECT --seed 1` in a child process (the one run engine, as a
// user starts it), its report.json "timing" split, or the reason in "missing"
QJsonObject runPaperRun(const std::string& project_file) {
  QTemporaryDir out;
  const QString self = QFileInfo("/proc/self/exe").canonicalFilePath();
  if (!out.isValid() || self.isEmpty())
    return {{"missing", "no temporary directory or executable"}};
  QProcess p;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("EQ_NO_JOURNAL", "1");  // the journal's syncs are the disk's figure, not ours
  p.setProcessEnvironment(env);
  p.start(self, {"run", QString::fromStdString(project_file), "--out", out.path(), "--seed", "1"});
  if (!p.waitForFinished(3600000)) {
    p.kill();
    p.waitForFinished();
    return {{"missing", "paper run timed out"}};
  }
  QFile f(out.path() + "/report.json");
  if (p.exitCode() != 0 || !f.open(QIODevice::ReadOnly))
    return {
        {"missing", "paper run failed: " +
                        QString::fromUtf8(p.readAllStandardError().trimmed().split('\n').last())}};
  const QJsonObject rep = QJsonDocument::fromJson(f.readAll()).object();
  QJsonObject o = rep.value("timing").toObject();
  o.insert("samples", rep.value("summary").toObject().value("samples"));
  return o;
}

struct Row {
  QString figure, unit;
  double ours{NAN}, peer{NAN};
  QString peer_label;
};

}  // namespace

const CommandSpec kBenchCommand{
    "bench",
    "PROJECT",
    1,
    1,
    "issue 11's speed table: training, SQP, phi + Jacobian, settle, beside the peer's",
    benchCommand,
    false,
    {{"--quick", nullptr, "fewer repeats and targets, no paper run (under 2 minutes)"},
     {"--settles", "N", "number of settles from rest, 1 or more (default 200, --quick 40)"},
     {"--json", "FILE", "where to write the table (default bench.json)"},
     {"--no-peer", nullptr, "do not run the Python peer benchmark"}}};

int benchCommand(const std::vector<std::string>& args) {
  const std::string file = positional(args, {"--settles", "--json"});
  if (file.empty())
    throw UsageError(
        "usage: equilibria bench PROJECT [--quick] [--settles N] [--json FILE] "
        "[--no-peer]");
  const bool quick = hasFlag(args, "--quick");
  const Project project = loadProject(file);
  const std::string n_text = optionValue(args, "--settles");
  const int settles = n_text.empty()
                          ? (quick ? 40 : 200)
                          : static_cast<int>(integerOption(args, "--settles", 200, 1, 10000000));
  const std::string json =
      optionValue(args, "--json").empty() ? "bench.json" : optionValue(args, "--json");
  const int repeats = quick ? 1 : 3, targets = quick ? 100 : 300, fit_epochs = quick ? 20 : 60;
  const std::uint64_t seed = 1;
  const std::string load_before = loadAverage();
  const auto t_start = std::chrono::steady_clock::now();

  // settle from rest on the project's plant
  const QJsonObject settle = settleBenchmark(project, settles);

  // one train call of the paper's schedule: N = 1200, 20 epochs, batch 32, Adam
  Rng data_rng(Rng::deriveSeed(seed, 2));
  Eigen::MatrixXd U, X;
  bench::armMapData(data_rng, &U, &X);
  std::vector<double> train_s;
  for (int r = 0; r < repeats; ++r) {
    ForwardModel fresh = bench::benchNetwork(seed);
    train_s.push_back(bench::fitBenchNetwork(fresh, U, X, 20, data_rng).wall_s);
  }

  // SQP (eq. 4, W = I, lambda = 1) on a network fitted to the arm map; phi and phi + J
  ForwardModel model = bench::benchNetwork(seed);
  bench::fitBenchNetwork(model, U, X, fit_epochs, data_rng);
  PolicyConfig cfg;
  cfg.u0 = (Eigen::VectorXd(6) << 0.23, 0.1, 0.1, 0.1, 0.2, 0.1).finished();
  Rng target_rng(Rng::deriveSeed(seed, 3));
  const std::vector<Eigen::VectorXd> x_refs =
      bench::benchTargets(model, cfg.u0, 0.1, targets, target_rng);
  solvePolicy(model, x_refs.front(), cfg);  // warm-up
  std::vector<double> solve_ms, pass_median_ms;
  double evaluations = 0.0;
  int successes = 0;
  for (int r = 0; r < repeats; ++r) {
    std::vector<double> pass;
    for (const Eigen::VectorXd& x_ref : x_refs) {
      const PolicyResult p = solvePolicy(model, x_ref, cfg);
      pass.push_back(1e3 * p.solve_time_s);
      if (r == 0) {
        evaluations += p.evaluations;
        successes += (p.predicted_x - x_ref).norm() < 1e-4 ? 1 : 0;
      }
    }
    pass_median_ms.push_back(median(pass));
    solve_ms.insert(solve_ms.end(), pass.begin(), pass.end());
  }
  double jacobian_evaluations = 0.0;
  for (const Eigen::VectorXd& x_ref : x_refs)
    jacobian_evaluations += solvePolicy(model, x_ref, cfg).jacobian_evaluations;
  Eigen::MatrixXd J;
  const double us_phi = microseconds([&] { model.evaluate(cfg.u0); }, 2000);
  const double us_phi_jacobian = microseconds([&] { model.evaluate(cfg.u0, &J); }, 2000);

  // the peer, in the same window
  const QJsonObject peer = hasFlag(args, "--no-peer") ? QJsonObject{{"missing", "--no-peer"}}
                                                      : runPeer(targets, repeats, fit_epochs, seed);
  auto peerValue = [&](const char* key) {
    return peer.contains(key) ? peer.value(key).toDouble() : NAN;
  };
  // the paper run last (minutes): the full bench only
  const QJsonObject run = quick ? QJsonObject{{"missing", "--quick"}} : runPaperRun(file);
  auto runValue = [&](const char* key) {
    return run.contains(key) ? run.value(key).toDouble() : NAN;
  };
  // one run retrains after every sample n = 1..1200 on n samples: sum n / 1200 = 600.5 calls of
  // N = 1200, so the peer's run is its train call times 600.5 (training alone, extrapolated)
  const double peer_run_training_s = 600.5 * peerValue("torch_train_call_s_median");

  const std::vector<Row> rows{
      {"whole paper run, seed 1, 1 thread (s)", "s", runValue("total_s"), NAN,
       run.contains("missing") ? "not run: " + run.value("missing").toString() : "-"},
      {"  of which training (s)", "s", runValue("training_s"), peer_run_training_s,
       "PyTorch, 600.5 train calls (extrapolated)"},
      {"  of which simulation (s)", "s", runValue("simulation_s"), NAN, "-"},
      {"  of which SQP (s)", "s", runValue("policy_s"), NAN, "-"},
      {"  of which evaluation (s)", "s", runValue("evaluation_s"), NAN, "-"},
      {"  SQP solve in the run, median (ms)", "ms", runValue("median_policy_solve_ms"), NAN, "-"},
      {"one train call, N = 1200, 20 epochs, Adam (s)", "s", median(train_s),
       peerValue("torch_train_call_s_median"), "PyTorch, 1 thread"},
      {"SQP solve, median (ms)", "ms", median(pass_median_ms), peerValue("scipy_slsqp_median_ms"),
       "SciPy SLSQP"},
      {"SQP solve, p99 (ms)", "ms", percentile(solve_ms, 99), peerValue("scipy_slsqp_p99_ms"),
       "SciPy SLSQP"},
      {"SQP map evaluations per solve (mean)", "", evaluations / targets,
       peerValue("scipy_function_evaluations_mean") + peerValue("scipy_jacobian_evaluations_mean"),
       "SciPy f + J calls"},
      {"  of which with the Jacobian (mean)", "", jacobian_evaluations / targets,
       peerValue("scipy_jacobian_evaluations_mean"), "SciPy J calls"},
      {"SQP success rate (%)", "%", 100.0 * successes / targets,
       100.0 * peerValue("scipy_success_rate"), "SciPy"},
      {"phi, one point (us)", "us", us_phi, peerValue("numpy_phi_us"), "numpy"},
      {"phi + Jacobian, one point (us)", "us", us_phi_jacobian, peerValue("numpy_phi_jacobian_us"),
       "numpy"},
      {"settle from rest, median (ms)", "ms", settle.value("median_wall_ms").toDouble(), NAN,
       "MuJoCo: not measured here (shared/peers/mujoco_arm_bench.c: 6.6-10 ms, rigid tendons)"},
  };
  std::printf(
      "\n| figure | Equilibria | peer | peer / Equilibria | peer is |\n|---|---|---|---|---|\n");
  QJsonArray rows_json;
  for (const Row& r : rows) {
    const double ratio = r.peer / r.ours;
    std::printf("| %s | %s | %s | %s | %s |\n", qPrintable(r.figure),
                std::isnan(r.ours) ? "-" : qPrintable(QString::number(r.ours, 'g', 4)),
                std::isnan(r.peer) ? "-" : qPrintable(QString::number(r.peer, 'g', 4)),
                std::isnan(ratio) ? "-" : qPrintable(QString::number(ratio, 'f', 2) + "x"),
                qPrintable(r.peer_label));
    auto value = [](double v) { return std::isnan(v) ? QJsonValue() : QJsonValue(v); };
    rows_json.append(QJsonObject{{"figure", r.figure},
                                 {"equilibria", value(r.ours)},
                                 {"peer", value(r.peer)},
                                 {"peer_is", r.peer_label}});
  }
  if (peer.contains("blas"))
    std::printf("peer BLAS: %s\n", qPrintable(peer.value("blas").toString()));
  if (peer.contains("missing"))
    std::printf("peer not measured: %s\n", qPrintable(peer.value("missing").toString()));
  const double total_s = secondsSince(t_start);
  std::printf("bench: %s, %.0f s, load average before %s, after %s\n", quick ? "quick" : "full",
              total_s, load_before.c_str(), loadAverage().c_str());
  const QJsonObject o{{"benchmark", "equilibria bench"},
                      {"quick", quick},
                      {"rows", rows_json},
                      {"settle", settle},
                      {"peer", peer},
                      {"paper_run", run},
                      {"training_kernels", ForwardModel::trainingKernels()},
                      {"load_average_before", QString::fromStdString(load_before)},
                      {"load_average_after", QString::fromStdString(loadAverage())},
                      {"wall_s", total_s}};
  writeFileAtomically(json, QJsonDocument(o).toJson());  // WriteError: exit 1 with the path
  std::printf("written to %s\n", json.c_str());
  return 0;
}

}  // namespace eq::cli
