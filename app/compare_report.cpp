#include "app/compare_report.h"

#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/eval/paper_results.h"

namespace eq::cli {
namespace {

/// The paper's numbers for a method (Sec. V-A, Fig. 6), as text for the table.
struct PaperValues {
  QString error_mm;
  QString stimulation;
  QString zero_solutions;
  QString dataset_zero;
};
QString ofGrid(int n) { return QString("%1 of %2").arg(n).arg(paper::kGridTargets); }
QString ofBudget(int n) { return QString("%1 of %2").arg(n).arg(paper::kBudgetSamples); }
PaperValues paperValues(Method m) {
  switch (m) {
    case Method::Ours:
      return {QString("%1 +- %2").arg(paper::kGridMeanErrorMm).arg(paper::kGridSdErrorMm),
              "1x (reference)", ofGrid(paper::kGridZeroComponentSolutions),
              ofBudget(paper::kOursDatasetZeroSamples)};
    case Method::DistalTeacher:
      return {"> ours (Fig. 6)", "~4x ours", "-", "-"};
    case Method::DistalReachedOnly:
      return {"-", "-", "-", "-"};
    case Method::WeightedInverse:
      return {"~6x ours", "~2x ours", "-", "-"};
    case Method::UniformBabbling:
      return {QString("%1 +- %2").arg(paper::kUniformMeanErrorMm).arg(paper::kUniformSdErrorMm),
              "-", "-", "-"};
    case Method::Lambda0:
      return {QString::number(paper::kLambda0MeanErrorMm), "lowest",
              ofGrid(paper::kLambda0ZeroComponentSolutions),
              ofBudget(paper::kLambda0DatasetZeroSamples)};
    case Method::NoNoise:
      return {"-", "-", "-", "-"};
  }
  return {"-", "-", "-", "-"};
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
  std::vector<std::uint64_t> seeds;  // of the runs below, in order
  std::vector<double> error, within_sd, stimulation, zero, dataset_zero, error_300;
  int grid_targets{0}, samples{0}, failed_reaches{0}, failed_samples{0};
  double error_mean() const { return mean(error); }
  double stim_mean() const { return mean(stimulation); }
};

QString pm(const std::vector<double>& v, int digits) {
  if (v.empty()) return "-";
  return QString("%1 +- %2").arg(mean(v), 0, 'f', digits).arg(sd(v), 0, 'f', digits);
}

QString seedList(const std::vector<std::uint64_t>& seeds) {
  QStringList s;
  for (std::uint64_t v : seeds) s << QString::number(v);
  return s.join(',');
}

}  // namespace

QJsonObject reachSummaryJson(const ReachSummary& s) {
  return {{"count", s.count},
          {"failed", s.failed},
          {"mean_error_mm", s.mean_error_mm},
          {"sd_error_mm", s.sd_error_mm},
          {"median_error_mm", s.median_error_mm},
          {"max_error_mm", s.max_error_mm},
          {"mean_stimulation", s.mean_stimulation},
          {"solutions_with_zero_component", s.zero_component_count}};
}

namespace {
ReachSummary reachSummaryFromJson(const QJsonObject& o) {
  ReachSummary s;
  s.count = o.value("count").toInt();
  s.failed = o.value("failed").toInt();
  s.mean_error_mm = o.value("mean_error_mm").toDouble();
  s.sd_error_mm = o.value("sd_error_mm").toDouble();
  s.median_error_mm = o.value("median_error_mm").toDouble();
  s.max_error_mm = o.value("max_error_mm").toDouble();
  s.mean_stimulation = o.value("mean_stimulation").toDouble();
  s.zero_component_count = o.value("solutions_with_zero_component").toInt();
  return s;
}
}  // namespace

CompareRun compareRunFromJson(const QJsonObject& o) {
  CompareRun r;
  r.method = parseMethod(o.value("method").toString().toStdString());
  r.seed = static_cast<std::uint64_t>(o.value("seed").toDouble());
  r.dir = o.value("dir").toString();
  r.ok = o.value("ok").toBool();
  r.failure = o.value("failure").toString().toStdString();
  r.samples = o.value("samples").toInt();
  r.failed_samples = o.value("failed_samples").toInt();
  r.usable_samples = o.value("usable_samples").toInt();
  r.dataset_zero_component = o.value("dataset_zero_component").toInt();
  r.final_grid = reachSummaryFromJson(o.value("grid").toObject());
  for (const QJsonValue& c : o.value("error_vs_samples").toArray())
    r.curve.push_back({c.toObject().value("samples").toInt(), reachSummaryFromJson(c.toObject())});
  const QJsonObject t = o.value("timing").toObject();
  r.wall_s = t.value("wall_s").toDouble();
  r.cpu_s = t.value("cpu_s").toDouble();
  r.simulate_s = t.value("simulation_s").toDouble();
  r.train_s = t.value("training_s").toDouble();
  r.policy_s = t.value("policy_s").toDouble();
  r.evaluation_s = t.value("evaluation_s").toDouble();
  return r;
}

std::vector<CompareRun> compareRunsFromJson(const QJsonObject& report) {
  std::vector<CompareRun> runs;
  for (const QJsonValue& v : report.value("runs").toArray())
    runs.push_back(compareRunFromJson(v.toObject()));
  return runs;
}

QJsonObject compareRunJson(const CompareRun& r) {
  QJsonArray curve;
  for (const CurvePoint& c : r.curve) {
    QJsonObject o = reachSummaryJson(c.grid);
    o.insert("samples", c.samples);
    curve.append(o);
  }
  return QJsonObject{{"method", QString::fromStdString(describeMethod(r.method).name)},
                     {"seed", static_cast<double>(r.seed)},
                     {"dir", r.dir},
                     {"ok", r.ok},
                     {"failure", QString::fromStdString(r.failure)},
                     {"samples", r.samples},
                     {"failed_samples", r.failed_samples},
                     {"usable_samples", r.usable_samples},
                     {"dataset_zero_component", r.dataset_zero_component},
                     {"grid", reachSummaryJson(r.final_grid)},
                     {"error_vs_samples", curve},
                     {"timing", QJsonObject{{"wall_s", r.wall_s},
                                            {"cpu_s", r.cpu_s},
                                            {"simulation_s", r.simulate_s},
                                            {"training_s", r.train_s},
                                            {"policy_s", r.policy_s},
                                            {"evaluation_s", r.evaluation_s}}}};
}

QString writeCompareReport(const QString& dir, const CompareSetup& setup,
                           const std::vector<CompareRun>& runs) {
  double serial_s = 0.0, cpu_s = 0.0, longest_cpu_s = 0.0;
  for (const CompareRun& r : runs)
    serial_s += r.wall_s, cpu_s += r.cpu_s, longest_cpu_s = std::max(longest_cpu_s, r.cpu_s);
  // aggregate per method, in the order asked for
  std::vector<MethodSummary> summary;
  for (Method m : setup.methods) {
    MethodSummary ms;
    ms.method = m;
    for (const CompareRun& r : runs) {
      if (r.method != m || !r.ok) continue;
      ++ms.runs;
      ms.seeds.push_back(r.seed);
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
      // paired by seed: in how many seeds ours was the more accurate
      int wins = 0, pairs = 0;
      for (size_t i = 0; i < s.seeds.size(); ++i)
        for (size_t j = 0; j < ours->seeds.size(); ++j)
          if (s.seeds[i] == ours->seeds[j]) ++pairs, wins += ours->error[j] < s.error[i] ? 1 : 0;
      others << QString("%1 %2 (ours better in %3 of %4 seeds)")
                    .arg(QString::fromStdString(describeMethod(s.method).name))
                    .arg(s.error_mean(), 0, 'f', 2)
                    .arg(wins)
                    .arg(pairs);
    }
    if (!others.isEmpty())
      checks.push_back({"ours is the most accurate", best,
                        QString("ours %1 mm; %2 mm").arg(e, 0, 'f', 2).arg(others.join(", "))});
    for (Method m : {Method::DistalTeacher, Method::WeightedInverse})
      if (const MethodSummary* s = find(m))
        checks.push_back({QString("ours uses less stimulation than %1")
                              .arg(QString::fromStdString(describeMethod(m).label)),
                          u < s->stim_mean(),
                          QString("mean u %1 vs %2 (%3x; paper %4)")
                              .arg(u, 0, 'f', 3)
                              .arg(s->stim_mean(), 0, 'f', 3)
                              .arg(s->stim_mean() / u, 0, 'f', 2)
                              .arg(paperValues(m).stimulation)});
    if (const MethodSummary* s = find(Method::UniformBabbling))
      checks.push_back({"uniform babbling is far worse (> 10x ours)", s->error_mean() > 10 * e,
                        QString("%1 mm vs %2 mm (paper %3 vs %4)")
                            .arg(s->error_mean(), 0, 'f', 1)
                            .arg(e, 0, 'f', 2)
                            .arg(paper::kUniformMeanErrorMm)
                            .arg(paper::kGridMeanErrorMm)});
    if (const MethodSummary* s = find(Method::Lambda0)) {
      checks.push_back({"lambda = 0 is clearly worse than lambda = 1 (> 2x the error)",
                        s->error_mean() > 2 * e,
                        QString("%1 mm vs %2 mm (paper %3 vs %4)")
                            .arg(s->error_mean(), 0, 'f', 2)
                            .arg(e, 0, 'f', 2)
                            .arg(paper::kLambda0MeanErrorMm)
                            .arg(paper::kGridMeanErrorMm)});
      checks.push_back({"lambda = 0 has more zero-stimulation solutions than lambda = 1",
                        mean(s->zero) > mean(ours->zero),
                        QString("%1 vs %2 of %3 (paper %4 vs %5 of %6)")
                            .arg(mean(s->zero), 0, 'f', 1)
                            .arg(mean(ours->zero), 0, 'f', 1)
                            .arg(ours->grid_targets)
                            .arg(paper::kLambda0ZeroComponentSolutions)
                            .arg(paper::kGridZeroComponentSolutions)
                            .arg(paper::kGridTargets)});
      checks.push_back(
          {"lambda = 0 has the lowest mean stimulation",
           [&] {
             for (const MethodSummary& o : summary)
               if (o.runs > 0 && &o != s && o.stim_mean() <= s->stim_mean()) return false;
             return true;
           }(),
           QString("mean u %1 (ours %2)").arg(s->stim_mean(), 0, 'f', 3).arg(u, 0, 'f', 3)});
    }
    if (!ours->error_300.empty()) {
      bool lower = true;
      int compared = 0;
      QStringList detail;
      for (const MethodSummary& s : summary)
        if (&s != ours && s.runs > 0 && s.method != Method::NoNoise) {
          lower = lower && mean(ours->error_300) < s.error_mean();
          ++compared;
          // paired by seed (the 300-sample errors are in the order of ours->seeds)
          int wins = 0, pairs = 0;
          for (size_t i = 0; i < s.seeds.size(); ++i)
            for (size_t j = 0; j < ours->seeds.size() && j < ours->error_300.size(); ++j)
              if (s.seeds[i] == ours->seeds[j])
                ++pairs, wins += ours->error_300[j] < s.error[i] ? 1 : 0;
          detail << QString("%1 %2 mm (in %3 of %4 seeds)")
                        .arg(QString::fromStdString(describeMethod(s.method).name))
                        .arg(s.error_mean(), 0, 'f', 2)
                        .arg(wins)
                        .arg(pairs);
        }
      if (compared)
        checks.push_back(
            {"ours after 300 samples beats the others after the full budget (on the means)", lower,
             QString("ours at 300: %1 mm; %2")
                 .arg(mean(ours->error_300), 0, 'f', 2)
                 .arg(detail.join(", "))});
    }
  }

  // table (markdown), CSV and JSON
  const int n_seeds = static_cast<int>(setup.seeds.size());
  QString md =
      QString(
          "# Method comparison: %1\n\n%2 samples per run, seeds %3, grid of %4 targets, "
          "network %5, %6 epochs per sample; mean +- sd over %7 seed(s).\n\n")
          .arg(QString::fromStdString(setup.base.name))
          .arg(setup.base.babbling.samples)
          .arg(seedList(setup.seeds))
          .arg(ours ? ours->grid_targets : (summary.empty() ? 0 : summary.front().grid_targets))
          .arg([&] {
            QStringList h;
            for (int s : setup.base.babbling.model.mlp.hidden_sizes) h << QString::number(s);
            return QString("%1-%2-2").arg(setup.base.babbling.policy.u0.size()).arg(h.join('-'));
          }())
          .arg(setup.base.babbling.model.training.epochs)
          .arg(n_seeds);
  md +=
      "| method | grid error (mm) | per seed (mm) | within-run sd (mm) | mean stimulation | vs "
      "ours | zero-u solutions | "
      "unsettled reaches | dataset zero-u | error at 300 (mm) | paper error (mm) | paper "
      "stimulation | "
      "paper zero-u |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  QString csv =
      "method,runs,error_mean_mm,error_sd_over_seeds_mm,within_run_sd_mm,stimulation_mean,"
      "stimulation_sd,stimulation_vs_ours,zero_component_solutions,grid_targets,"
      "dataset_zero_component,samples,error_at_300_mm,failed_reaches,failed_samples\n";
  QJsonArray summary_json;
  for (const MethodSummary& s : summary) {
    const MethodDescription& d = describeMethod(s.method);
    const PaperValues pv = paperValues(s.method);
    const double ratio = ours && s.runs ? s.stim_mean() / ours->stim_mean() : NAN;
    QStringList per_seed;
    for (double v : s.error) per_seed << QString::number(v, 'f', 2);
    md += QString(
              "| %1 | %2 | %15 | %3 | %4 | %5 | %6 of %7 | %14 | %8 of %9 | %10 | %11 | %12 | %13 "
              "|\n")
              .arg(QString::fromStdString(d.label))
              .arg(pm(s.error, 2))
              .arg(mean(s.within_sd), 0, 'f', 2)
              .arg(pm(s.stimulation, 3))
              .arg(std::isnan(ratio) ? "-" : QString("%1x").arg(ratio, 0, 'f', 2))
              .arg(mean(s.zero), 0, 'f', 1)
              .arg(s.grid_targets)
              .arg(mean(s.dataset_zero), 0, 'f', 0)
              .arg(s.samples)
              .arg(s.error_300.empty() ? "-" : pm(s.error_300, 2))
              .arg(pv.error_mm)
              .arg(pv.stimulation)
              .arg(pv.zero_solutions)
              .arg(static_cast<double>(s.failed_reaches) / std::max(1, s.runs), 0, 'f', 1)
              .arg(per_seed.join(", "));
    csv += QString("%1,%2,%3,%4,%5,%6,%7,%8,%9,%10,%11,%12,%13,%14,%15\n")
               .arg(QString::fromStdString(d.name))
               .arg(s.runs)
               .arg(s.error_mean())
               .arg(sd(s.error))
               .arg(mean(s.within_sd))
               .arg(s.stim_mean())
               .arg(sd(s.stimulation))
               .arg(ratio)
               .arg(mean(s.zero))
               .arg(s.grid_targets)
               .arg(mean(s.dataset_zero))
               .arg(s.samples)
               .arg(s.error_300.empty() ? NAN : mean(s.error_300))
               .arg(s.failed_reaches)
               .arg(s.failed_samples);
    constexpr auto arr = [](const std::vector<double>& v) { return toJsonArray(v); };
    summary_json.append(
        QJsonObject{{"method", QString::fromStdString(d.name)},
                    {"label", QString::fromStdString(d.label)},
                    {"runs", s.runs},
                    {"error_mm", arr(s.error)},
                    {"within_run_sd_mm", arr(s.within_sd)},
                    {"mean_stimulation", arr(s.stimulation)},
                    {"zero_component_solutions", arr(s.zero)},
                    {"dataset_zero_component", arr(s.dataset_zero)},
                    {"error_at_300_mm", arr(s.error_300)},
                    {"grid_targets", s.grid_targets},
                    {"samples", s.samples},
                    {"failed_reaches", s.failed_reaches},
                    {"failed_samples", s.failed_samples},
                    {"paper", QJsonObject{{"error_mm", pv.error_mm},
                                          {"stimulation", pv.stimulation},
                                          {"zero_component_solutions", pv.zero_solutions},
                                          {"dataset_zero_component", pv.dataset_zero}}}});
  }
  md += QString(
            "\nPaper (Sec. V-A): ours %1 +- %2 mm after %3 samples; weighted regression ~6x less "
            "accurate with ~2x the stimulation; distal teacher ~4x the stimulation; uniform "
            "babbling %4 +- %5 mm; lambda = 0 %6 mm, the lowest stimulation, %7 of %8 solutions "
            "with a zero component (lambda = 1: none); dataset %9 (lambda = 0) vs %10 "
            "(lambda = 1) of %3 samples with a zero component. ")
            .arg(paper::kGridMeanErrorMm)
            .arg(paper::kGridSdErrorMm)
            .arg(paper::kBudgetSamples)
            .arg(paper::kUniformMeanErrorMm)
            .arg(paper::kUniformSdErrorMm)
            .arg(paper::kLambda0MeanErrorMm)
            .arg(paper::kLambda0ZeroComponentSolutions)
            .arg(paper::kGridTargets)
            .arg(paper::kLambda0DatasetZeroSamples)
            .arg(paper::kOursDatasetZeroSamples);
  md +=
      "A component counts as zero below 1e-3. Grid errors include the reaches that did not settle "
      "within "
      "the settle timeout (hand position at the timeout); 'unsettled reaches' counts them (mean "
      "per run).\n\n"
      "## The paper's claims on these runs\n\n";
  QJsonArray checks_json;
  for (const Check& c : checks) {
    md += QString("- %1 %2: %3\n")
              .arg(c.holds ? "[holds]" : "[DOES NOT HOLD]")
              .arg(c.claim)
              .arg(c.detail);
    checks_json.append(QJsonObject{{"claim", c.claim}, {"holds", c.holds}, {"detail", c.detail}});
  }
  md += QString(
            "\nWall time %1 s for %2 runs on %3 worker thread(s); the runs' own wall times add up "
            "to %4 s.")
            .arg(setup.wall_s, 0, 'f', 0)
            .arg(runs.size())
            .arg(setup.jobs)
            .arg(serial_s, 0, 'f', 0);
  if (cpu_s > 0)  // (older reports have no CPU times)
    md += QString(
              " The runs used %1 s of CPU (longest run %2 s): on %3 otherwise idle cores about %4 "
              "s of "
              "wall time, serially about %1 s.")
              .arg(cpu_s, 0, 'f', 0)
              .arg(longest_cpu_s, 0, 'f', 0)
              .arg(setup.jobs)
              .arg(std::max(cpu_s / std::max(1, setup.jobs), longest_cpu_s), 0, 'f', 0);
  md += "\n";
  QJsonArray runs_json, curve_rows;
  QString curve_csv =
      "method,seed,samples,mean_error_mm,sd_error_mm,max_error_mm,mean_stimulation,zero_component_"
      "solutions\n";
  for (const CompareRun& r : runs) {
    for (const CurvePoint& c : r.curve)
      curve_csv += QString("%1,%2,%3,%4,%5,%6,%7,%8\n")
                       .arg(QString::fromStdString(describeMethod(r.method).name))
                       .arg(r.seed)
                       .arg(c.samples)
                       .arg(c.grid.mean_error_mm)
                       .arg(c.grid.sd_error_mm)
                       .arg(c.grid.max_error_mm)
                       .arg(c.grid.mean_stimulation)
                       .arg(c.grid.zero_component_count);
    runs_json.append(compareRunJson(r));
  }
  QJsonArray method_names, seed_values;
  for (Method m : setup.methods)
    method_names.append(QString::fromStdString(describeMethod(m).name));
  for (std::uint64_t s : setup.seeds) seed_values.append(static_cast<double>(s));
  const QJsonObject report{
      {"format", "equilibria-compare"},
      {"project", QString::fromStdString(setup.base.name)},
      {"project_file", QFileInfo(QString::fromStdString(setup.file)).absoluteFilePath()},
      {"samples", setup.base.babbling.samples},
      {"methods", method_names},
      {"seeds", seed_values},
      {"evaluate_every", setup.base.evaluation.evaluate_every},
      {"overrides", toJsonArray(setup.overrides)},
      {"jobs", setup.jobs},
      {"wall_s", setup.wall_s},
      {"sum_of_run_s", serial_s},
      {"cpu_s", cpu_s},
      {"summary", summary_json},
      {"checks", checks_json},
      {"runs", runs_json}};
  writeTextFile(dir + "/compare.json", QJsonDocument(report).toJson());
  writeTextFile(dir + "/summary.md", md);
  writeTextFile(dir + "/summary.csv", csv);
  writeTextFile(dir + "/error_vs_samples.csv", curve_csv);
  return md;
}

}  // namespace eq::cli
