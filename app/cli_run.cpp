// `equilibria run` (babbling + evaluations + report) and `equilibria reach`.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTextStream>
#include <algorithm>
#include <chrono>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "app/beyond_report.h"
#include "app/cli.h"
#include "app/cli_signals.h"
#include "core/eval/evaluation.h"
#include "core/eval/paper_results.h"
#include "core/eval/training_metrics.h"
#include "core/learn/babbler.h"
#include "core/learn/baselines.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "core/project/atomic_file.h"
#include "core/project/project_checks.h"
#include "core/run/experiment_engine.h"
#include "core/run/run_checkpoint.h"
#include "core/run/run_journal.h"
#include "app/run_files.h"
#include "app/run_manifest.h"

namespace eq::cli {

const CommandSpec kRunCommand{
    "run",
    "PROJECT",
    1,
    1,
    "babble, evaluate (grid, circle, stiffness), write a report to DIR",
    runCommand,
    false,
    {{"--out", "DIR", "output directory (created if missing)"},
     {"--samples", "N", "babbling budget (babbling.samples)"},
     {"--seed", "S", "the project's seed"},
     {"--set", "KEY=VALUE", "any dotted key of the project file, e.g. policy.lambda=0",
      OptionSpec::kRepeatable},
     {"--robot", "HOST:PORT", "use this robot in place of the project's plant"},
     {"--resume", nullptr, "continue the run in DIR from its journal"},
     {"--checkpoint-every", "N",
      "checkpoint the learner's state every N samples (default 50; 0: none, a resume replays "
      "every sample)"},
     {"--method", "M", "ours, distal, weighted, uniform, lambda0 or nonoise (default ours)"}}};

const CommandSpec kReachCommand{
    "reach",
    "TRAINED_PROJECT",
    1,
    1,
    "solve the policy of a trained project for x_ref and reach it",
    reachCommand,
    false,
    {{"--target", "X,Y", "the target hand position x_ref in metres"},
     {"--seed", "S", "the project's seed"},
     {"--set", "KEY=VALUE", "any dotted key of the project file", OptionSpec::kRepeatable},
     {"--robot", "HOST:PORT", "use this robot in place of the project's plant"}}};

Project loadWithOverrides(const std::vector<std::string>& args, const std::string& file) {
  Project p = loadProject(file);
  const std::string samples = optionValue(args, "--samples");
  if (!samples.empty()) p = applyOverride(p, "babbling.samples=" + samples, file);
  const std::string seed = optionValue(args, "--seed");
  if (!seed.empty()) p = applyOverride(p, "seed=" + seed, file);
  for (const std::string& s : optionValues(args, "--set")) p = applyOverride(p, s, file);
  return p;
}

namespace {

QJsonObject summaryJson(const ReachSummary& s) {
  return {{"count", s.count},
          {"failed", s.failed},
          {"mean_error_mm", s.mean_error_mm},
          {"sd_error_mm", s.sd_error_mm},
          {"median_error_mm", s.median_error_mm},
          {"max_error_mm", s.max_error_mm},
          {"mean_stimulation", s.mean_stimulation},
          {"solutions_with_zero_component", s.zero_component_count}};
}

QJsonObject ellipseJson(int k, const StiffnessResult& r) {
  return {{"projections", k},
          {"ok", r.ok},
          {"K_N_per_m", QJsonArray{r.stiffness_N_per_m(0, 0), r.stiffness_N_per_m(0, 1),
                                   r.stiffness_N_per_m(1, 0), r.stiffness_N_per_m(1, 1)}},
          {"eigenvalues_N_per_m", QJsonArray{r.eigenvalues_N_per_m[0], r.eigenvalues_N_per_m[1]}},
          {"major_axis_deg", r.major_axis_angle_rad * 180 / M_PI}};
}

// the paper's grid result for this kind of plant (Sec. V-A: simulation; V-B: the robot)
struct PaperGrid {
  double mean_mm, sd_mm;
  const char* zero_components;
};
PaperGrid paperGrid(const Project& p) {
  static const std::string zero_of_grid = std::to_string(paper::kGridZeroComponentSolutions) +
                                          " of " + std::to_string(paper::kGridTargets);
  if (p.plant_kind == "human_arm")
    return {paper::kGridMeanErrorMm, paper::kGridSdErrorMm, zero_of_grid.c_str()};
  // the pneumatic robot (and a remote robot)
  return {paper::kRobotGridMeanErrorMm, paper::kRobotGridSdErrorMm, "-"};
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int runCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{
      "--out", "--samples", "--seed", "--set", "--robot", "--method", "--checkpoint-every"};
  const std::string file = positional(args, value_options);
  const std::string out = optionValue(args, "--out");
  if (file.empty() || out.empty())
    throw UsageError(
        "usage: equilibria run PROJECT --out DIR [--samples N] [--seed S] [--set key=value] "
        "[--robot host:port] [--resume] "
        "[--method ours|distal|weighted|uniform|lambda0|nonoise]");
  Project project = loadWithOverrides(args, file);
  // 50: a checkpoint costs about a millisecond of the run's thread (the write runs beside the
  // training), and a resume replays at most 49 samples (README, "Journal and resume")
  int checkpoint_every = 50;
  if (const std::string text = optionValue(args, "--checkpoint-every"); !text.empty()) {
    const std::vector<double> v = parseNumberList(text, "--checkpoint-every");
    if (v.size() != 1 || v[0] < 0 || v[0] != std::floor(v[0]) || v[0] > 1e9)
      throw UsageError("--checkpoint-every: '" + text + "' is not a whole number in [0, 1e9]");
    checkpoint_every = static_cast<int>(v[0]);
  }
  const std::string slow = slowRunWarning(project, file);  // hours: say so before starting
  if (!slow.empty()) std::fprintf(stderr, "equilibria run: %s\n", slow.c_str());
  // --method: another babbling strategy of the paper's comparison (core/learn/baselines.h);
  // lambda0 and nonoise are settings, so the trained project records them
  const std::string method_option = optionValue(args, "--method");
  const Method method = method_option.empty() ? Method::Ours : parseMethod(method_option);
  const std::string method_name = describeMethod(method).name;
  project.babbling = methodConfig(project.babbling, method);
  if (!QDir().mkpath(QString::fromStdString(out))) throw UsageError("--out: cannot create " + out);
  const QString dir = QString::fromStdString(out) + "/";
  const std::string journal_path = (dir + kJournalFileName).toStdString();
  const std::string resume_command = "equilibria run " + file + " --out " + out + " --resume" +
                                     (method_option.empty() ? "" : " --method " + method_option);

  // the journal: resume from it (--resume), or start a new one
  std::optional<JournalContents> recorded;
  if (hasFlag(args, "--resume")) {
    if (!QFile::exists(QString::fromStdString(journal_path))) {
      std::fprintf(stderr, "equilibria run: %s holds no journal; starting a new run\n",
                   out.c_str());
    } else {
      try {
        recorded = readJournal(journal_path);
      } catch (const std::runtime_error& e) {
        throw UsageError(std::string("--resume: ") + e.what());
      }
      if (!recorded->has_header) {
        std::fprintf(stderr, "equilibria run: %s holds an empty journal; starting a new run\n",
                     out.c_str());
        recorded.reset();
      }
    }
    if (recorded) {
      const std::vector<std::string> differences =
          settingsDifferences(recorded->settings, journalSettings(project));
      if (!differences.empty() || recorded->method != method_name) {
        std::string why = journal_path + " belongs to another project or settings:";
        for (const std::string& d : differences) why += "\n  " + d;
        if (recorded->method != method_name)
          why += "\n  method: " + recorded->method + " in the journal, " + method_name + " now";
        throw UsageError(why);
      }
      if (recorded->finished) {
        std::fprintf(stderr,
                     "equilibria run: the run in %s is finished (%zu samples); nothing to "
                     "do\n",
                     out.c_str(), recorded->samples.size());
        return 0;
      }
      std::fprintf(stderr,
                   "equilibria run: resuming %s: %zu samples and %zu grid evaluations in "
                   "the journal%s\n",
                   out.c_str(), recorded->samples.size(), recorded->curve.size(),
                   recorded->dropped_bytes > 0 ? " (a torn last record dropped)" : "");
    }
  }
  // a saved project's dataset is continued the same way: its samples are replayed, not measured
  const bool continue_dataset = !recorded && !project.dataset.samples.empty();
  if (continue_dataset) {
    recorded = JournalContents{};
    recorded->samples = project.dataset.samples;
    std::vector<HistoryEntry> kept;  // its error curve is evaluated again
    for (const HistoryEntry& h : project.history)
      if (h.event != "evaluation") kept.push_back(h);
    project.history = kept;
    std::fprintf(stderr, "equilibria run: continuing the %zu samples of %s\n",
                 project.dataset.samples.size(), file.c_str());
  }
  // the newest checkpoint that fits the journal (read before the journal is cut to its valid
  // records)
  const bool resuming = recorded && !continue_dataset;
  std::optional<RunCheckpoint> checkpoint;
  if (resuming) {
    CheckpointChoice choice = findCheckpoint(out, journal_path, *recorded);
    for (const std::string& note : choice.notes)
      std::fprintf(stderr, "equilibria run: %s\n", note.c_str());
    checkpoint = std::move(choice.checkpoint);
  }
  if (!checkpoint) removeCheckpoints(out);  // none fits: stale files must not be taken later
  // EQ_NO_JOURNAL=1: no journal (to measure what it costs); such a run cannot be resumed
  std::unique_ptr<JournalWriter> journal;
  if (std::getenv("EQ_NO_JOURNAL") != nullptr)
    QFile::remove(QString::fromStdString(journal_path));
  else if (resuming)
    journal = std::make_unique<JournalWriter>(journal_path, recorded->valid_bytes);
  else
    journal = std::make_unique<JournalWriter>(journal_path, journalSettings(project), method_name);
  std::unique_ptr<CheckpointWriter> checkpoints;
  if (journal && checkpoint_every > 0)
    checkpoints =
        std::make_unique<CheckpointWriter>(out, checkpoint ? checkpoint->sequence + 1 : 1);
  const StopSignals stop_signals;
  const auto t_start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };

