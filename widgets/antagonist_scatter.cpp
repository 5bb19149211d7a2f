#include "widgets/antagonist_scatter.h"

namespace eq {

AntagonistScatter::AntagonistScatter(QWidget* parent) : EqPlot(tr("Flexor vs extensor"), parent) {
  noisy_ = addGraph();
  clean_ = addGraph();
  noisy_->setName(tr("with noise"));
  clean_->setName(tr("without noise"));
  for (auto [g, c] : {std::pair{noisy_, QColor(240, 140, 40, 170)},
                      std::pair{clean_, QColor(40, 110, 200, 200)}}) {
    g->setLineStyle(QCPGraph::lsNone);
    g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, c, c, 4));
    g->setAdaptiveSampling(false);
  }
  legendBelow(2);
  setPair(0, 1, "EF", "EE");
}

void AntagonistScatter::setPair(int first, int second, const QString& a, const QString& b) {
  first_ = first;
  second_ = second;
  first_name_ = a;
  second_name_ = b;
  xAxis->setLabel(tr("%1 stimulation").arg(a));
  yAxis->setLabel(tr("%1 stimulation").arg(b));
  scheduleReplot();
}

void AntagonistScatter::add(const Sample& s) {
  if (s.u.size() <= std::max(first_, second_)) return;
  points_.emplace_back(s.u[first_], s.u[second_]);
  (s.noisy ? noisy_ : clean_)->addData(s.u[first_], s.u[second_]);
}

void AntagonistScatter::setSamples(const std::vector<Sample>& samples) {
  points_.clear();
  noisy_->data()->clear();
  clean_->data()->clear();
  for (const Sample& s : samples) add(s);
  scheduleReplot();
}

void AntagonistScatter::appendSample(const Sample& sample) {
  add(sample);
  scheduleReplot();
}

void AntagonistScatter::autoRange() {
  double top = 0.3;
  for (const auto& [a, b] : points_) top = std::max({top, a, b});
  xAxis->setRange(0, std::min(1.0, top * 1.1));
  yAxis->setRange(0, std::min(1.0, top * 1.1));
}

QString AntagonistScatter::csv() const {
  QString out = QString("%1_u,%2_u\n").arg(first_name_, second_name_);
  for (const auto& [a, b] : points_)
    out += QString("%1,%2\n").arg(a, 0, 'g', 10).arg(b, 0, 'g', 10);
  return out;
}

}  // namespace eq
