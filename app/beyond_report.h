// The report of the evaluations beyond the paper (core/eval/tracking.h; the engine runs them in
// its final stage) for `run`: its part of report.json, of the text table and its CSV files,
// beside the paper's rows.
#pragma once

#include <QJsonObject>
#include <QString>

#include "core/eval/tracking.h"
#include "core/learn/forward_model.h"
#include "core/plant/plant.h"

namespace eq {

struct EvaluationConfig;

/// report.json's "tracking" object: the mode's settings, its circle errors beside the static
/// ones of the paper's mode, and the error-vs-duration rows.
QJsonObject beyondJson(const BeyondThePaper& b, const EvaluationConfig& evaluation);
/// The lines of `run`'s text table (tracking beside the static circle, drift-free nullspace).
void printBeyondThePaper(const BeyondThePaper& b, const CircleEvaluation& paper_circle);
/// tracking_circle.csv, circle_error_vs_duration.csv and stiffness_drift_free.csv in dir.
void writeBeyondFiles(const BeyondThePaper& b, const QString& dir);

}  // namespace eq