  const std::unique_ptr<Plant> plant_ptr = makePlantFromArgs(project, args);
  Plant& plant = *plant_ptr;
  const PlantInfo info = plant.info();
  const bool remote = info.kind == "remote";
  ExperimentEngine engine(plant, project, method);
  const Babbler& babbler = engine.babbler();
  engine.attachJournal(journal.get());
  if (!engine.checkpointable()) {  // a baseline's own state is not in a checkpoint: full replay
    checkpoints.reset();
    checkpoint.reset();
  }
  engine.attachCheckpoints(checkpoints.get(), checkpoint_every);
  if (recorded) engine.replay(*recorded, !continue_dataset, !continue_dataset);
  // the error curve in the project's history (saved in trained-project.json)
  auto appendCurveToHistory = [&] {
    for (const CurvePoint& c : engine.curve())
      project.history.push_back({c.samples, "evaluation", c.grid.mean_error_mm, c.grid.sd_error_mm,
                                 c.grid.mean_stimulation, ""});
  };
  // a lost robot or an emergency stop ends the run cleanly: the data so far is saved, exit 1;
  // a stop signal the same way, exit 130 (SIGINT) or 143 (SIGTERM)
  auto saveSoFar = [&](const std::string& why, const char* status = "failed") {
    const int m = info.controlCount();
    OutputFiles files(QString::fromStdString(out));
    files.write("dataset.csv", datasetCsv(babbler.dataset(), m));
    project.dataset = babbler.dataset();
    if (babbler.initialised()) {
      project.x0_m = babbler.x0();
      project.network = babbler.model().weights();
    }
    appendCurveToHistory();
    files.saveProject("trained-project.json", project);
    const int n = static_cast<int>(babbler.dataset().samples.size());
    files.write("report.json",
                QJsonDocument(QJsonObject{{"project", QString::fromStdString(project.name)},
                                          {"status", status},
                                          {"message", QString::fromStdString(why)},
                                          {"samples", n},
                                          {"resume", QString::fromStdString(resume_command)},
                                          {"unwritten_files", files.failuresJson()}})
                    .toJson());
    files.printFailures("run");
    std::fprintf(stderr, "equilibria run: %s\n", why.c_str());
    std::fprintf(stderr,
                 "equilibria run: the run ended early; the %d samples so far are saved in %s "
                 "(dataset.csv, trained-project.json, %s)\n",
                 n, dir.toStdString().c_str(), kJournalFileName);
    std::fprintf(stderr, "equilibria run: to continue it: %s\n", resume_command.c_str());
    return StopSignals::requested() ? StopSignals::exitCode() : 1;
  };
  auto stopRequested = [] { return StopSignals::requested(); };
  auto stoppedBy = [] { return StopSignals::description(); };
  std::string failure;
  if (checkpoint) {
    try {
      engine.resumeFromCheckpoint(*checkpoint);
    } catch (const std::exception& e) {  // a checkpoint that does not fit: replay everything
      std::fprintf(stderr,
                   "equilibria run: the checkpoint does not fit (%s); replaying the whole "
                   "journal\n",
                   e.what());
      checkpoint.reset();  // the engine is as it was (resumeFromCheckpoint is all or nothing)
    }
  }
  if (checkpoint) {
    std::fprintf(stderr,
                 "equilibria run: continuing from the checkpoint at sample %d; replaying "
                 "the %d samples after it\n",
                 checkpoint->samples, engine.pendingReplay());
  } else if (!engine.initialise(&failure)) {
    if (!plant.fault().ok()) return saveSoFar(plant.fault().message);
    throw std::runtime_error(failure);
  }
  if (stopRequested()) return saveSoFar(stoppedBy(), "interrupted");
  project.x0_m = babbler.x0();
  const EvaluationConfig& ev = project.evaluation;
  const TargetList& grid = engine.grid();
  const double grid_clearance_mm = 1e3 * minDistanceToPath(grid, babbler.trainingTargets());
  std::fprintf(stderr,
               "%s: x0 = (%.4f, %.4f) m, %d training targets per pass, %zu grid targets "
               "(>= %.1f mm from any training target), budget %d samples\n",
               project.name.c_str(), babbler.x0()[0], babbler.x0()[1],
               static_cast<int>(babbler.trainingTargets().size()), grid.size(), grid_clearance_mm,
               project.babbling.samples);

