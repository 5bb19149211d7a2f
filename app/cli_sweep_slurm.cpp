#include "app/cli_sweep_slurm.h"

#include <QDir>
#include <QFile>
#include <QProcess>
#include <cstdio>

#include "app/cli.h"
#include "app/run_files.h"

namespace eq::cli {
namespace {

/// Single-quoted for bash.
QString shellQuoted(const QString& s) {
  QString q = s;
  q.replace("'", "'\\''");
  return "'" + q + "'";
}

}  // namespace

SlurmOptions slurmOptionsFromArgs(const std::vector<std::string>& args) {
  SlurmOptions o;
  o.partition = optionValue(args, "--partition");
  if (!optionValue(args, "--time").empty()) o.time = optionValue(args, "--time");
  if (!optionValue(args, "--mem").empty()) o.mem = optionValue(args, "--mem");
  const std::string cpus = optionValue(args, "--cpus-per-task");
  if (!cpus.empty()) {
    bool ok = false;
    o.cpus_per_task = QString::fromStdString(cpus).toInt(&ok);
    if (!ok || o.cpus_per_task < 1)
      throw UsageError("--cpus-per-task: '" + cpus + "' is not an integer >= 1");
  }
  o.extra = optionValues(args, "--sbatch-arg");
  o.dry_run = hasFlag(args, "--dry-run");
  return o;
}

std::string arraySpec(const std::vector<int>& indices) {
  std::string spec;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!spec.empty()) spec += ",";
    spec += std::to_string(indices[i]);
    if (j > i) spec += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return spec;
}

QString sbatchScript(const SweepPlan& plan, const QString& dir, const SlurmOptions& options) {
  QString s = "#!/bin/bash\n";
  s += QString(
           "# Equilibria sweep, %1 runs of %2\n"
           "# (written by 'equilibria sweep --backend slurm'): one array task per run;\n"
           "# a task sent again resumes its run from the run's journal.\n")
           .arg(plan.runs.size())
           .arg(QString::fromStdString(plan.project_name));
  s += "#SBATCH --job-name=eq-sweep\n";
  s += QString("#SBATCH --array=0-%1\n").arg(plan.runs.size() - 1);
  if (!options.partition.empty())
    s += QString("#SBATCH --partition=%1\n").arg(QString::fromStdString(options.partition));
  s += QString("#SBATCH --time=%1\n").arg(QString::fromStdString(options.time));
  s += QString("#SBATCH --cpus-per-task=%1\n").arg(options.cpus_per_task);
  s += QString("#SBATCH --mem=%1\n").arg(QString::fromStdString(options.mem));
  s += QString("#SBATCH --output=%1/slurm/%A_%a.out\n").arg(dir);
  for (const std::string& e : options.extra) s += "#SBATCH " + QString::fromStdString(e) + "\n";
  // exec: Slurm's SIGTERM (scancel, time limit) reaches the run, which saves its journal
  s += QString("exec %1 sweep-task %2 --index \"$SLURM_ARRAY_TASK_ID\"\n")
           .arg(shellQuoted(QString::fromStdString(plan.executable)), shellQuoted(dir));
  return s;
}

int submitToSlurm(SweepPlan& plan, const QString& dir, const std::vector<int>& todo,
                  const SlurmOptions& options) {
  QDir().mkpath(dir + "/slurm");
  writeTextFile(dir + "/sweep.sbatch", sbatchScript(plan, dir, options));
  const std::string array = arraySpec(todo);
  if (options.dry_run) {
    std::printf("%s", sbatchScript(plan, dir, options).toStdString().c_str());
    std::fprintf(stderr,
                 "sweep: wrote %s/sweep.sbatch (dry run); submit with: sbatch "
                 "--array=%s %s/sweep.sbatch\n",
                 dir.toStdString().c_str(), array.c_str(), dir.toStdString().c_str());
    return 0;
  }
  QProcess sbatch;
  sbatch.start("sbatch",
               {"--parsable", "--array=" + QString::fromStdString(array), dir + "/sweep.sbatch"});
  if (!sbatch.waitForStarted(10000)) {
    std::fprintf(stderr,
                 "sweep: cannot run sbatch (%s): is Slurm installed here? "
                 "(scripts/slurm-start.sh starts a one-machine cluster)\n",
                 sbatch.errorString().toStdString().c_str());
    return 1;
  }
  sbatch.waitForFinished(60000);
  const QString out = QString::fromUtf8(sbatch.readAllStandardOutput()).trimmed();
  if (sbatch.exitStatus() != QProcess::NormalExit || sbatch.exitCode() != 0 || out.isEmpty()) {
    std::fprintf(stderr, "sweep: sbatch failed (exit %d): %s\n", sbatch.exitCode(),
                 QString::fromUtf8(sbatch.readAllStandardError()).trimmed().toStdString().c_str());
    return 1;
  }
  const std::string job_id = out.split(';').front().toStdString();  // "JOBID[;CLUSTER]"
  plan.submissions.push_back({job_id, array});
  std::printf("%s\n", job_id.c_str());
  std::fprintf(stderr,
               "sweep: submitted job %s (array %s, %zu task(s)); follow it with "
               "'equilibria sweep-status %s'\n",
               job_id.c_str(), array.c_str(), todo.size(), dir.toStdString().c_str());
  return 0;
}

}  // namespace eq::cli
