// `equilibria compare`: the paper's method comparison (Sec. IV-E, V-A, Fig. 6). Every method and
// seed runs the same babbling loop with the same budget, targets, network, epochs and seed, is
// evaluated on the grid every `evaluation.evaluate_every` samples, and the summary table puts
// the paper's values beside ours. Runs go in parallel, one plant per worker thread.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "app/cli.h"
#include "app/cli_signals.h"
#include "app/run_manifest.h"
#include "app/compare_report.h"
#include "app/run_files.h"
#include "core/eval/evaluation.h"
#include "core/learn/baselines.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "core/run/experiment_engine.h"
#include "core/run/run_journal.h"

namespace eq::cli {

const CommandSpec kCompareCommand{
    "compare",
    "PROJECT",
    0,
    1,
    "the paper's method comparison (Fig. 6), runs in parallel; --summarize DIR rewrites DIR's "
    "table and claims from its compare.json",
    compareCommand,
    false,
    {{"--out", "DIR", "output directory"},
     {"--methods", "M1,M2,...", "of ours, distal, weighted, uniform, lambda0, nonoise"},
     {"--seeds", "S1,S2,...", "one run per method and seed (default: the project's seed)"},
     {"--samples", "N", "babbling budget of every run"},
     {"--jobs", "J", "runs in parallel (default: the number of cores)"},
     {"--set", "KEY=VALUE", "any dotted key of the project file", OptionSpec::kRepeatable},
     {"--summarize", "DIR", "no runs: rewrite DIR's summary from its compare.json"},
     {"--resume", nullptr, "continue the unfinished runs in DIR from their journals"}}};
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// CPU time of the calling thread [s].
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Relative cost of a method (longest first keeps both cores busy to the end).
int costRank(Method m) {
  switch (m) {
    case Method::DistalTeacher:
      return 0;
    case Method::DistalReachedOnly:
      return 0;
    case Method::WeightedInverse:
      return 2;
    default:
      return 1;
  }
}

/// Babbles one method with one seed on its own plant and writes its files into `abs_dir`, with
/// a journal there; `resume`: continues the journal's run, or returns a finished run's result.
/// A stop signal (cli_signals.h) ends the run after the sample in flight: `*interrupted` is
/// set, the journal holds every sample so far, and no result file is written.
CompareRun runOne(const Project& project, Method method, const QString& abs_dir, bool resume,
                  const std::function<void(const std::string&)>& log, bool* interrupted) {
  CompareRun res;
  res.method = method;
  res.seed = project.seed;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = threadCpuSeconds();
  const std::string tag = describeMethod(method).name + " seed " + std::to_string(project.seed);
  const std::string method_name = describeMethod(method).name;
  QDir().mkpath(abs_dir);
  const std::string journal_path = (abs_dir + "/" + kJournalFileName).toStdString();
  std::optional<JournalContents> recorded;
  if (resume && QFile::exists(QString::fromStdString(journal_path))) {
    recorded = readJournal(journal_path);
    if (!recorded->has_header) recorded.reset();  // killed at its very start: nothing recorded
  }
  if (recorded) {
    std::vector<std::string> differences =
        settingsDifferences(recorded->settings, journalSettings(project));
    if (recorded->method != method_name)
      differences.push_back("method: " + recorded->method + " in the journal, " + method_name +
                            " now");
    if (!differences.empty()) {
      std::string why = journal_path + " belongs to another project or settings:";
      for (const std::string& d : differences) why += "\n  " + d;
      throw std::runtime_error(why);
    }
    QFile result_file(abs_dir + "/run.json");
    if (recorded->finished && result_file.open(QIODevice::ReadOnly)) {
      log("[" + tag + "] finished before; not run again");
      return compareRunFromJson(QJsonDocument::fromJson(result_file.readAll()).object());
    }
    log("[" + tag + "] resuming: " + std::to_string(recorded->samples.size()) +
        " samples in the journal");
  }
  JournalWriter journal = recorded
                              ? JournalWriter(journal_path, recorded->valid_bytes)
                              : JournalWriter(journal_path, journalSettings(project), method_name);
  const std::unique_ptr<Plant> plant = makePlant(project);
  ExperimentEngine engine(*plant, project, method);
  engine.attachJournal(&journal);
  if (recorded) engine.replay(*recorded);
  if (!engine.initialise(&res.failure)) return res;
  const Babbler& babbler = engine.babbler();
  engine.runToEnd([&](const EngineStep& step) {
    if (!step.report.usable) ++res.failed_samples;
    // a stop signal: this sample is journaled; the run stops before the next one
    if (!step.evaluated) return !StopSignals::requested();
    const ReachSummary& s = step.summary;
    char line[256];
    std::snprintf(line, sizeof line,
                  "[%s] %5d/%d  grid error %6.2f +- %6.2f mm, mean u %.3f, %2d zero, "
                  "%2d unsettled | %.0f s",
                  tag.c_str(), step.report.n, project.babbling.samples, s.mean_error_mm,
                  s.sd_error_mm, s.mean_stimulation, s.zero_component_count, s.failed,
                  secondsSince(t0));
    log(line);
    return !StopSignals::requested();
  });
  if (!engine.finished() && StopSignals::requested()) {
    *interrupted = true;
    res.samples = static_cast<int>(babbler.dataset().samples.size());
    log("[" + tag + "] " + StopSignals::description() + " at " + std::to_string(res.samples) +
        " samples; the journal holds them");
    return res;
  }
  const GridEvaluation last = engine.evaluateGridNow();
  res.samples = static_cast<int>(babbler.dataset().samples.size());
  res.curve = engine.curve();
  res.final_grid = res.curve.back().grid;
  res.evaluation_s = engine.evaluation_s();

  // dataset statistics (paper: 910 of 1200 samples with a zero component for lambda = 0, 133 for 1)
  const int m = plant->info().controlCount();
  for (const Sample& s : babbler.dataset().samples)
    if (s.usable) {
      ++res.usable_samples;
      if (s.u.minCoeff() < res.final_grid.zero_threshold) ++res.dataset_zero_component;
    }
  QDir().mkpath(abs_dir);
  writeTextFile(abs_dir + "/dataset.csv", datasetCsv(babbler.dataset(), m));
  writeTextFile(abs_dir + "/grid.csv", gridCsv(last.reaches, m));
  QString curve =
      "samples,mean_error_mm,sd_error_mm,max_error_mm,mean_stimulation,zero_component_solutions\n";
  for (const CurvePoint& c : res.curve)
    curve += QString("%1,%2,%3,%4,%5,%6\n")
                 .arg(c.samples)
                 .arg(c.grid.mean_error_mm)
                 .arg(c.grid.sd_error_mm)
                 .arg(c.grid.max_error_mm)
                 .arg(c.grid.mean_stimulation)
                 .arg(c.grid.zero_component_count);
  writeTextFile(abs_dir + "/error_vs_samples.csv", curve);
  const BabblingTimings& tm = babbler.timings();
  res.simulate_s = tm.simulate_s;
  res.train_s = tm.train_s;
  res.policy_s = tm.policy_s;
  res.wall_s = secondsSince(t0);
  res.cpu_s = threadCpuSeconds() - cpu0;
  res.ok = true;
  // the result for a later `compare --resume`, then the journal's end: the run is complete
  writeTextFile(abs_dir + "/run.json", QJsonDocument(compareRunJson(res)).toJson());
  journal.appendEnd();
  return res;
}

}  // namespace

