#include "widgets/comparison_plot.h"

#include <algorithm>

namespace eq {

ComparisonPlot::ComparisonPlot(QWidget* parent) : EqPlot(tr("Method comparison"), parent) {
  setInteractions(QCP::Interactions());
  yAxis->setLabel(tr("grid error (mm)"));
  yAxis2->setVisible(true);
  yAxis2->setLabel(tr("mean stimulation"));
  auto* group = new QCPBarsGroup(this);
  error_ = new QCPBars(xAxis, yAxis);
  error_->setName(tr("grid error, mean ± sd"));
  error_->setPen(QPen(QColor(40, 90, 170)));
  error_->setBrush(QColor(90, 150, 230, 200));
  stimulation_ = new QCPBars(xAxis, yAxis2);
  stimulation_->setName(tr("mean stimulation"));
  stimulation_->setPen(QPen(QColor(190, 90, 20)));
  stimulation_->setBrush(QColor(240, 140, 40, 200));
  for (QCPBars* b : {error_, stimulation_}) {
    b->setWidth(0.38);
    b->setBarsGroup(group);
  }
  sd_ = new QCPErrorBars(xAxis, yAxis);
  sd_->setDataPlottable(error_);
  sd_->removeFromLegend();
  legendBelow(2);
  caption_ = new QCPTextElement(this,
                                tr("Evaluate > Compare methods babbles every method with this "
                                   "project's budget"),
                                QFont(font().family(), std::max(7, font().pointSize() - 2)));
  plotLayout()->insertRow(0);
  plotLayout()->addElement(0, 0, caption_);
  setToolTip(
      tr("The paper's Fig. 6: every method babbles the same budget from u0 (same targets, "
         "noise, network and training), then reaches the evaluation grid"));
}

void ComparisonPlot::setResults(const std::vector<MethodResult>& results) {
  results_ = results;
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  QVector<double> k, err, sd, stim;
  for (size_t i = 0; i < results.size(); ++i) {
    ticker->addTick(double(i), QString::fromStdString(results[i].name));
    k << double(i);
    err << (results[i].ok ? results[i].grid.mean_error_mm : 0.0);
    sd << (results[i].ok ? results[i].grid.sd_error_mm : 0.0);
    stim << (results[i].ok ? results[i].grid.mean_stimulation : 0.0);
  }
  xAxis->setTicker(ticker);
  error_->setData(k, err, true);
  sd_->setData(sd);
  stimulation_->setData(k, stim, true);
  if (!results.empty())
    caption_->setText(tr("after %1 samples per method").arg(results.front().samples));
  scheduleReplot();
}

void ComparisonPlot::autoRange() {
  double top = 1, stim = 0.05;
  for (const MethodResult& r : results_)
    if (r.ok) {
      top = std::max(top, r.grid.mean_error_mm + r.grid.sd_error_mm);
      stim = std::max(stim, r.grid.mean_stimulation);
    }
  xAxis->setRange(-0.6, std::max<double>(1, results_.size()) - 0.4);
  yAxis->setRange(0, top * 1.1);
  yAxis2->setRange(0, stim * 1.25);
}

QString ComparisonPlot::csv() const {
  QString out =
      "method,label,ok,samples,mean_error_mm,sd_error_mm,median_error_mm,max_error_mm,"
      "mean_stimulation,zero_component_solutions,unsettled,wall_s,message\n";
  for (const MethodResult& r : results_)
    out += QString("%1,\"%2\",%3,%4,%5,%6,%7,%8,%9,%10,%11,%12,\"%13\"\n")
               .arg(QString::fromStdString(r.name), QString::fromStdString(r.label))
               .arg(r.ok ? 1 : 0)
               .arg(r.samples)
               .arg(r.grid.mean_error_mm)
               .arg(r.grid.sd_error_mm)
               .arg(r.grid.median_error_mm)
               .arg(r.grid.max_error_mm)
               .arg(r.grid.mean_stimulation)
               .arg(r.grid.zero_component_count)
               .arg(r.grid.failed)
               .arg(r.wall_s, 0, 'f', 1)
               .arg(QString::fromStdString(r.message));
  return out;
}

}  // namespace eq
