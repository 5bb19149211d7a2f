// MainWindow construction: widgets, docks, actions and menus.
#include "app/main_window.h"
#include "app/gui_tooltips.h"

#include <QAction>
#include <QApplication>
#include <QCoreApplication>
#include <QDir>
#include <QDockWidget>
#include <QFileInfo>
#include <QKeySequence>
#include <QLabel>
#include <QMenuBar>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QUndoStack>
#include <QWhatsThis>

#include "widgets/antagonist_scatter.h"
#include "widgets/arm_view.h"
#include "widgets/cocontraction_panel.h"
#include "widgets/comparison_plot.h"
#include "widgets/error_curve_plot.h"
#include "widgets/history_view.h"
#include "widgets/parameter_panel.h"
#include "widgets/reach_panel.h"
#include "widgets/run_controls.h"
#include "widgets/stiffness_ellipse_plot.h"
#include "widgets/stimulation_bars.h"
#include "widgets/stimulation_histogram.h"
#include "widgets/workspace_plot.h"

// the icon and desktop resources live in a static library: register them explicitly
static void initEquilibriaResources() { Q_INIT_RESOURCE(equilibria); }

#ifndef EQ_SOURCE_PROJECTS_DIR
#define EQ_SOURCE_PROJECTS_DIR ""
#endif

namespace eq {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  initEquilibriaResources();
  setObjectName("EquilibriaMainWindow");
  setWindowIcon(QIcon(":/equilibria/equilibria.svg"));
  setDockNestingEnabled(true);
  qApp->installEventFilter(new WrappingToolTips(this));  // long tooltips as paragraphs
  host_ = new SessionHost(this);
  player_ = new ReachPlayer(this);
  undo_ = new QUndoStack(this);
  step_timer_.setSingleShot(true);
  step_timer_.setInterval(40);
  connect(&step_timer_, &QTimer::timeout, this, &MainWindow::flushStep);
  createWidgets();
  createDocks();
  createActions();
  connectSession();
  connectViews();
  activity_ = new QLabel(tr("ready"), this);
  statusBar()->addPermanentWidget(activity_);
  // the layout a user arranged last time; "Reset layout" goes back to this default
  default_layout_ = saveState();
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
  updateRecentMenu();
  updateTitle();
}

MainWindow::~MainWindow() { host_->shutdown(); }

QString MainWindow::projectsDir() {
  // next to the executable (build tree or installed), then the source tree
  const QString exe = QCoreApplication::applicationDirPath();
  const QStringList candidates{
      qEnvironmentVariable("EQ_PROJECTS_DIR"), exe + "/../../projects",
      exe + "/../share/equilibria/projects",   exe + "/../projects",
      QStringLiteral(EQ_SOURCE_PROJECTS_DIR),  QDir::currentPath() + "/projects"};
  for (const QString& c : candidates)
    if (!c.isEmpty() && QFileInfo::exists(c + "/human-arm.json")) return QDir(c).canonicalPath();
  return QDir::currentPath() + "/projects";
}

void MainWindow::createWidgets() {
  arm_ = new ArmView(this);
  setCentralWidget(arm_);
  run_ = new RunControls(this);
  reach_ = new ReachPanel(this);
  cocontraction_ = new CocontractionPanel(this);
  params_ = new ParameterPanel(this);
  history_ = new HistoryView(this);
  workspace_ = new WorkspacePlot(this);
  error_ = new ErrorCurvePlot(this);
  histogram_ = new StimulationHistogram(this);
  bars_ = new StimulationBars(this);
  scatter_ = new AntagonistScatter(this);
  stiffness_ = new StiffnessEllipsePlot(this);
  comparison_ = new ComparisonPlot(this);
}

QDockWidget* MainWindow::addDock(QWidget* widget, const QString& title, const QString& name,
                                 Qt::DockWidgetArea area) {
  auto* dock = new QDockWidget(title, this);
  dock->setObjectName(name);
  dock->setWidget(widget);
  addDockWidget(area, dock);
  return dock;
}

