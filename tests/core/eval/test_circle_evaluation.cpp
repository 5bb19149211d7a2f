// Circle following (paper Fig. 4b) against the analytic response of a first-order lag: with an
// exact policy the only path error left is the lag's amplitude loss, r (1 - 1/sqrt(1 + (w tau)^2)),
// and the quasi-static reference of the evaluation must be exact.
#include <QtTest>
#include <Eigen/Dense>
#include <cmath>

#include "core/eval/evaluation.h"
#include "tests/support/lag_plant.h"

using namespace eq;

using eq_test::LagPlant;

class TestCircleEvaluation : public QObject {
  Q_OBJECT

 private slots:
  void aLaggingPlantShrinksTheCircleAsTheFirstOrderResponseSays() {
    Eigen::MatrixXd A(2, 2);
    A << 0.2, 0.0, 0.0, 0.2;
    const Eigen::Vector2d b(0.4, -0.1);
    const double tau_s = 0.5, radius_m = 0.05, duration_s = 5.0;
    LagPlant plant(A, b, tau_s);
    const Eigen::Vector2d center(0.5, 0.0);  // the circle lies inside u in [0, 1]^2
    // the exact inverse of the plant's static map
    const PolicyFn exact = [&](const Eigen::Vector2d& x_ref) {
      PolicyResult r;
      r.u = A.colPivHouseholderQr().solve(x_ref - b);
      r.predicted_x = x_ref;
      r.constraint_met = true;
      return r;
    };
    SettleOptions settle;
    settle.speed_threshold_m_per_s = 1e-6;
    settle.hold_time_s = 0.01;
    settle.timeout_s = 30.0;
    settle.polish_static = false;
    const CircleEvaluation c =
        evaluateCircle(plant, exact, center, radius_m, 50, duration_s, settle, 0.001);
    QVERIFY2(c.ok, c.message.c_str());
    QCOMPARE(int(c.targets.size()), 50);
    QCOMPARE(int(c.static_hand_m.size()), 50);
    // the quasi-static reference reaches every target (exact policy, settled to 1e-6 m/s)
    QVERIFY2(c.static_target_error_mm < 1e-3,
             qPrintable(QString::number(c.static_target_error_mm)));
    QVERIFY(c.static_path_error_mm < 1e-3);
    // after the start transient (6 tau), the hand circles at radius r |H(i w)|
    const double w = 2.0 * M_PI / duration_s;
    const double expected_mm =
        1e3 * radius_m * (1.0 - 1.0 / std::sqrt(1.0 + w * w * tau_s * tau_s));
    double sum = 0.0;
    int n = 0;
    for (size_t k = 0; k < c.hand_m.size(); ++k) {
      if (c.time_s[k] < 6.0 * tau_s) continue;
      sum += 1e3 * std::abs((c.hand_m[k] - center).norm() - radius_m);
      ++n;
    }
    QVERIFY(n > 1000);
    const double measured_mm = sum / n;
    qInfo("lag path error %.3f mm, first-order analytic %.3f mm", measured_mm, expected_mm);
    QVERIFY2(std::abs(measured_mm - expected_mm) < 0.03 * expected_mm,
             qPrintable(QString("lag path error %1 mm, first-order analytic %2 mm")
                            .arg(measured_mm)
                            .arg(expected_mm)));
    // the whole-path mean includes the start, where the hand leaves the circle: smaller
    QVERIFY(c.mean_path_error_mm < measured_mm);
    QVERIFY(c.mean_path_error_mm > 0.5 * expected_mm);
  }

  void withoutLagThePathIsTheStaticPolicy() {
    Eigen::MatrixXd A(2, 2);
    A << 0.2, 0.0, 0.0, 0.2;
    const Eigen::Vector2d b(0.4, -0.1);
    LagPlant plant(A, b, 1e-4);  // effectively instantaneous
    const PolicyFn exact = [&](const Eigen::Vector2d& x_ref) {
      PolicyResult r;
      r.u = A.colPivHouseholderQr().solve(x_ref - b);
      r.constraint_met = true;
      return r;
    };
    SettleOptions settle;
    settle.speed_threshold_m_per_s = 1e-6;
    settle.hold_time_s = 0.01;
    settle.polish_static = false;
    const CircleEvaluation c =
        evaluateCircle(plant, exact, {0.5, 0.0}, 0.05, 50, 5.0, settle, 0.001);
    QVERIFY(c.ok);
    // the hand jumps between the 50 vertices: chords of the circle, no radial error at the
    // vertices, and the target error is zero
    QVERIFY(c.mean_target_error_mm < 1e-3);
    QVERIFY(c.mean_path_error_mm < 1e-3);
  }
};

QTEST_APPLESS_MAIN(TestCircleEvaluation)
#include "test_circle_evaluation.moc"