  // babbling with the grid evaluated every k samples (error vs samples): the engine
  engine.runToEnd([&](const EngineStep& step) {
    const StepReport& r = step.report;
    if (r.fatal) return false;
    // a robot is slow: say how every sample went
    if (remote)
      std::fprintf(stderr, "sample %d/%d: reach error %.1f mm%s%s\n", r.n, project.babbling.samples,
                   1e3 * r.reach_error_m, r.noise_scale > 0 ? " (noisy)" : "",
                   recorded && r.n <= static_cast<int>(recorded->samples.size())
                       ? " (from the journal)"
                       : "");
    if (!r.usable) {
      std::fprintf(stderr, "sample %d excluded: %s\n", r.n, r.failure.c_str());
    }
    if (step.evaluated)
      std::fprintf(stderr,
                   "[%5d/%d] grid error %.2f +- %.2f mm, mean u %.3f | %.0f s elapsed, "
                   "~%.0f s left\n",
                   r.n, project.babbling.samples, step.summary.mean_error_mm,
                   step.summary.sd_error_mm, step.summary.mean_stimulation, elapsed(),
                   step.progress.eta_s);
    if (checkpoints)
      if (const std::string w = checkpoints->takeWarning(); !w.empty())
        std::fprintf(stderr,
                     "equilibria run: warning: a checkpoint was not written (%s); the "
                     "journal alone still resumes the run\n",
                     w.c_str());
    return !stopRequested();
  });
  if (engine.fatal() || !plant.fault().ok())
    return saveSoFar(plant.fault().ok() ? engine.fatalMessage() : plant.fault().message);
  if (stopRequested()) return saveSoFar(stoppedBy(), "interrupted");
  const int n_samples = static_cast<int>(babbler.dataset().samples.size());
  // from the dataset, not from the steps: a resume from a checkpoint takes its samples unstepped
  const int failed_samples = n_samples - babbler.dataset().usableCount();
  const double babbling_s = elapsed();

