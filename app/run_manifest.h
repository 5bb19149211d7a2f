// manifest.json of a run directory (issue 17): the program, build, machine, effective settings
// and seed of a run, and the SHA-256 of every result file, so that `equilibria verify` can
// re-run it and say "same bits" or where the first difference is.
#pragma once

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <string>
#include <vector>

namespace eq {

constexpr const char* kRunManifestFormat = "equilibria-run-manifest";
constexpr const char* kSweepManifestFormat = "equilibria-sweep-manifest";
/// A sweep run's task state (app/cli_sweep_plan.cpp), beside the run's files: not a result.
constexpr const char* kSweepTaskStateFile = "task.json";

/// What a command passes to writeRunManifest.
struct RunManifestInput {
  std::string command;                 ///< "run", "compare", "sweep", ...
  std::vector<std::string> arguments;  ///< the subcommand's arguments as given (PROJECT first)
  std::string project_file;            ///< the PROJECT argument
  int training_threads{1};             ///< threads of one train call (TrainConfig::threads)
};

/// Writes DIR/manifest.json after a command has written its files into DIR. It records the
/// program (version, git commit baked in at configure time, compiler, flags), the machine (CPU
/// model, ISA flags, the training kernels ForwardModel::trainingKernels() selects), the project
/// file's SHA-256, the effective project (file + --samples/--seed/--set, without learned state)
/// and its SHA-256, the seed, and manifestFileHash() of every .csv and .json file under DIR
/// (sorted by path; other files, e.g. summary.md with its wall times, are listed as not hashed).
/// command.options holds the arguments without PROJECT and --out DIR: what verify re-runs.
/// Throws std::runtime_error naming the file if it cannot be written.
void writeRunManifest(const QString& dir, const RunManifestInput& input);

/// One run of a sweep as the sweep's manifest records it.
struct SweepManifestRun {
  QString id;     ///< the run's id
  QString dir;    ///< its directory, relative to the sweep's ("runs/<id>")
  QString state;  ///< "done", "failed", ... (runStateName)
};

/// What writeSweepManifest covered: the runs whose manifest.json it recorded, and the
/// finished runs without a readable one.
struct SweepManifestSummary {
  int covered{0};
  QStringList missing;  ///< ids of finished runs without a run manifest
};

/// Writes DIR/manifest.json of a sweep (format kSweepManifestFormat): this program and machine,
/// the SHA-256 of DIR/sweep.json and of the project file, and per run its state and, if it has
/// a manifest.json (every finished run does: it is an ordinary `run`), that file's SHA-256, the
/// program and machine it records, and "results_sha256", the SHA-256 of its "files" list (the
/// hashes of every result: equal for equal results on any machine). `equilibria verify` checks
/// a run directory of the sweep. Throws std::runtime_error if the file cannot be written.
SweepManifestSummary writeSweepManifest(const QString& dir, const QString& project_file,
                                        const std::vector<SweepManifestRun>& runs);

/// The "program" member of a manifest for this binary (version, commit, compiler, flags).
QJsonObject manifestProgramJson();

/// SHA-256 (hex) of a file's bytes; empty if it cannot be read.
QString fileSha256(const QString& path);

/// SHA-256 (hex) of a result file as the manifest records it: of the bytes for most files; for
/// .json files of the document without what is not a result: every member named "timing",
/// "wall_s", "cpu_s", "sum_of_run_s", "jobs", "project_file", "write_s" or "journal" (the journal's
/// bookkeeping: a resumed run has the same results) removed at any depth, serialised
/// compactly with sorted keys (QJsonDocument::Compact). Empty if the file cannot be read.
QString manifestFileHash(const QString& path);

}  // namespace eq
