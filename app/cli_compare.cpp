// `equilibria compare`: the paper's method comparison (Sec. IV-E, V-A, Fig. 6). Every method and
// seed runs the same babbling loop with the same budget, targets, network, epochs and seed, is
// evaluated on the grid every `evaluation.evaluate_every` samples, and the summary table puts
// the paper's values beside ours. Runs go in parallel, one plant per worker thread.
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>

#include "app/cli.h"
#include "core/eval/evaluation.h"
#include "core/learn/baselines.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"

namespace eq::cli {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void writeText(const QString& path, const QString& text) {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Text))
    throw std::runtime_error(path.toStdString() + ": cannot be written");
  f.write(text.toUtf8());
}

QString vecCsv(const Eigen::VectorXd& v) {
  QStringList parts;
  for (int i = 0; i < v.size(); ++i) parts << QString::number(v[i], 'g', 10);
  return parts.join(',');
}

QString header(const char* prefix, int n) {
  QStringList parts;
  for (int i = 0; i < n; ++i) parts << QString(prefix) + QString::number(i + 1);
  return parts.join(',');
}

/// The paper's numbers for a method (Sec. V-A, Fig. 6), as text for the table.
struct PaperValues {
  const char* error_mm;
  const char* stimulation;
  const char* zero_solutions;
  const char* dataset_zero;
};
PaperValues paperValues(Method m) {
  switch (m) {
    case Method::Ours: return {"1.6 +- 1.1", "1x (reference)", "0 of 36", "133 of 1200"};
    case Method::DistalTeacher: return {"> ours (Fig. 6)", "~4x ours", "-", "-"};
    case Method::WeightedInverse: return {"~6x ours", "~2x ours", "-", "-"};
    case Method::UniformBabbling: return {"87.8 +- 48.3", "-", "-", "-"};
    case Method::Lambda0: return {"12", "lowest", "30 of 36", "910 of 1200"};
    case Method::NoNoise: return {"-", "-", "-", "-"};
  }
  return {"-", "-", "-", "-"};
}

/// Relative cost of a method (longest first keeps both cores busy to the end).
int costRank(Method m) {
  switch (m) {
    case Method::DistalTeacher: return 0;
    case Method::WeightedInverse: return 2;
    default: return 1;
  }
}

struct CurvePoint {
  int samples{0};
  ReachSummary grid;
};

/// One (method, seed) run.
struct RunResult {
  Method method{Method::Ours};
  std::uint64_t seed{1};
  QString dir;  // relative to the compare directory
  bool ok{false};
  std::string failure;
  std::vector<CurvePoint> curve;
  ReachSummary final_grid;
  int samples{0}, failed_samples{0}, usable_samples{0}, dataset_zero_component{0};
  double wall_s{0}, simulate_s{0}, train_s{0}, policy_s{0}, evaluation_s{0};
};

QJsonObject summaryJson(const ReachSummary& s) {
  return {{"count", s.count}, {"failed", s.failed}, {"mean_error_mm", s.mean_error_mm},
          {"sd_error_mm", s.sd_error_mm}, {"median_error_mm", s.median_error_mm},
          {"max_error_mm", s.max_error_mm}, {"mean_stimulation", s.mean_stimulation},
          {"solutions_with_zero_component", s.zero_component_count}};
}

/// The summary over all reaches: one that did not settle within the timeout counts with the hand
/// position at the timeout (excluding it would favour the policies that fail); `failed` still
/// counts them.
ReachSummary summariseAll(const GridEvaluation& g) {
  std::vector<ReachResult> all = g.reaches;
  for (ReachResult& r : all) r.settled = true;
  ReachSummary s = summariseReaches(all);
  s.failed = g.summary.failed;
  return s;
}

