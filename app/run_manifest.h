// manifest.json of a run directory (issue 17): the program, build, machine, effective settings
// and seed of a run, and the SHA-256 of every result file, so that `equilibria verify` can
// re-run it and say "same bits" or where the first difference is.
#pragma once

#include <QJsonObject>
#include <QString>
#include <string>
#include <vector>

namespace eq {

constexpr const char* kRunManifestFormat = "equilibria-run-manifest";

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

/// The "program" member of a manifest for this binary (version, commit, compiler, flags).
QJsonObject manifestProgramJson();

/// SHA-256 (hex) of a file's bytes; empty if it cannot be read.
QString fileSha256(const QString& path);

/// SHA-256 (hex) of a result file as the manifest records it: of the bytes for most files; for
/// .json files of the document without what is not a result: every member named "timing",
/// "wall_s", "cpu_s", "sum_of_run_s", "jobs", "project_file" or "write_s" removed at any depth, serialised
/// compactly with sorted keys (QJsonDocument::Compact). Empty if the file cannot be read.
QString manifestFileHash(const QString& path);

}  // namespace eq
