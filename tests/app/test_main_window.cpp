// End-to-end tests of the workbench (app/main_window + the session worker thread): babble, click
// a target and watch the reach end on it, close mid-run cleanly; project files; undo.
#include <QtTest>

#include <QLineEdit>
#include <QSettings>
#include <QTemporaryDir>
#include <QUndoStack>

#include "app/main_window.h"
#include "widgets/arm_view.h"
#include "widgets/parameter_panel.h"
#include "widgets/reach_panel.h"

using namespace eq;

namespace {
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";

// the worker's status on the test thread
class StatusLog : public QObject {
 public:
  explicit StatusLog(SessionWorker* w) {
    connect(w, &SessionWorker::statusChanged, this, [this](const RunStatus& s) { last = s; ++count; });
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
    QVERIFY(QTest::qWaitFor([&] { return log.steps == 50 && log.last.activity == RunStatus::Activity::Idle; }, 120000));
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
    QVERIFY((last.x_ref_m - target).norm() < 1e-9);  // the click, in metres
    const Eigen::Vector2d hand = w.armView()->snapshot().hand_m;  // what the view shows now
    qInfo("reach to (%.4f, %.4f): hand ended %.3f mm away after %d feedback steps", target.x(),
          target.y(), 1e3 * (hand - target).norm(), last.index);
    QVERIFY2((hand - target).norm() < 3e-3, qPrintable(QString("%1 mm").arg(1e3 * (hand - target).norm())));

    // close with a run going: the worker is cancelled and joined
    w.session()->runToBudget();
    QVERIFY(QTest::qWaitFor([&] { return log.last.activity == RunStatus::Activity::Babbling; }, 30000));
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
      QVERIFY(QTest::qWaitFor([&] { return log.steps == 10 && log.last.activity == RunStatus::Activity::Idle; }, 60000));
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
};

QTEST_MAIN(TestMainWindow)
#include "test_main_window.moc"
