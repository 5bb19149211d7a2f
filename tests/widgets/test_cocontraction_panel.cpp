// Tests for widgets/cocontraction_panel: moving a slider requests a nullspace update.
#include <QtTest>

#include <QCheckBox>
#include <QSlider>

#include "widgets/cocontraction_panel.h"

using namespace eq;

class TestCocontractionPanel : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { registerSessionTypes(); }

  void sliderMoveRequestsANullspaceUpdate() {
    CocontractionPanel panel;
    panel.setMuscleNames({"EF", "EE", "BiF", "BiE", "SF", "SE"});
    Eigen::VectorXd paper(6);
    paper << 0.1, 0, 0.1, 0, 0.1, 0;
    panel.setDefaults(paper, 0.5, 0.01);
    panel.show();
    QSignalSpy requested(&panel, &CocontractionPanel::nullspaceRequested);
    QVERIFY(requested.isEmpty());  // defaults do not request anything
    // the global level, by keyboard as a user would
    panel.levelSlider()->setFocus();
    QTest::keyClick(panel.levelSlider(), Qt::Key_PageUp);
    QCOMPARE(requested.count(), 1);
    NullspaceRequest r = requested.last()[0].value<NullspaceRequest>();
    QVERIFY(r.projections > 0);
    QCOMPARE(r.delta_a, paper);
    QVERIFY(r.feedback);
    QCOMPARE(r.feedback_gain, 0.5);
    QCOMPARE(r.nullspace_step, 0.01);
    // one muscle's delta_a
    panel.deltaSlider(1)->setValue(5);
    QCOMPARE(requested.count(), 2);
    r = requested.last()[0].value<NullspaceRequest>();
    QCOMPARE(r.delta_a[1], 0.05);
    // feedback off
    panel.feedbackBox()->setChecked(false);
    QCOMPARE(requested.count(), 3);
    QVERIFY(!requested.last()[0].value<NullspaceRequest>().feedback);
  }

  void aFreshReachResetsTheLevelQuietly() {
    CocontractionPanel panel;
    panel.levelSlider()->setValue(50);
    QSignalSpy requested(&panel, &CocontractionPanel::nullspaceRequested);
    NullspaceState s;
    s.done = true;
    s.drift_mm = 0.4;
    panel.setState(s);
    QCOMPARE(panel.levelSlider()->value(), 0);
    QCOMPARE(requested.count(), 0);
  }
};

QTEST_MAIN(TestCocontractionPanel)
#include "test_cocontraction_panel.moc"
