// Tests for core/plant/arm2_dynamics: arm-model.md §2, §4, §12.1 and energy conservation.
#include <QtTest>
#include <cmath>

#include "core/plant/arm2_dynamics.h"

using namespace eq;

namespace {
constexpr double kDeg = M_PI / 180.0;
Eigen::Vector2d deg(double a, double b) { return {a * kDeg, b * kDeg}; }
}  // namespace

class TestArm2Dynamics : public QObject {
  Q_OBJECT
 private slots:
  void handAndGravityMatchReferencePostures_data() {
    QTest::addColumn<double>("q1_deg");
    QTest::addColumn<double>("q2_deg");
    QTest::addColumn<double>("x_m");
    QTest::addColumn<double>("y_m");
    QTest::addColumn<double>("g1_Nm");
    QTest::addColumn<double>("g2_Nm");
    // arm-model.md §12.1 (printed to 4-5 digits)
    QTest::newRow("P0") << 0.0 << 0.0 << 0.0 << -0.642 << 0.0 << 0.0;
    QTest::newRow("P1") << 90.0 << 90.0 << 0.309 << 0.333 << 6.7451 << 0.0;
    QTest::newRow("P2") << 49.393 << 77.760 << 0.5000 << 0.0000 << 6.9657 << 1.8448;
    QTest::newRow("30_60") << 30.0 << 60.0 << 0.4875 << -0.2676 << 5.6872 << 2.3147;
  }
  void handAndGravityMatchReferencePostures() {
    QFETCH(double, q1_deg);
    QFETCH(double, q2_deg);
    QFETCH(double, x_m);
    QFETCH(double, y_m);
    QFETCH(double, g1_Nm);
    QFETCH(double, g2_Nm);
    const Arm2Params p;
    const Eigen::Vector2d hand = arm2HandPosition_m(p, deg(q1_deg, q2_deg));
    const Eigen::Vector2d G = arm2GravityTorque_Nm(p, deg(q1_deg, q2_deg));
    QVERIFY(std::abs(hand.x() - x_m) < 6e-5 && std::abs(hand.y() - y_m) < 6e-5);
    QVERIFY(std::abs(G[0] - g1_Nm) < 6e-4 && std::abs(G[1] - g2_Nm) < 6e-4);
  }

  void massMatrixMatchesReference() {
    const Arm2Params p;
    const Eigen::Matrix2d M = arm2MassMatrix(p, 77.760 * kDeg);
    QVERIFY(std::abs(M(0, 0) - 0.27545) < 1e-5 && std::abs(M(0, 1) - 0.07246) < 1e-5);
    QVERIFY(std::abs(M(1, 0) - 0.07246) < 1e-5 && std::abs(M(1, 1) - 0.05700) < 1e-5);
    const Eigen::Matrix2d M0 = arm2MassMatrix(p, 0.0);
    QVERIFY(std::abs(M0(0, 0) - 0.39035) < 1e-5 && std::abs(M0(0, 1) - 0.12991) < 1e-5);
  }

  void handJacobianMatchesFiniteDifferences() {
    const Arm2Params p;
    const Eigen::Vector2d q = deg(37, 61);
    const Eigen::Matrix2d J = arm2HandJacobian(p, q);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h[j] = 1e-6;
      const Eigen::Vector2d fd =
          (arm2HandPosition_m(p, q + h) - arm2HandPosition_m(p, q - h)) / 2e-6;
      QVERIFY((fd - J.col(j)).norm() < 1e-9);
    }
  }

  void gravityIsTheGradientOfPotentialEnergy() {
    const Arm2Params p;
    const Eigen::Vector2d q = deg(20, 50), zero = Eigen::Vector2d::Zero();
    const Eigen::Vector2d G = arm2GravityTorque_Nm(p, q);
    const Eigen::Matrix2d K = arm2GravityStiffness_Nm_per_rad(p, q);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h[j] = 1e-6;
      const double dV =
          (arm2MechanicalEnergy_J(p, q + h, zero) - arm2MechanicalEnergy_J(p, q - h, zero)) / 2e-6;
      QVERIFY(std::abs(dV - G[j]) < 1e-7);
      const Eigen::Vector2d dG =
          (arm2GravityTorque_Nm(p, q + h) - arm2GravityTorque_Nm(p, q - h)) / 2e-6;
      QVERIFY((dG - K.col(j)).norm() < 1e-7);
    }
  }

  void inverseKinematicsRoundTrips() {
    const Arm2Params p;
    Eigen::Vector2d q;
    QVERIFY(arm2InverseKinematics(p, {0.5, 0.0}, &q));
    QVERIFY(std::abs(q[0] / kDeg - 49.3935) < 1e-3 && std::abs(q[1] / kDeg - 77.7599) < 1e-3);
    QVERIFY((arm2HandPosition_m(p, q) - Eigen::Vector2d(0.5, 0.0)).norm() < 1e-12);
    QVERIFY(!arm2InverseKinematics(p, {0.7, 0.0}, &q));  // beyond l1 + l2
  }

  void limitTorqueActsOnlyOutsideTheRange() {
    const Arm2Params p;
    const Eigen::Vector2d v(0.3, -0.2);
    QCOMPARE(arm2LimitTorque_Nm(p, deg(10, 10), v), Eigen::Vector2d(0, 0));
    const Eigen::Vector2d below = arm2LimitTorque_Nm(p, deg(-46, -1), Eigen::Vector2d::Zero());
    QVERIFY(below[0] > 0 && below[1] > 0);
    QVERIFY(std::abs(below[1] - 500.0 * kDeg) < 1e-9);
    const Eigen::Vector2d above = arm2LimitTorque_Nm(p, deg(151, 156), Eigen::Vector2d::Zero());
    QVERIFY(above[0] < 0 && above[1] < 0);
  }

  void zeroGravityHasNoStaticTorque() {
    Arm2Params p;
    p.gravity_m_per_s2 = 0.0;
    QCOMPARE(arm2Acceleration_rad_per_s2(p, deg(30, 40), Eigen::Vector2d::Zero(),
                                         Eigen::Vector2d::Zero()),
             Eigen::Vector2d(0, 0));
  }

  void invalidSegmentIsRejectedByName() {
    Arm2Params p;
    p.forearm_mass_kg = -1.0;
    try {
      validateArm2Params(p);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      QVERIFY(QString(e.what()).contains("forearm_mass_kg"));
    }
  }
};

QTEST_GUILESS_MAIN(TestArm2Dynamics)
#include "test_arm2_dynamics.moc"
