// Tests for widgets/run_controls: buttons ask for steps and runs; status and steps are shown.
#include <QtTest>

#include <QAction>
#include <QLabel>
#include <QProgressBar>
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

  // issue 12 item 2: the menu's actions and the buttons share one enabled state
  void actionsAndButtonsShareTheirEnabledState() {
    RunControls c;
    const QList<QAction*> actions = c.runActions();
    QCOMPARE(actions.size(), 6);
    auto buttonOf = [&](QAction* a) {
      for (QPushButton* b : c.findChildren<QPushButton*>())
        if (a->text().remove('&').startsWith(b->text()) ||
            (b == c.pauseButton() && a->text().contains("Pause")))
          return b;
      return static_cast<QPushButton*>(nullptr);
    };
    for (const RunStatus::Activity activity :
         {RunStatus::Activity::Idle, RunStatus::Activity::Babbling, RunStatus::Activity::Paused,
          RunStatus::Activity::Evaluating, RunStatus::Activity::Reaching}) {
      RunStatus s;
      s.activity = activity;
      s.total = 10;
      c.setStatus(s);
      for (QAction* a : actions) {
        QPushButton* b = buttonOf(a);
        QVERIFY2(b, qPrintable(a->text()));
        QCOMPARE(a->isEnabled(), b->isEnabled());
      }
      // a run in progress or paused cannot be replaced by a new one, nor reset while busy
      const bool running = activity != RunStatus::Activity::Idle;
      QCOMPARE(c.stepButton()->isEnabled(), !running);
    }
    // a paused run is resumed or cancelled, not reset without a word: reset stays (it asks)
    RunStatus paused;
    paused.activity = RunStatus::Activity::Paused;
    c.setStatus(paused);
    QVERIFY(c.pauseButton()->isEnabled());
    QVERIFY(actions.last()->isEnabled());
    // the menu action triggers the same request as the button
    QSignalSpy step(&c, &RunControls::stepRequested);
    RunStatus idle;
    c.setStatus(idle);
    actions.first()->trigger();
    QCOMPARE(step.count(), 1);
  }

  // item 8: the bar counts samples of the dataset while babbling, as the label does
  void theProgressBarCountsSamples() {
    RunControls c;
    c.setSamples(56, 1200);
    RunStatus s;
    s.activity = RunStatus::Activity::Babbling;
    s.done = 240;
    s.total = 1144;
    c.setSamples(296, 1200);
    c.setStatus(s);
    auto* bar = c.findChild<QProgressBar*>();
    QCOMPARE(bar->text(), QString("296 / 1200 samples"));
    QVERIFY(c.stepText().contains("296 of 1200 samples"));
  }

  void formatsDurations() {
    QCOMPARE(formatDuration(12.2), QString("12 s"));
    QCOMPARE(formatDuration(185), QString("3 min 05 s"));
    QCOMPARE(formatDuration(3725), QString("1 h 02 min"));
  }
};

QTEST_MAIN(TestRunControls)
#include "test_run_controls.moc"
