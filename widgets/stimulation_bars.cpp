#include "widgets/stimulation_bars.h"

namespace eq {

StimulationBars::StimulationBars(QWidget* parent) : EqPlot(tr("Current stimulation u"), parent) {
  setInteractions(QCP::Interactions());
  yAxis->setLabel(tr("stimulation u"));
  group_ = new QCPBarsGroup(this);
  policy_bars_ = new QCPBars(xAxis, yAxis);
  policy_bars_->setName(tr("policy u"));
  policy_bars_->setPen(QPen(QColor(40, 90, 170)));
  policy_bars_->setBrush(QColor(90, 150, 230, 190));
  applied_bars_ = new QCPBars(xAxis, yAxis);
  applied_bars_->setName(tr("applied u"));
  applied_bars_->setPen(QPen(QColor(190, 90, 20)));
  applied_bars_->setBrush(QColor(240, 140, 40, 200));
  for (QCPBars* b : {policy_bars_, applied_bars_}) {
    b->setWidth(0.38);
    b->setBarsGroup(group_);
  }
  legendBelow(1);
}

void StimulationBars::setMuscleNames(const std::vector<std::string>& names) {
  names_ = names;
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  for (size_t i = 0; i < names.size(); ++i)
    ticker->addTick(double(i), QString::fromStdString(names[i]));
  xAxis->setTicker(ticker);
  setStimulation({}, Eigen::VectorXd::Zero(static_cast<int>(names.size())));
}

void StimulationBars::setStimulation(const Eigen::VectorXd& u_policy, const Eigen::VectorXd& u,
                                     const QString& label) {
  u_policy_ = u_policy;
  u_ = u;
  applied_bars_->setName(label.isEmpty() ? tr("applied u") : label);
  QVector<double> k, vp, va;
  for (int i = 0; i < u.size(); ++i) {
    k << i;
    va << u[i];
    vp << (i < u_policy.size() ? u_policy[i] : 0.0);
  }
  // the policy's u only where there is one (babbling steps), and only then in the legend
  policy_bars_->setVisible(u_policy.size() > 0);
  if (u_policy.size() > 0)
    policy_bars_->addToLegend();
  else
    policy_bars_->removeFromLegend();
  policy_bars_->setData(k, vp, true);
  applied_bars_->setData(k, va, true);
  scheduleReplot();
}

void StimulationBars::autoRange() {
  xAxis->setRange(-0.6, std::max<double>(1, names_.size()) - 0.4);
  // muscle names upright when there is room for them, else turned (no "EEBiFBiE")
  const bool crowded = axisRect()->width() < 42 * std::max<int>(1, names_.size());
  xAxis->setTickLabelRotation(crowded ? 90 : 0);
  const double top = std::max(
      {0.3, u_.size() ? u_.maxCoeff() : 0.0, u_policy_.size() ? u_policy_.maxCoeff() : 0.0});
  yAxis->setRange(0, std::min(1.05, top * 1.25));
}

QString StimulationBars::csv() const {
  QString out = "muscle,u_policy,u_applied\n";
  for (int i = 0; i < u_.size(); ++i)
    out += QString("%1,%2,%3\n")
               .arg(i < int(names_.size()) ? QString::fromStdString(names_[i]) : QString::number(i))
               .arg(i < u_policy_.size() ? QString::number(u_policy_[i], 'g', 10) : QString())
               .arg(u_[i], 0, 'g', 10);
  return out;
}

}  // namespace eq
