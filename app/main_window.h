// MainWindow: the Equilibria workbench. It only wires: the session (a SessionWorker on its own
// thread, through SessionHost) to the small views in widgets/, menus, docks and project files.
// The GUI thread never simulates, trains or solves.
#pragma once

#include <QMainWindow>
#include <QPointer>
#include <QString>
#include <QStringList>
#include <QTimer>

#include "core/session/reach_player.h"
#include "core/session/session_host.h"
#include "core/session/session_types.h"

class QAction;
class QDockWidget;
class QLabel;
class QMenu;
class QUndoStack;

namespace eq {

class AntagonistScatter;
class ArmView;
class CocontractionPanel;
class ComparisonPlot;
class EqPlot;
class ErrorCurvePlot;
class HistoryView;
class ParameterPanel;
class ReachPanel;
class RunControls;
class StiffnessEllipsePlot;
class StimulationBars;
class StimulationHistogram;
class WorkspacePlot;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a project file (asynchronous; sessionReady or loadFailed follows).
  void openProject(const QString& path);
  /// A new untitled project from a bundled template file.
  void newFromTemplate(const QString& template_path);
  /// Saves to `path` (asynchronous; saved or a message follows).
  void saveProjectAs(const QString& path);
  /// false: closing never asks about unsaved changes, and a learner reset asks for no
  /// confirmation (tests, scripted screenshots).
  void setPromptOnClose(bool prompt) { prompt_on_close_ = prompt; }
  /// Folder of the bundled projects (templates).
  static QString projectsDir();

  // for tests and the screenshot script
  SessionHost* session() const { return host_; }
  ArmView* armView() const { return arm_; }
  ParameterPanel* parameterPanel() const { return params_; }
  CocontractionPanel* cocontractionPanel() const { return cocontraction_; }
  RunControls* runControls() const { return run_; }
  ReachPanel* reachPanel() const { return reach_; }
  QString projectPath() const { return path_; }
  bool isDirty() const { return dirty_; }
  QString lastError() const { return last_error_; }
  const RunStatus& runStatus() const { return status_; }
  /// The open project's settings (no dataset, no network) and its plant's kind ("human_arm").
  const Project& currentSettings() const { return settings_; }
  QString plantKind() const { return plant_kind_; }
  QUndoStack* undoStack() const { return undo_; }
  /// Shows a collected sweep (DIR/collect of `equilibria collect DIR`) read-only in the
  /// comparison view and a "Sweep" dock (gui_sweep_view.cpp). False with a message otherwise.
  bool openSweepDirectory(const QString& dir, QString* error = nullptr);
  QString sweepDirectory() const { return sweep_dir_; }
  ComparisonPlot* comparisonPlot() const { return comparison_; }

 signals:
  /// A project was opened, created or reset; the views show it.
  void sessionReady();
  void loadFailed(const QString& message);
  /// The last phase of a reach was shown (the animation ended).
  void reachShown(const eq::ReachPhase& phase);
  void projectSaved(const QString& path);
  /// An opened project had an interrupted session; the recovery question is shown (a
  /// QMessageBox named "recovery": Recover / Open the saved project).
  void recoveryOffered(const eq::RecoveryOffer& offer);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  // construction (main_window.cpp)
  void createWidgets();
  void createDocks();
  void createActions();
  QDockWidget* addDock(QWidget* widget, const QString& title, const QString& name,
                       Qt::DockWidgetArea area);
  // session wiring (gui_session_wiring.cpp)
  void connectSession();
  void connectViews();
  void showSession(const SessionSnapshot& s);
  void showStep(const StepSnapshot& s);
  void flushStep();
  void showEvaluation(const EvaluationSnapshot& e);
  void showNullspace(const NullspaceState& s);
  void showStatus(const RunStatus& s);
  /// Clears what was measured at the previous posture or project: reach log, drift, stiffness.
  void clearMeasurements();
  /// Why a measured stiffness is not the arm's (untrained model, unsettled arm, a joint limit);
  /// empty when it can be shown.
  QString stiffnessCaveat(const StiffnessResult& stiffness) const;
  void confirmReset();
  void cancelWithMessage();
  void updateEvaluationActions(const Project& settings);
  void reachTo(const Eigen::Vector2d& x_ref_m, bool clear);
  void exportPlot(EqPlot* plot, const QString& format);
  // project files (gui_project_actions.cpp)
  void newProject();
  void openDialog();
  bool save();
  bool saveAsDialog();
  void addRecent(const QString& path);
  void updateRecentMenu();
  void updateTitle();
  void setDirty(bool dirty);
  void about();
  void showManual();
  void openSweepDialog();  // gui_sweep_view.cpp
  void showError(const QString& title, const QString& message);
  /// Asks whether to recover an interrupted session (non-modal; the answer goes to the worker).
  void offerRecovery(const RecoveryOffer& offer);
  /// The open session is left (another project, a template): its journal goes when the user
  /// discarded its changes or it has none.
  void leaveSession(bool discarded);

  SessionHost* host_{nullptr};
  ReachPlayer* player_{nullptr};
  QUndoStack* undo_{nullptr};
  ArmView* arm_{nullptr};
  RunControls* run_{nullptr};
  ReachPanel* reach_{nullptr};
  CocontractionPanel* cocontraction_{nullptr};
  ParameterPanel* params_{nullptr};
  HistoryView* history_{nullptr};
  WorkspacePlot* workspace_{nullptr};
  ErrorCurvePlot* error_{nullptr};
  StimulationHistogram* histogram_{nullptr};
  StimulationBars* bars_{nullptr};
  AntagonistScatter* scatter_{nullptr};
  StiffnessEllipsePlot* stiffness_{nullptr};
  ComparisonPlot* comparison_{nullptr};
  QDockWidget* comparison_dock_{nullptr};
  QLabel* activity_{nullptr};
  QMenu* recent_menu_{nullptr};
  QMenu* view_menu_{nullptr};
  QAction* circle_action_{nullptr};
  QAction* stiffness_action_{nullptr};
  QByteArray default_layout_;

  QString path_;       ///< file of the open project (empty: untitled)
  QString sweep_dir_;  ///< the sweep shown in the comparison view (empty: none)
  QString project_name_;
  Project settings_;
  QString plant_kind_;
  bool pending_template_{false};
  bool dirty_{false};
  bool prompt_on_close_{true};
  bool close_after_save_{false};
  bool closing_{false};
  QString last_error_;
  RunStatus status_;
  int samples_{0}, budget_{0};
  bool last_reach_settled_{true};        ///< the last phase of the last reach settled
  bool history_dependent_plant_{false};  ///< hysteresis or sensor noise (not the human arm)
  double ellipse_m_per_N_per_m_{0.0};    ///< scale of the stiffness evaluation in the arm view
  Eigen::Vector2d ellipse_center_m_{Eigen::Vector2d::Zero()};
  StepSnapshot pending_step_;
  bool has_pending_step_{false};
  QTimer step_timer_;
};

}  // namespace eq