  // final evaluations
  const FinalEvaluations final_eval = engine.evaluateFinal();
  const GridEvaluation& final_grid = final_eval.grid;
  const CircleEvaluation& circle = final_eval.circle;
  const StiffnessRun& with_fb = final_eval.stiffness_with_feedback;
  const StiffnessRun& without_fb = final_eval.stiffness_without_feedback;
  const BeyondThePaper& beyond = final_eval.beyond;
  const double total_s = elapsed();
  if (!plant.fault().ok()) return saveSoFar(plant.fault().message);
  if (stopRequested()) return saveSoFar(stoppedBy(), "interrupted");
  const double eval_s = engine.evaluation_s();
  QString curve =
      "samples,mean_error_mm,sd_error_mm,max_error_mm,mean_stimulation,"
      "zero_component_solutions\n";
  QJsonArray curve_json;
  for (const CurvePoint& c : engine.curve()) {
    const ReachSummary& s = c.grid;
    curve += QString("%1,%2,%3,%4,%5,%6\n")
                 .arg(c.samples)
                 .arg(s.mean_error_mm)
                 .arg(s.sd_error_mm)
                 .arg(s.max_error_mm)
                 .arg(s.mean_stimulation)
                 .arg(s.zero_component_count);
    QJsonObject o = summaryJson(s);
    o.insert("samples", c.samples);
    curve_json.append(o);
  }
  appendCurveToHistory();

