// Tests for core/session/reach_player: frames are played in order at the chosen speed.
#include <QtTest>

#include "core/session/reach_player.h"

using namespace eq;

namespace {
ReachPhase phase(int frames, double interval_s, int index) {
  ReachPhase p;
  p.index = index;
  p.frame_interval_s = interval_s;
  for (int i = 0; i < frames; ++i) {
    PlantSnapshot s;
    s.time_s = i * interval_s;
    s.hand_m = Eigen::Vector2d(index, i);
    p.frames.push_back(s);
  }
  return p;
}
}  // namespace

class TestReachPlayer : public QObject {
  Q_OBJECT

 private slots:
  void playsAtRealTime() {
    ReachPlayer player;
    QSignalSpy frames(&player, &ReachPlayer::frame);
    QSignalSpy done(&player, &ReachPlayer::finished);
    QElapsedTimer clock;
    clock.start();
    player.enqueue(phase(31, 0.01, 0));  // 0.3 s of simulated motion
    QVERIFY(player.playing());
    QVERIFY(done.wait(3000));
    const double wall_s = clock.elapsed() / 1000.0;
    QVERIFY2(wall_s > 0.25 && wall_s < 1.0, qPrintable(QString::number(wall_s)));
    // frames in order, ending on the last one
    double last = -1;
    for (const QList<QVariant>& f : frames) {
      const double y = f[0].value<PlantSnapshot>().hand_m.y();
      QVERIFY(y > last);
      last = y;
    }
    QCOMPARE(last, 30.0);
  }

  void instantShowsOnlyTheLastFrameOfEachPhase() {
    ReachPlayer player;
    player.setSpeed(0.0);
    QSignalSpy frames(&player, &ReachPlayer::frame);
    QSignalSpy phases(&player, &ReachPlayer::phaseShown);
    player.enqueue(phase(100, 0.01, 0));
    player.enqueue(phase(100, 0.01, 1));
    QTRY_COMPARE(phases.count(), 2);
    QCOMPARE(frames.count(), 2);
    QCOMPARE(phases[1][0].value<ReachPhase>().index, 1);
    QVERIFY(phases[1][0].value<ReachPhase>().frames.empty());
    QVERIFY(!player.playing());
  }

  void clearDropsTheQueue() {
    ReachPlayer player;
    QSignalSpy phases(&player, &ReachPlayer::phaseShown);
    player.enqueue(phase(300, 0.01, 0));
    player.enqueue(phase(300, 0.01, 1));
    player.clear();
    QVERIFY(!player.playing());
    QTest::qWait(100);
    QCOMPARE(phases.count(), 0);
  }
};

QTEST_GUILESS_MAIN(TestReachPlayer)
#include "test_reach_player.moc"
