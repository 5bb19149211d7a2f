// `equilibria sweep` and `equilibria sweep-task`: many runs over settings, methods and seeds,
// each an ordinary `equilibria run` in its own process and directory DIR/runs/<id>/, handed to
// a pool of local worker processes or to Slurm as a job array (app/cli_sweep_slurm.cpp).
#include <unistd.h>

#include <QCoreApplication>
#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QJsonDocument>
#include <QProcess>
#include <QSysInfo>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "app/cli.h"
#include "app/cli_sweep_plan.h"
#include "app/cli_sweep_slurm.h"
#include "core/learn/baselines.h"
#include "core/project/project.h"

namespace eq::cli {

const CommandSpec kSweepCommand{
    "sweep",
    "PROJECT|DIR",
    1,
    1,
    "many runs, one process each, here or on Slurm; DIR --resubmit-failed runs the failed and "
    "missing runs of a sweep again",
    sweepCommand,
    false,
    {{"--out", "DIR", "directory of the sweep"},
     {"--vary", "KEY=V1,V2|FROM:TO:STEP", "a setting to vary", OptionSpec::kRepeatable},
     {"--methods", "M1,M2,...", "babbling methods (see run --method)"},
     {"--seeds", "1-10", "seeds of every point"},
     {"--samples", "N", "babbling budget of every run"},
     {"--set", "KEY=VALUE", "a setting of every run", OptionSpec::kRepeatable},
     {"--backend", "local|slurm", "where the runs go (default local)"},
     {"--jobs", "J", "local runs in parallel"},
     {"--partition", "P", "slurm partition"},
     {"--time", "T", "slurm time limit per run"},
     {"--cpus-per-task", "C", "slurm CPUs per run"},
     {"--mem", "M", "slurm memory per run"},
     {"--sbatch-arg", "ARG", "extra sbatch argument", OptionSpec::kRepeatable},
     {"--executable", "FILE", "the equilibria binary the runs use"},
     {"--dry-run", nullptr, "write the plan (and the sbatch script), run nothing"},
     {"--resubmit-failed", nullptr, "with DIR: run the failed and missing runs again"}}};

const CommandSpec kSweepTaskCommand{"sweep-task",
                                    "DIR",
                                    1,
                                    1,
                                    "run (or resume) run I of a sweep (a worker's job)",
                                    sweepTaskCommand,
                                    false,
                                    {{"--index", "I", "the run's index in the sweep plan"}}};
namespace {

QString nowIso() { return QDateTime::currentDateTimeUtc().toString(Qt::ISODate); }

/// True when this build's `run` continues a run from its journal (`--resume`).
bool runSupportsResume() {
  try {
    runCommand({});
  } catch (const UsageError& e) {
    return std::string(e.what()).find("--resume") != std::string::npos;
  }
  return false;
}

/// The plan of a new sweep from the command line (runs not built yet).
SweepPlan planFromArgs(const std::vector<std::string>& args, const std::string& file) {
  SweepPlan plan;
  plan.project_file = QFileInfo(QString::fromStdString(file)).absoluteFilePath().toStdString();
  if (!optionValue(args, "--samples").empty())
    plan.common_overrides.push_back("babbling.samples=" + optionValue(args, "--samples"));
  for (const std::string& s : optionValues(args, "--set")) plan.common_overrides.push_back(s);
  for (const std::string& v : optionValues(args, "--vary")) plan.axes.push_back(parseVary(v));
  std::string method_text = optionValue(args, "--methods");
  if (method_text.empty()) method_text = "ours";
  for (const QString& name : QString::fromStdString(method_text).split(',', Qt::SkipEmptyParts)) {
    try {
      const std::string m = describeMethod(parseMethod(name.trimmed().toStdString())).name;
      if (std::find(plan.methods.begin(), plan.methods.end(), m) == plan.methods.end())
        plan.methods.push_back(m);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--methods: ") + e.what());
    }
  }
  const std::string seeds = optionValue(args, "--seeds");
  if (!seeds.empty()) {
    plan.seeds = parseSeedList(seeds);
  } else {  // the project's own seed (after --set)
    Project p = loadProject(plan.project_file);
    for (const std::string& o : plan.common_overrides) p = applyOverride(p, o, plan.project_file);
    plan.seeds = {p.seed};
  }
  return plan;
}

/// Runs `todo` with at most `jobs` worker processes (`equilibria sweep-task DIR --index I`),
/// each logging to its run directory. Returns the number of runs that failed.
int runLocal(const SweepPlan& plan, const QString& dir, const std::vector<int>& todo, int jobs) {
  struct Worker {
    int index;
    std::unique_ptr<QProcess> process;
    std::chrono::steady_clock::time_point started;
  };
  std::vector<Worker> running;
  size_t next = 0;
  int finished = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [](std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
  };
  while (next < todo.size() || !running.empty()) {
    // start workers while there are free slots
    while (static_cast<int>(running.size()) < jobs && next < todo.size()) {
      const SweepRun& run = plan.runs[todo[next++]];
      auto p = std::make_unique<QProcess>();
      const QString run_dir = dir + "/" + run.dir();
      p->setStandardOutputFile(run_dir + "/task.log", QIODevice::Append);
      p->setProcessChannelMode(QProcess::MergedChannels);
      p->start(QString::fromStdString(plan.executable),
               {"sweep-task", dir, "--index", QString::number(run.index)});
      std::fprintf(stderr, "sweep: started %s (%s)\n", run.id.c_str(),
                   run.settingLabel().toStdString().c_str());
      running.push_back({run.index, std::move(p), std::chrono::steady_clock::now()});
    }
    // reap the finished ones
    for (size_t w = 0; w < running.size();) {
      QProcess& p = *running[w].process;
      if (p.state() != QProcess::NotRunning && !p.waitForFinished(100)) {
        ++w;
        continue;
      }
      const SweepRun& run = plan.runs[running[w].index];
      const QString run_dir = dir + "/" + run.dir();
      const bool crashed =
          p.exitStatus() == QProcess::CrashExit || p.error() == QProcess::FailedToStart;
      const int code = crashed ? -1 : p.exitCode();
      // a worker that died without saying so (killed, crashed): record it for sweep-status
      QJsonObject task = readTaskState(run_dir);
      if (crashed || task.value("state").toString() != "finished") {
        task.insert("state", "finished");
        task.insert("exit_code", code);
        task.insert("finished", nowIso());
        task.insert("message",
                    crashed ? "the worker process was killed or crashed (" + p.errorString() + ")"
                            : QString("exit code %1").arg(code));
        writeTaskState(run_dir, task);
      }
      ++finished;
      if (code != 0) ++failed;
      std::fprintf(stderr, "sweep: [%d/%zu] %s %s after %.1f s%s\n", finished, todo.size(),
                   run.id.c_str(), code == 0 ? "done" : "FAILED", seconds(running[w].started),
                   code == 0 ? ""
                             : qPrintable(" (" + task.value("message").toString() +
                                          "; log: " + run_dir + "/task.log)"));
      running.erase(running.begin() + static_cast<long>(w));
    }
  }
  std::fprintf(stderr, "sweep: %zu runs in %.1f s on %d worker(s), %d failed\n", todo.size(),
               seconds(t0), jobs, failed);
  return failed;
}

}  // namespace

int sweepCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{
      "--out",           "--vary",    "--methods",    "--seeds",     "--samples",
      "--set",           "--backend", "--jobs",       "--partition", "--time",
      "--cpus-per-task", "--mem",     "--sbatch-arg", "--executable"};
  const std::string input = positional(args, value_options);
  const bool resubmit = hasFlag(args, "--resubmit-failed");
  if (input.empty() || (!resubmit && optionValue(args, "--out").empty()))
    throw UsageError(
        "usage: equilibria sweep PROJECT --out DIR [--vary key=v1,v2|FROM:TO:STEP ...] "
        "[--methods ours,...] [--seeds 1-10] [--samples N] [--set key=value ...] "
        "[--backend local|slurm] [--jobs J] [slurm: --partition P --time T --cpus-per-task C "
        "--mem M --sbatch-arg ARG --dry-run] | equilibria sweep DIR --resubmit-failed");
  SweepPlan plan;
  QString dir;
  if (resubmit) {  // an existing sweep: its plan, as written
    dir = QFileInfo(QString::fromStdString(input)).absoluteFilePath();
    plan = loadSweepPlan(dir);
  } else {
    dir = QFileInfo(QString::fromStdString(optionValue(args, "--out"))).absoluteFilePath();
    if (!QDir().mkpath(dir)) throw UsageError("--out: cannot create " + dir.toStdString());
    plan = planFromArgs(args, input);
    buildSweepRuns(plan, dir);
    if (QFileInfo::exists(dir + "/sweep.json")) {  // the same sweep again continues it
      const SweepPlan old = loadSweepPlan(dir);
      bool same = old.runs.size() == plan.runs.size();
      for (size_t i = 0; same && i < plan.runs.size(); ++i)
        same = old.runs[i].id == plan.runs[i].id;
      if (!same)
        throw UsageError("--out: " + dir.toStdString() +
                         " holds a different sweep (sweep.json); "
                         "use another directory, or 'equilibria sweep DIR --resubmit-failed'");
      plan.submissions = old.submissions;
    }
  }
  const std::string backend = optionValue(args, "--backend");
  if (!backend.empty()) plan.backend = backend;
  if (plan.backend != "local" && plan.backend != "slurm")
    throw UsageError("--backend: '" + plan.backend + "' is not one of local, slurm");
  const std::string executable = optionValue(args, "--executable");
  plan.executable = !executable.empty() ? executable
                    : !plan.executable.empty() && resubmit
                        ? plan.executable
                        : QCoreApplication::applicationFilePath().toStdString();

