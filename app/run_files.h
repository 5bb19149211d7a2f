// The CSV files that `run` and `compare` write for every run (dataset, grid), and their helpers.
#pragma once

#include <Eigen/Core>
#include <QJsonArray>
#include <QString>
#include <QStringList>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"

namespace eq {

struct Project;

/// The files of one output directory. Every write is atomic (writeFileAtomically) and is tried
/// even after an earlier one failed: a failure is recorded, not thrown, so that one full disk or
/// bad path does not throw the rest of a run away (issue 16.2). The run reports failures() and
/// exits 1.
class OutputFiles {
 public:
  explicit OutputFiles(QString dir) : dir_(std::move(dir)) {}
  /// Writes DIR/name; false (and recorded) on failure.
  bool write(const QString& name, const QByteArray& bytes);
  bool write(const QString& name, const QString& text) { return write(name, text.toUtf8()); }
  bool saveProject(const QString& name, const Project& project);
  /// A failure of a write made elsewhere (a WriteError's message), reported with the others.
  void recordFailure(const QString& message) { failures_ << message; }
  /// "DIR/name: cannot be written (OS error)", one per failed write, in order.
  const QStringList& failures() const { return failures_; }
  QJsonArray failuresJson() const { return QJsonArray::fromStringList(failures_); }
  /// Prints every failure to stderr, prefixed by `command`.
  void printFailures(const char* command) const;

 private:
  QString dir_;
  QStringList failures_;
};

/// Writes `text` to `path` atomically (writeFileAtomically); throws WriteError naming the path
/// and the OS error if it cannot, leaving a previous file intact.
void writeTextFile(const QString& path, const QString& text);
/// "v1,v2,..." with 10 significant digits.
QString vecCsv(const Eigen::VectorXd& v);
/// "prefix1,prefix2,...,prefixN".
QString csvHeader(const QString& prefix, int n);
/// dataset.csv: index, u, u_policy, x, x_ref, usable, noisy, settle time per sample.
QString datasetCsv(const Dataset& dataset, int controls);
/// grid.csv: the reaches in the order reached.
QString gridCsv(const std::vector<ReachResult>& reaches, int controls);

}  // namespace eq
