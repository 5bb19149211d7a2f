// Tests for widgets/arm_view: a click emits the target in metres, a drag a sequence of targets.
#include <QtTest>

#include "widgets/arm_view.h"

using namespace eq;

namespace {
PlantSnapshot twoLinkArm(double q1, double q2) {
  PlantSnapshot s;
  const Eigen::Vector2d elbow(0.3 * std::cos(q1), 0.3 * std::sin(q1));
  const Eigen::Vector2d hand = elbow + 0.33 * Eigen::Vector2d(std::cos(q1 + q2), std::sin(q1 + q2));
  s.skeleton_points_m = {Eigen::Vector2d::Zero(), elbow, hand};
  s.hand_m = hand;
  MusclePathSnapshot m;
  m.name = "EF";
  m.points_m = {0.5 * elbow, hand};
  m.activation = 0.7;
  s.muscles.push_back(m);
  return s;
}
}  // namespace

class TestArmView : public QObject {
  Q_OBJECT

 private slots:
  void clickEmitsTheTargetInMetres() {
    ArmView view;
    view.resize(600, 500);
    view.setViewBox(QRectF(-0.2, -0.5, 1.0, 0.9));
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QSignalSpy clicked(&view, &ArmView::targetClicked);
    const Eigen::Vector2d target(0.55, 0.05);
    const QPoint pixel = view.toScreen(target).toPoint();
    QTest::mouseClick(&view, Qt::LeftButton, Qt::NoModifier, pixel);
    QCOMPARE(clicked.count(), 1);
    const QPointF got = clicked[0][0].toPointF();
    // within a pixel of the target
    const double metres_per_pixel = 1.0 / std::min(600 / 1.0, 500 / 0.9);
    QVERIFY(std::abs(got.x() - target.x()) <= metres_per_pixel);
    QVERIFY(std::abs(got.y() - target.y()) <= metres_per_pixel);
  }

  void screenAndWorldMapBothWaysWithYUp() {
    ArmView view;
    view.resize(400, 400);
    view.setViewBox(QRectF(0, 0, 1, 1));
    const Eigen::Vector2d p(0.25, 0.75);
    QVERIFY((view.toWorld(view.toScreen(p)) - p).norm() < 1e-12);
    QVERIFY(view.toScreen({0, 1}).y() < view.toScreen({0, 0}).y());  // y up on screen
  }

