// The report of `equilibria compare`: per-method aggregates over seeds, the paper's claims
// checked on them, and the table (summary.md), summary.csv, compare.json, error_vs_samples.csv.
#pragma once

#include "app/run_files.h"

#include <QJsonObject>
#include <QString>
#include <cstdint>
#include <string>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/baselines.h"
#include "core/project/project.h"
#include "core/run/experiment_engine.h"

namespace eq::cli {

/// One (method, seed) run of a comparison.
struct CompareRun {
  Method method{Method::Ours};
  std::uint64_t seed{1};
  QString dir;  // relative to the compare directory
  bool ok{false};
  std::string failure;            // empty when ok
  std::vector<CurvePoint> curve;  ///< every evaluate_every samples and at the end
  ReachSummary final_grid;        ///< after the full budget
  int samples{0}, failed_samples{0}, usable_samples{0};
  int dataset_zero_component{0};  ///< usable samples with a component below 1e-3
  double wall_s{0}, simulate_s{0}, train_s{0}, policy_s{0}, evaluation_s{0};  ///< [s]
  double cpu_s{0};  ///< CPU time of the run's thread [s] (wall_s minus waiting for a core)
};

/// What the comparison ran.
struct CompareSetup {
  std::string file;  ///< the project file
  const Project& base;
  std::vector<Method> methods;
  std::vector<std::uint64_t> seeds;
  int jobs{1};
  double wall_s{0.0};
  std::vector<std::string> overrides;  ///< the --set assignments (and babbling.samples)
};

/// Writes compare.json, summary.md, summary.csv and error_vs_samples.csv into `dir` and returns the
/// markdown table with the checked claims. Throws std::runtime_error if a file cannot be written.
QString writeCompareReport(const QString& dir, const CompareSetup& setup,
                           const std::vector<CompareRun>& runs);
/// The runs recorded in a compare.json (the inverse of its "runs" array), so that the report can
/// be rewritten without running again (`compare --summarize DIR`).
std::vector<CompareRun> compareRunsFromJson(const QJsonObject& report);
/// One run as compare.json's "runs" array holds it (also each run's runs/.../run.json), and back.
QJsonObject compareRunJson(const CompareRun& run);
CompareRun compareRunFromJson(const QJsonObject& run);
/// The summary's JSON fields (counts, errors in mm, stimulation, zero-component solutions).
QJsonObject reachSummaryJson(const ReachSummary& s);
/// Writes `text` to `path` (UTF-8); throws std::runtime_error if it cannot.

}  // namespace eq::cli
