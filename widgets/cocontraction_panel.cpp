#include "widgets/cocontraction_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QScrollArea>
#include <QGridLayout>
#include <QLabel>
#include <QSlider>
#include <QVBoxLayout>
#include <cmath>

namespace eq {

CocontractionPanel::CocontractionPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  auto* intro = new QLabel(tr("Raise co-contraction at the current target without moving the hand "
                              "(nullspace of the muscle Jacobian, eq. 14)."),
                           this);
  intro->setWordWrap(true);
  layout->addWidget(intro);
  grid_ = new QGridLayout;
  layout->addLayout(grid_);
  auto* level_row = new QGridLayout;
  level_ = new QSlider(Qt::Horizontal, this);
  level_->setRange(0, kMaxLevel);
  level_->setToolTip(tr("Global level: the number of nullspace projections of delta_a applied from "
                        "the reached stimulation (0 .. %1)")
                         .arg(kMaxLevel));
  level_label_ = new QLabel(this);
  level_row->addWidget(new QLabel(tr("level"), this), 0, 0);
  level_row->addWidget(level_, 0, 1);
  level_row->addWidget(level_label_, 0, 2);
  layout->addLayout(level_row);
  feedback_ = new QCheckBox(tr("feedback term (holds the hand)"), this);
  feedback_->setChecked(true);
  feedback_->setToolTip(
      tr("Eq. 14 with the pseudoinverse feedback term; off: nullspace steps only, "
         "the hand drifts"));
  layout->addWidget(feedback_);
  // stiffness on command: the drift-free walk until the measured stiffness meets the request
  auto* stiffen_row = new QGridLayout;
  stiffen_mode_ = new QComboBox(this);
  stiffen_mode_->addItem(tr("min stiffness"));
  stiffen_mode_->addItem(tr("scale stiffness"));
  stiffen_mode_->setToolTip(
      tr("Ask for the smallest eigenvalue of the hand stiffness in N/m, or "
         "for a factor on the smallest eigenvalue measured at the target now "
         "(a scale of today's ellipse)"));
  min_stiffness_ = new QDoubleSpinBox(this);
  stiffen_ = new QPushButton(tr("Stiffen"), this);
  stiffen_outcome_ = new QLabel(this);
  stiffen_outcome_->setWordWrap(true);
  stiffen_row->addWidget(stiffen_mode_, 0, 0);
  stiffen_row->addWidget(min_stiffness_, 0, 1);
  stiffen_row->addWidget(stiffen_, 0, 2);
  layout->addLayout(stiffen_row);
  layout->addWidget(stiffen_outcome_);
  setStiffenMode(0);
  connect(stiffen_mode_, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          &CocontractionPanel::setStiffenMode);
  connect(stiffen_, &QPushButton::clicked, this, [this] {
    NullspaceRequest r = request();
    if (stiffen_mode_->currentIndex() == 0) {
      r.min_stiffness_N_per_m = min_stiffness_->value();
      stiffen_outcome_->setText(
          tr("stiffening to %1 N/m …").arg(r.min_stiffness_N_per_m, 0, 'f', 0));
    } else {
      r.stiffen_scale = min_stiffness_->value();
      stiffen_outcome_->setText(
          tr("stiffening to %1 times today's minor eigenvalue …").arg(r.stiffen_scale, 0, 'f', 2));
    }
    emit nullspaceRequested(r);
  });
  progress_ = new QLabel(this);
  drift_ = new QLabel(this);
  stiffness_ = new QLabel(this);
  drift_->setStyleSheet("font-weight: bold;");
  for (QLabel* l : {progress_, drift_, stiffness_}) {
    l->setWordWrap(true);
    layout->addWidget(l);
  }
  layout->addStretch(1);
  connect(level_, &QSlider::valueChanged, this, &CocontractionPanel::changed);
  connect(feedback_, &QCheckBox::toggled, this, &CocontractionPanel::changed);
  setMuscleNames({"EF", "EE", "BiF", "BiE", "SF", "SE"});
  updateLabels();
}

