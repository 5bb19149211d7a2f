// Tests for core/learn/target_paths.h: training star/spiral, evaluation grid, circle.
#include <QtTest>
#include <cmath>
#include <stdexcept>

#include "core/learn/target_paths.h"

namespace {

const Eigen::Vector2d kArmX0(0.5009, 0.0009);       // reference/arm-model.md §11: hand(u0)
const Eigen::Vector2d kRobotX0(0.45736, -0.11013);  // reference/pneumatic-robot.md: hand(u0)

double maxStepError(const eq::TargetList& path, double step_m) {
  double worst = 0.0;
  for (std::size_t n = 0; n < path.size(); ++n) {
    const Eigen::Vector2d& next = path[(n + 1) % path.size()];  // wraps into the next pass
    worst = std::max(worst, std::abs((next - path[n]).norm() - step_m));
  }
  return worst;
}

}  // namespace

class TestTargetPaths : public QObject {
  Q_OBJECT

 private slots:
  void consecutiveTargetsAreExactlyOneStepApart_data() {
    QTest::addColumn<QString>("shape");
    QTest::addColumn<int>("rays");
    QTest::newRow("star 15 rays") << "star" << 15;
    QTest::newRow("star 10 rays") << "star" << 10;
    QTest::newRow("star 6 rays") << "star" << 6;
    QTest::newRow("spiral") << "spiral" << 0;
  }
  void consecutiveTargetsAreExactlyOneStepApart() {
    QFETCH(QString, shape);
    QFETCH(int, rays);
    eq::TargetPathConfig cfg;
    cfg.shape = shape.toStdString();
    if (rays > 0) cfg.rays = rays;
    const eq::TargetList path = eq::trainingPath(kArmX0, cfg);
    QCOMPARE(static_cast<int>(path.size()), 300);
    QVERIFY2(maxStepError(path, 0.01) < 1e-12,
             qPrintable(QString("step error %1").arg(maxStepError(path, 0.01))));
    // the first target is one step from x0, the last one is x0 (the pass closes there)
    QVERIFY(std::abs((path.front() - kArmX0).norm() - 0.01) < 1e-12);
    QVERIFY((path.back() - kArmX0).norm() < 1e-15);
  }

  void starIsCentredOnX0() {
    const eq::TargetList path = eq::trainingPath(kArmX0, eq::TargetPathConfig{});
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double radius = 0.0;
    for (const Eigen::Vector2d& t : path) {
      mean += t;
      radius = std::max(radius, (t - kArmX0).norm());
    }
    mean /= static_cast<double>(path.size());
    QVERIFY((mean - kArmX0).norm() < 1e-12);
    QVERIFY(std::abs(radius - 0.10) < 1e-12);  // 15 rays x 10 steps of 1 cm
  }

  void passesRepeatTheSamePath() {
    const eq::TargetList a = eq::trainingPath(kArmX0, eq::TargetPathConfig{});
    const eq::TargetList b = eq::trainingPath(kArmX0, eq::TargetPathConfig{});
    QVERIFY(a == b);
    for (long long n = 0; n < 1200; ++n)
      QVERIFY(eq::trainingTarget(a, n) == a[static_cast<std::size_t>(n % 300)]);
    QVERIFY(eq::trainingTarget(a, 300) == eq::trainingTarget(a, 900));
    QVERIFY_EXCEPTION_THROWN(eq::trainingTarget(eq::TargetList{}, 0), std::invalid_argument);
  }

  void perRayStepsFollowANarrowBand() {
    // the robot's band: longer rays along it (pneumatic-robot.md: 21 steps fit at +z, 6 at -z)
    eq::TargetPathConfig cfg;
    cfg.rays = 8;
    cfg.ray_steps = {2, 2, 6, 2, 2, 2, 5, 2};
    cfg.targets_per_pass = 2 * 23;
    const eq::TargetList path = eq::trainingPath(kRobotX0, cfg);
    QCOMPARE(static_cast<int>(path.size()), 46);
    QVERIFY(maxStepError(path, 0.01) < 1e-12);
    cfg.targets_per_pass = 300;
    QVERIFY_EXCEPTION_THROWN(eq::trainingPath(kRobotX0, cfg), std::invalid_argument);
  }

