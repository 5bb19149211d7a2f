// End-to-end tests of the workbench (app/main_window + the session worker thread): babble, click
// a target and watch the reach end on it, close mid-run cleanly; project files; undo; what a new
// user sees (issue 12): every target in view, menu actions in step with their buttons, the title,
// an untrained reach, no stale text after a switch, one unit for the progress.
#include <QtTest>

#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QMessageBox>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QUndoStack>

#include "app/main_window.h"
#include "core/plant/human_arm_plant.h"
#include "core/project/project.h"
#include "widgets/arm_view.h"
#include "widgets/cocontraction_panel.h"
#include "widgets/parameter_panel.h"
#include "widgets/reach_panel.h"
#include "widgets/run_controls.h"
#include "widgets/stiffness_ellipse_plot.h"
#include "widgets/workspace_plot.h"

using namespace eq;

namespace {
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
const QString kRobotFast = EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";

// all text a panel shows: its labels and list rows (what a user reads)
QString shownText(const QWidget* panel) {
  QStringList parts;
  for (const QLabel* l : panel->findChildren<QLabel*>()) parts << l->text();
  for (const QListWidget* list : panel->findChildren<QListWidget*>())
    for (int i = 0; i < list->count(); ++i) parts << list->item(i)->text();
  return parts.join('\n');
}

// the Run menu's action whose text starts with `prefix` (menu texts carry '&' mnemonics)
QAction* runAction(MainWindow& w, const QString& prefix) {
  for (QAction* top : w.menuBar()->actions())
    if (top->menu() && top->text().remove('&') == "Run")
      for (QAction* a : top->menu()->actions())
        if (a->text().remove('&').startsWith(prefix)) return a;
  return nullptr;
}

QPushButton* button(MainWindow& w, const QString& text) {
  for (QPushButton* b : w.runControls()->findChildren<QPushButton*>())
    if (b->text() == text) return b;
  return nullptr;
}

// every Run-menu action against its button: "" when they agree, else what differs
QString menuButtonMismatch(MainWindow& w) {
  const std::pair<const char*, QPushButton*> pairs[] = {
      {"Step", w.runControls()->stepButton()},
      {"Run N", w.runControls()->runButton()},
      {"Run to budget", button(w, "Run to budget")},
      {"Pause", w.runControls()->pauseButton()},
      {"Cancel", button(w, "Cancel")},
      {"Reset learner", button(w, "Reset learner")}};
  QStringList out;
  for (const auto& [prefix, b] : pairs) {
    QAction* a = runAction(w, prefix);
    if (!a || !b) {
      out << QString("%1: no action or button").arg(prefix);
      continue;
    }
    if (a->isEnabled() != b->isEnabled())
      out << QString("%1: menu %2, button %3").arg(prefix).arg(a->isEnabled()).arg(b->isEnabled());
  }
  return out.join("; ");
}

// "kind,index,x_m,y_m,..." rows of the workspace plot's CSV whose kind is `kind`
std::vector<QPointF> csvPoints(const QString& csv, const QString& kind) {
  std::vector<QPointF> points;
  for (const QString& line : csv.split('\n')) {
    const QStringList f = line.split(',');
    if (f.size() >= 4 && f[0] == kind) points.emplace_back(f[2].toDouble(), f[3].toDouble());
  }
  return points;
}

QByteArray fileBytes(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

// the file's modification time a minute back: a journal written now is newer
void ageFile(const QString& path) {
  QFile f(path);
  if (f.open(QIODevice::ReadWrite))
    f.setFileTime(QDateTime::currentDateTime().addSecs(-60), QFileDevice::FileModificationTime);
}

// the button of the open recovery question whose text is `text` (nullptr: no question)
QAbstractButton* recoveryButton(QWidget& w, const QString& text) {
  for (QMessageBox* box : w.findChildren<QMessageBox*>("recovery"))
    for (QAbstractButton* b : box->buttons())
      if (b->text() == text && box->isVisible()) return b;
  return nullptr;
}

// the environment variable of the CLI, set for the whole test case, lifted for one test
struct JournalingOn {
  JournalingOn() { qunsetenv("EQ_NO_JOURNAL"); }
  ~JournalingOn() { qputenv("EQ_NO_JOURNAL", "1"); }
};

// the worker's status on the test thread
class StatusLog : public QObject {
 public:
  explicit StatusLog(SessionWorker* w) {
    connect(w, &SessionWorker::statusChanged, this, [this](const RunStatus& s) {
      last = s;
      ++count;
    });
    connect(w, &SessionWorker::stepDone, this, [this](const StepSnapshot&) { ++steps; });
  }
  RunStatus last;
  int count{0}, steps{0};
};
}  // namespace

class TestMainWindow : public QObject {
  Q_OBJECT
  QTemporaryDir settings_dir_;