void CocontractionPanel::setStiffenMode(int mode) {
  // the spin box holds the other mode's value while hidden: each mode keeps what was typed
  const bool scale = mode == 1;
  if (min_stiffness_->suffix().isEmpty()) {
    // first call: nothing typed yet
  } else if (scale) {
    asked_N_per_m_ = min_stiffness_->value();
  } else {
    asked_scale_ = min_stiffness_->value();
  }
  QSignalBlocker block(min_stiffness_);
  min_stiffness_->setDecimals(scale ? 2 : 0);
  min_stiffness_->setRange(scale ? 1.01 : 1.0, scale ? 50.0 : 5000.0);
  min_stiffness_->setSingleStep(scale ? 0.1 : 1.0);
  min_stiffness_->setSuffix(scale ? tr(" x") : tr(" N/m"));
  min_stiffness_->setValue(scale ? asked_scale_ : asked_N_per_m_);
  min_stiffness_->setToolTip(
      scale ? tr("Stiffness on command: the smallest eigenvalue of the hand stiffness wanted, as a "
                 "factor on the one measured at the target before the walk (1.01 .. 50); force "
                 "probes measure it while the nullspace walk (eq. 14, drift-free) goes on")
            : tr("Stiffness on command: the smallest eigenvalue of the hand stiffness wanted at "
                 "the target (1 .. 5000 N/m), measured by force probes while the nullspace walk "
                 "(eq. 14, drift-free) goes on"));
  stiffen_->setToolTip(min_stiffness_->toolTip());
}

void CocontractionPanel::setMuscleNames(const std::vector<std::string>& names) {
  for (QSlider* s : deltas_) delete s;
  for (QLabel* l : delta_labels_) delete l;
  for (QLabel* l : muscle_labels_) delete l;
  deltas_.clear();
  delta_labels_.clear();
  muscle_labels_.clear();
  for (size_t i = 0; i < names.size(); ++i) {
    auto* name = new QLabel(QString::fromStdString(names[i]), this);
    auto* slider = new QSlider(Qt::Horizontal, this);
    slider->setRange(-kDeltaSteps, kDeltaSteps);
    slider->setToolTip(tr("delta_a of %1: its share of the co-contraction direction (-0.2 .. 0.2)")
                           .arg(QString::fromStdString(names[i])));
    auto* value = new QLabel(this);
    value->setMinimumWidth(40);
    grid_->addWidget(name, int(i), 0);
    grid_->addWidget(slider, int(i), 1);
    grid_->addWidget(value, int(i), 2);
    connect(slider, &QSlider::valueChanged, this, &CocontractionPanel::changed);
    deltas_.push_back(slider);
    delta_labels_.push_back(value);
    muscle_labels_.push_back(name);
  }
  updateLabels();
}

void CocontractionPanel::setDefaults(const Eigen::VectorXd& delta_a, double gain, double step) {
  quiet_ = true;
  for (int i = 0; i < std::min<int>(delta_a.size(), deltas_.size()); ++i)
    deltas_[i]->setValue(static_cast<int>(std::lround(delta_a[i] / kDeltaStep)));
  level_->setValue(0);
  feedback_gain_ = gain;
  nullspace_step_ = step;
  quiet_ = false;
  updateLabels();
}

NullspaceRequest CocontractionPanel::request() const {
  NullspaceRequest r;
  r.delta_a.resize(static_cast<int>(deltas_.size()));
  for (size_t i = 0; i < deltas_.size(); ++i) r.delta_a[int(i)] = deltas_[i]->value() * kDeltaStep;
  r.projections = level_->value();
  r.feedback = feedback_->isChecked();
  r.feedback_gain = feedback_gain_;
  r.nullspace_step = nullspace_step_;
  return r;
}