  void armGridHas36TargetsOffThePath() {
    // a centred grid can pass within 0.5 mm of a star point; clearanceOffset shifts it clear
    for (int rays : {10, 15}) {
      eq::TargetPathConfig cfg;
      cfg.rays = rays;
      const eq::TargetList path = eq::trainingPath(kArmX0, cfg);
      for (int k = 2; k <= 10; ++k) {
        const double hw = 0.01 * k;
        const eq::TargetList centred = eq::evaluationGrid(kArmX0, hw, hw, 6, 6);
        const Eigen::Vector2d offset = eq::clearanceOffset(centred, path);
        const eq::TargetList grid = eq::evaluationGrid(kArmX0, hw, hw, 6, 6, offset);
        QCOMPARE(static_cast<int>(grid.size()), 36);
        QVERIFY(offset.cwiseAbs().maxCoeff() <= 0.005 + 1e-15);
        const double d = eq::minDistanceToPath(grid, path);
        QVERIFY2(
            d > 1.5e-3,
            qPrintable(QString("rays %1, half width %2: %3 mm").arg(rays).arg(hw).arg(d * 1e3)));
        if (eq::minDistanceToPath(centred, path) >= 0.002) QVERIFY(offset.norm() == 0.0);
      }
    }
    const eq::TargetList grid = eq::evaluationGrid(kArmX0, 0.05, 0.05, 6, 6);
    QVERIFY((grid.front() - (kArmX0 - Eigen::Vector2d(0.05, 0.05))).norm() < 1e-15);
    QVERIFY((grid.back() - (kArmX0 + Eigen::Vector2d(0.05, 0.05))).norm() < 1e-15);
    QVERIFY((grid[1] - grid[0] - Eigen::Vector2d(0.02, 0.0)).norm() < 1e-15);  // x inner
  }

  void robotReferenceGridIs3mmFromTheStar() {
    // pneumatic-robot.md: 8 rays x 2 steps; 4 x 8 grid of 20 mm x 42 mm; nearest star point 3.0 mm
    eq::TargetPathConfig cfg;
    cfg.rays = 8;
    cfg.targets_per_pass = 32;
    const eq::TargetList star = eq::trainingPath(kRobotX0, cfg);
    const eq::TargetList grid = eq::evaluationGrid(kRobotX0, 0.010, 0.021, 4, 8);
    QCOMPARE(static_cast<int>(grid.size()), 32);
    QVERIFY(std::abs(grid[0].x() - 0.44736) < 1e-12 && std::abs(grid[0].y() + 0.13113) < 1e-12);
    QVERIFY(std::abs(eq::minDistanceToPath(grid, star) - 0.0030) < 1e-4);
  }

  void circleHas50TargetsOnTheCircle() {
    const eq::TargetList c = eq::circleTargets(kArmX0, 0.05);
    QCOMPARE(static_cast<int>(c.size()), 50);
    const double chord = 2.0 * 0.05 * std::sin(3.14159265358979323846 / 50);
    for (std::size_t i = 0; i < c.size(); ++i) {
      QVERIFY(std::abs((c[i] - kArmX0).norm() - 0.05) < 1e-15);
      QVERIFY(std::abs((c[(i + 1) % c.size()] - c[i]).norm() - chord) < 1e-15);
    }
    QVERIFY((c[0] - (kArmX0 + Eigen::Vector2d(0.05, 0.0))).norm() < 1e-15);
  }

  void unknownShapeIsAClearError() {
    eq::TargetPathConfig cfg;
    cfg.shape = "hexagon";
    try {
      eq::trainingPath(kArmX0, cfg);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      const QString what(e.what());
      QVERIFY2(what.contains("hexagon") && what.contains("star") && what.contains("spiral"),
               e.what());
    }
  }

  void pathsOutsideTheWorkspaceAreRejected() {
    eq::TargetPathConfig cfg;  // 10 cm rays
    cfg.max_radius_m = 0.08;
    QVERIFY_EXCEPTION_THROWN(eq::trainingPath(kArmX0, cfg), std::invalid_argument);
    cfg.max_radius_m = 0.10;
    QCOMPARE(static_cast<int>(eq::trainingPath(kArmX0, cfg).size()), 300);
    // about the arm's interior box (arm-model.md §11: x in [0.2, 0.6], y in [-0.45, 0.2])
    cfg.workspace_min_m = Eigen::Vector2d(0.2, -0.45);
    cfg.workspace_max_m = Eigen::Vector2d(0.62, 0.2);  // +x ray ends at 0.6009
    QCOMPARE(static_cast<int>(eq::trainingPath(kArmX0, cfg).size()), 300);
    cfg.workspace_max_m = Eigen::Vector2d(0.55, 0.2);
    try {
      eq::trainingPath(kArmX0, cfg);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains("workspace"), e.what());
    }
    eq::TargetPathConfig odd;
    odd.rays = 7;  // 300 is not a multiple of 14
    QVERIFY_EXCEPTION_THROWN(eq::trainingPath(kArmX0, odd), std::invalid_argument);
  }
};

QTEST_GUILESS_MAIN(TestTargetPaths)
#include "test_target_paths.moc"