void MainWindow::createDocks() {
  // left: controls (babbling on top, the other panels as tabs); right: a 2 x 2 grid of live
  // plots; under the arm view: the current stimulation and the stiffness ellipse
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
  // control panels scroll rather than force a window taller than a 1280 x 800 laptop screen
  auto scrolled = [this](QWidget* panel) {
    auto* scroll = new QScrollArea(this);
    scroll->setWidget(panel);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    return scroll;
  };
  QDockWidget* run = addDock(scrolled(run_), tr("Babbling"), "dock_run", Qt::LeftDockWidgetArea);
  QDockWidget* reach = addDock(scrolled(reach_), tr("Reach"), "dock_reach", Qt::LeftDockWidgetArea);
  QDockWidget* cc = addDock(scrolled(cocontraction_), tr("Co-contraction"), "dock_cocontraction",
                            Qt::LeftDockWidgetArea);
  QDockWidget* params =
      addDock(scrolled(params_), tr("Parameters"), "dock_parameters", Qt::LeftDockWidgetArea);
  QDockWidget* history = addDock(history_, tr("History"), "dock_history", Qt::LeftDockWidgetArea);
  setTabPosition(Qt::LeftDockWidgetArea, QTabWidget::North);
  tabifyDockWidget(run, params);
  tabifyDockWidget(params, history);
  tabifyDockWidget(reach, cc);
  run->raise();
  reach->raise();
  // Help > What's this: one or two sentences per panel (the manual has the rest)
  arm_->setWhatsThis(
      tr("The arm at its current equilibrium, muscles coloured by activation. "
         "Click to reach a target; drag for a sequence."));
  run_->setWhatsThis(
      tr("Goal-directed babbling: each sample reaches a training target with the "
         "policy plus exploration noise, stores (u, x) and retrains the model."));
  reach_->setWhatsThis(
      tr("How a clicked target is reached: the policy (eq. 4), then feedback "
         "steps through the model's muscle Jacobian (eq. 8)."));
  cocontraction_->setWhatsThis(
      tr("Stiffen the arm without moving the hand: steps in the "
         "nullspace of the muscle Jacobian (eq. 14)."));
  params_->setWhatsThis(tr("The project's settings; each field's tooltip gives its range."));
  history_->setWhatsThis(tr("Evaluations, setting edits and resets, with the sample count."));
  QDockWidget* ws = addDock(workspace_, tr("Workspace"), "dock_workspace", Qt::RightDockWidgetArea);
  QDockWidget* err = addDock(error_, tr("Error curve"), "dock_error", Qt::RightDockWidgetArea);
  QDockWidget* sc =
      addDock(scatter_, tr("Flexor vs extensor"), "dock_scatter", Qt::RightDockWidgetArea);
  QDockWidget* hist =
      addDock(histogram_, tr("Stimulation histograms"), "dock_histogram", Qt::RightDockWidgetArea);
  splitDockWidget(ws, err, Qt::Horizontal);
  splitDockWidget(ws, sc, Qt::Vertical);
  splitDockWidget(err, hist, Qt::Vertical);
  comparison_dock_ =
      addDock(comparison_, tr("Comparison"), "dock_comparison", Qt::RightDockWidgetArea);
  tabifyDockWidget(err, comparison_dock_);
  err->raise();
  QDockWidget* bars = addDock(bars_, tr("Current u"), "dock_bars", Qt::BottomDockWidgetArea);
  QDockWidget* st =
      addDock(stiffness_, tr("Stiffness"), "dock_stiffness", Qt::BottomDockWidgetArea);
  splitDockWidget(bars, st, Qt::Horizontal);
  resizeDocks({run, ws, err}, {390, 310, 310}, Qt::Horizontal);
  resizeDocks({run, reach}, {520, 420}, Qt::Vertical);
  resizeDocks({bars}, {300}, Qt::Vertical);
}

