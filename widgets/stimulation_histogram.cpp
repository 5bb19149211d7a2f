#include "widgets/stimulation_histogram.h"

#include <algorithm>
#include <cmath>

namespace eq {

StimulationHistogram::StimulationHistogram(QWidget* parent)
    : EqPlot(tr("Stimulation histograms"), parent) {
  setInteractions(QCP::Interactions());
}

void StimulationHistogram::setMuscleNames(const std::vector<std::string>& names, int bins) {
  names_ = names;
  bins_ = std::max(1, bins);
  counts_.assign(names.size(), std::vector<int>(bins_, 0));
  bars_.clear();
  clearPlottables();
  plotLayout()->clear();
  // a grid of small panels, two rows
  const int n = static_cast<int>(names.size());
  const int cols = std::max(1, (n + 1) / 2);
  for (int i = 0; i < n; ++i) {
    auto* rect = new QCPAxisRect(this);
    plotLayout()->addElement(i / cols, i % cols, rect);
    styleAxes(rect);
    rect->setupFullAxesBox(false);
    QCPAxis* x = rect->axis(QCPAxis::atBottom);
    QCPAxis* y = rect->axis(QCPAxis::atLeft);
    x->setRange(0, 1);
    QSharedPointer<QCPAxisTickerFixed> fixed(new QCPAxisTickerFixed);
    fixed->setTickStep(0.5);
    x->setTicker(fixed);
    y->ticker()->setTickCount(3);
    x->setLabel(QString::fromStdString(names[i]) + " u");
    QFont f = font();
    f.setPointSize(std::max(7, f.pointSize() - 2));
    x->setTickLabelFont(f);
    y->setTickLabelFont(f);
    x->setLabelFont(f);
    auto* bars = new QCPBars(x, y);
    bars->setWidth(1.0 / bins_);
    bars->setPen(QPen(QColor(40, 90, 170)));
    bars->setBrush(QColor(90, 150, 230, 170));
    bars_.push_back(bars);
  }
  push();
}

void StimulationHistogram::add(const Eigen::VectorXd& u) {
  for (int i = 0; i < std::min<int>(u.size(), counts_.size()); ++i) {
    const int b = std::clamp(static_cast<int>(std::floor(u[i] * bins_)), 0, bins_ - 1);
    ++counts_[i][b];
  }
}

void StimulationHistogram::setSamples(const std::vector<Sample>& samples) {
  for (std::vector<int>& c : counts_) std::fill(c.begin(), c.end(), 0);
  for (const Sample& s : samples) add(s.u);
  push();
}

void StimulationHistogram::appendSample(const Sample& sample) {
  add(sample.u);
  push();
}

void StimulationHistogram::push() {
  for (size_t i = 0; i < bars_.size(); ++i) {
    QVector<double> centre, value;
    for (int b = 0; b < bins_; ++b) centre << (b + 0.5) / bins_, value << counts_[i][b];
    bars_[i]->setData(centre, value, true);
  }
  scheduleReplot();
}

void StimulationHistogram::autoRange() {
  int top = 1;
  for (const std::vector<int>& c : counts_)
    top = std::max(top, *std::max_element(c.begin(), c.end()));
  for (QCPBars* b : bars_) {
    b->keyAxis()->setRange(0, 1);
    b->valueAxis()->setRange(0, top * 1.1);
  }
}

QString StimulationHistogram::csv() const {
  QString out = "bin_low,bin_high";
  for (const std::string& n : names_) out += "," + QString::fromStdString(n);
  out += "\n";
  for (int b = 0; b < bins_; ++b) {
    out += QString("%1,%2").arg(double(b) / bins_).arg(double(b + 1) / bins_);
    for (const std::vector<int>& c : counts_) out += QString(",%1").arg(c[b]);
    out += "\n";
  }
  return out;
}

}  // namespace eq
