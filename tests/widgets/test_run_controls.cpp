// Tests for widgets/run_controls: buttons ask for steps and runs; status and steps are shown.
#include <QtTest>

#include <QLabel>
#include <QPushButton>

#include "widgets/run_controls.h"

using namespace eq;

class TestRunControls : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { registerSessionTypes(); }

  void buttonsRequestStepsAndRuns() {
    RunControls c;
    QSignalSpy step(&c, &RunControls::stepRequested);
    QSignalSpy run(&c, &RunControls::runRequested);
    QTest::mouseClick(c.stepButton(), Qt::LeftButton);
    QTest::mouseClick(c.runButton(), Qt::LeftButton);
    QCOMPARE(step.count(), 1);
    QCOMPARE(run.count(), 1);
    QCOMPARE(run[0][0].toInt(), c.runLength());
  }

  void pauseTurnsIntoResumeWhilePaused() {
    RunControls c;
    QSignalSpy pause(&c, &RunControls::pauseRequested);
    QSignalSpy resume(&c, &RunControls::resumeRequested);
    RunStatus s;
    s.activity = RunStatus::Activity::Babbling;
    s.done = 3;
    s.total = 10;
    s.eta_s = 75;
    c.setStatus(s);
    QVERIFY(!c.stepButton()->isEnabled());  // no second run while one runs
    QTest::mouseClick(c.pauseButton(), Qt::LeftButton);
    QCOMPARE(pause.count(), 1);
    s.activity = RunStatus::Activity::Paused;
    c.setStatus(s);
    QCOMPARE(c.pauseButton()->text(), QString("Resume"));
    QTest::mouseClick(c.pauseButton(), Qt::LeftButton);
    QCOMPARE(resume.count(), 1);
  }

  void showsWhatAStepDid() {
    RunControls c;
    c.setMuscleNames({"EF", "EE"});
    StepSnapshot s;
    s.report.n = 12;
    s.report.x_ref = Eigen::Vector2d(0.5, 0.01);
    s.report.u_policy = Eigen::Vector2d(0.2, 0.1);
    s.report.u = Eigen::Vector2d(0.25, 0.05);
    s.report.x = Eigen::Vector2d(0.49, 0.02);
    s.report.model_error_m = 0.0042;
    s.samples = 12;
    s.budget = 200;
    c.setStep(s);
    const QString all = c.stepText();
    QVERIFY(all.contains("sample 12"));
    QVERIFY(all.contains("0.250"));  // u after noise
    QVERIFY(all.contains("0.200"));  // u before noise
    QVERIFY(all.contains("4.20 mm"));
    QVERIFY(all.contains("12 of 200"));
  }

  void formatsDurations() {
    QCOMPARE(formatDuration(12.2), QString("12 s"));
    QCOMPARE(formatDuration(185), QString("3 min 05 s"));
    QCOMPARE(formatDuration(3725), QString("1 h 02 min"));
  }
};

QTEST_MAIN(TestRunControls)
#include "test_run_controls.moc"
