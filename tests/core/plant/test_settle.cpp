// Tests for core/plant/settle against closed-form truth on a first-order lag (tests/support):
// the settle time of an exponential approach, the timeout, the recorded trajectory, and the
// stiffness that force probes recover from a known compliance.
#include <QtTest>
#include <Eigen/Dense>
#include <cmath>

#include "core/plant/settle.h"
#include "tests/support/lag_plant.h"
#include "tests/support/linear_plant.h"

using namespace eq;
using eq_test::LagPlant;

namespace {

Eigen::MatrixXd identity2() { return Eigen::MatrixXd::Identity(2, 2); }

}  // namespace

class TestSettle : public QObject {
  Q_OBJECT

 private slots:
  void theSettleTimeOfALagIsAnalytic() {
    // from x = b towards A u + b at distance d: speed d / tau e^(-t / tau), below the threshold
    // from t* = tau ln(d / (tau v)); the criterion then needs the hold time
    const double tau_s = 0.2;
    LagPlant plant(identity2(), Eigen::Vector2d(0.4, 0.0), tau_s);
    SettleOptions o;
    o.speed_threshold_m_per_s = 1e-3;
    o.hold_time_s = 0.2;
    o.sample_interval_s = 1e-3;
    o.polish_static = false;
    const Eigen::Vector2d u(0.03, 0.04);  // d = 0.05 m
    const Equilibrium e = settle(plant, u, o);
    const double t_star = tau_s * std::log(0.05 / (tau_s * o.speed_threshold_m_per_s));
    qInfo("settled after %.4f s, analytic %.4f s", e.time_s, t_star + o.hold_time_s);
    QVERIFY(e.settled && e.usable());
    QVERIFY(std::abs(e.time_s - (t_star + o.hold_time_s)) <= 2.0 * o.sample_interval_s);
    // what is left of the way: speed x tau at the end
    const double left_m = (e.x - plant.equilibrium(u)).norm();
    const double expected_left_m = 0.05 * std::exp(-e.time_s / tau_s);
    QVERIFY(std::abs(left_m - expected_left_m) < 1e-9);
  }

  void aHandThatNeverStopsTimesOut() {
    LagPlant plant(identity2(), Eigen::Vector2d(0.4, 0.0), 50.0);  // creeps for minutes
    SettleOptions o;
    o.speed_threshold_m_per_s = 1e-6;
    o.timeout_s = 0.5;
    o.record_trajectory = true;
    o.sample_interval_s = 0.01;
    const Equilibrium e = settle(plant, Eigen::Vector2d(0.1, 0.0), o);
    QVERIFY(!e.settled);
    QVERIFY(!e.usable());
    QVERIFY(e.step.ok());
    QVERIFY(std::abs(e.time_s - 0.5) < 1e-9);
    // one recorded sample per interval, on the plant's clock
    QCOMPARE(int(e.trajectory_m.size()), 50);
    QVERIFY(std::abs(e.trajectory_time_s.back() - 0.5) < 1e-9);
    QVERIFY(e.trajectory_m.back().x() > e.trajectory_m.front().x());
  }

  void probesRecoverAKnownStiffness() {
    Eigen::Matrix2d K;
    K << 300.0, 60.0, 60.0, 80.0;
    LagPlant plant(identity2(), Eigen::Vector2d(0.4, 0.0), 0.05, K);
    StiffnessOptions o;
    o.hold_s = 2.0;  // 40 tau: the lag has settled to 1e-17
    const StiffnessResult r = measureStiffness(plant, Eigen::Vector2d(0.1, 0.1), o);
    QVERIFY2(r.ok, r.message.c_str());
    QVERIFY((r.stiffness_N_per_m - K).norm() < 1e-6 * K.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(K);
    QVERIFY((r.eigenvalues_N_per_m - es.eigenvalues()).norm() < 1e-6 * K.norm());
    const Eigen::Vector2d major = es.eigenvectors().col(1);
    const double angle = std::atan(major.y() / major.x());  // an axis: in (-90, 90) deg
    QVERIFY(std::abs(r.major_axis_angle_rad - angle) < 1e-6);
    // the probes leave the plant unloaded at the equilibrium for u
    QVERIFY((plant.observe() - plant.equilibrium(Eigen::Vector2d(0.1, 0.1))).norm() < 1e-9);
  }

  void stiffnessNeedsAnExactState() {
    eq_test::LinearPlant plant(identity2(), Eigen::Vector2d(0.4, 0.0));
    const StiffnessResult r = measureStiffness(plant, Eigen::Vector2d(0.1, 0.1));
    QVERIFY(!r.ok);
    QVERIFY(r.message.find("exact state") != std::string::npos);
  }
};

QTEST_APPLESS_MAIN(TestSettle)
#include "test_settle.moc"