namespace {

/// `compare --summarize DIR`: rewrites the report of DIR from its compare.json (no runs).
int summarizeCommand(const std::string& dir_text) {
  const QString dir = QString::fromStdString(dir_text);
  QFile f(dir + "/compare.json");
  if (!f.open(QIODevice::ReadOnly)) throw UsageError(dir_text + "/compare.json: cannot be read");
  const QJsonObject report = QJsonDocument::fromJson(f.readAll()).object();
  if (report.value("format").toString() != "equilibria-compare")
    throw UsageError(dir_text + "/compare.json: not a compare report");
  const std::string file = report.value("project_file").toString().toStdString();
  Project base = loadProject(file);
  std::vector<std::string> overrides;
  for (const QJsonValue& o : report.value("overrides").toArray())
    overrides.push_back(o.toString().toStdString());
  if (overrides.empty())
    overrides.push_back("babbling.samples=" + std::to_string(report.value("samples").toInt()));
  for (const std::string& o : overrides) base = applyOverride(base, o, file);
  std::vector<Method> methods;
  for (const QJsonValue& m : report.value("methods").toArray())
    methods.push_back(parseMethod(m.toString().toStdString()));
  std::vector<std::uint64_t> seeds;
  for (const QJsonValue& s : report.value("seeds").toArray())
    seeds.push_back(static_cast<std::uint64_t>(s.toDouble()));
  const CompareSetup setup{file,
                           base,
                           methods,
                           seeds,
                           report.value("jobs").toInt(1),
                           report.value("wall_s").toDouble(),
                           overrides};
  const QString md = writeCompareReport(dir, setup, compareRunsFromJson(report));
  std::printf("%s", md.toStdString().c_str());
  return 0;
}

}  // namespace

int compareCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{"--out",  "--methods", "--seeds",    "--samples",
                                               "--jobs", "--set",     "--summarize"};
  const bool resume = hasFlag(args, "--resume");
  if (!optionValue(args, "--summarize").empty())
    return summarizeCommand(optionValue(args, "--summarize"));
  const std::string file = positional(args, value_options);
  const std::string out = optionValue(args, "--out");
  if (file.empty() || out.empty())
    throw UsageError(
        "usage: equilibria compare PROJECT --out DIR [--methods ours,distal,weighted,"
        "uniform,lambda0] [--seeds 1,2,3] [--samples N] [--jobs J] [--set key=value] "
        "[--resume]");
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
  std::vector<std::string> overrides;
  if (!optionValue(args, "--samples").empty())
    overrides.push_back("babbling.samples=" + optionValue(args, "--samples"));
  for (const std::string& s : optionValues(args, "--set")) overrides.push_back(s);
  for (const std::string& o : overrides) base = applyOverride(base, o, file);
  std::vector<std::uint64_t> seeds;
  const std::string seed_text = optionValue(args, "--seeds");
  if (seed_text.empty()) seeds.push_back(base.seed);
  for (double s :
       seed_text.empty() ? std::vector<double>{} : parseNumberList(seed_text, "--seeds")) {
    if (s < 0 || s != std::floor(s))
      throw UsageError("--seeds: '" + std::to_string(s) + "' is not a non-negative integer");
    seeds.push_back(static_cast<std::uint64_t>(s));
  }
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string jobs_text = optionValue(args, "--jobs");
  if (!jobs_text.empty()) {
    const std::vector<double> j = parseNumberList(jobs_text, "--jobs");
    if (j.size() != 1 || j[0] < 1 || j[0] != std::floor(j[0]))
      throw UsageError("--jobs: expected an integer >= 1");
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
      queue.push_back(
          {m, std::move(p),
           QString("runs/%1-seed%2").arg(QString::fromStdString(describeMethod(m).name)).arg(s)});
    }
  std::stable_sort(queue.begin(), queue.end(), [](const Job& a, const Job& b) {
    return costRank(a.method) < costRank(b.method);
  });
  jobs = std::min<int>(jobs, static_cast<int>(queue.size()));
  // parallel runs each train on one thread; a lone run may take a second core for training
  if (jobs > 1)
    for (Job& j : queue) j.project.babbling.model.training.threads = 1;
  std::fprintf(stderr,
               "compare: %zu runs (%zu methods x %zu seeds), %d samples each, %d in parallel\n",
               queue.size(), methods.size(), seeds.size(), base.babbling.samples, jobs);

  std::vector<CompareRun> results(queue.size());
  std::vector<std::string> errors(queue.size());
  std::atomic<size_t> next{0};
  std::mutex log_mutex;
  auto log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(log_mutex);
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  // SIGINT / SIGTERM: every worker finishes its sample in flight, no new run starts, and
  // report.json says "interrupted" with the command that resumes (a second signal: at once)
  const StopSignals stop_signals;
  std::vector<char> interrupted(queue.size(), 0), started(queue.size(), 0);
  const auto t_start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (size_t i = next++; i < queue.size(); i = next++) {
      if (StopSignals::requested()) break;
      started[i] = 1;
      try {
        bool stopped = false;
        results[i] = runOne(queue[i].project, queue[i].method, dir + "/" + queue[i].rel_dir, resume,
                            log, &stopped);
        interrupted[i] = stopped ? 1 : 0;
        if (stopped) continue;
        results[i].dir = queue[i].rel_dir;
        if (!results[i].ok) errors[i] = results[i].failure;
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      if (!errors[i].empty())
        log("[" + describeMethod(queue[i].method).name + "] failed: " + errors[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  const double wall_s = secondsSince(t_start);
  const QString report_path = dir + "/report.json";
  if (StopSignals::requested()) {
    std::string resume_command = "equilibria compare";
    for (const std::string& a : args) resume_command += " " + a;
    if (!resume) resume_command += " --resume";
    QJsonArray runs_json;
    int finished = 0;
    for (size_t i = 0; i < queue.size(); ++i) {
      const bool done = started[i] && !interrupted[i] && errors[i].empty() && results[i].ok;
      finished += done ? 1 : 0;
      runs_json.append(QJsonObject{{"dir", queue[i].rel_dir},
                                   {"status", !started[i]      ? "not started"
                                              : interrupted[i] ? "interrupted"
                                              : done           ? "finished"
                                                               : "failed"},
                                   {"samples", started[i] ? results[i].samples : 0}});
    }
    const std::string why = StopSignals::description();
    writeTextFile(report_path,
                  QJsonDocument(QJsonObject{{"command", "compare"},
                                            {"status", "interrupted"},
                                            {"message", QString::fromStdString(why)},
                                            {"resume", QString::fromStdString(resume_command)},
                                            {"runs", runs_json}})
                      .toJson());
    std::fprintf(stderr,
                 "compare: %s; %d of %zu runs finished, the others' journals hold their "
                 "samples (%s/runs/*/journal.eqj)\n",
                 why.c_str(), finished, queue.size(), out.c_str());
    std::fprintf(stderr, "compare: to continue it: %s\n", resume_command.c_str());
    return StopSignals::exitCode();
  }
  // a finished comparison: the report of an earlier interrupted attempt is out of date
  QFile::remove(report_path);

  std::vector<CompareRun> runs(queue.size());
  for (size_t i = 0; i < queue.size(); ++i) {
    runs[i] = results[i];
    runs[i].method = queue[i].method;
    runs[i].seed = queue[i].project.seed;
    runs[i].dir = queue[i].rel_dir;
    runs[i].failure = errors[i];
  }
  const CompareSetup setup{file, base, methods, seeds, jobs, wall_s, overrides};
  const QString md = writeCompareReport(dir, setup, runs);
  const int train_threads = jobs > 1 ? 1 : base.babbling.model.training.threads;
  writeRunManifest(dir, {"compare", args, file, train_threads});
  std::printf("%s", md.toStdString().c_str());
  std::printf("\nfiles: %s/{compare.json,summary.md,summary.csv,error_vs_samples.csv,runs/}\n",
              out.c_str());
  bool all_ok = true;
  for (const std::string& e : errors) all_ok = all_ok && e.empty();
  return all_ok ? 0 : 1;
}

}  // namespace eq::cli
