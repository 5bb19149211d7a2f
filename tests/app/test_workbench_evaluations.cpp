// End-to-end tests of the workbench's evaluations as a user meets them (issue 12, items 6, 7, 9):
// the circle plays in the arm view with the arm moving along the evaluation's own path, the
// stiffness ellipses grow batch by batch in the arm view and the plot, both results land in
// History; the robot template greys out (and the worker refuses) what its project switches off,
// and its reaches start from rest and report the measured and the true hand; long tooltips wrap.
#include <QtTest>

#include <QAction>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QSettings>
#include <QTemporaryDir>
#include <QTextDocument>
#include <QToolTip>
#include <QTreeWidget>

#include "app/main_window.h"
#include "widgets/arm_view.h"
#include "widgets/history_view.h"
#include "widgets/reach_panel.h"
#include "widgets/stiffness_ellipse_plot.h"
#include "widgets/workspace_plot.h"

using namespace eq;

namespace {
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
const QString kRobotFast = EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";

QAction* menuAction(MainWindow& w, const QString& menu, const QString& prefix) {
  for (QAction* top : w.menuBar()->actions())
    if (top->menu() && top->text().remove('&') == menu)
      for (QAction* a : top->menu()->actions())
        if (a->text().remove('&').startsWith(prefix)) return a;
  return nullptr;
}

// the rows of the History panel: "samples|event|result"
QStringList historyRows(MainWindow& w) {
  QStringList rows;
  auto* history = w.findChild<HistoryView*>();
  for (int i = 0; history && i < history->topLevelItemCount(); ++i) {
    const QTreeWidgetItem* item = history->topLevelItem(i);
    rows << item->text(0) + "|" + item->text(1) + "|" + item->text(2);
  }
  return rows;
}

bool babble(MainWindow& w, int n) {
  int steps = 0;
  bool idle = false;
  QMetaObject::Connection a = QObject::connect(w.session()->worker(), &SessionWorker::stepDone, &w,
                                               [&](const StepSnapshot&) { ++steps; });
  QMetaObject::Connection b = QObject::connect(
      w.session()->worker(), &SessionWorker::statusChanged, &w,
      [&](const RunStatus& s) { idle = steps >= n && s.activity == RunStatus::Activity::Idle; });
  w.session()->runSteps(n);
  const bool ok = QTest::qWaitFor([&] { return idle; }, 300000);
  QObject::disconnect(a);
  QObject::disconnect(b);
  return ok;
}
}  // namespace

class TestWorkbenchEvaluations : public QObject {
  Q_OBJECT
  QTemporaryDir settings_dir_;

  bool open(MainWindow& w, const QString& path) {
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(path);
    return ready.wait(60000);
  }