void CocontractionPanel::changed() {
  updateLabels();
  if (!quiet_) emit nullspaceRequested(request());
}

void CocontractionPanel::updateLabels() {
  for (size_t i = 0; i < deltas_.size(); ++i)
    delta_labels_[i]->setText(QString::number(deltas_[i]->value() * kDeltaStep, 'f', 2));
  level_label_->setText(QString::number(level_->value()));
}

void CocontractionPanel::setState(const NullspaceState& s) {
  if (s.requested == 0 && s.done && level_->value() != 0 && s.projections == 0) {
    quiet_ = true;  // a new reach: co-contraction starts again from its stimulation
    level_->setValue(0);
    quiet_ = false;
    updateLabels();
  }
  const bool stiffened = !s.stiffen_outcome.empty();
  if (stiffened && level_->value() != 0) {
    // the stiffen walk starts from pi(x_ref), not from the level's projections: a level left
    // standing would claim projections the shown stimulation does not have
    quiet_ = true;
    level_->setValue(0);
    quiet_ = false;
    updateLabels();
  }
  // a stiffen walk has no fixed count: its `requested` is only the limit
  progress_->setText(
      stiffened
          ? tr("%1 projections (drift-free walk, at most %2)").arg(s.projections).arg(s.requested)
          : tr("%1 of %2 projections%3")
                .arg(s.projections)
                .arg(s.requested)
                .arg(s.done ? QString() : tr(" …")));
  drift_->setText(tr("hand drift: %1 mm").arg(s.drift_mm, 0, 'f', 2));
  if (stiffened) {
    const QString outcome =
        s.stiffen_outcome == "reached"
            ? tr("reached")
            : tr("not reached (%1)").arg(QString::fromStdString(s.stiffen_outcome));
    if (s.stiffen_failed)
      stiffen_outcome_->setText(
          tr("stiffness on command failed: %1").arg(QString::fromStdString(s.stiffen_outcome)));
    else if (s.hasStiffness())
      stiffen_outcome_->setText(tr("stiffness on command: %1 — minor eigenvalue %2 N/m, asked "
                                   "%3 N/m, after %4 projections")
                                    .arg(outcome)
                                    .arg(s.stiffness->eigenvalues_N_per_m[0], 0, 'f', 1)
                                    .arg(s.stiffen_requested_N_per_m, 0, 'f', 0)
                                    .arg(s.projections));
    else
      stiffen_outcome_->setText(tr("stiffness on command: %1 (asked %2 N/m) after %3 projections")
                                    .arg(outcome)
                                    .arg(s.stiffen_requested_N_per_m, 0, 'f', 0)
                                    .arg(s.projections));
    // the answer to the button, in view also where the dock is short and scrolls (1366x768)
    for (QWidget* p = parentWidget(); p; p = p->parentWidget())
      if (auto* area = qobject_cast<QScrollArea*>(p)) {
        area->ensureWidgetVisible(stiffness_);
        area->ensureWidgetVisible(stiffen_outcome_);
        break;
      }
  } else if (s.done) {
    stiffen_outcome_->clear();  // another request's result is shown now
  }
  if (s.hasStiffness())
    stiffness_->setText(tr("stiffness eigenvalues: %1 / %2 N/m")
                            .arg(s.stiffness->eigenvalues_N_per_m[0], 0, 'f', 1)
                            .arg(s.stiffness->eigenvalues_N_per_m[1], 0, 'f', 1));
  else if (s.done)
    stiffness_->clear();  // not the previous posture's
}

void CocontractionPanel::clear() {
  quiet_ = true;
  level_->setValue(0);
  quiet_ = false;
  updateLabels();
  for (QLabel* l : {progress_, drift_, stiffness_, stiffen_outcome_}) l->clear();
}

void CocontractionPanel::setStiffnessNote(const QString& note) { stiffness_->setText(note); }

}  // namespace eq