  void dragEmitsATargetEveryCentimetre() {
    ArmView view;
    view.resize(600, 500);
    view.setViewBox(QRectF(-0.2, -0.5, 1.0, 0.9));
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    QSignalSpy clicked(&view, &ArmView::targetClicked);
    QSignalSpy dragged(&view, &ArmView::targetDragged);
    const QPoint a = view.toScreen({0.40, 0.0}).toPoint();
    QTest::mousePress(&view, Qt::LeftButton, Qt::NoModifier, a);
    // QTest::mouseMove does not carry the button state: send the events directly
    for (int i = 1; i <= 50; ++i) {
      const QPointF p = view.toScreen({0.40 + 0.1 * i / 50, 0.0});
      QMouseEvent move(QEvent::MouseMove, p, Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(&view, &move);
    }
    QTest::mouseRelease(&view, Qt::LeftButton, Qt::NoModifier, view.toScreen({0.5, 0.0}).toPoint());
    QCOMPARE(clicked.count(), 1);
    QVERIFY2(dragged.count() >= 8 && dragged.count() <= 10,
             qPrintable(QString::number(dragged.count())));
    double last_x = 0.40;
    for (const QList<QVariant>& d : dragged) {
      const double x = d[0].toPointF().x();
      QVERIFY(x - last_x >= 0.0099);
      last_x = x;
    }
  }

  void drawsASnapshotWithTargetsAndGhosts() {
    ArmView view;
    view.resize(500, 400);
    const PlantSnapshot rest = twoLinkArm(-1.5, 0.2), u0 = twoLinkArm(-0.6, 1.4);
    view.setReferencePostures(rest, u0);
    view.setShowRest(true);
    view.setSnapshot(u0);
    view.setTrainingTargets({{0.4, 0.0}, {0.45, 0.05}});
    view.setGridTargets({{0.42, 0.02}});
    view.setEquilibria({{0.41, 0.01}});
    view.setTarget({0.6, 0.2}, false);
    // the fitted view shows both postures
    for (const PlantSnapshot* s : {&rest, &u0})
      for (const Eigen::Vector2d& p : s->skeleton_points_m) {
        const QPointF q = view.toScreen(p);
        QVERIFY(q.x() >= 0 && q.x() <= 500 && q.y() >= 0 && q.y() <= 400);
      }
    const QImage image = view.grab().toImage();
    QCOMPARE(image.size(), QSize(500, 400));
    // the active muscle is drawn in red-ish
    const QPointF mid =
        view.toScreen(0.5 * (u0.muscles[0].points_m[0] + u0.muscles[0].points_m[1]));
    const QColor c = image.pixelColor(mid.toPoint());
    QVERIFY2(c.red() > c.blue(), qPrintable(c.name()));
  }

  // issue 12 item 7: the robot's SA and BI share their first path segment: their names must
  // not be drawn over each other (nor over any other muscle's)
  void muscleNamesOfASharedPathDoNotOverlap() {
    ArmView view;
    view.resize(500, 400);
    PlantSnapshot s = twoLinkArm(-0.6, 1.4);
    const Eigen::Vector2d elbow = s.skeleton_points_m[1];
    for (const char* name : {"SA", "BI", "SR"}) {
      MusclePathSnapshot m;
      m.name = name;
      m.points_m = {Eigen::Vector2d(0.02, 0.05), 0.8 * elbow};  // one segment for all three
      s.muscles.push_back(m);
    }
    view.setReferencePostures(s, s);
    view.setSnapshot(s);
    const auto labels = view.muscleLabelBoxes();
    QCOMPARE(int(labels.size()), 4);
    for (size_t i = 0; i < labels.size(); ++i)
      for (size_t j = i + 1; j < labels.size(); ++j)
        QVERIFY2(!labels[i].second.intersects(labels[j].second),
                 qPrintable(labels[i].first + " over " + labels[j].first));
    QVERIFY(!view.grab().isNull());
  }

  // issue 12 item 9: the stiffness evaluation's ellipses are drawn at the target, to one scale
  void stiffnessEllipsesGrowAtTheTargetAndClearWithThePath() {
    ArmView view;
    view.resize(500, 400);
    const PlantSnapshot s = twoLinkArm(-0.6, 1.4);
    view.setReferencePostures(s, s);
    view.setSnapshot(s);
    Eigen::Matrix2d K;
    K << 200, 50, 50, 40;
    view.addStiffnessEllipse(s.hand_m, K, "0 projections", 0.08 / 230);
    view.addStiffnessEllipse(s.hand_m, 2 * K, "100 projections", 0.08 / 230);
    QCOMPARE(view.stiffnessEllipseCount(), 2);
    QVERIFY(!view.grab().isNull());
    view.clearPath();
    QCOMPARE(view.stiffnessEllipseCount(), 0);
  }

  // issue 12 item 9: the circle's hand path is played over the circle, then stays drawn
  void aPlayedPathGrowsAndEnds() {
    ArmView view;
    view.resize(400, 300);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    std::vector<double> t;
    std::vector<Eigen::Vector2d> hand, circle;
    for (int i = 0; i < 50; ++i) {
      const double a = 2 * M_PI * i / 50;
      t.push_back(0.01 * (i + 1));  // half a second
      hand.emplace_back(0.5 + 0.05 * std::cos(a), 0.05 * std::sin(a));
      circle.push_back(hand.back());
    }
    QSignalSpy played(&view, &ArmView::pathPlayed);
    view.playPath(t, hand, circle, 1.0);
    QVERIFY(view.playingPath());
    QVERIFY(view.pathPointsShown() < 50);
    QVERIFY(played.wait(3000));
    QCOMPARE(view.pathPointsShown(), 50);
    view.playPath(t, hand, circle, 0.0);  // instant
    QCOMPARE(played.count(), 2);
    view.clearPath();
    QCOMPARE(view.pathPointsShown(), 0);
  }

  void theHintIsShownUntilCleared() {
    ArmView view;
    view.setHint("Step or Run to babble; click to reach");
    QCOMPARE(view.hint(), QString("Step or Run to babble; click to reach"));
    QVERIFY(!view.grab().isNull());
    view.setHint({});
    QVERIFY(view.hint().isEmpty());
  }
};

QTEST_MAIN(TestArmView)
#include "test_arm_view.moc"