  // the runs to (re)send: everything not done, running or queued
  const std::vector<std::string> queue =
      plan.backend == "slurm" ? slurmQueueStates(plan) : std::vector<std::string>(plan.runs.size());
  std::vector<int> todo;
  int done = 0, busy = 0;
  for (const SweepRun& r : plan.runs) {
    const RunStatus s = readRunStatus(dir, r, queue[r.index]);
    if (s.state == RunState::Done)
      ++done;
    else if (s.state == RunState::Running || s.state == RunState::Queued)
      ++busy;
    else
      todo.push_back(r.index);
  }
  std::fprintf(stderr,
               "sweep: %zu runs (%zu setting(s) x %zu method(s) x %zu seed(s)) in %s; "
               "%d done, %d running or queued, %zu to run\n",
               plan.runs.size(),
               plan.runs.size() / std::max<size_t>(1, plan.methods.size() * plan.seeds.size()),
               plan.methods.size(), plan.seeds.size(), dir.toStdString().c_str(), done, busy,
               todo.size());
  saveSweepPlan(plan, dir);
  if (todo.empty()) return 0;

  if (plan.backend == "local" && hasFlag(args, "--dry-run")) {  // the plan only
    for (int i : todo)
      std::printf("%d %s %s\n", i, plan.runs[i].id.c_str(),
                  plan.runs[i].settingLabel().toStdString().c_str());
    return 0;
  }
  if (plan.backend == "slurm") {
    const SlurmOptions options = slurmOptionsFromArgs(args);
    const int code = submitToSlurm(plan, dir, todo, options);
    saveSweepPlan(plan, dir);  // with the job id
    return code;
  }
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string jobs_text = optionValue(args, "--jobs");
  if (!jobs_text.empty()) {
    const std::vector<double> j = parseNumberList(jobs_text, "--jobs");
    if (j.size() != 1 || j[0] < 1 || j[0] != static_cast<int>(j[0]))
      throw UsageError("--jobs: '" + jobs_text + "' is not an integer >= 1");
    jobs = static_cast<int>(j[0]);
  }
  const int failed = runLocal(plan, dir, todo, std::min<int>(jobs, static_cast<int>(todo.size())));
  std::vector<RunStatus> status;
  for (const SweepRun& r : plan.runs) status.push_back(readRunStatus(dir, r, ""));
  const SweepManifestSummary manifests = writeSweepManifestOf(plan, dir, status);
  std::fprintf(stderr, "sweep: %s/manifest.json records the manifests of %d run(s)\n",
               dir.toStdString().c_str(), manifests.covered);
  if (failed > 0)
    std::fprintf(stderr,
                 "sweep: %d run(s) failed; 'equilibria sweep-status %s' lists them, "
                 "'equilibria sweep %s --resubmit-failed' runs them again\n",
                 failed, dir.toStdString().c_str(), dir.toStdString().c_str());
  return failed > 0 ? 1 : 0;
}

