#include "widgets/run_controls.h"

#include <QAction>
#include <QGridLayout>
#include <QHeaderView>
#include <QTableWidget>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

namespace eq {

QString formatDuration(double s) {
  if (s < 0) return QObject::tr("unknown");
  const long t = std::lround(s);
  if (t >= 3600)
    return QString("%1 h %2 min").arg(t / 3600).arg((t % 3600) / 60, 2, 10, QChar('0'));
  if (t >= 60) return QString("%1 min %2 s").arg(t / 60).arg(t % 60, 2, 10, QChar('0'));
  return QString("%1 s").arg(t);
}

RunControls::RunControls(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  auto* buttons = new QGridLayout;
  step_ = new QPushButton(tr("Step"), this);
  step_->setToolTip(tr("One babbling sample (F10)"));
  steps_ = new QSpinBox(this);
  steps_->setRange(1, 1000000);
  steps_->setValue(50);
  steps_->setToolTip(tr("Samples for Run N"));
  run_ = new QPushButton(tr("Run N"), this);
  run_->setToolTip(tr("Run the number of samples on the left (F5)"));
  to_budget_ = new QPushButton(tr("Run to budget"), this);
  to_budget_->setToolTip(tr("Babble until the sample budget is used (Shift+F5)"));
  pause_ = new QPushButton(tr("Pause"), this);
  pause_->setToolTip(tr("Pause after the current step; press again to resume (F6)"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setToolTip(tr("Stop the run or evaluation (Esc)"));
  reset_ = new QPushButton(tr("Reset learner"), this);
  reset_->setToolTip(tr("Drop the dataset and network and start again from u0"));
  buttons->addWidget(step_, 0, 0);
  buttons->addWidget(steps_, 0, 1);
  buttons->addWidget(run_, 0, 2);
  buttons->addWidget(to_budget_, 1, 0);
  buttons->addWidget(pause_, 1, 1);
  buttons->addWidget(cancel_, 1, 2);
  buttons->addWidget(reset_, 2, 0, 1, 3);
  layout->addLayout(buttons);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setFormat(tr("%v / %m samples"));
  layout->addWidget(progress_);
  samples_label_ = new QLabel(this);
  eta_ = new QLabel(this);
  info_ = new QLabel(tr("No step yet: press Step or Run."), this);
  result_ = new QLabel(this);
  for (QLabel* l : {info_, result_}) {
    l->setTextFormat(Qt::PlainText);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  }
  // the stimulation of the last step, before and after the exploration noise
  table_ = new QTableWidget(2, 0, this);
  table_->setVerticalHeaderLabels({tr("policy"), tr("applied")});
  QFont cells = table_->font();
  cells.setPointSizeF(cells.pointSizeF() * 0.85);
  table_->setFont(cells);
  table_->horizontalHeader()->setFont(cells);
  table_->verticalHeader()->setFont(cells);
  table_->setTextElideMode(Qt::ElideNone);
  table_->setWordWrap(false);
  const int row = QFontMetrics(cells).height() + 6;
  table_->verticalHeader()->setDefaultSectionSize(row);
  table_->horizontalHeader()->setFixedHeight(row);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->setFocusPolicy(Qt::NoFocus);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setSectionResizeMode(QHeaderView::Fixed);
  table_->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  table_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  table_->setFixedHeight(3 * row + 2 * table_->frameWidth());
  table_->setToolTip(
      tr("The policy's stimulation for the target and the one applied after the "
         "exploration noise (eq. 11), per muscle"));
  for (QLabel* l : {samples_label_, eta_}) layout->addWidget(l);
  layout->addWidget(info_);
  layout->addWidget(table_);
  layout->addWidget(result_);
  layout->addStretch(1);

  step_action_ = addCommand(step_, tr("&Step one sample"), Qt::Key_F10);
  run_action_ = addCommand(run_, tr("Run &N samples"), Qt::Key_F5);
  to_budget_action_ = addCommand(to_budget_, tr("Run to &budget"), Qt::SHIFT | Qt::Key_F5);
  pause_action_ = addCommand(pause_, tr("&Pause / resume"), Qt::Key_F6);
  cancel_action_ = addCommand(cancel_, tr("&Cancel"), Qt::Key_Escape);
  reset_action_ = addCommand(reset_, tr("&Reset learner…"), Qt::CTRL | Qt::Key_R);
  connect(step_action_, &QAction::triggered, this, &RunControls::stepRequested);
  connect(run_action_, &QAction::triggered, this, [this] { emit runRequested(steps_->value()); });
  connect(to_budget_action_, &QAction::triggered, this, &RunControls::runToBudgetRequested);
  connect(pause_action_, &QAction::triggered, this, [this] {
    if (paused_)
      emit resumeRequested();
    else
      emit pauseRequested();
  });
  connect(cancel_action_, &QAction::triggered, this, &RunControls::cancelRequested);
  connect(reset_action_, &QAction::triggered, this, &RunControls::resetRequested);
  // idle with no project yet: nothing to pause or cancel
  pause_action_->setEnabled(false);
  cancel_action_->setEnabled(false);
}

QAction* RunControls::addCommand(QPushButton* button, const QString& menu_text,
                                 const QKeySequence& key) {
  auto* action = new QAction(menu_text, this);
  action->setShortcut(key);
  action->setStatusTip(button->toolTip());
  connect(button, &QPushButton::clicked, action, &QAction::trigger);
  connect(action, &QAction::changed, button,
          [action, button] { button->setEnabled(action->isEnabled()); });
  return action;
}

QList<QAction*> RunControls::runActions() const {
  return {step_action_,  run_action_,    to_budget_action_,
          pause_action_, cancel_action_, reset_action_};
}

int RunControls::runLength() const { return steps_->value(); }

void RunControls::setStatus(const RunStatus& s) {
  paused_ = s.activity == RunStatus::Activity::Paused;
  pause_->setText(paused_ ? tr("Resume") : tr("Pause"));
  const bool babbling = s.activity == RunStatus::Activity::Babbling;
  // the enabled state lives in the actions; the buttons follow them. A paused run is resumed or
  // cancelled: a new run (or a reset) would silently discard it.
  pause_action_->setEnabled(babbling || paused_);
  cancel_action_->setEnabled(s.busy() || paused_);
  for (QAction* a : {step_action_, run_action_, to_budget_action_})
    a->setEnabled(!s.busy() && !paused_);
  reset_action_->setEnabled(!s.busy());
  if (babbling || paused_) {
    showDatasetProgress();  // one unit: samples in the dataset, as the label says
  } else if (s.total > 0) {
    progress_->setFormat(tr("%v / %m"));
    progress_->setRange(0, s.total);
    progress_->setValue(s.done);
  } else if (s.busy()) {
    progress_->setRange(0, 0);  // busy indicator
  } else {
    showDatasetProgress();
  }
  QString run;
  if ((babbling || paused_) && s.total > 0)
    run = tr("this run: %1 of %2 samples").arg(s.done).arg(s.total);
  if (s.eta_s >= 0 && babbling) run += tr(", about %1 left").arg(formatDuration(s.eta_s));
  eta_->setText(run);
}

void RunControls::setSamples(int samples, int budget) {
  samples_ = samples;
  budget_ = budget;
  samples_label_->setText(tr("dataset: %1 of %2 samples").arg(samples).arg(budget));
  if (progress_->format().contains(tr("samples"))) showDatasetProgress();
}

void RunControls::clearStep() {
  info_->setText(tr("No step yet: press Step or Run."));
  result_->clear();
  eta_->clear();
  for (int r = 0; r < table_->rowCount(); ++r)
    for (int c = 0; c < table_->columnCount(); ++c)
      if (table_->item(r, c)) table_->item(r, c)->setText("–");
}

void RunControls::showDatasetProgress() {
  // idle: how much of the sample budget is used
  progress_->setFormat(tr("%v / %m samples"));
  progress_->setRange(0, std::max(1, budget_));
  progress_->setValue(std::min(samples_, std::max(1, budget_)));
}

void RunControls::setMuscleNames(const std::vector<std::string>& names) {
  QStringList header;
  for (const std::string& n : names) header << QString::fromStdString(n);
  table_->setColumnCount(header.size());
  table_->setHorizontalHeaderLabels(header);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < header.size(); ++c) {
      auto* item = new QTableWidgetItem("–");
      item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      table_->setItem(r, c, item);
    }
}

void RunControls::setStep(const StepSnapshot& s) {
  // plain text and table cells: cheap to update while babbling runs
  setSamples(s.samples, s.budget);
  const StepReport& r = s.report;
  QStringList lines;
  lines << tr("sample %1%2")
               .arg(r.n)
               .arg(r.usable ? QString()
                             : tr("  (excluded: %1)").arg(QString::fromStdString(r.failure)));
  lines << tr("target x_ref (%1, %2) m%3")
               .arg(r.x_ref[0], 0, 'f', 4)
               .arg(r.x_ref[1], 0, 'f', 4)
               .arg(r.policy_constraint_met ? QString() : tr("  (not met on the model)"));
  for (int c = 0; c < table_->columnCount(); ++c) {
    if (c < r.u_policy.size()) table_->item(0, c)->setText(QString::number(r.u_policy[c], 'f', 3));
    if (c < r.u.size()) table_->item(1, c)->setText(QString::number(r.u[c], 'f', 3));
  }
  if (r.x.size() >= 2)
    lines << tr("reached x (%1, %2) m").arg(r.x[0], 0, 'f', 4).arg(r.x[1], 0, 'f', 4);
  lines << tr("noise scale beta %1").arg(r.noise_scale, 0, 'f', 3);
  lines << tr("model error |phi(u) - x| %1 mm").arg(1e3 * r.model_error_m, 0, 'f', 2);
  lines << tr("reach error |x - x_ref| %1 mm").arg(1e3 * r.reach_error_m, 0, 'f', 2);
  info_->setText(lines.mid(0, 2).join('\n'));
  result_->setText(lines.mid(2).join('\n'));
}

QString RunControls::stepText() const {
  QString text = info_->text() + "\n";
  for (int r = 0; r < table_->rowCount(); ++r)
    for (int c = 0; c < table_->columnCount(); ++c) text += table_->item(r, c)->text() + " ";
  return text + "\n" + result_->text() + "\n" + samples_label_->text();
}

}  // namespace eq
