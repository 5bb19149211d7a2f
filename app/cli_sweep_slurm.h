// The Slurm backend of `equilibria sweep`: DIR/sweep.sbatch, a job array with one task per run,
// each task `equilibria sweep-task DIR --index $SLURM_ARRAY_TASK_ID`.
#pragma once

#include <QString>
#include <string>
#include <vector>

#include "app/cli_sweep_plan.h"

namespace eq::cli {

/// The job array's resources (sbatch options of the same names).
struct SlurmOptions {
  std::string partition;           ///< empty: the cluster's default partition
  std::string time{"02:00:00"};    ///< per task; a 1200-sample human-arm run takes ~2 min
  int cpus_per_task{1};            ///< a run trains on one thread
  std::string mem{"2G"};           ///< per task
  std::vector<std::string> extra;  ///< --sbatch-arg, one #SBATCH line each
  bool dry_run{false};             ///< write sweep.sbatch, do not submit
};
/// Throws UsageError for a bad --cpus-per-task.
SlurmOptions slurmOptionsFromArgs(const std::vector<std::string>& args);

/// "0-3,5,7-8" for sorted indices.
std::string arraySpec(const std::vector<int>& indices);
/// The text of DIR/sweep.sbatch for all of the plan's runs.
QString sbatchScript(const SweepPlan& plan, const QString& dir, const SlurmOptions& options);

/// Writes DIR/sweep.sbatch and, unless a dry run, submits the array tasks `todo` with
/// `sbatch --parsable --array=...`, recording the job id in plan.submissions. Returns 0, or 1
/// (with sbatch's message on stderr) if sbatch fails or is missing.
int submitToSlurm(SweepPlan& plan, const QString& dir, const std::vector<int>& todo,
                  const SlurmOptions& options);

}  // namespace eq::cli
