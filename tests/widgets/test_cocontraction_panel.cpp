// Tests for widgets/cocontraction_panel: moving a slider requests a nullspace update.
#include <QtTest>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QPushButton>
#include <QLabel>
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

  // stiffness on command: the button asks in the mode shown, each mode keeps its own value
  void stiffenAsksForTheMinimumOrAScale() {
    CocontractionPanel panel;
    QSignalSpy requested(&panel, &CocontractionPanel::nullspaceRequested);
    panel.minStiffnessBox()->setValue(120);
    panel.stiffenButton()->click();
    QCOMPARE(requested.count(), 1);
    NullspaceRequest r = requested.last()[0].value<NullspaceRequest>();
    QCOMPARE(r.min_stiffness_N_per_m, 120.0);
    QCOMPARE(r.stiffen_scale, 0.0);
    panel.stiffenModeBox()->setCurrentIndex(1);
    QCOMPARE(requested.count(), 1);  // switching the mode asks for nothing
    QCOMPARE(panel.minStiffnessBox()->value(), 2.0);
    panel.minStiffnessBox()->setValue(1.5);
    panel.stiffenButton()->click();
    r = requested.last()[0].value<NullspaceRequest>();
    QCOMPARE(r.min_stiffness_N_per_m, 0.0);
    QCOMPARE(r.stiffen_scale, 1.5);
    panel.stiffenModeBox()->setCurrentIndex(0);
    QCOMPARE(panel.minStiffnessBox()->value(), 120.0);
    // the answer: not reached says so, with the measured and the asked eigenvalue
    NullspaceState s;
    s.done = true;
    s.projections = 300;
    s.requested = 1000;
    s.stiffen_outcome = "stimulation bound";
    s.stiffen_requested_N_per_m = 120;
    auto k = std::make_shared<StiffnessResult>();
    k->ok = true;
    k->eigenvalues_N_per_m << 95.5, 600;
    s.stiffness = k;
    panel.setState(s);
    QString all;
    for (QLabel* l : panel.findChildren<QLabel*>()) all += l->text() + "\n";
    QVERIFY2(all.contains("not reached (stimulation bound)") && all.contains("95.5 N/m") &&
                 all.contains("asked 120 N/m") && !all.contains("300 of 1000"),
             qPrintable(all));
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

  // issue 12 item 5: a new project leaves no drift or stiffness of the previous one
  void clearLeavesNoStaleText() {
    CocontractionPanel panel;
    NullspaceState s;
    s.done = true;
    s.requested = 20;
    s.projections = 20;
    s.drift_mm = 0.4;
    auto k = std::make_shared<StiffnessResult>();
    k->ok = true;
    k->eigenvalues_N_per_m << 54, 5216738;
    s.stiffness = k;
    panel.setState(s);
    auto shown = [&] {
      QString all;
      for (QLabel* l : panel.findChildren<QLabel*>()) all += l->text() + "\n";
      return all;
    };
    QVERIFY(shown().contains("N/m"));
    QSignalSpy requested(&panel, &CocontractionPanel::nullspaceRequested);
    panel.clear();
    QVERIFY2(!shown().contains("N/m") && !shown().contains("drift"), qPrintable(shown()));
    QCOMPARE(requested.count(), 0);
    panel.setStiffnessNote("No stiffness shown: the arm did not settle at this target.");
    QVERIFY(shown().contains("did not settle"));
  }
};

QTEST_MAIN(TestCocontractionPanel)
#include "test_cocontraction_panel.moc"