int sweepTaskCommand(const std::vector<std::string>& args) {
  const std::string input = positional(args, {"--index"});
  const std::string index_text = optionValue(args, "--index");
  if (input.empty() || index_text.empty())
    throw UsageError("usage: equilibria sweep-task DIR --index I");
  const QString dir = QFileInfo(QString::fromStdString(input)).absoluteFilePath();
  const SweepPlan plan = loadSweepPlan(dir);
  bool ok = false;
  const int index = QString::fromStdString(index_text).toInt(&ok);
  if (!ok || index < 0 || index >= static_cast<int>(plan.runs.size()))
    throw UsageError("--index: '" + index_text + "' is not a run of " + dir.toStdString() +
                     " (0.." + std::to_string(plan.runs.size() - 1) + ")");
  const SweepRun& run = plan.runs[index];
  const QString run_dir = dir + "/" + run.dir();
  QJsonObject task = readTaskState(run_dir);
  const int attempt = task.value("attempt").toInt() + 1;
  task = QJsonObject{{"state", "running"},
                     {"pid", static_cast<double>(::getpid())},
                     {"host", QSysInfo::machineHostName()},
                     {"started", nowIso()},
                     {"attempt", attempt}};
  if (qEnvironmentVariableIsSet("SLURM_ARRAY_JOB_ID"))
    task.insert("slurm_job", qEnvironmentVariable("SLURM_ARRAY_JOB_ID") + "_" +
                                 qEnvironmentVariable("SLURM_ARRAY_TASK_ID"));
  writeTaskState(run_dir, task);
  std::fprintf(stderr, "sweep-task: run %d (%s), attempt %d, on %s\n", index, run.id.c_str(),
               attempt, QSysInfo::machineHostName().toStdString().c_str());

  // an ordinary `equilibria run` of the run's own project, resuming from its journal
  int code = 0;
  if (readRunStatus(dir, run, "").state == RunState::Done && !runSupportsResume()) {
    std::fprintf(stderr, "sweep-task: %s is already done\n", run.id.c_str());
  } else {
    std::vector<std::string> run_args{(run_dir + "/project.json").toStdString(), "--out",
                                      run_dir.toStdString()};
    if (run.method != "ours") run_args.insert(run_args.end(), {"--method", run.method});
    if (runSupportsResume()) run_args.push_back("--resume");
    std::fflush(stdout);
    code = runReportingErrors("run", runCommand, run_args);
  }
  task.insert("state", "finished");
  task.insert("exit_code", code);
  task.insert("finished", nowIso());
  task.insert("message",
              code == 0 ? QString("ok") : QString("equilibria run exited with %1").arg(code));
  writeTaskState(run_dir, task);
  return code;
}

}  // namespace eq::cli
