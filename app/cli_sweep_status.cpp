// `equilibria sweep-status DIR` and `equilibria collect DIR`: the state of every run of a sweep,
// and one summary over its finished runs: per setting the compare tables and figures (mean +- sd
// over seeds, app/compare_report.cpp), runs.csv with one row per run, and the failed runs.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <cstdio>
#include <map>

#include "app/cli.h"
#include "app/cli_sweep_plan.h"
#include "app/compare_report.h"
#include "app/figures/figures.h"
#include "app/run_files.h"
#include "core/learn/baselines.h"
#include "core/project/project.h"

namespace eq::cli {

const CommandSpec kSweepStatusCommand{
    "sweep-status",     "DIR", 1, 1, "done / running / failed / not started per run of a sweep",
    sweepStatusCommand, false, {}};

const CommandSpec kCollectCommand{
    "collect",
    "DIR",
    1,
    1,
    "tables, figures and runs.csv of a (partial) sweep",
    collectCommand,
    true,
    {{"--out", "SUMMARY_DIR", "where to write them (default DIR/collect)"}}};
namespace {

std::string directoryArg(const std::vector<std::string>& args, const char* usage) {
  const std::string dir = positional(args, {"--out"});
  if (dir.empty()) throw UsageError(usage);
  return dir;
}

/// A finished run as compare_report sees it: its report.json in the shape of a compare.json run
/// (compareRunFromJson parses it), with the dataset counts from dataset.csv.
CompareRun compareRunOf(const QString& dir, const SweepRun& run, const QString& rel_dir) {
  const QString run_dir = dir + "/" + run.dir();
  const QJsonObject report = figures::readJson(run_dir + "/report.json");
  const figures::CsvTable dataset = figures::readCsv(run_dir + "/dataset.csv");
  const int m = figures::controlCount(dataset, "u");
  const double zero_threshold = ReachSummary{}.zero_threshold;
  int usable = 0, zero = 0;
  const int usable_col = dataset.col("usable");
  for (const std::vector<double>& row : dataset.rows) {
    if (usable_col < 0 || row[usable_col] == 0) continue;
    ++usable;
    bool has_zero = false;
    for (int i = 0; i < m; ++i)
      has_zero = has_zero || row[dataset.col(QString("u%1").arg(i + 1))] < zero_threshold;
    zero += has_zero ? 1 : 0;
  }
  const QJsonObject timing = report.value("timing").toObject();
  const QJsonObject as_compare{
      {"method", QString::fromStdString(run.method)},
      {"seed", static_cast<double>(run.seed)},
      {"dir", rel_dir},
      {"ok", report.value("status").toString() == "ok"},
      {"failure", report.value("message")},
      {"samples", report.value("samples")},
      {"failed_samples", report.value("failed_samples")},
      {"usable_samples", usable},
      {"dataset_zero_component", zero},
      {"grid", report.value("grid")},
      {"error_vs_samples", report.value("error_vs_samples")},
      {"timing", QJsonObject{{"wall_s", timing.value("total_s")},
                             {"simulation_s", timing.value("simulation_s")},
                             {"training_s", timing.value("training_s")},
                             {"policy_s", timing.value("policy_s")},
                             {"evaluation_s", timing.value("evaluation_s")}}}};
  return compareRunFromJson(as_compare);
}

QString csvField(QString s) {
  if (s.contains(',') || s.contains('"') || s.contains('\n'))
    s = '"' + s.replace('"', "\"\"") + '"';
  return s;
}

}  // namespace

int sweepStatusCommand(const std::vector<std::string>& args) {
  const QString dir =
      QString::fromStdString(directoryArg(args, "usage: equilibria sweep-status DIR"));
  const SweepPlan plan = loadSweepPlan(dir);
  const std::vector<std::string> queue = slurmQueueStates(plan);
  std::map<RunState, int> count;
  std::printf("%-5s %-32s %-11s %s\n", "index", "run", "state", "setting / message");
  for (const SweepRun& r : plan.runs) {
    const RunStatus s = readRunStatus(dir, r, queue[r.index]);
    ++count[s.state];
    QString detail = r.settingLabel();
    if (!s.message.empty())
      detail += (detail.isEmpty() ? "" : " | ") + QString::fromStdString(s.message);
    std::printf("%-5d %-32s %-11s %s\n", r.index, r.id.c_str(), runStateName(s.state),
                detail.toStdString().c_str());
  }
  std::printf("\n%zu runs: %d done, %d running, %d queued, %d failed, %d not started\n",
              plan.runs.size(), count[RunState::Done], count[RunState::Running],
              count[RunState::Queued], count[RunState::Failed], count[RunState::NotStarted]);
  return 0;
}

int collectCommand(const std::vector<std::string>& args) {
  const QString dir = QString::fromStdString(
      directoryArg(args, "usage: equilibria collect DIR [--out SUMMARY_DIR]"));
  const SweepPlan plan = loadSweepPlan(dir);
  const QString out = optionValue(args, "--out").empty()
                          ? dir + "/collect"
                          : QString::fromStdString(optionValue(args, "--out"));
  if (!QDir().mkpath(out)) throw UsageError("--out: cannot create " + out.toStdString());
  const std::vector<std::string> queue = slurmQueueStates(plan);

  // one row per run (no timings: two sweeps of the same settings give the same file)
  QString csv = "index,id,method,seed";
  for (const SweepAxis& a : plan.axes) csv += "," + csvField(QString::fromStdString(a.key));
  csv +=
      ",state,samples,failed_samples,grid_mean_error_mm,grid_sd_error_mm,grid_median_error_mm,"
      "grid_max_error_mm,grid_mean_stimulation,grid_zero_component_solutions,grid_unsettled,"
      "message\n";
  std::vector<RunStatus> status;
  QStringList missing, failed;
  QJsonArray failed_json;
  for (const SweepRun& r : plan.runs) {
    status.push_back(readRunStatus(dir, r, queue[r.index]));
    const RunStatus& s = status.back();
    csv += QString("%1,%2,%3,%4")
               .arg(r.index)
               .arg(QString::fromStdString(r.id))
               .arg(QString::fromStdString(r.method))
               .arg(r.seed);
    for (const auto& kv : r.setting) csv += "," + csvField(QString::fromStdString(kv.second));
    csv += "," + QString(runStateName(s.state));
    if (s.state == RunState::Done) {
      const QJsonObject report = figures::readJson(dir + "/" + r.dir() + "/report.json");
      const QJsonObject g = report.value("grid").toObject();
      csv += QString(",%1,%2,%3,%4,%5,%6,%7,%8,%9,")
                 .arg(report.value("samples").toInt())
                 .arg(report.value("failed_samples").toInt())
                 .arg(g.value("mean_error_mm").toDouble(), 0, 'g', 17)
                 .arg(g.value("sd_error_mm").toDouble(), 0, 'g', 17)
                 .arg(g.value("median_error_mm").toDouble(), 0, 'g', 17)
                 .arg(g.value("max_error_mm").toDouble(), 0, 'g', 17)
                 .arg(g.value("mean_stimulation").toDouble(), 0, 'g', 17)
                 .arg(g.value("solutions_with_zero_component").toInt())
                 .arg(g.value("failed").toInt());
    } else {
      csv += ",,,,,,,,,," + csvField(QString::fromStdString(s.message));
      const QString line = QString("%1 (%2%3%4)")
                               .arg(QString::fromStdString(r.id))
                               .arg(r.settingLabel())
                               .arg(r.setting.empty() ? "" : ", ")
                               .arg(runStateName(s.state));
      if (s.state == RunState::Failed) {
        failed << line + ": " + QString::fromStdString(s.message);
        failed_json.append(QJsonObject{{"id", QString::fromStdString(r.id)},
                                       {"message", QString::fromStdString(s.message)}});
      } else {
        missing << line;
      }
    }
    csv += "\n";
  }
  writeTextFile(out + "/runs.csv", csv);

  // per setting (all axes but method and seed): the compare report and its figures
  std::vector<QString> labels;
  std::map<QString, std::vector<int>> by_setting;
  for (const SweepRun& r : plan.runs) {
    if (!by_setting.count(r.settingLabel())) labels.push_back(r.settingLabel());
    by_setting[r.settingLabel()].push_back(r.index);
  }
  std::vector<Method> methods;
  for (const std::string& m : plan.methods) methods.push_back(parseMethod(m));
  int done = 0;
  for (const RunStatus& s : status) done += s.state == RunState::Done ? 1 : 0;
  QString md = QString(
                   "# Sweep: %1\n\n%2 of %3 runs finished (%4 setting(s) x %5 method(s) x %6 "
                   "seed(s)); %7 failed, %8 not finished. One row per run: runs.csv.\n\n")
                   .arg(QString::fromStdString(plan.project_name))
                   .arg(done)
                   .arg(plan.runs.size())
                   .arg(labels.size())
                   .arg(plan.methods.size())
                   .arg(plan.seeds.size())
                   .arg(failed.size())
                   .arg(missing.size());
  if (!failed.isEmpty()) md += "## Failed runs\n\n- " + failed.join("\n- ") + "\n\n";
  if (!missing.isEmpty())
    md += "## Missing runs (not finished yet)\n\n- " + missing.join("\n- ") + "\n\n";
  QJsonArray settings_json;
  for (size_t k = 0; k < labels.size(); ++k) {
    const QString sub = QString("setting-%1").arg(k + 1);
    std::vector<CompareRun> runs;
    for (int i : by_setting[labels[k]])
      if (status[i].state == RunState::Done)
        runs.push_back(compareRunOf(dir, plan.runs[i], "../../" + plan.runs[i].dir()));
    settings_json.append(QJsonObject{
        {"setting", labels[k]}, {"dir", sub}, {"finished_runs", static_cast<int>(runs.size())}});
    md += QString("## Setting %1: %2\n\n")
              .arg(k + 1)
              .arg(labels[k].isEmpty() ? "(as in the project)" : labels[k]);
    if (runs.empty()) {
      md += "No finished run yet.\n\n";
      continue;
    }
    const SweepRun& first = plan.runs[by_setting[labels[k]].front()];
    const Project base = loadProject((dir + "/" + first.dir() + "/project.json").toStdString());
    std::vector<std::string> overrides = plan.common_overrides;
    for (const auto& [key, value] : first.setting) overrides.push_back(key + "=" + value);
    QDir().mkpath(out + "/" + sub);
    double runs_wall_s = 0.0;  // one process per run: the report's "wall time" is their sum
    for (const CompareRun& r : runs) runs_wall_s += r.wall_s;
    const CompareSetup setup{plan.project_file, base,     methods, plan.seeds, 1,
                             runs_wall_s,       overrides};
    const QString table = writeCompareReport(out + "/" + sub, setup, runs);
    md += QString("Files: %1/ (compare.json, summary.csv, figures/)\n\n").arg(sub) +
          table.mid(table.indexOf('\n') + 1) + "\n";
    figures::FigureWriter writer(out + "/" + sub + "/figures");
    QDir().mkpath(out + "/" + sub + "/figures");
    figures::compareFigures({out + "/" + sub, figures::readJson(out + "/" + sub + "/compare.json")},
                            writer);
    writer.writeIndex(QString("Sweep %1, %2")
                          .arg(QString::fromStdString(plan.project_name))
                          .arg(labels[k].isEmpty() ? "as in the project" : labels[k]));
  }
  // the runs' manifests, recorded in the sweep's own (DIR/manifest.json)
  const SweepManifestSummary manifests = writeSweepManifestOf(plan, dir, status);
  md += QString(
            "## Manifests\n\n%1 of %2 finished runs have a manifest.json (`equilibria verify "
            "%3/runs/<id>` re-runs one); recorded with their hashes in %3/manifest.json.%4\n")
            .arg(manifests.covered)
            .arg(done)
            .arg(dir)
            .arg(manifests.missing.isEmpty()
                     ? QString()
                     : " Finished without a manifest: " + manifests.missing.join(", ") + ".");
  writeTextFile(out + "/summary.md", md);
  writeTextFile(
      out + "/collect.json",
      QJsonDocument(
          QJsonObject{{"format", "equilibria-sweep-collect"},
                      {"runs", static_cast<int>(plan.runs.size())},
                      {"finished", done},
                      {"failed", failed_json},
                      {"missing", static_cast<int>(missing.size())},
                      {"settings", settings_json},
                      {"manifests", QJsonObject{{"file", dir + "/manifest.json"},
                                                {"covered", manifests.covered},
                                                {"finished_without",
                                                 QJsonArray::fromStringList(manifests.missing)}}}})
          .toJson());
  std::printf("%s", md.toStdString().c_str());
  std::printf("files: %s/{summary.md,runs.csv,collect.json,setting-*/}\n",
              out.toStdString().c_str());
  std::printf("manifests: %d of %d finished runs covered, in %s/manifest.json\n", manifests.covered,
              done, dir.toStdString().c_str());
  if (done < static_cast<int>(plan.runs.size()))
    std::fprintf(stderr,
                 "collect: %zu of %zu runs are missing or failed (listed above); the "
                 "summary covers the %d finished\n",
                 plan.runs.size() - done, plan.runs.size(), done);
  return 0;
}

}  // namespace eq::cli