 private slots:
  void initTestCase() {
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir_.path());
    QCoreApplication::setOrganizationName("EquilibriaTest");
    QCoreApplication::setApplicationName("EquilibriaTest");
  }

  // item 9: the circle plays in the arm view, the arm on the evaluation's own path; the
  // stiffness ellipses grow batch by batch; both results in History and the plots
  void theCircleAndTheStiffnessPlayInTheArmViewAndLandInHistory() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(open(w, kFast));
    QVERIFY(babble(w, 40));
    CircleEvaluation circle;
    connect(w.session()->worker(), &SessionWorker::evaluationDone, this,
            [&](const EvaluationSnapshot& e) {
              if (e.kind == EvaluationSnapshot::Kind::Circle) circle = e.circle;
            });
    QSignalSpy played(w.armView(), &ArmView::pathPlayed);
    QAction* circle_action = menuAction(w, "Evaluate", "Circle");
    QVERIFY(circle_action && circle_action->isEnabled());
    circle_action->trigger();
    // while it plays, the arm drawn is where the evaluation measured the hand at that time
    std::vector<Eigen::Vector2d> seen;
    QVERIFY(QTest::qWaitFor([&] { return w.armView()->playingPath(); }, 300000));
    while (w.armView()->playingPath()) {
      seen.push_back(w.armView()->shownBody().hand_m);
      QTest::qWait(150);
    }
    QVERIFY(played.count() == 1 || played.wait(20000));
    QVERIFY(circle.ok && !circle.hand_m.empty());
    int on_path = 0, distinct = 0;
    for (size_t i = 0; i < seen.size(); ++i) {
      double nearest = 1e9;
      for (const Eigen::Vector2d& h : circle.hand_m)
        nearest = std::min(nearest, (h - seen[i]).norm());
      on_path += nearest < 1e-9 ? 1 : 0;
      distinct += i > 0 && (seen[i] - seen[i - 1]).norm() > 1e-4 ? 1 : 0;
    }
    QVERIFY2(seen.size() >= 5 && on_path == int(seen.size()) && distinct >= 3,
             qPrintable(QString("%1 frames seen, %2 on the path, %3 moves")
                            .arg(seen.size())
                            .arg(on_path)
                            .arg(distinct)));
    QCOMPARE(w.armView()->pathPointsShown(), int(circle.hand_m.size()));
    QStringList rows = historyRows(w);
    QVERIFY2(rows.last().contains("|circle|mean distance from the circle " +
                                  QString::number(circle.mean_path_error_mm, 'f', 2) + " mm"),
             qPrintable(rows.join('\n')));
    auto* workspace = w.findChild<WorkspacePlot*>();
    QCOMPARE(workspace->csv().count("\ncircle_hand,"), int(circle.hand_m.size()));

    // the stiffness modulation: one ellipse per measured batch, in the plot and the arm view
    auto* plot = w.findChild<StiffnessEllipsePlot*>();
    QSignalSpy done(plot, &StiffnessEllipsePlot::referencesPlayed);
    std::vector<int> counts;  // ellipses in the arm view as each batch appears
    connect(plot, &StiffnessEllipsePlot::referenceShown, this,
            [&](int) { counts.push_back(w.armView()->stiffnessEllipseCount()); });
    QAction* stiffness_action = menuAction(w, "Evaluate", "Stiffness");
    QVERIFY(stiffness_action && stiffness_action->isEnabled());
    stiffness_action->trigger();
    QVERIFY(done.wait(300000));
    const int batches = int(w.currentSettings().evaluation.stiffness.measure_at.size());
    QCOMPARE(plot->referenceCount(), batches);
    QCOMPARE(int(counts.size()), batches);
    for (int i = 0; i < batches; ++i) QCOMPARE(counts[i], i + 1);  // one more each time
    rows = historyRows(w);
    QVERIFY2(rows.last().contains("|stiffness|hand drift"), qPrintable(rows.join('\n')));
    QVERIFY(w.close());
  }

  // item 6: the robot template: circle and stiffness are off in its project, so greyed out and
  // refused; a reach starts each phase from rest and shows the measured and the true hand
  void theRobotTemplateRefusesWhatItsProjectSwitchesOffAndReachesFromRest() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    SessionSnapshot session;
    connect(w.session()->worker(), &SessionWorker::sessionChanged, this,
            [&](const SessionSnapshot& s) { session = s; });
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.newFromTemplate(kRobotFast);
    QVERIFY(ready.wait(60000));
    QVERIFY(!w.currentSettings().evaluation.circle_enabled);
    QVERIFY(!menuAction(w, "Evaluate", "Circle")->isEnabled());
    QVERIFY(!menuAction(w, "Evaluate", "Stiffness")->isEnabled());
    QVERIFY(menuAction(w, "Evaluate", "Grid")->isEnabled());
    // a request that gets past the menu (a script, a shortcut) is refused, nothing runs
    QSignalSpy failed(w.session()->worker(), &SessionWorker::failed);
    QSignalSpy evaluated(w.session()->worker(), &SessionWorker::evaluationDone);
    w.session()->evaluateCircle();
    w.session()->evaluateStiffness();
    QVERIFY(QTest::qWaitFor([&] { return failed.count() == 2; }, 30000));
    QVERIFY(failed[0][0].toString().contains("evaluation.circle_enabled"));
    QVERIFY(failed[1][0].toString().contains("evaluation.stiffness_enabled"));
    QCOMPARE(evaluated.count(), 0);
    QVERIFY(historyRows(w).isEmpty());

    QVERIFY(babble(w, 60));
    std::vector<ReachPhase> phases;
    connect(w.session()->worker(), &SessionWorker::reachPhase, this,
            [&](const ReachPhase& p) { phases.push_back(p); });
    QSignalSpy shown(&w, &MainWindow::reachShown);
    const Eigen::Vector2d target = session.x0_m + Eigen::Vector2d(0.004, 0.003);
    emit w.armView()->targetClicked(QPointF(target.x(), target.y()));
    QVERIFY(shown.wait(120000));
    QVERIFY(phases.size() >= 2);
    QStringList errors;  // the figures, for the log: measured (true) per phase
    for (const ReachPhase& p : phases)
      errors << QString("%1 (%2)")
                    .arg(1e3 * p.error_m, 0, 'f', 2)
                    .arg(1e3 * p.true_error_m, 0, 'f', 2);
    qInfo("robot reach, error per phase in mm, measured (true): %s", qPrintable(errors.join(", ")));
    for (const ReachPhase& p : phases) {
      // from rest, as the model learnt and the grid is evaluated (evaluation.grid_from_rest)
      QVERIFY(p.from_rest && !p.frames.empty());
      QVERIFY2((p.frames.front().hand_m - session.rest.hand_m).norm() < 1e-6,
               qPrintable(QString("phase %1 starts %2 mm from rest")
                              .arg(p.index)
                              .arg(1e3 * (p.frames.front().hand_m - session.rest.hand_m).norm())));
      // the measured error is the true one plus the sensor's noise; the true one is the hand's
      QVERIFY(p.true_error_m >= 0);
      QVERIFY(std::abs(p.true_error_m - (p.frames.back().hand_m - target).norm()) < 1e-12);
    }
    QStringList log;
    auto* list = w.reachPanel()->findChild<QListWidget*>();
    for (int i = 0; i < list->count(); ++i) log << list->item(i)->text();
    QVERIFY2(log.join('\n').contains("sensor noise") && log.first().contains("measured, hand"),
             qPrintable(log.join('\n')));
  }

  // item 7: a long result in History is wrapped in its row, not cut off at the panel's edge
  void historyRowsAreHighEnoughForTheirWrappedResult() {
    HistoryView view;
    view.resize(360, 300);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    const std::string note =
        "hand drift 3.85 mm with feedback, 17.30 mm without; stiffness "
        "24 / 229 N/m at 0 projections, 92 / 514 at 200";
    view.setHistory({{151, "circle", 0, 0, 0, "mean distance from the circle 6.01 mm"},
                     {151, "stiffness", 0, 0, 0, note}});
    QTest::qWait(50);
    const QFontMetrics metrics(view.font());
    for (int row = 0; row < 2; ++row) {
      const QModelIndex index = view.model()->index(row, 2);
      const QRect cell = view.visualRect(index);
      const QRect text = metrics.boundingRect(QRect(0, 0, cell.width() - 8, 100000),
                                              Qt::TextWordWrap, index.data().toString());
      QVERIFY2(cell.height() >= text.height(),
               qPrintable(QString("row %1: %2 px high, its text needs %3")
                              .arg(row)
                              .arg(cell.height())
                              .arg(text.height())));
    }
    QVERIFY(view.visualRect(view.model()->index(1, 2)).height() > 2 * metrics.height());
  }

  // item 7: a tooltip wider than a short line is shown as a paragraph, which Qt wraps (a plain
  // one is drawn as one line, 1360 px for the workspace's)
  void longTooltipsAreShownWrapped() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(open(w, kFast));
    const QFontMetrics metrics(QToolTip::font());
    QStringList one_line;
    int long_tips = 0;
    for (QWidget* c : w.findChildren<QWidget*>()) {
      const QString tip = c->toolTip();
      if (!c->isVisible() || Qt::mightBeRichText(tip) || metrics.horizontalAdvance(tip) <= 600)
        continue;
      ++long_tips;
      QHelpEvent help(QEvent::ToolTip, QPoint(5, 5), c->mapToGlobal(QPoint(5, 5)));
      QApplication::sendEvent(c, &help);
      if (!Qt::mightBeRichText(QToolTip::text()))
        one_line << QString("%1 (%2 px): %3")
                        .arg(c->metaObject()->className())
                        .arg(metrics.horizontalAdvance(tip))
                        .arg(QToolTip::text());
      QToolTip::hideText();
    }
    QVERIFY(long_tips >= 3);  // the panels have several (the table of u, the history)
    QVERIFY2(one_line.isEmpty(), qPrintable(one_line.join('\n')));
  }
};

QTEST_MAIN(TestWorkbenchEvaluations)
#include "test_workbench_evaluations.moc"