  bool openFast(MainWindow& w) {
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(kFast);
    return ready.wait(60000);
  }

 private slots:
  void initTestCase() {
    // keep the user's layout and recent files out of the tests
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir_.path());
    QCoreApplication::setOrganizationName("EquilibriaTest");
    QCoreApplication::setApplicationName("EquilibriaTest");
    // no journal beside the bundled projects: the recovery tests below journal in temp dirs
    qputenv("EQ_NO_JOURNAL", "1");
  }

  void babbleThenClickATargetAndTheHandEndsOnIt() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openFast(w));
    StatusLog log(w.session()->worker());
    const Eigen::Vector2d x0 = w.armView()->snapshot().hand_m;

    // 50 babbling steps through the worker
    w.session()->runSteps(50);
    QVERIFY(QTest::qWaitFor(
        [&] { return log.steps == 50 && log.last.activity == RunStatus::Activity::Idle; }, 120000));
    QCOMPARE(w.runStatus().activity, RunStatus::Activity::Idle);
    QVERIFY(w.isDirty());

    // click a target 4 cm from x0 and wait until the animated reach (with feedback) has ended
    w.reachPanel()->setFeedbackSteps(5);
    const QPoint pixel = w.armView()->toScreen(x0 + Eigen::Vector2d(0.03, 0.025)).toPoint();
    const Eigen::Vector2d target = w.armView()->toWorld(pixel);
    QSignalSpy shown(&w, &MainWindow::reachShown);
    QTest::mouseClick(w.armView(), Qt::LeftButton, Qt::NoModifier, pixel);
    QVERIFY(shown.wait(60000));
    const ReachPhase last = shown.last()[0].value<ReachPhase>();
    QVERIFY((last.x_ref_m - target).norm() < 1e-9);               // the click, in metres
    const Eigen::Vector2d hand = w.armView()->snapshot().hand_m;  // what the view shows now
    qInfo("reach to (%.4f, %.4f): hand ended %.3f mm away after %d feedback steps", target.x(),
          target.y(), 1e3 * (hand - target).norm(), last.index);
    QVERIFY2((hand - target).norm() < 3e-3,
             qPrintable(QString("%1 mm").arg(1e3 * (hand - target).norm())));

    // close with a run going: the worker is cancelled and joined
    w.session()->runToBudget();
    QVERIFY(
        QTest::qWaitFor([&] { return log.last.activity == RunStatus::Activity::Babbling; }, 30000));
    QVERIFY(w.close());
    QVERIFY(!w.session()->running());
    QVERIFY(w.session()->worker() == nullptr);
  }

  void saveAndOpenRoundTripTheProjectExactly() {
    QTemporaryDir dir;
    const QString a = dir.filePath("a.json"), b = dir.filePath("b.json");
    {
      MainWindow w;
      w.setPromptOnClose(false);
      QVERIFY(openFast(w));
      StatusLog log(w.session()->worker());
      w.session()->runSteps(10);
      QVERIFY(QTest::qWaitFor(
          [&] { return log.steps == 10 && log.last.activity == RunStatus::Activity::Idle; },
          60000));
      QSignalSpy saved(&w, &MainWindow::projectSaved);
      w.saveProjectAs(a);
      QVERIFY(saved.wait(10000));
      QCOMPARE(w.projectPath(), a);
      QVERIFY(!w.isDirty());
    }
    MainWindow w;
    w.setPromptOnClose(false);
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(a);
    QVERIFY(ready.wait(60000));
    QCOMPARE(w.projectPath(), a);
    QSignalSpy saved(&w, &MainWindow::projectSaved);
    w.saveProjectAs(b);
    QVERIFY(saved.wait(10000));
    QFile fa(a), fb(b);
    QVERIFY(fa.open(QIODevice::ReadOnly) && fb.open(QIODevice::ReadOnly));
    QVERIFY(fa.readAll() == fb.readAll());
  }

  // issue 10: a session that dies before it is saved is recovered from its journal, bit for bit;
  // declining keeps the journal aside; a saved project offers nothing
  void anInterruptedSessionIsRecoveredBitForBit_data() {
    QTest::addColumn<int>("base_samples");  // 0: from u0; else a saved project continued
    QTest::newRow("from u0") << 0;
    QTest::newRow("continuing a saved project") << 12;
  }
  void anInterruptedSessionIsRecoveredBitForBit() {
    QFETCH(int, base_samples);
    QTemporaryDir dir;
    const QString project = dir.filePath("arm.json");
    const QString journal = dir.filePath("arm.journal.eqj");
    if (base_samples == 0) {
      QVERIFY(QFile::copy(kFast, project));
    } else {  // a saved project with a dataset and a network (no journal: EQ_NO_JOURNAL)
      MainWindow w;
      w.setPromptOnClose(false);
      QVERIFY(openFast(w));
      StatusLog log(w.session()->worker());
      w.session()->runSteps(base_samples - 1);
      QVERIFY(QTest::qWaitFor(
          [&] {
            return log.steps == base_samples - 1 && log.last.activity == RunStatus::Activity::Idle;
          },
          60000));
      QSignalSpy saved(&w, &MainWindow::projectSaved);
      w.saveProjectAs(project);
      QVERIFY(saved.wait(10000));
    }
    ageFile(project);
    const JournalingOn journaling;
    const QString reference = dir.filePath("reference.json"), backup = dir.filePath("crash.eqj");
    const int babbled = 36;
    {
      // babble with a grid every 10 samples and an edit mid-run, then "crash": the journal as
      // the killed process leaves it is kept, the session saved as the reference to compare
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy ready(&w, &MainWindow::sessionReady);
      w.openProject(project);
      QVERIFY(ready.wait(60000));
      StatusLog log(w.session()->worker());
      w.session()->applySetting("evaluation.evaluate_every", 10);
      w.session()->runSteps(babbled / 2);
      QVERIFY(QTest::qWaitFor(
          [&] {
            return log.steps == babbled / 2 && log.last.activity == RunStatus::Activity::Idle;
          },
          60000));
      w.session()->applySetting("babbling.noise.sigma1", 0.05);
      w.session()->runSteps(babbled / 2);
      QVERIFY(QTest::qWaitFor(
          [&] { return log.steps == babbled && log.last.activity == RunStatus::Activity::Idle; },
          60000));
      QVERIFY(QFile::exists(journal));
      QVERIFY(QFile::copy(journal, backup));
      QSignalSpy saved(&w, &MainWindow::projectSaved);
      w.saveProjectAs(reference);
      QVERIFY(saved.wait(10000));
    }  // destroyed without closing
    const int total = base_samples + babbled + (base_samples == 0 ? 1 : 0);  // + the u0 sample
    const QString recovered = dir.filePath("recovered.json");
    QVERIFY(QFile::copy(backup, journal));
    {
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy offered(&w, &MainWindow::recoveryOffered);
      QSignalSpy ready(&w, &MainWindow::sessionReady);
      w.openProject(project);
      QVERIFY(offered.wait(60000));
      const RecoveryOffer offer = offered.last()[0].value<RecoveryOffer>();
      QCOMPARE(offer.journal_samples, total);
      QCOMPARE(offer.project_samples, base_samples);
      QCOMPARE(QFileInfo(offer.journal_path).absoluteFilePath(),
               QFileInfo(journal).absoluteFilePath());
      QAbstractButton* recover = recoveryButton(w, "Recover");
      QVERIFY(recover);
      QVERIFY(ready.count() == 1 || ready.wait(60000));  // the saved project first
      QElapsedTimer replay;
      replay.start();
      recover->click();
      QVERIFY(ready.wait(120000));  // the recovered session
      qInfo("recovered %d samples (%lld journal bytes) in %.2f s", total,
            static_cast<long long>(QFileInfo(journal).size()), replay.elapsed() / 1000.0);
      QVERIFY(w.isDirty());
      QCOMPARE(w.projectPath(), QFileInfo(project).absoluteFilePath());
      QSignalSpy saved(&w, &MainWindow::projectSaved);
      w.saveProjectAs(recovered);
      QVERIFY(saved.wait(10000));
    }
    // the same dataset, network (bits: shortest round-trip decimals), history and settings
    QVERIFY(!fileBytes(reference).isEmpty());
    QCOMPARE(fileBytes(recovered), fileBytes(reference));
    {
      // saved: reopening offers nothing
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy offered(&w, &MainWindow::recoveryOffered);
      QSignalSpy ready(&w, &MainWindow::sessionReady);
      w.openProject(recovered);
      QVERIFY(ready.wait(60000));
      QTest::qWait(300);
      QCOMPARE(offered.count(), 0);
    }
    // declined: the saved project opens and the journal is kept aside, not deleted
    QVERIFY(QFile::remove(journal) || !QFile::exists(journal));
    QVERIFY(QFile::copy(backup, journal));
    {
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy offered(&w, &MainWindow::recoveryOffered);
      QSignalSpy ready(&w, &MainWindow::sessionReady);
      w.openProject(project);
      QVERIFY(offered.wait(60000));
      QAbstractButton* decline = recoveryButton(w, "Open the saved project");
      QVERIFY(decline);
      decline->click();
      QVERIFY(QTest::qWaitFor([&] { return !QFile::exists(journal); }, 10000));
      const QStringList aside = QDir(dir.path()).entryList({"arm.journal.declined-*.eqj"});
      QCOMPARE(aside.size(), 1);
      QCOMPARE(fileBytes(dir.filePath(aside[0])), fileBytes(backup));
      QVERIFY(ready.count() == 1);
      QVERIFY(!w.isDirty());
      // a journal opened as a file is recovered as an untitled project
      w.openProject(dir.filePath(aside[0]));
      QVERIFY(ready.wait(120000));
      QVERIFY(w.projectPath().isEmpty());
      QVERIFY(w.isDirty());
      QSignalSpy saved(&w, &MainWindow::projectSaved);
      w.saveProjectAs(dir.filePath("from-journal.json"));
      QVERIFY(saved.wait(10000));
    }
    QCOMPARE(fileBytes(dir.filePath("from-journal.json")), fileBytes(reference));
  }

  // the replay is a job like the others, off the GUI thread: it reports progress, Cancel (Esc)
  // stops it, the saved project stays open and the journal is kept to be offered again
  void aRecoveryShowsProgressAndCanBeCancelled() {
    QTemporaryDir dir;
    const QString project = dir.filePath("arm.json"), journal = dir.filePath("arm.journal.eqj");
    QVERIFY(QFile::copy(kFast, project));
    ageFile(project);
    const JournalingOn journaling;
    {
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy ready(&w, &MainWindow::sessionReady);
      w.openProject(project);
      QVERIFY(ready.wait(60000));
      StatusLog log(w.session()->worker());
      w.session()->runSteps(150);  // long enough a replay to be cancelled in the middle
      QVERIFY(QTest::qWaitFor(
          [&] { return log.steps == 150 && log.last.activity == RunStatus::Activity::Idle; },
          300000));
    }  // destroyed without closing: a crash
    const QByteArray crashed = fileBytes(journal);
    QVERIFY(!crashed.isEmpty());
    for (int round = 0; round < 2; ++round) {
      MainWindow w;
      w.setPromptOnClose(false);
      QSignalSpy offered(&w, &MainWindow::recoveryOffered);
      w.openProject(project);
      QVERIFY(offered.wait(60000));  // offered again after the cancel
      if (round == 1) break;
      StatusLog log(w.session()->worker());
      recoveryButton(w, "Recover")->click();
      QVERIFY(QTest::qWaitFor([&] { return log.last.text.startsWith("recovering"); }, 60000));
      QVERIFY(log.last.total == 151 && log.last.done > 0 && log.last.done < 151);
      QPushButton* cancel = button(w, "Cancel");
      QVERIFY(cancel && cancel->isEnabled());
      cancel->click();
      QVERIFY(
          QTest::qWaitFor([&] { return log.last.activity == RunStatus::Activity::Idle; }, 60000));
      QVERIFY2(w.lastError().contains("recovery cancelled"), qPrintable(w.lastError()));
      QVERIFY(!w.isDirty());  // the saved project, as it was opened
      QCOMPARE(fileBytes(journal), crashed);
    }
  }

  void aFileThatFailsToLoadLeavesTheOpenProjectAndSaysWhy() {
    MainWindow w;
    w.setPromptOnClose(false);
    QVERIFY(openFast(w));
    QTemporaryDir dir;
    const QString bad = dir.filePath("broken.json");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("{ not json");
    f.close();
    QSignalSpy failed(&w, &MainWindow::loadFailed);
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(bad);
    QVERIFY(failed.wait(10000));
    QVERIFY(failed[0][0].toString().contains("malformed JSON"));
    QCOMPARE(ready.count(), 0);
    QCOMPARE(w.projectPath(), kFast);
  }

  void parameterEditsAreUndoable() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.show();
    QVERIFY(openFast(w));
    int settings = 0;  // counted on this thread (QSignalSpy would record on the worker's)
    connect(w.session()->worker(), &SessionWorker::settingsChanged, this, [&] { ++settings; });
    QLineEdit* lambda = w.parameterPanel()->field("policy.lambda");
    lambda->setText("0.3");
    emit lambda->editingFinished();
    QCOMPARE(w.undoStack()->count(), 1);
    QTRY_COMPARE(lambda->text(), QString("0.3"));
    QTRY_VERIFY(settings >= 1);
    w.undoStack()->undo();
    QTRY_COMPARE(lambda->text(), QString("1"));
    w.undoStack()->redo();
    QTRY_COMPARE(lambda->text(), QString("0.3"));
  }

  void aTemplateOpensAsAnUntitledProject() {
    MainWindow w;
    w.setPromptOnClose(false);
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.newFromTemplate(kFast);
    QVERIFY(ready.wait(60000));
    QVERIFY(w.projectPath().isEmpty());
    QVERIFY(w.windowTitle().contains("untitled"));
    QVERIFY(!w.isDirty());
    // a reset keeps it untitled (Save must not overwrite the bundled template) and unsaved
    w.session()->resetLearner();
    QVERIFY(ready.wait(60000));
    QVERIFY(w.projectPath().isEmpty());
    QVERIFY(w.isDirty());
  }

  // issue 12, item 1: all of the training star and the grid are in view after startup
  void theWorkspacePlotShowsEveryTargetAtStartup() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openFast(w));
    auto* plot = w.findChild<WorkspacePlot*>();
    QVERIFY(plot);
    QTest::qWait(300);  // the coalesced replot
    std::vector<QPointF> targets = csvPoints(plot->csv(), "training_target");
    const std::vector<QPointF> grid = csvPoints(plot->csv(), "grid_target");
    QVERIFY(targets.size() > 10 && !grid.empty());
    targets.insert(targets.end(), grid.begin(), grid.end());
    const QCPRange x = plot->xAxis->range(), y = plot->yAxis->range();
    int outside = 0;
    for (const QPointF& t : targets)
      if (!x.contains(t.x()) || !y.contains(t.y())) ++outside;
    QVERIFY2(outside == 0, qPrintable(QString("%1 of %2 targets outside x [%3, %4] y [%5, %6]")
                                          .arg(outside)
                                          .arg(targets.size())
                                          .arg(x.lower)
                                          .arg(x.upper)
                                          .arg(y.lower)
                                          .arg(y.upper)));
    // and the view stays undistorted: one metre is as long on both axes
    const double px_per_m_x = plot->axisRect()->width() / x.size();
    const double px_per_m_y = plot->axisRect()->height() / y.size();
    QVERIFY2(std::abs(px_per_m_x / px_per_m_y - 1.0) < 0.02,
             qPrintable(QString("%1 vs %2 px/m").arg(px_per_m_x).arg(px_per_m_y)));
  }

  // item 2: a Run-menu action is enabled exactly when its button is, idle, running and paused
  void runMenuActionsAreEnabledExactlyWhenTheirButtonsAre() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.show();
    QVERIFY(openFast(w));
    QTest::qWait(50);
    QCOMPARE(menuButtonMismatch(w), QString());
    QStringList mismatches;
    int babbling = 0, paused = 0;
    // connected after MainWindow's own handler: it sees the window as the user does
    connect(w.session()->worker(), &SessionWorker::statusChanged, this, [&](const RunStatus& s) {
      if (s.activity == RunStatus::Activity::Babbling) ++babbling;
      if (s.activity == RunStatus::Activity::Paused) ++paused;
      const QString m = menuButtonMismatch(w);
      if (!m.isEmpty()) mismatches << s.text + ": " + m;
    });
    w.session()->runSteps(40);
    QVERIFY(QTest::qWaitFor([&] { return babbling > 0; }, 30000));
    w.session()->pause();
    QVERIFY(QTest::qWaitFor([&] { return paused > 0; }, 30000));
    QVERIFY(!runAction(w, "Step")->isEnabled() || w.runControls()->stepButton()->isEnabled());
    w.session()->cancel();
    QVERIFY(QTest::qWaitFor([&] { return w.runStatus().activity == RunStatus::Activity::Idle; },
                            30000));
    QTest::qWait(50);
    QVERIFY2(mismatches.isEmpty(), qPrintable(mismatches.join('\n')));
    QCOMPARE(menuButtonMismatch(w), QString());
  }

  // item 3: the title is the file name, with the modified mark while there are unsaved changes
  void theTitleFollowsOpenSaveAndModify() {
    QTemporaryDir dir;
    const QString b = dir.filePath("b.json");
    MainWindow w;
    w.setPromptOnClose(false);
    w.show();
    QVERIFY(openFast(w));
    QVERIFY2(w.windowTitle().contains("human-arm-fast.json"), qPrintable(w.windowTitle()));
    QVERIFY(!w.windowTitle().contains("untitled"));
    QVERIFY(!w.isWindowModified());
    StatusLog log(w.session()->worker());
    w.session()->step();
    QVERIFY(QTest::qWaitFor(
        [&] { return log.steps == 1 && log.last.activity == RunStatus::Activity::Idle; }, 30000));
    QVERIFY(w.isWindowModified());
    QSignalSpy saved(&w, &MainWindow::projectSaved);
    w.saveProjectAs(b);
    QVERIFY(saved.wait(10000));
    QVERIFY2(w.windowTitle().contains("b.json"), qPrintable(w.windowTitle()));
    QVERIFY(!w.isWindowModified());
    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(kFast);
    QVERIFY(ready.wait(60000));
    QVERIFY2(w.windowTitle().contains("human-arm-fast.json"), qPrintable(w.windowTitle()));
    QVERIFY(!w.isWindowModified());
  }

  // item 4: a reach before babbling says what state the model is in and shows no stiffness
  void anUntrainedReachShowsTheHintAndNoStiffness() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openFast(w));
    int done = 0;
    connect(w.session()->worker(), &SessionWorker::nullspaceChanged, this,
            [&](const NullspaceState& s) { done += s.done ? 1 : 0; });
    const Eigen::Vector2d x0 = w.armView()->snapshot().hand_m;
    QSignalSpy shown(&w, &MainWindow::reachShown);
    emit w.armView()->targetClicked(QPointF(x0.x() + 0.05, x0.y() + 0.04));
    QVERIFY(shown.wait(60000));
    QVERIFY(QTest::qWaitFor([&] { return done > 0; }, 60000));
    QTest::qWait(100);
    const QString reach = shownText(w.reachPanel());
    QVERIFY2(reach.contains("babble first"), qPrintable(reach));
    auto* stiffness = w.findChild<StiffnessEllipsePlot*>();
    QVERIFY(stiffness);
    QVERIFY(!stiffness->hasCurrent());
    const QString cc = shownText(w.cocontractionPanel());
    QVERIFY2(!cc.contains("N/m"), qPrintable(cc));
  }

  // item 5: a reach, then another project: no reach log, drift or stiffness of the previous one
  void switchingProjectClearsReachAndStiffnessText() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openFast(w));
    StatusLog log(w.session()->worker());
    w.session()->runSteps(60);
    QVERIFY(QTest::qWaitFor(
        [&] { return log.steps == 60 && log.last.activity == RunStatus::Activity::Idle; }, 120000));
    int done = 0;
    connect(w.session()->worker(), &SessionWorker::nullspaceChanged, this,
            [&](const NullspaceState& s) { done += s.done ? 1 : 0; });
    const Eigen::Vector2d x0 = w.armView()->snapshot().hand_m;
    QSignalSpy shown(&w, &MainWindow::reachShown);
    emit w.armView()->targetClicked(QPointF(x0.x() + 0.02, x0.y() + 0.015));
    QVERIFY(shown.wait(60000));
    QVERIFY(QTest::qWaitFor([&] { return done > 0; }, 60000));
    QTest::qWait(100);
    QVERIFY2(shownText(w.reachPanel()).contains("policy"), qPrintable(shownText(w.reachPanel())));
    QVERIFY(shownText(w.cocontractionPanel()).contains("drift"));

    QSignalSpy ready(&w, &MainWindow::sessionReady);
    w.openProject(kRobotFast);
    QVERIFY(ready.wait(60000));
    QTest::qWait(100);
    const QString reach = shownText(w.reachPanel());
    QVERIFY2(!reach.contains("policy") && !reach.contains(" mm"), qPrintable(reach));
    const QString cc = shownText(w.cocontractionPanel());
    QVERIFY2(!cc.contains("N/m") && !cc.contains("drift") && !cc.contains("projections"),
             qPrintable(cc));
    auto* stiffness = w.findChild<StiffnessEllipsePlot*>();
    QVERIFY(!stiffness->hasCurrent());
    QCOMPARE(stiffness->csv().trimmed().count('\n'), 0);  // the header only
  }

  // item 8: the progress bar and the panel count the same thing, samples
  void theProgressBarCountsSamplesLikeThePanel() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.show();
    QVERIFY(openFast(w));
    auto* bar = w.runControls()->findChild<QProgressBar*>();
    QVERIFY(bar);
    int samples = 0, budget = 0, checked = 0;
    QStringList wrong;
    connect(w.session()->worker(), &SessionWorker::stepDone, this, [&](const StepSnapshot& s) {
      samples = s.samples;
      budget = s.budget;
    });
    connect(w.session()->worker(), &SessionWorker::statusChanged, this, [&](const RunStatus& s) {
      if (s.activity != RunStatus::Activity::Babbling || samples == 0) return;
      ++checked;
      const QString expected = QString("%1 / %2 samples").arg(samples).arg(budget);
      if (bar->text() != expected) wrong << bar->text() + " (expected " + expected + ")";
    });
    w.session()->runSteps(30);
    QVERIFY(QTest::qWaitFor(
        [&] { return samples > 0 && w.runStatus().activity == RunStatus::Activity::Idle; },
        120000));
    QTest::qWait(100);
    QVERIFY(checked > 0);
    QVERIFY2(wrong.isEmpty(), qPrintable(wrong.join('\n')));
    const QString panel = shownText(w.runControls());
    QVERIFY2(panel.contains(QString("%1 of %2 samples").arg(samples).arg(budget)),
             qPrintable(panel));
    QCOMPARE(bar->text(), QString("%1 / %2 samples").arg(samples).arg(budget));
  }

  // issue 13: the Co-contraction panel's stiffness on command, end to end: babble the fast
  // project, reach (0.5, 0), ask for 1.5 times the minor eigenvalue measured there, press
  // Stiffen; the worker's walk ends reached (the panel says so and shows a minor eigenvalue >=
  // the request) or at the stimulation bound (the panel says that). Independent truth: the arm
  // from rest at the final stimulation, probed again.
  void theStiffenButtonReachesTheAskedStiffnessMeasuredAgainFromRest() {
    MainWindow w;
    w.setPromptOnClose(false);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openFast(w));
    StatusLog log(w.session()->worker());
    w.session()->runToBudget();
    QVERIFY(QTest::qWaitFor(
        [&] { return log.steps > 0 && log.last.activity == RunStatus::Activity::Idle; }, 300000));
    NullspaceState last;
    int done = 0;
    connect(w.session()->worker(), &SessionWorker::nullspaceChanged, this,
            [&](const NullspaceState& s) {
              if (!s.done) return;
              last = s;
              ++done;
            });
    const Eigen::Vector2d target(0.5, 0.0);
    QSignalSpy shown(&w, &MainWindow::reachShown);
    emit w.armView()->targetClicked(QPointF(target.x(), target.y()));
    QVERIFY(shown.wait(60000));
    QVERIFY(QTest::qWaitFor([&] { return done > 0; }, 60000));
    QVERIFY2(last.hasStiffness(), "the reach measured no stiffness");
    const double before_N_per_m = last.stiffness->eigenvalues_N_per_m[0];
    const double asked_N_per_m = std::round(1.5 * before_N_per_m);

    CocontractionPanel* panel = w.cocontractionPanel();
    panel->minStiffnessBox()->setValue(asked_N_per_m);
    const int before_done = done;
    QTest::mouseClick(panel->stiffenButton(), Qt::LeftButton);
    QVERIFY(QTest::qWaitFor([&] { return done > before_done; }, 600000));
    QTest::qWait(100);
    const QString text = shownText(panel);
    qInfo("stiffen %.1f -> asked %.0f N/m: %s after %d projections, drift %.2f mm\n%s",
          before_N_per_m, asked_N_per_m, last.stiffen_outcome.c_str(), last.projections,
          last.drift_mm, qPrintable(text));
    QVERIFY2((last.x_ref_m - target).norm() < 1e-12, "the walk held another target");
    if (last.stiffen_outcome == "stimulation bound") {
      QVERIFY2(text.contains("not reached (stimulation bound)"), qPrintable(text));
      return;
    }
    QCOMPARE(QString::fromStdString(last.stiffen_outcome), QString("reached"));
    QVERIFY2(text.contains("on command: reached"), qPrintable(text));
    QVERIFY2(text.contains(QString("asked %1 N/m").arg(asked_N_per_m, 0, 'f', 0)),
             qPrintable(text));
    QVERIFY(last.hasStiffness());
    const double minor_N_per_m = last.stiffness->eigenvalues_N_per_m[0];
    QVERIFY2(minor_N_per_m >= asked_N_per_m, qPrintable(QString::number(minor_N_per_m)));
    QVERIFY2(text.contains(QString::number(minor_N_per_m, 'f', 1)), qPrintable(text));
    QVERIFY(last.drift_mm < 1.0);

    // the arm from rest at the walk's final stimulation: the stiffness is the plant's
    const Project p = loadProject(kFast.toStdString());
    HumanArmPlant fresh(p.human_arm);
    fresh.reset(0);
    const Equilibrium e = settle(fresh, last.u, p.babbling.settle);
    QVERIFY(e.usable());
    QVERIFY((e.x.head<2>() - target).norm() < 1.5e-3);
    const StiffnessResult again = measureStiffness(fresh, last.u, p.evaluation.stiffness.stiffness);
    QVERIFY2(again.ok, again.message.c_str());
    qInfo("measured again from rest: %.1f N/m", again.eigenvalues_N_per_m[0]);
    QVERIFY(again.eigenvalues_N_per_m[0] >= 0.97 * asked_N_per_m);

    // a scale of today's ellipse: the request is resolved against the walk's own start
    panel->stiffenModeBox()->setCurrentIndex(1);
    panel->minStiffnessBox()->setValue(1.3);
    const int scaled_done = done;
    QTest::mouseClick(panel->stiffenButton(), Qt::LeftButton);
    QVERIFY(QTest::qWaitFor([&] { return done > scaled_done; }, 600000));
    QTest::qWait(100);
    const QString scaled = shownText(panel);
    QVERIFY(last.hasStiffness());
    qInfo("scale 1.3: asked %.1f N/m, %s, minor %.1f N/m", last.stiffen_requested_N_per_m,
          last.stiffen_outcome.c_str(), last.stiffness->eigenvalues_N_per_m[0]);
    QVERIFY(std::abs(last.stiffen_requested_N_per_m / before_N_per_m - 1.3) < 0.1);
    QCOMPARE(QString::fromStdString(last.stiffen_outcome), QString("reached"));
    QVERIFY(last.stiffness->eigenvalues_N_per_m[0] >= last.stiffen_requested_N_per_m);
    const QString asked = QString("asked %1 N/m").arg(last.stiffen_requested_N_per_m, 0, 'f', 0);
    QVERIFY2(scaled.contains(asked), qPrintable(scaled));
  }
};

QTEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