  // the paper's Fig. 8 summaries, for every plant: precision per batch of 100 noise-free
  // training reaches (8b) and the mean stimulation per muscle (8c)
  const std::vector<BatchPrecision> batches = precisionPerBatch(babbler.dataset(), 100);
  const Eigen::VectorXd grid_stimulation = meanStimulationPerMuscle(final_grid.reaches);
  const Eigen::VectorXd train_stimulation = meanStimulationPerMuscle(babbler.dataset(), true);

  // files
  const int m = info.controlCount();
  OutputFiles files(QString::fromStdString(out));  // a failed write is reported, not thrown
  files.write("dataset.csv", datasetCsv(babbler.dataset(), m));
  files.write("error_vs_samples.csv", curve);
  files.write("grid.csv", gridCsv(final_grid.reaches, m));
  QString pb = "first_sample,last_sample,count,mean_error_mm,sd_error_mm,median_error_mm\n";
  QJsonArray batches_json;
  for (const BatchPrecision& b : batches) {
    pb += QString("%1,%2,%3,%4,%5,%6\n")
              .arg(b.first)
              .arg(b.last - 1)
              .arg(b.count)
              .arg(b.mean_error_mm)
              .arg(b.sd_error_mm)
              .arg(b.median_error_mm);
    batches_json.append(QJsonObject{{"first_sample", b.first},
                                    {"last_sample", b.last - 1},
                                    {"count", b.count},
                                    {"mean_error_mm", b.mean_error_mm},
                                    {"sd_error_mm", b.sd_error_mm},
                                    {"median_error_mm", b.median_error_mm}});
  }
  files.write("precision_per_batch.csv", pb);
  QString st = "muscle,grid_mean_u,training_mean_u\n";
  QJsonArray names_json;
  for (int i = 0; i < m; ++i) {
    st += QString("%1,%2,%3\n")
              .arg(QString::fromStdString(info.control_names[i]))
              .arg(grid_stimulation.size() == m ? grid_stimulation[i] : 0.0)
              .arg(train_stimulation.size() == m ? train_stimulation[i] : 0.0);
    names_json.append(QString::fromStdString(info.control_names[i]));
  }
  files.write("stimulation_per_muscle.csv", st);
  QString tt = "index,x_ref_m,y_ref_m\n";
  for (size_t i = 0; i < babbler.trainingTargets().size(); ++i)
    tt += QString("%1,%2,%3\n")
              .arg(i)
              .arg(babbler.trainingTargets()[i].x(), 0, 'g', 10)
              .arg(babbler.trainingTargets()[i].y(), 0, 'g', 10);
  files.write("training_targets.csv", tt);
  QString cc = "t_s,x_m,y_m\n";
  for (size_t i = 0; i < circle.hand_m.size(); ++i)
    cc += QString("%1,%2,%3\n")
              .arg(circle.time_s[i])
              .arg(circle.hand_m[i].x(), 0, 'g', 10)
              .arg(circle.hand_m[i].y(), 0, 'g', 10);
  files.write("circle.csv", cc);
  QString cs = "target,x_ref_m,y_ref_m,x_m,y_m\n";  // the same stimulations held to equilibrium
  for (size_t i = 0; i < circle.static_hand_m.size(); ++i)
    cs += QString("%1,%2,%3,%4,%5\n")
              .arg(i)
              .arg(circle.targets[i].x(), 0, 'g', 10)
              .arg(circle.targets[i].y(), 0, 'g', 10)
              .arg(circle.static_hand_m[i].x(), 0, 'g', 10)
              .arg(circle.static_hand_m[i].y(), 0, 'g', 10);
  files.write("circle_static.csv", cs);
  QString sc = "feedback,projection," + csvHeader("u", m) + "," + csvHeader("force_N_", m) +
               ",x_m,y_m,drift_x_mm,drift_y_mm\n";
  for (const StiffnessRun* run : {&with_fb, &without_fb})
    for (const StiffnessIteration& it : run->iterations)
      sc += QString("%1,%2,%3,%4,%5,%6,%7,%8\n")
                .arg(run->with_feedback ? 1 : 0)
                .arg(it.k)
                .arg(vecCsv(it.u))
                .arg(vecCsv(it.force_N))
                .arg(it.x_m.x(), 0, 'g', 10)
                .arg(it.x_m.y(), 0, 'g', 10)
                .arg(1e3 * it.drift_m.x())
                .arg(1e3 * it.drift_m.y());
  files.write("stiffness.csv", sc);
  try {
    writeBeyondFiles(beyond, dir);
  } catch (const WriteError& e) {
    files.recordFailure(QString::fromStdString(e.what()));
  }

