// Tests for core/plant/cvode_integrator: the isometric step response of the Haeufle MTU with
// Hatze activation (muscle-model.md §9.3, haeufle_isometric_step.csv) integrated by CVODE BDF,
// an analytic solution, and failure reporting.
#include <QtTest>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/muscle/haeufle_mtu.h"
#include "core/muscle/hatze_activation.h"
#include "core/plant/cvode_integrator.h"

using namespace eq;

class TestCvodeIntegrator : public QObject {
  Q_OBJECT
 private slots:
  void exponentialDecayMatchesClosedForm() {
    CvodeOptions o;
    o.relative_tolerance = 1e-10;
    o.absolute_tolerance = Eigen::VectorXd::Constant(1, 1e-14);
    CvodeIntegrator ode(
        1,
        [](double, const double* y, double* yd) {
          yd[0] = -11.3 * y[0];
          return 0;
        },
        o);
    Eigen::VectorXd y(1);
    y << 1.0;
    ode.reinitialise(0.0, y);
    for (double t = 0.1; t <= 1.0 + 1e-12; t += 0.1) {
      QCOMPARE(ode.integrateTo(t, y, nullptr), 0);
      // the global error of BDF is a small multiple of rtol (local control only)
      QVERIFY2(std::abs(y[0] - std::exp(-11.3 * t)) < 1e-7 * std::exp(-11.3 * t) + 1e-14,
               qPrintable(QString("t %1 err %2").arg(t).arg(y[0] - std::exp(-11.3 * t))));
    }
    QVERIFY(ode.stats().steps > 0);
  }

  void isometricStepMatchesAuthorsReference() {
    const MtuParams mp = haeufleExampleMuscle2014();
    const HatzeParams hp;
    const double l_mtu = 0.264, l_opt = mp.optimal_fiber_length_m;
    CvodeOptions o;
    o.relative_tolerance = 1e-10;
    o.absolute_tolerance = Eigen::Vector2d(1e-14, 1e-14);
    o.max_step_s = 1e-3;
    CvodeIntegrator ode(
        2,
        [&](double, const double* y, double* yd) {
          const double q = hatzeActivity(hp, y[1], y[0], l_opt);
          yd[0] = evaluateMtu(mp, y[0], l_mtu, 0.0, q, false).fiber_velocity_m_per_s;
          yd[1] = hatzeCalciumRate_per_s(hp, 1.0, y[1]);
          return 0;
        },
        o);
    // initial isometric length at gamma = 0 (muscle-model.md §9.3)
    const double l0 = isometricFiberLength_m(
        mp, l_mtu, [&](double l) { return hatzeActivity(hp, 0.0, l, l_opt); });
    QVERIFY(std::abs(l0 - 0.089536899628801389) < 1e-12);
    Eigen::VectorXd y(2);
    y << l0, 0.0;
    ode.reinitialise(0.0, y);

    std::ifstream in(EQ_TEST_DATA_DIR "/haeufle_isometric_step.csv");
    QVERIFY(in.good());
    std::string line;
    std::getline(in, line);  // header: t,u,gamma,q,lCE,dlCE,F_MTU,F_SEE,F_PEE,F_CE,F_SDE
    double worst_l = 0, worst_g = 0, worst_q = 0, worst_f = 0;
    int rows = 0;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::vector<double> v;
      for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
      QCOMPARE(int(v.size()), 11);
      QCOMPARE(ode.integrateTo(v[0], y, nullptr), 0);
      const double q = hatzeActivity(hp, y[1], y[0], l_opt);
      const double f = evaluateMtu(mp, y[0], l_mtu, 0.0, q, false).mtu_force_N;
      worst_l = std::max(worst_l, std::abs(y[0] - v[4]));
      worst_g = std::max(worst_g, std::abs(y[1] - v[2]));
      worst_q = std::max(worst_q, std::abs(q - v[3]));
      worst_f = std::max(worst_f, std::abs(f - v[6]));
      // gamma has the exact solution 1 - exp(-m t)
      QVERIFY(std::abs(y[1] - (1.0 - std::exp(-hp.rate_per_s * v[0]))) < 1e-9);
      ++rows;
    }
    QCOMPARE(rows, 501);
    // muscle-model.md §9.4: with rtol <= 1e-9 expect 1e-8 m, 1e-9, 1e-7 and 1e-2 N
    qInfo("worst deviations: l_CE %.2e m, gamma %.2e, q %.2e, F_MTU %.2e N", worst_l, worst_g,
          worst_q, worst_f);
    QVERIFY(worst_l <= 1e-8);
    QVERIFY(worst_g <= 1e-9);
    QVERIFY(worst_q <= 1e-7);
    QVERIFY(worst_f <= 1e-2);
  }

  void failingRightHandSideIsReportedNotThrown() {
    CvodeOptions o;
    o.absolute_tolerance = Eigen::VectorXd::Constant(1, 1e-8);
    CvodeIntegrator ode(
        1,
        [](double t, const double*, double* yd) -> int {
          if (t > 0.5) throw std::runtime_error("boom");  // must not unwind through CVODE
          yd[0] = 1.0;
          return 0;
        },
        o);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
    ode.reinitialise(0.0, y);
    std::string message;
    const int flag = ode.integrateTo(1.0, y, &message);
    QVERIFY(flag < 0);
    QVERIFY2(QString::fromStdString(message).startsWith("CV_"), message.c_str());
  }
};

QTEST_GUILESS_MAIN(TestCvodeIntegrator)
#include "test_cvode_integrator.moc"
