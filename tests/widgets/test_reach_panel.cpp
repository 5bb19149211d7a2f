// Tests for widgets/reach_panel: the model's state before a reach, the phases and clearing them.
#include <QtTest>

#include <QLabel>
#include <QListWidget>

#include "widgets/reach_panel.h"

using namespace eq;

namespace {
QString shown(const ReachPanel& panel) {
  QString all;
  for (const QLabel* l : panel.findChildren<QLabel*>()) all += l->text() + "\n";
  for (const QListWidget* list : panel.findChildren<QListWidget*>())
    for (int i = 0; i < list->count(); ++i) all += list->item(i)->text() + "\n";
  return all;
}
ReachPhase phase(int index, double error_m, bool last) {
  ReachPhase p;
  p.index = index;
  p.error_m = error_m;
  p.settled = true;
  p.last = last;
  return p;
}
}  // namespace

class TestReachPanel : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { registerSessionTypes(); }

  // issue 12 item 4: before babbling the panel says so, and an untrained reach is marked
  void anUntrainedModelIsNamed() {
    ReachPanel panel;
    panel.setModelState(1, false);
    QVERIFY(panel.modelUntrained());
    QVERIFY2(shown(panel).contains("1 sample: babble first"), qPrintable(shown(panel)));
    panel.startTarget({0.5, 0.1});
    panel.addPhase(phase(0, 0.873, false));
    QVERIFY(shown(panel).contains("untrained model"));
    panel.setModelState(300, false);
    QVERIFY(!panel.modelUntrained());
    panel.startTarget({0.5, 0.1});  // the next reach: the old log goes
    QVERIFY2(!shown(panel).contains("babble first"), qPrintable(shown(panel)));
  }

  // item 6: on a plant with hysteresis, feedback that raised the error is explained
  void feedbackThatRaisedTheErrorIsExplained() {
    ReachPanel panel;
    panel.setModelState(700, true);
    panel.startTarget({0.5, 0.1});
    panel.addPhase(phase(0, 0.00028, false));
    panel.addPhase(phase(1, 0.00207, true));
    QVERIFY2(shown(panel).contains("hysteresis"), qPrintable(shown(panel)));
    // not on a plant without it
    ReachPanel arm;
    arm.setModelState(700, false);
    arm.addPhase(phase(0, 0.00028, false));
    arm.addPhase(phase(1, 0.00207, true));
    QVERIFY(!shown(arm).contains("hysteresis"));
  }

  // item 5: clear() leaves no target and no phase of the previous reach
  void clearLeavesNoStaleText() {
    ReachPanel panel;
    panel.setModelState(300, false);
    panel.startTarget({0.5, 0.1});
    panel.addPhase(phase(0, 0.002, true));
    QVERIFY(shown(panel).contains("policy: 2.00 mm"));
    panel.clear();
    QVERIFY(!shown(panel).contains("policy"));
    QVERIFY(!shown(panel).contains("0.5000"));
  }
};

QTEST_MAIN(TestReachPanel)
#include "test_reach_panel.moc"
