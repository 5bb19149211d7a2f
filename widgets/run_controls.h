// RunControls: step through babbling (one sample, N, to the budget), pause / resume, cancel and
// reset; a progress bar with the time left; what the last step did (target, u before and after
// noise, reached equilibrium, model error).
#pragma once

#include <QWidget>
#include <string>
#include <vector>

#include "core/session/session_types.h"

class QAction;
class QKeySequence;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;

namespace eq {

class RunControls : public QWidget {
  Q_OBJECT

 public:
  explicit RunControls(QWidget* parent = nullptr);

  void setStatus(const RunStatus& status);
  void setStep(const StepSnapshot& step);
  /// Samples in the dataset and the budget (after a load or reset).
  void setSamples(int samples, int budget);
  void setMuscleNames(const std::vector<std::string>& names);
  /// Back to "no step yet" (a new project, a reset).
  void clearStep();
  /// Everything the last step shows, as text (tests).
  QString stepText() const;
  /// The run commands with their shortcuts, for the Run menu. Each button triggers its action
  /// and follows its enabled state: menu and panel cannot disagree.
  QList<QAction*> runActions() const;
  int runLength() const;
  QPushButton* stepButton() const { return step_; }
  QPushButton* runButton() const { return run_; }
  QPushButton* pauseButton() const { return pause_; }

 signals:
  void stepRequested();
  void runRequested(int steps);
  void runToBudgetRequested();
  void pauseRequested();
  void resumeRequested();
  void cancelRequested();
  void resetRequested();

 private:
  QAction* addCommand(QPushButton* button, const QString& menu_text, const QKeySequence& key);
  QPushButton *step_, *run_, *to_budget_, *pause_, *cancel_, *reset_;
  QAction *step_action_, *run_action_, *to_budget_action_, *pause_action_, *cancel_action_,
      *reset_action_;
  QSpinBox* steps_;
  QProgressBar* progress_;
  QLabel *eta_, *samples_label_, *info_, *result_;
  QTableWidget* table_;
  bool paused_{false};
  int samples_{0}, budget_{0};
  void showDatasetProgress();
};

/// "1 h 02 min", "3 min 05 s", "12 s".
QString formatDuration(double seconds);

}  // namespace eq