void MainWindow::createActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QMenu* templates = file->addMenu(tr("&New from template"));
  const std::pair<QString, QString> bundled[] = {
      {tr("Human arm (paper simulation, 1200 samples)"), "human-arm.json"},
      {tr("Human arm, fast (small network, 200 samples)"), "human-arm-fast.json"},
      {tr("Pneumatic robot (paper robot setup)"), "pneumatic-robot.json"}};
  for (const auto& [label, file_name] : bundled) {
    const QString path = projectsDir() + "/" + file_name;
    QAction* a = templates->addAction(label, this, [this, path] { newFromTemplate(path); });
    a->setEnabled(QFileInfo::exists(path));
    if (!a->isEnabled()) a->setText(label + tr(" (not bundled)"));
  }
  templates->actions().first()->setShortcut(QKeySequence::New);
  file->addAction(tr("&Open…"), this, &MainWindow::openDialog, QKeySequence::Open);
  recent_menu_ = file->addMenu(tr("Open &recent"));
  file->addAction(tr("&Save"), this, &MainWindow::save, QKeySequence::Save);
  // explicit: QKeySequence::SaveAs is empty on some platforms
  file->addAction(tr("Save &as…"), this, &MainWindow::saveAsDialog,
                  QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
  file->addAction(tr("Open s&weep directory…"), this, &MainWindow::openSweepDialog);
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = undo_->createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = undo_->createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  // the panel's own actions: one enabled state for the menu, the shortcut and the button
  QMenu* run = menuBar()->addMenu(tr("&Run"));
  const QList<QAction*> run_actions = run_->runActions();
  for (QAction* a : run_actions) {
    if (a == run_actions.last()) run->addSeparator();
    run->addAction(a);
  }

  QMenu* evaluate = menuBar()->addMenu(tr("E&valuate"));
  evaluate->addAction(
      tr("&Grid reaching"), this, [this] { host_->evaluateGrid(); }, Qt::CTRL | Qt::Key_G);
  circle_action_ = evaluate->addAction(
      tr("&Circle following"), this, [this] { host_->evaluateCircle(); }, Qt::CTRL | Qt::Key_L);
  stiffness_action_ = evaluate->addAction(
      tr("&Stiffness modulation"), this, [this] { host_->evaluateStiffness(); },
      Qt::CTRL | Qt::Key_K);
  evaluate->addSeparator();
  QAction* compare = evaluate->addAction(
      tr("Compare &methods (Fig. 6)"), this, [this] { host_->compareMethods(); },
      Qt::CTRL | Qt::Key_M);
  compare->setStatusTip(
      tr("Babble every method (ours, distal teacher, weighted inverse, uniform, "
         "lambda = 0, no noise) with this project's budget, then evaluate each on "
         "the grid; Esc cancels. 'equilibria compare' does it with several seeds."));

  view_menu_ = menuBar()->addMenu(tr("&View"));
  QAction* rest = view_menu_->addAction(tr("Show &rest posture"));
  rest->setCheckable(true);
  connect(rest, &QAction::toggled, arm_, &ArmView::setShowRest);
  QAction* u0 = view_menu_->addAction(tr("Show &u0 posture"));
  u0->setCheckable(true);
  u0->setChecked(true);
  connect(u0, &QAction::toggled, arm_, &ArmView::setShowU0);
  view_menu_->addSeparator();
  for (QDockWidget* d : findChildren<QDockWidget*>()) view_menu_->addAction(d->toggleViewAction());
  view_menu_->addSeparator();
  view_menu_->addAction(tr("Reset &layout"), this, [this] { restoreState(default_layout_); });

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&Manual"), this, &MainWindow::showManual, Qt::Key_F1);
  help->addAction(QWhatsThis::createAction(this));
  help->addSeparator();
  help->addAction(tr("&About Equilibria"), this, &MainWindow::about);
  help->addAction(tr("About &Qt"), qApp, &QApplication::aboutQt);
}

}  // namespace eq
