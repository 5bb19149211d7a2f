// A sweep (`equilibria sweep`): the list of runs over settings x methods x seeds, its file
// DIR/sweep.json, and the state of every run read from its directory DIR/runs/<id>/.
#pragma once

#include <QJsonObject>
#include <QString>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "app/run_manifest.h"

namespace eq::cli {

/// One varied setting: a `--set` key and the values it takes (as `--set` text).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

/// One run of a sweep.
struct SweepRun {
  int index{0};    ///< position in sweep.json (the Slurm array task id)
  std::string id;  ///< "<method>-seed<S>-<hash>": hash of the exact effective settings
  std::string method{"ours"};
  std::uint64_t seed{1};
  /// The varied settings of this run (axis key, value), in axis order.
  std::vector<std::pair<std::string, std::string>> setting;
  /// Every assignment applied to the project file, in order (common --set, axes, seed).
  std::vector<std::string> overrides;
  QString dir() const { return "runs/" + QString::fromStdString(id); }
  /// "policy.lambda=0, babbling.noise.sigma1=0.033" (empty when nothing is varied).
  QString settingLabel() const;
};

/// A Slurm submission of some of the sweep's array tasks.
struct SweepSubmission {
  std::string job_id;
  std::string array;  ///< the --array value, e.g. "0-7" or "3,5"
};

/// DIR/sweep.json.
struct SweepPlan {
  std::string project_file;  ///< absolute path of the project the runs start from
  std::string project_name;
  std::vector<std::string> common_overrides;  ///< --samples / --set for every run
  std::vector<SweepAxis> axes;                ///< --vary
  std::vector<std::string> methods;
  std::vector<std::uint64_t> seeds;
  std::vector<SweepRun> runs;
  std::string backend{"local"};
  std::string executable;                    ///< the equilibria binary the tasks run
  std::vector<SweepSubmission> submissions;  ///< Slurm job ids, oldest first
};

/// Builds the runs of a sweep: the Cartesian product of the axes, methods and seeds (axes
/// outermost, seeds innermost), each with its project written to DIR/runs/<id>/project.json.
/// Throws ProjectError for a value the project refuses, UsageError for duplicate runs.
void buildSweepRuns(SweepPlan& plan, const QString& dir);

/// Parses `--vary key=v1,v2,...`: values, `[a,b]` lists (for array settings) and inclusive
/// ranges `FROM:TO:STEP`. Throws UsageError naming the option and the value.
SweepAxis parseVary(const std::string& text);
/// Parses `--seeds 1-10` / `1,3,5` / `1-3,7` (non-negative integers). Throws UsageError.
std::vector<std::uint64_t> parseSeedList(const std::string& text);

void saveSweepPlan(const SweepPlan& plan, const QString& dir);
/// Reads DIR/sweep.json; throws UsageError naming the file if it is missing or not a sweep.
SweepPlan loadSweepPlan(const QString& dir);

/// What became of a run, from its directory (and the queue, where known).
enum class RunState { NotStarted, Queued, Running, Done, Failed };
const char* runStateName(RunState s);
struct RunStatus {
  RunState state{RunState::NotStarted};
  std::string message;  ///< why it failed, or where it runs
};
/// The state of `run` from DIR/runs/<id>/ (report.json, task.json). `queue_state` is the
/// scheduler's state of its array task ("RUNNING", "PENDING", ...; empty if unknown).
RunStatus readRunStatus(const QString& dir, const SweepRun& run, const std::string& queue_state);

/// DIR/runs/<id>/task.json: written by the task when it starts and ends (and by the local
/// backend when a worker dies without writing it).
void writeTaskState(const QString& run_dir, const QJsonObject& state);
QJsonObject readTaskState(const QString& run_dir);

/// Writes DIR/manifest.json of the sweep (writeSweepManifest, app/run_manifest.h) from the runs'
/// states (status[i] of plan.runs[i]) and their manifests.
SweepManifestSummary writeSweepManifestOf(const SweepPlan& plan, const QString& dir,
                                          const std::vector<RunStatus>& status);

/// Array task index -> scheduler state ("RUNNING", "PENDING"...) of the sweep's Slurm jobs
/// that squeue still lists; empty without Slurm.
std::vector<std::string> slurmQueueStates(const SweepPlan& plan);

}  // namespace eq::cli
