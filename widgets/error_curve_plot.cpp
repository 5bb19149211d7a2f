#include "widgets/error_curve_plot.h"

#include <algorithm>

namespace eq {

ErrorCurvePlot::ErrorCurvePlot(QWidget* parent) : EqPlot(tr("Error vs samples"), parent) {
  xAxis->setLabel(tr("samples"));
  yAxis->setLabel(tr("grid error (mm), mean ± sd"));
  xAxis->ticker()->setTickCount(4);
  yAxis2->setVisible(true);
  yAxis2->setLabel(tr("mean stimulation"));
  mean_ = addGraph();
  mean_->setPen(QPen(QColor(40, 110, 200), 2));
  mean_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, 6));
  mean_->setName(tr("grid error"));
  sd_ = new QCPErrorBars(xAxis, yAxis);
  sd_->setDataPlottable(mean_);
  sd_->setPen(QPen(QColor(40, 110, 200, 150)));
  sd_->removeFromLegend();
  stimulation_ = addGraph(xAxis, yAxis2);
  stimulation_->setPen(QPen(QColor(230, 120, 30), 1.5, Qt::DashLine));
  stimulation_->setName(tr("mean stimulation"));
  legendBelow(2);
}

void ErrorCurvePlot::setHistory(const std::vector<HistoryEntry>& history) {
  points_.clear();
  for (const HistoryEntry& e : history)
    if (e.event == "evaluation") points_.push_back(e);
  rebuild();
}

void ErrorCurvePlot::appendEntry(const HistoryEntry& entry) {
  if (entry.event != "evaluation") return;
  points_.push_back(entry);
  rebuild();
}

void ErrorCurvePlot::rebuild() {
  std::vector<HistoryEntry> sorted = points_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const HistoryEntry& a, const HistoryEntry& b) {
    return a.samples < b.samples;
  });
  QVector<double> n, mean, sd, stim;
  for (const HistoryEntry& e : sorted)
    n << e.samples, mean << e.grid_mean_error_mm, sd << e.grid_sd_error_mm,
        stim << e.grid_mean_stimulation;
  mean_->setData(n, mean, true);
  sd_->setData(sd);
  stimulation_->setData(n, stim, true);
  scheduleReplot();
}

void ErrorCurvePlot::autoRange() {
  if (points_.empty()) {
    xAxis->setRange(0, 100);
    yAxis->setRange(0, 10);
    yAxis2->setRange(0, 0.5);
    return;
  }
  double top = 0, right = 0, stim = 0;
  for (const HistoryEntry& e : points_) {
    top = std::max(top, e.grid_mean_error_mm + e.grid_sd_error_mm);
    right = std::max(right, double(e.samples));
    stim = std::max(stim, e.grid_mean_stimulation);
  }
  xAxis->setRange(0, right * 1.05 + 1);
  yAxis->setRange(0, top * 1.1 + 0.1);
  yAxis2->setRange(0, stim * 1.2 + 0.01);
}

QString ErrorCurvePlot::csv() const {
  QString out = "samples,mean_error_mm,sd_error_mm,mean_stimulation,note\n";
  for (const HistoryEntry& e : points_)
    out += QString("%1,%2,%3,%4,%5\n")
               .arg(e.samples)
               .arg(e.grid_mean_error_mm)
               .arg(e.grid_sd_error_mm)
               .arg(e.grid_mean_stimulation)
               .arg(QString::fromStdString(e.note));
  return out;
}

}  // namespace eq
