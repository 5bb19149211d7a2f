#include "widgets/reach_panel.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QListWidget>
#include <QSpinBox>
#include <QVBoxLayout>

namespace eq {
namespace {
QString samplesText(int n) {
  return n == 1 ? QObject::tr("1 sample") : QObject::tr("%1 samples").arg(n);
}
}  // namespace

ReachPanel::ReachPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  auto* hint =
      new QLabel(tr("Click in the arm view to reach a target, drag for a sequence."), this);
  hint->setWordWrap(true);
  layout->addWidget(hint);
  auto* form = new QFormLayout;
  steps_ = new QSpinBox(this);
  steps_->setRange(0, 20);
  steps_->setValue(5);
  steps_->setToolTip(tr("Feedback steps (eq. 8) after the policy's reach, 0 .. 20"));
  gain_ = new QDoubleSpinBox(this);
  gain_->setRange(0.05, 1.0);
  gain_->setSingleStep(0.05);
  gain_->setValue(0.8);
  gain_->setToolTip(tr("Feedback gain alpha of eq. 8, 0.05 .. 1"));
  speed_ = new QComboBox(this);
  const std::pair<const char*, double> speeds[] = {{"0.25x (slow motion)", 0.25},
                                                   {"0.5x", 0.5},
                                                   {"1x (real time)", 1.0},
                                                   {"2x", 2.0},
                                                   {"4x", 4.0},
                                                   {"instant", 0.0}};
  for (const auto& [name, factor] : speeds) speed_->addItem(tr(name), factor);
  speed_->setCurrentIndex(2);
  speed_->setToolTip(tr("Playback speed of the simulated transient"));
  form->addRow(tr("feedback steps"), steps_);
  form->addRow(tr("feedback gain"), gain_);
  form->addRow(tr("playback"), speed_);
  layout->addLayout(form);
  model_ = new QLabel(this);
  model_->setWordWrap(true);
  layout->addWidget(model_);
  target_ = new QLabel(tr("no target yet"), this);
  target_->setWordWrap(true);
  layout->addWidget(target_);
  phases_ = new QListWidget(this);
  phases_->setToolTip(tr("Hand error after the policy's reach and after each feedback step"));
  layout->addWidget(phases_, 1);
  connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this] { emit playbackSpeedChanged(playbackSpeed()); });
}

ReachRequest ReachPanel::makeRequest(const Eigen::Vector2d& x_ref_m) const {
  ReachRequest r;
  r.x_ref_m = x_ref_m;
  r.feedback_steps = steps_->value();
  r.feedback_gain = gain_->value();
  return r;
}

double ReachPanel::playbackSpeed() const { return speed_->currentData().toDouble(); }

void ReachPanel::setFeedbackSteps(int steps) { steps_->setValue(steps); }

void ReachPanel::clear() {
  target_->setText(tr("no target yet"));
  phases_->clear();
}

void ReachPanel::setModelState(int samples, bool noisy_plant) {
  samples_ = samples;
  noisy_plant_ = noisy_plant;
  if (samples < kFewSamples) {
    model_->setText(tr("The model has seen %1: babble first (Step or Run), or a reach is a "
                       "guess.")
                        .arg(samplesText(samples)));
    model_->setStyleSheet("color: #b05000;");
  } else {
    model_->setText(tr("The model has learnt from %1.").arg(samplesText(samples)));
    model_->setStyleSheet(QString());
  }
}

void ReachPanel::startTarget(const Eigen::Vector2d& x) {
  target_->setText(tr("target (%1, %2) m").arg(x.x(), 0, 'f', 4).arg(x.y(), 0, 'f', 4));
  phases_->clear();
}

void ReachPanel::addPhase(const ReachPhase& p) {
  QString line = p.index == 0
                     ? tr("policy: %1 mm").arg(1e3 * p.error_m, 0, 'f', 2)
                     : tr("feedback %1: %2 mm").arg(p.index).arg(1e3 * p.error_m, 0, 'f', 2);
  // a simulated sensor: what eq. 8 sees is the measurement, the simulation knows the truth
  if (p.true_error_m >= 0) line += tr(" measured, hand %1 mm").arg(1e3 * p.true_error_m, 0, 'f', 2);
  if (p.index == 0 && !p.reachable)
    line +=
        tr("  — unreachable on the model (closest %1 mm away)").arg(1e3 * p.model_gap_m, 0, 'f', 1);
  if (!p.settled) line += tr("  (did not settle)");
  if (p.index == 0) policy_error_m_ = p.error_m;
  auto* item = new QListWidgetItem(line, phases_);
  if (p.index == 0 && !p.reachable) item->setForeground(QColor(190, 20, 20));
  if (p.index == 0 && samples_ < kFewSamples)
    new QListWidgetItem(tr("  untrained model (%1): babble first").arg(samplesText(samples_)),
                        phases_);
  if (p.index == 0 && p.true_error_m >= 0)
    new QListWidgetItem(tr("  measured: with sensor noise, as eq. 8 sees it;\n"
                           "  hand: the simulation's true distance"),
                        phases_);
  // eq. 8 corrects with the measured hand: on a plant with sensor noise or hysteresis the
  // correction can chase the noise (and, unless each phase starts from rest, the history)
  if (p.last && p.index > 0 && noisy_plant_ && p.error_m > policy_error_m_)
    new QListWidgetItem(p.from_rest
                            ? tr("  feedback raised the measured error: eq. 8 corrects\n"
                                 "  from a noisy measurement; try fewer steps or a lower gain")
                            : tr("  feedback raised the error: this plant has sensor\n"
                                 "  noise and hysteresis; try 0 or 1 feedback steps"),
                        phases_);
  phases_->scrollToBottom();
}

}  // namespace eq