/// Babbles one method with one seed on its own plant and writes its files into `abs_dir`.
RunResult runOne(const Project& project, Method method, const QString& abs_dir,
                 const std::function<void(const std::string&)>& log) {
  RunResult res;
  res.method = method;
  res.seed = project.seed;
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<Plant> plant = makePlant(project);
  MethodLearner learner(*plant, project.babbling, method);
  if (!learner.initialise(&res.failure)) return res;
  const Babbler& babbler = learner.babbler();
  const EvaluationConfig& ev = project.evaluation;
  const TargetList grid = projectEvaluationGrid(ev, babbler.x0(), babbler.trainingTargets());
  const PolicyFn pi = [&](const Eigen::Vector2d& x) { return learner.policy(x); };
  const std::string tag = describeMethod(method).name + " seed " + std::to_string(project.seed);
  GridEvaluation last;
  auto evaluateNow = [&](int n) {
    const auto te = std::chrono::steady_clock::now();
    last = evaluateGrid(*plant, pi, grid, learner.config().settle, ev.grid_from_rest,
                        Rng::deriveSeed(project.seed, 7));
    res.evaluation_s += secondsSince(te);
    const ReachSummary s = summariseAll(last);
    res.curve.push_back({n, s});
    char line[256];
    std::snprintf(line, sizeof line,
                  "[%s] %5d/%d  grid error %6.2f +- %6.2f mm, mean u %.3f, %2d zero, %2d unsettled | %.0f s",
                  tag.c_str(), n, project.babbling.samples, s.mean_error_mm, s.sd_error_mm,
                  s.mean_stimulation, s.zero_component_count, s.failed, secondsSince(t0));
    log(line);
  };
  learner.babbler().run(project.babbling.samples, [&](const StepReport& r) {
    if (!r.usable) ++res.failed_samples;
    if (ev.evaluate_every > 0 && r.n % ev.evaluate_every == 0) evaluateNow(r.n);
    return true;
  });
  res.samples = static_cast<int>(babbler.dataset().samples.size());
  if (res.curve.empty() || res.curve.back().samples != res.samples) evaluateNow(res.samples);
  res.final_grid = res.curve.back().grid;

  // dataset statistics (paper: 910 of 1200 samples with a zero component for lambda = 0, 133 for 1)
  const int m = plant->info().controlCount();
  QString ds = "index," + header("u", m) + "," + header("u_policy", m) +
               ",x_m,y_m,x_ref_m,y_ref_m,usable,noisy,settle_time_s\n";
  for (size_t i = 0; i < babbler.dataset().samples.size(); ++i) {
    const Sample& s = babbler.dataset().samples[i];
    if (s.usable) {
      ++res.usable_samples;
      if (s.u.minCoeff() < res.final_grid.zero_threshold) ++res.dataset_zero_component;
    }
    ds += QString("%1,%2,%3,%4,%5,%6,%7,%8\n").arg(i).arg(vecCsv(s.u)).arg(vecCsv(s.u_policy))
              .arg(vecCsv(s.x)).arg(vecCsv(s.x_ref)).arg(s.usable ? 1 : 0).arg(s.noisy ? 1 : 0)
              .arg(s.settle_time_s);
  }
  QDir().mkpath(abs_dir);
  writeText(abs_dir + "/dataset.csv", ds);
  QString gc = "order,x_ref_m,y_ref_m,x_m,y_m,error_mm,settled," + header("u", m) + "\n";
  for (size_t i = 0; i < last.reaches.size(); ++i) {
    const ReachResult& r = last.reaches[i];
    gc += QString("%1,%2,%3,%4,%5,%6\n").arg(i).arg(vecCsv(r.x_ref)).arg(vecCsv(r.x))
              .arg(1e3 * r.error_m).arg(r.settled ? 1 : 0).arg(vecCsv(r.u));
  }
  writeText(abs_dir + "/grid.csv", gc);
  QString curve = "samples,mean_error_mm,sd_error_mm,max_error_mm,mean_stimulation,zero_component_solutions\n";
  for (const CurvePoint& c : res.curve)
    curve += QString("%1,%2,%3,%4,%5,%6\n").arg(c.samples).arg(c.grid.mean_error_mm)
                 .arg(c.grid.sd_error_mm).arg(c.grid.max_error_mm).arg(c.grid.mean_stimulation)
                 .arg(c.grid.zero_component_count);
  writeText(abs_dir + "/error_vs_samples.csv", curve);
  const BabblingTimings& tm = babbler.timings();
  res.simulate_s = tm.simulate_s;
  res.train_s = tm.train_s;
  res.policy_s = tm.policy_s;
  res.wall_s = secondsSince(t0);
  res.ok = true;
  return res;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}
double sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double mu = mean(v);
  double s = 0;
  for (double x : v) s += (x - mu) * (x - mu);
  return std::sqrt(s / (v.size() - 1));
}

/// Per-method aggregate over seeds.
struct MethodSummary {
  Method method{Method::Ours};
  int runs{0};
  std::vector<double> error, within_sd, stimulation, zero, dataset_zero, error_300;
  int grid_targets{0}, samples{0}, failed_reaches{0}, failed_samples{0};
  double error_mean() const { return mean(error); }
  double stim_mean() const { return mean(stimulation); }
};

