// Tests for core/session/guarded_plant: aborting a plant loop and recording its transient.
#include <QtTest>

#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "core/session/guarded_plant.h"

using namespace eq;

class TestGuardedPlant : public QObject {
  Q_OBJECT
  Project project_;

 private slots:
  void initTestCase() { project_ = loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json"); }

  void forwardsToTheInnerPlant() {
    GuardedPlant g(makePlant(project_));
    auto direct = makePlant(project_);
    g.reset(1);
    direct->reset(1);
    const Equilibrium a = settle(g, project_.babbling.policy.u0, project_.babbling.settle);
    const Equilibrium b = settle(*direct, project_.babbling.policy.u0, project_.babbling.settle);
    QVERIFY(a.usable());
    QCOMPARE(a.x, b.x);
    QCOMPARE(g.info().controlCount(), 6);
  }

  void abortStopsASettleAtOnce() {
    GuardedPlant g(makePlant(project_));
    bool abort = false;
    g.setAbort([&] { return abort; });
    g.reset(1);
    abort = true;
    const Equilibrium e = settle(g, project_.babbling.policy.u0, project_.babbling.settle);
    QVERIFY(!e.usable());
    QCOMPARE(e.step.status, StepStatus::Stopped);
    QCOMPARE(g.time_s(), 0.0);
  }

  void recordsFramesAtTheFrameRate() {
    GuardedPlant g(makePlant(project_));
    g.reset(1);
    g.startRecording(0.05);
    const Equilibrium e = settle(g, project_.babbling.policy.u0, project_.babbling.settle);
    const std::vector<PlantSnapshot> frames = g.takeFrames();
    QVERIFY(!g.recording());
    // one frame at the start, one per 50 ms of the transient, one final
    const int expected = static_cast<int>(e.time_s / 0.05) + 2;
    QVERIFY2(std::abs(int(frames.size()) - expected) <= 1,
             qPrintable(QString("%1 frames for %2 s").arg(frames.size()).arg(e.time_s)));
    for (size_t i = 1; i + 1 < frames.size(); ++i) QVERIFY(frames[i].time_s > frames[i - 1].time_s);
    QVERIFY((frames.back().hand_m - e.x.head<2>()).norm() < 1e-9);
  }
};

QTEST_GUILESS_MAIN(TestGuardedPlant)
#include "test_guarded_plant.moc"
