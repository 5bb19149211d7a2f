// ErrorCurvePlot: grid reaching error (mean +- sd, mm) against the number of samples, from the
// project history's evaluation entries (one every K samples while babbling, K a setting).
#pragma once

#include <vector>

#include "core/project/project.h"
#include "widgets/eq_plot.h"

namespace eq {

class ErrorCurvePlot : public EqPlot {
  Q_OBJECT

 public:
  explicit ErrorCurvePlot(QWidget* parent = nullptr);

  /// Replaces the curve by the evaluation entries of `history` (other events are skipped).
  void setHistory(const std::vector<HistoryEntry>& history);
  /// Adds one entry if it is an evaluation.
  void appendEntry(const HistoryEntry& entry);
  int pointCount() const { return static_cast<int>(points_.size()); }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  void rebuild();
  std::vector<HistoryEntry> points_;
  QCPGraph* mean_;
  QCPGraph* stimulation_;
  QCPErrorBars* sd_;
};

}  // namespace eq