  // the trained project
  project.dataset = babbler.dataset();
  project.network = babbler.model().weights();
  files.saveProject("trained-project.json", project);

  // the last checkpoint was written beside the final evaluations; its count goes in the report
  if (checkpoints) checkpoints->wait();
  const BabblingTimings& tm = babbler.timings();
  // samples the resume re-trained on (a checkpoint's samples are taken, not replayed)
  const double replayed_samples =
      recorded ? static_cast<double>(recorded->samples.size()) - engine.resumedFromCheckpoint()
               : 0.0;
  const double flop = 3.0 * 2.0 * babbler.model().forwardMacsPerSample() * double(tm.sample_epochs);
  std::vector<int> layer_sizes{babbler.model().inputDim()};
  for (int h : project.babbling.model.mlp.hidden_sizes) layer_sizes.push_back(h);
  layer_sizes.push_back(babbler.model().outputDim());
  const int train_threads = trainingThreads(project.babbling.model.training, layer_sizes);
  auto stiffnessJson = [&](const StiffnessRun& r) {
    QJsonArray ellipses;
    for (const auto& [k, e] : r.ellipses) ellipses.append(ellipseJson(k, e));
    QJsonObject o{{"ok", r.ok},
                  {"message", QString::fromStdString(r.message)},
                  {"with_feedback", r.with_feedback},
                  {"max_drift_mm", r.max_drift_mm},
                  {"final_drift_mm", QJsonArray{r.final_drift_mm.x(), r.final_drift_mm.y()}},
                  {"ellipses", ellipses}};
    if (!r.iterations.empty()) {
      o.insert("stimulation_first", toJsonArray(r.iterations.front().u));
      o.insert("stimulation_last", toJsonArray(r.iterations.back().u));
      o.insert("force_first_N", toJsonArray(r.iterations.front().force_N));
      o.insert("force_last_N", toJsonArray(r.iterations.back().force_N));
    }
    return o;
  };
  QJsonObject report{
      {"project", QString::fromStdString(project.name)},
      {"status", "ok"},
      {"plant", QString::fromStdString(project.plant_kind)},
      {"seed", static_cast<double>(project.seed)},
      {"samples", n_samples},
      {"failed_samples", failed_samples},
      {"x0_m", toJsonArray(Eigen::VectorXd(babbler.x0()))},
      {"grid_clearance_mm", grid_clearance_mm},
      {"grid", summaryJson(final_eval.grid_summary)},
      {"grid_from_rest", ev.grid_from_rest},
      {"precision_per_batch", QJsonObject{{"batch_size", 100},
                                          {"excludes", "noisy and unusable samples, and u0"},
                                          {"batches", batches_json}}},
      {"mean_stimulation_per_muscle",
       QJsonObject{{"muscles", names_json},
                   {"grid", toJsonArray(grid_stimulation)},
                   {"training_noise_free", toJsonArray(train_stimulation)}}},
      {"error_vs_samples", curve_json},
      {"circle", QJsonObject{{"ok", circle.ok},
                             {"targets", ev.circle_targets},
                             {"duration_s", ev.circle_duration_s},
                             {"mean_path_error_mm", circle.mean_path_error_mm},
                             {"max_path_error_mm", circle.max_path_error_mm},
                             {"mean_target_error_mm", circle.mean_target_error_mm},
                             {"static_path_error_mm", circle.static_path_error_mm},
                             {"static_target_error_mm", circle.static_target_error_mm}}},
      {"stiffness_with_feedback", stiffnessJson(with_fb)},
      {"stiffness_without_feedback", stiffnessJson(without_fb)},
      {"stiffness_drift_free", stiffnessJson(beyond.drift_free)},
      {"tracking", beyondJson(beyond, project.evaluation)},
      {"timing",
       QJsonObject{{"total_s", total_s},
                   {"babbling_s", babbling_s},
                   {"simulation_s", tm.simulate_s},
                   {"training_s", tm.train_s},
                   {"policy_s", tm.policy_s},
                   {"evaluation_s", eval_s},
                   {"median_policy_solve_ms", 1e3 * median(tm.policy_solve_s)},
                   {"sample_epochs", static_cast<double>(tm.sample_epochs)},
                   {"minibatch_steps", static_cast<double>(tm.minibatch_steps)},
                   {"training_sample_epochs_per_s", tm.sample_epochs / std::max(tm.train_s, 1e-9)},
                   {"training_gflop_per_s", flop / std::max(tm.train_s, 1e-9) / 1e9},
                   {"training_kernels", ForwardModel::trainingKernels()},
                   {"training_threads", train_threads},
                   // a wall-clock figure: with the timings, not in "journal"
                   {"journal_write_s", journal ? journal->write_s() : 0.0},
                   {"checkpoint_write_s", checkpoints ? checkpoints->write_s() : 0.0}}},
      {"journal", QJsonObject{{"file", journal ? kJournalFileName : ""},
                              {"bytes", journal ? static_cast<double>(journal->bytes()) : 0.0},
                              {"replayed_samples", replayed_samples},
                              {"resumed_from_checkpoint", engine.resumedFromCheckpoint()},
                              {"checkpoint_every", checkpoints ? checkpoint_every : 0},
                              {"checkpoints_written", checkpoints ? checkpoints->written() : 0},
                              {"checkpoint_bytes",
                               checkpoints ? static_cast<double>(checkpoints->bytes()) : 0.0},
                              {"continued_project_dataset", continue_dataset}}},
      {"paper",
       QJsonObject{{"grid_mean_error_mm", paperGrid(project).mean_mm},
                   {"grid_sd_error_mm", paperGrid(project).sd_mm},
                   {"circle_error_mm", paper::kCircleErrorMm},
                   {"drift_with_feedback_mm",
                    QJsonArray{paper::kDriftWithFeedbackMm[0], paper::kDriftWithFeedbackMm[1]}},
                   {"drift_without_feedback_mm", QJsonArray{paper::kDriftWithoutFeedbackMm[0],
                                                            paper::kDriftWithoutFeedbackMm[1]}}}}};
  if (!method_option.empty()) report.insert("method", QString::fromStdString(method_name));
  if (!files.failures().isEmpty()) {  // say in the report what is missing
    report.insert("status", "incomplete");
    report.insert("unwritten_files", files.failuresJson());
  }
  files.write("report.json", QJsonDocument(report).toJson());
  // every file is written: a resume has nothing left to do (after a failed write it rewrites)
  if (journal && files.failures().isEmpty()) journal->appendEnd();
  writeRunManifest(dir, {"run", args, file, train_threads});