QString pm(const std::vector<double>& v, int digits) {
  if (v.empty()) return "-";
  return QString("%1 +- %2").arg(mean(v), 0, 'f', digits).arg(sd(v), 0, 'f', digits);
}

}  // namespace

int compareCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{"--out", "--methods", "--seeds", "--samples",
                                               "--jobs", "--set"};
  const std::string file = positional(args, value_options);
  const std::string out = optionValue(args, "--out");
  if (file.empty() || out.empty())
    throw UsageError("usage: equilibria compare PROJECT --out DIR [--methods ours,distal,weighted,"
                     "uniform,lambda0] [--seeds 1,2,3] [--samples N] [--jobs J] [--set key=value]");
  // methods, seeds, overrides
  std::vector<Method> methods;
  std::string method_text = optionValue(args, "--methods");
  if (method_text.empty()) method_text = "ours,distal,weighted,uniform,lambda0";
  for (const QString& name : QString::fromStdString(method_text).split(',', Qt::SkipEmptyParts)) {
    try {
      const Method m = parseMethod(name.trimmed().toStdString());
      if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--methods: ") + e.what());
    }
  }
  Project base = loadProject(file);
  const std::string samples = optionValue(args, "--samples");
  if (!samples.empty()) base = applyOverride(base, "babbling.samples=" + samples, file);
  for (const std::string& s : optionValues(args, "--set")) base = applyOverride(base, s, file);
  std::vector<std::uint64_t> seeds;
  const std::string seed_text = optionValue(args, "--seeds");
  if (seed_text.empty()) seeds.push_back(base.seed);
  for (double s : seed_text.empty() ? std::vector<double>{} : parseNumberList(seed_text, "--seeds")) {
    if (s < 0 || s != std::floor(s)) throw UsageError("--seeds: '" + std::to_string(s) + "' is not a non-negative integer");
    seeds.push_back(static_cast<std::uint64_t>(s));
  }
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string jobs_text = optionValue(args, "--jobs");
  if (!jobs_text.empty()) {
    const std::vector<double> j = parseNumberList(jobs_text, "--jobs");
    if (j.size() != 1 || j[0] < 1 || j[0] != std::floor(j[0])) throw UsageError("--jobs: expected an integer >= 1");
    jobs = static_cast<int>(j[0]);
  }
  const QString dir = QString::fromStdString(out);
  if (!QDir().mkpath(dir + "/runs")) throw UsageError("--out: cannot create " + out);

  // one job per (method, seed); projects with the seed applied are built here, on one thread
  struct Job {
    Method method;
    Project project;
    QString rel_dir;
  };
  std::vector<Job> queue;
  for (Method m : methods)
    for (std::uint64_t s : seeds) {
      Project p = applyOverride(base, "seed=" + std::to_string(s), file);
      queue.push_back({m, std::move(p),
                       QString("runs/%1-seed%2").arg(QString::fromStdString(describeMethod(m).name)).arg(s)});
    }
  std::stable_sort(queue.begin(), queue.end(),
                   [](const Job& a, const Job& b) { return costRank(a.method) < costRank(b.method); });
  jobs = std::min<int>(jobs, static_cast<int>(queue.size()));
  std::fprintf(stderr, "compare: %zu runs (%zu methods x %zu seeds), %d samples each, %d in parallel\n",
               queue.size(), methods.size(), seeds.size(), base.babbling.samples, jobs);

  std::vector<RunResult> results(queue.size());
  std::vector<std::string> errors(queue.size());
  std::atomic<size_t> next{0};
  std::mutex log_mutex;
  auto log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex);
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  const auto t_start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (size_t i = next++; i < queue.size(); i = next++) {
      try {
        results[i] = runOne(queue[i].project, queue[i].method, dir + "/" + queue[i].rel_dir, log);
        results[i].dir = queue[i].rel_dir;
        if (!results[i].ok) errors[i] = results[i].failure;
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      if (!errors[i].empty()) log("[" + describeMethod(queue[i].method).name + "] failed: " + errors[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  const double wall_s = secondsSince(t_start);
  double serial_s = 0.0;
  for (const RunResult& r : results) serial_s += r.wall_s;

  // aggregate per method, in the order asked for
  std::vector<MethodSummary> summary;
  for (Method m : methods) {
    MethodSummary ms;
    ms.method = m;
    for (size_t i = 0; i < queue.size(); ++i) {
      const RunResult& r = results[i];
      if (queue[i].method != m || !r.ok) continue;
      ++ms.runs;
      ms.error.push_back(r.final_grid.mean_error_mm);
      ms.within_sd.push_back(r.final_grid.sd_error_mm);
      ms.stimulation.push_back(r.final_grid.mean_stimulation);
      ms.zero.push_back(r.final_grid.zero_component_count);
      ms.dataset_zero.push_back(r.dataset_zero_component);
      for (const CurvePoint& c : r.curve)
        if (c.samples == 300) ms.error_300.push_back(c.grid.mean_error_mm);
      ms.grid_targets = r.final_grid.count;
      ms.samples = r.samples;
      ms.failed_reaches += r.final_grid.failed;
      ms.failed_samples += r.failed_samples;
    }
    summary.push_back(ms);
  }
  const MethodSummary* ours = nullptr;
  for (const MethodSummary& s : summary)
    if (s.method == Method::Ours && s.runs > 0) ours = &s;

  // the paper's claims, checked on these numbers
  struct Check {
    QString claim;
    bool holds;
    QString detail;
  };
  std::vector<Check> checks;
  auto find = [&](Method m) -> const MethodSummary* {
    for (const MethodSummary& s : summary)
      if (s.method == m && s.runs > 0) return &s;
    return nullptr;
  };
  if (ours) {
    const double e = ours->error_mean(), u = ours->stim_mean();
    bool best = true;
    QStringList others;
    for (const MethodSummary& s : summary) {
      if (&s == ours || s.runs == 0) continue;
      best = best && e < s.error_mean();
      others << QString("%1 %2").arg(QString::fromStdString(describeMethod(s.method).name)).arg(s.error_mean(), 0, 'f', 2);
    }
    if (!others.isEmpty())
      checks.push_back({"ours is the most accurate", best,
                        QString("ours %1 mm; %2 mm").arg(e, 0, 'f', 2).arg(others.join(", "))});
    for (Method m : {Method::DistalTeacher, Method::WeightedInverse})
      if (const MethodSummary* s = find(m))
        checks.push_back({QString("ours uses less stimulation than %1").arg(QString::fromStdString(describeMethod(m).label)),
                          u < s->stim_mean(),
                          QString("mean u %1 vs %2 (%3x; paper %4)").arg(u, 0, 'f', 3).arg(s->stim_mean(), 0, 'f', 3)
                              .arg(s->stim_mean() / u, 0, 'f', 2).arg(paperValues(m).stimulation)});
    if (const MethodSummary* s = find(Method::UniformBabbling))
      checks.push_back({"uniform babbling is far worse (> 10x ours)", s->error_mean() > 10 * e,
                        QString("%1 mm vs %2 mm (paper 87.8 vs 1.6)").arg(s->error_mean(), 0, 'f', 1).arg(e, 0, 'f', 2)});
    if (const MethodSummary* s = find(Method::Lambda0)) {
      checks.push_back({"lambda = 0 is clearly worse than lambda = 1 (> 2x the error)", s->error_mean() > 2 * e,
                        QString("%1 mm vs %2 mm (paper 12 vs 1.6)").arg(s->error_mean(), 0, 'f', 2).arg(e, 0, 'f', 2)});
      checks.push_back({"lambda = 0 has more zero-stimulation solutions than lambda = 1",
                        mean(s->zero) > mean(ours->zero),
                        QString("%1 vs %2 of %3 (paper 30 vs 0 of 36)").arg(mean(s->zero), 0, 'f', 1)
                            .arg(mean(ours->zero), 0, 'f', 1).arg(ours->grid_targets)});
      checks.push_back({"lambda = 0 has the lowest mean stimulation", [&] {
                          for (const MethodSummary& o : summary)
                            if (o.runs > 0 && &o != s && o.stim_mean() <= s->stim_mean()) return false;
                          return true;
                        }(),
                        QString("mean u %1 (ours %2)").arg(s->stim_mean(), 0, 'f', 3).arg(u, 0, 'f', 3)});
    }
    if (!ours->error_300.empty()) {
      bool lower = true;
      int compared = 0;
      for (const MethodSummary& s : summary)
        if (&s != ours && s.runs > 0 && s.method != Method::NoNoise) {
          lower = lower && mean(ours->error_300) < s.error_mean();
          ++compared;
        }
      if (compared)
        checks.push_back({"ours after 300 samples beats the others after the full budget", lower,
                          QString("ours at 300: %1 mm").arg(mean(ours->error_300), 0, 'f', 2)});
    }
  }

  // table (markdown), CSV and JSON
  const int n_seeds = static_cast<int>(seeds.size());
  QString md = QString("# Method comparison: %1\n\n%2 samples per run, seeds %3, grid of %4 targets, "
                       "network %5, %6 epochs per sample; mean +- sd over %7 seed(s).\n\n")
                   .arg(QString::fromStdString(base.name)).arg(base.babbling.samples)
                   .arg(QString::fromStdString(seed_text.empty() ? std::to_string(base.seed) : seed_text))
                   .arg(ours ? ours->grid_targets : (summary.empty() ? 0 : summary.front().grid_targets))
                   .arg([&] {
                     QStringList h;
                     for (int s : base.babbling.model.mlp.hidden_sizes) h << QString::number(s);
                     return QString("%1-%2-2").arg(base.babbling.policy.u0.size()).arg(h.join('-'));
                   }())
                   .arg(base.babbling.model.training.epochs).arg(n_seeds);
  md += "| method | grid error (mm) | within-run sd (mm) | mean stimulation | vs ours | zero-u solutions | "
        "unsettled reaches | dataset zero-u | error at 300 (mm) | paper error (mm) | paper stimulation | "
        "paper zero-u |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  QString csv = "method,runs,error_mean_mm,error_sd_over_seeds_mm,within_run_sd_mm,stimulation_mean,"
                "stimulation_sd,stimulation_vs_ours,zero_component_solutions,grid_targets,"
                "dataset_zero_component,samples,error_at_300_mm,failed_reaches,failed_samples\n";
  QJsonArray summary_json;
  for (const MethodSummary& s : summary) {
    const MethodDescription& d = describeMethod(s.method);
    const PaperValues pv = paperValues(s.method);
    const double ratio = ours && s.runs ? s.stim_mean() / ours->stim_mean() : NAN;
    md += QString("| %1 | %2 | %3 | %4 | %5 | %6 of %7 | %14 | %8 of %9 | %10 | %11 | %12 | %13 |\n")
              .arg(QString::fromStdString(d.label)).arg(pm(s.error, 2)).arg(mean(s.within_sd), 0, 'f', 2)
              .arg(pm(s.stimulation, 3)).arg(std::isnan(ratio) ? "-" : QString("%1x").arg(ratio, 0, 'f', 2))
              .arg(mean(s.zero), 0, 'f', 1).arg(s.grid_targets).arg(mean(s.dataset_zero), 0, 'f', 0)
              .arg(s.samples).arg(s.error_300.empty() ? "-" : pm(s.error_300, 2))
              .arg(pv.error_mm).arg(pv.stimulation).arg(pv.zero_solutions)
              .arg(static_cast<double>(s.failed_reaches) / std::max(1, s.runs), 0, 'f', 1);
    csv += QString("%1,%2,%3,%4,%5,%6,%7,%8,%9,%10,%11,%12,%13,%14,%15\n")
               .arg(QString::fromStdString(d.name)).arg(s.runs).arg(s.error_mean()).arg(sd(s.error))
               .arg(mean(s.within_sd)).arg(s.stim_mean()).arg(sd(s.stimulation)).arg(ratio)
               .arg(mean(s.zero)).arg(s.grid_targets).arg(mean(s.dataset_zero)).arg(s.samples)
               .arg(s.error_300.empty() ? NAN : mean(s.error_300)).arg(s.failed_reaches).arg(s.failed_samples);
    auto arr = [](const std::vector<double>& v) {
      QJsonArray a;
      for (double x : v) a.append(x);
      return a;
    };
    summary_json.append(QJsonObject{
        {"method", QString::fromStdString(d.name)}, {"label", QString::fromStdString(d.label)},
        {"runs", s.runs}, {"error_mm", arr(s.error)}, {"within_run_sd_mm", arr(s.within_sd)},
        {"mean_stimulation", arr(s.stimulation)}, {"zero_component_solutions", arr(s.zero)},
        {"dataset_zero_component", arr(s.dataset_zero)}, {"error_at_300_mm", arr(s.error_300)},
        {"grid_targets", s.grid_targets}, {"samples", s.samples},
        {"failed_reaches", s.failed_reaches}, {"failed_samples", s.failed_samples},
        {"paper", QJsonObject{{"error_mm", pv.error_mm}, {"stimulation", pv.stimulation},
                              {"zero_component_solutions", pv.zero_solutions},
                              {"dataset_zero_component", pv.dataset_zero}}}});
  }
  md += "\nPaper (Sec. V-A): ours 1.6 +- 1.1 mm after 1200 samples; weighted regression ~6x less accurate "
        "with ~2x the stimulation; distal teacher ~4x the stimulation; uniform babbling 87.8 +- 48.3 mm; "
        "lambda = 0 12 mm, the lowest stimulation, 30 of 36 solutions with a zero component (lambda = 1: "
        "none); dataset 910 (lambda = 0) vs 133 (lambda = 1) of 1200 samples with a zero component. "
        "A component counts as zero below 1e-3. Grid errors include the reaches that did not settle within "
        "the settle timeout (hand position at the timeout); 'unsettled reaches' counts them (mean per run).\n\n"
        "## The paper's claims on these runs\n\n";
  QJsonArray checks_json;
  for (const Check& c : checks) {
    md += QString("- %1 %2: %3\n").arg(c.holds ? "[holds]" : "[DOES NOT HOLD]").arg(c.claim).arg(c.detail);
    checks_json.append(QJsonObject{{"claim", c.claim}, {"holds", c.holds}, {"detail", c.detail}});
  }
  md += QString("\nWall time %1 s for %2 runs on %3 worker thread(s) (sum of run times %4 s, speed-up %5x).\n")
            .arg(wall_s, 0, 'f', 0).arg(queue.size()).arg(jobs).arg(serial_s, 0, 'f', 0)
            .arg(serial_s / std::max(wall_s, 1e-9), 0, 'f', 2);
  QJsonArray runs_json, curve_rows;
  QString curve_csv = "method,seed,samples,mean_error_mm,sd_error_mm,max_error_mm,mean_stimulation,zero_component_solutions\n";
  for (size_t i = 0; i < queue.size(); ++i) {
    const RunResult& r = results[i];
    QJsonArray curve;
    for (const CurvePoint& c : r.curve) {
      QJsonObject o = summaryJson(c.grid);
      o.insert("samples", c.samples);
      curve.append(o);
      curve_csv += QString("%1,%2,%3,%4,%5,%6,%7,%8\n").arg(QString::fromStdString(describeMethod(queue[i].method).name))
                       .arg(queue[i].project.seed).arg(c.samples).arg(c.grid.mean_error_mm).arg(c.grid.sd_error_mm)
                       .arg(c.grid.max_error_mm).arg(c.grid.mean_stimulation).arg(c.grid.zero_component_count);
    }
    runs_json.append(QJsonObject{
        {"method", QString::fromStdString(describeMethod(queue[i].method).name)},
        {"seed", static_cast<double>(queue[i].project.seed)}, {"dir", queue[i].rel_dir},
        {"ok", r.ok}, {"failure", QString::fromStdString(errors[i])}, {"samples", r.samples},
        {"failed_samples", r.failed_samples}, {"usable_samples", r.usable_samples},
        {"dataset_zero_component", r.dataset_zero_component}, {"grid", summaryJson(r.final_grid)},
        {"error_vs_samples", curve},
        {"timing", QJsonObject{{"wall_s", r.wall_s}, {"simulation_s", r.simulate_s},
                               {"training_s", r.train_s}, {"policy_s", r.policy_s},
                               {"evaluation_s", r.evaluation_s}}}});
  }
  QJsonArray method_names, seed_values;
  for (Method m : methods) method_names.append(QString::fromStdString(describeMethod(m).name));
  for (std::uint64_t s : seeds) seed_values.append(static_cast<double>(s));
  const QJsonObject report{
      {"format", "equilibria-compare"}, {"project", QString::fromStdString(base.name)},
      {"project_file", QFileInfo(QString::fromStdString(file)).absoluteFilePath()},
      {"samples", base.babbling.samples}, {"methods", method_names}, {"seeds", seed_values},
      {"evaluate_every", base.evaluation.evaluate_every},
      {"jobs", jobs}, {"wall_s", wall_s}, {"sum_of_run_s", serial_s},
      {"summary", summary_json}, {"checks", checks_json}, {"runs", runs_json}};
  writeText(dir + "/compare.json", QJsonDocument(report).toJson());
  writeText(dir + "/summary.md", md);
  writeText(dir + "/summary.csv", csv);
  writeText(dir + "/error_vs_samples.csv", curve_csv);
  std::printf("%s", md.toStdString().c_str());
  std::printf("\nfiles: %s/{compare.json,summary.md,summary.csv,error_vs_samples.csv,runs/}\n", out.c_str());
  bool all_ok = true;
  for (const std::string& e : errors) all_ok = all_ok && e.empty();
  return all_ok ? 0 : 1;
}

}  // namespace eq::cli
