// The CSV files that `run` and `compare` write for every run (dataset, grid), and their helpers.
#pragma once

#include <Eigen/Core>
#include <QString>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"

namespace eq {

/// Writes `text` to `path`; throws std::runtime_error naming the path if it cannot.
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