  const ReachSummary& g = final_eval.grid_summary;
  std::printf("\nEquilibria run: %s, %d samples (%d excluded), seed %llu\n", project.name.c_str(),
              n_samples, failed_samples, static_cast<unsigned long long>(project.seed));
  std::printf("%-44s %18s %18s\n", "measure", "ours", "paper");
  const PaperGrid paper_grid = paperGrid(project);
  std::printf("%-44s %8.2f +- %-7.2f %8.1f +- %-7.1f\n", "grid reaching error (mm)",
              g.mean_error_mm, g.sd_error_mm, paper_grid.mean_mm, paper_grid.sd_mm);
  std::printf("%-44s %18.2f %18s\n", "grid max error (mm)", g.max_error_mm, "-");
  std::printf("%-44s %18.3f %18s\n", "grid mean stimulation", g.mean_stimulation, "-");
  std::printf("%-44s %18d %18s\n", "grid solutions with a zero component", g.zero_component_count,
              paper_grid.zero_components);
  for (const BatchPrecision& b : batches)
    std::printf("  training precision, samples %3d-%3d (%3d noise-free): %6.2f +- %-6.2f mm\n",
                b.first, b.last - 1, b.count, b.mean_error_mm, b.sd_error_mm);
  if (grid_stimulation.size() == m) {
    std::printf("  mean grid stimulation per muscle:");
    for (int i = 0; i < m; ++i)
      std::printf(" %s %.3f", info.control_names[i].c_str(), grid_stimulation[i]);
    std::printf("\n");
  }
  if (circle.ok) {
    std::printf("%-44s %18.2f %18.1f\n", "circle: mean distance from the circle (mm)",
                circle.mean_path_error_mm, paper::kCircleErrorMm);
    std::printf("%-44s %18.2f %18s\n", "circle: mean distance to active target (mm)",
                circle.mean_target_error_mm, "-");
    std::printf("%-44s %18.2f %18s\n", "circle: same targets held to equilibrium (mm)",
                circle.static_target_error_mm, "-");
  }
  printBeyondThePaper(beyond, circle);
  const std::string drift_fb = QString("%1, %2")
                                   .arg(paper::kDriftWithFeedbackMm[0])
                                   .arg(paper::kDriftWithFeedbackMm[1])
                                   .toStdString();
  const std::string drift_no_fb = QString("%1, %2")
                                      .arg(paper::kDriftWithoutFeedbackMm[0])
                                      .arg(paper::kDriftWithoutFeedbackMm[1])
                                      .toStdString();
  for (const StiffnessRun* r : {&with_fb, &without_fb}) {
    if (!r->ok) continue;
    std::printf("%-44s %8.2f, %-8.2f %18s\n",
                r->with_feedback ? "nullspace drift with feedback, x, y (mm)"
                                 : "nullspace drift without feedback (mm)",
                r->final_drift_mm.x(), r->final_drift_mm.y(),
                (r->with_feedback ? drift_fb : drift_no_fb).c_str());
    for (const auto& [k, e] : r->ellipses)
      std::printf(
          "  stiffness eigenvalues after %3d projections: %7.1f %7.1f N/m (axis %.1f deg)\n", k,
          e.eigenvalues_N_per_m[1], e.eigenvalues_N_per_m[0], e.major_axis_angle_rad * 180 / M_PI);
  }
  std::printf("%-44s %18.1f %18s\n", "wall time total (s)", total_s, "-");
  std::printf(
      "  simulation %.1f s, training %.1f s (%.1f GFLOP/s, %d thread%s), SQP %.1f s (median %.2f "
      "ms), evaluation %.1f s\n",
      tm.simulate_s, tm.train_s, flop / std::max(tm.train_s, 1e-9) / 1e9, train_threads,
      train_threads == 1 ? "" : "s", tm.policy_s, 1e3 * median(tm.policy_solve_s), eval_s);
  std::printf("report: %sreport.json\n", dir.toStdString().c_str());
  if (!files.failures().isEmpty()) {
    files.printFailures("run");
    std::fprintf(stderr, "equilibria run: %d file(s) could not be written; the others are in %s\n",
                 int(files.failures().size()), out.c_str());
    return 1;
  }
  return 0;
}

int reachCommand(const std::vector<std::string>& args) {
  const std::string file = positional(args, {"--target", "--set", "--robot"});
  const std::string target_text = optionValue(args, "--target");
  if (file.empty() || target_text.empty())
    throw UsageError("usage: equilibria reach PROJECT --target x,y");
  Project project = loadWithOverrides(args, file);
  const std::vector<double> t = parseNumberList(target_text, "--target");
  if (t.size() != 2) throw UsageError("--target: expected x,y in metres");
  if (!project.network)
    throw UsageError(file +
                     ": has no trained network (state.network); run 'equilibria run' first and use "
                     "its trained-project.json");
  const std::unique_ptr<Plant> plant_ptr = makePlantFromArgs(project, args);
  Plant& plant = *plant_ptr;
  ForwardModel model = makeForwardModel(plant.info().controlCount(), project.x0_m,
                                        project.babbling.model, project.seed);
  model.setWeights(*project.network);
  const Eigen::Vector2d x_ref(t[0], t[1]);
  const PolicyResult p = solvePolicy(model, x_ref, project.babbling.policy);
  plant.reset(project.seed);
  const Equilibrium e = settle(plant, p.u, project.babbling.settle);
  std::printf("target:     (%.5f, %.5f) m\n", x_ref.x(), x_ref.y());
  std::printf("u*:         %s  (%s, constraint %s, %.2f ms)\n", vecCsv(p.u).toStdString().c_str(),
              p.status.c_str(), p.constraint_met ? "met" : "NOT met (unreachable?)",
              1e3 * p.solve_time_s);
  std::printf("predicted:  (%.5f, %.5f) m\n", p.predicted_x[0], p.predicted_x[1]);
  std::printf("reached:    (%.5f, %.5f) m  (%s, error %.2f mm)\n", e.x[0], e.x[1],
              e.usable() ? "settled" : "did not settle", 1e3 * (e.x - x_ref).norm());
  return e.usable() ? 0 : 1;
}

}  // namespace eq::cli
