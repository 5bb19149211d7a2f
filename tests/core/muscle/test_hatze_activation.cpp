// Tests of core/muscle/hatze_activation.cpp against shared/reference/muscle-model.md §4 / §9.2
// (block expressions of the authors' Simulink library evaluated in Octave) and arm-model.md §8.
#include <QtTest>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/muscle/hatze_activation.h"
#include "tests/core/muscle/test_support.h"

using namespace eq;

namespace {

constexpr double kOptimalLength = 0.092;  // l_opt of the reference vectors [m]

}  // namespace

class TestHatzeActivation : public QObject {
  Q_OBJECT

 private slots:
  void reproducesActivationVectors();
  void restingCalciumGivesMinimumActivity();
  void steadyStateActivityMatchesArmModel();
  void halfActivationAtUnitRhoGamma();
  void lengthDerivativeMatchesFiniteDifference();
  void calciumRelaxesExponentiallyToStimulation();
  void invalidParametersThrowNamingTheField();
};

void TestHatzeActivation::reproducesActivationVectors() {
  // §9.2 / §9.4: rtol 1e-12, atol 1e-14 on rho, q and d(gamma)/dt
  const test::ReferenceCsv csv =
      test::readReferenceCsv(QStringLiteral("haeufle_activation_vectors.csv"));
  QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
  QCOMPARE(csv.rows.size(), 350);
  const HatzeParams h;
  const int iu = csv.column("u"), ig = csv.column("gamma"), il = csv.column("lCE");
  const char* names[] = {"rho", "q", "dgamma_dt"};
  test::DeviationStat stats[3];
  QStringList failures;
  for (int row = 0; row < csv.rows.size(); ++row) {
    const double u = csv.number(row, iu), g = csv.number(row, ig), l = csv.number(row, il);
    const double got[3] = {hatzeRho(h, l, kOptimalLength), hatzeActivity(h, g, l, kOptimalLength),
                           hatzeCalciumRate_per_s(h, u, g)};
    for (int c = 0; c < 3; ++c) {
      const double ref = csv.number(row, csv.column(names[c]));
      if (!stats[c].add(got[c], ref, 1e-14, 1e-12, row))
        failures << QStringLiteral("case %1 column %2: got %3, want %4")
                        .arg(csv.text(row, 0), QLatin1String(names[c]))
                        .arg(got[c], 0, 'g', 17)
                        .arg(ref, 0, 'g', 17);
    }
  }
  for (int c = 0; c < 3; ++c)
    qInfo("%-9s worst |dev|/tol = %.3g (|dev| = %.3g)", names[c], stats[c].worst_ratio,
          stats[c].worst_abs);
  QVERIFY2(failures.isEmpty(),
           qPrintable(QStringLiteral("%1 mismatches, first: ").arg(failures.size()) +
                      failures.mid(0, 10).join(QStringLiteral("; "))));
}

void TestHatzeActivation::restingCalciumGivesMinimumActivity() {
  const HatzeParams h;
  for (double rel : {0.3, 1.0, 2.0})
    QCOMPARE(hatzeActivity(h, 0.0, rel * kOptimalLength, kOptimalLength), h.activity_min);
  // at l_opt rho = c eta = 7.2199 and q(gamma = 1) = 0.997363200522 (§4)
  QVERIFY(std::fabs(hatzeRho(h, kOptimalLength, kOptimalLength) - 7.2199) < 1e-12);
  QVERIFY(std::fabs(hatzeActivity(h, 1.0, kOptimalLength, kOptimalLength) - 0.997363200522) <
          1e-12);
}

void TestHatzeActivation::steadyStateActivityMatchesArmModel() {
  // arm-model.md §8: a(u) at l_opt with gamma = u, and a(0.1) at three lengths
  const HatzeParams h;
  const double u[] = {0.0, 0.05, 0.1, 0.2, 0.23, 0.3, 0.5, 1.0};
  const double a[] = {0.005, 0.0497, 0.2771, 0.7519, 0.8217, 0.9109, 0.9793, 0.9974};
  for (int i = 0; i < 8; ++i) {
    const double got = hatzeActivity(h, u[i], kOptimalLength, kOptimalLength);
    VERIFY_NEAR(got, a[i], test::printed(1e-4));
  }
  const double rel[] = {0.6, 0.8, 1.2};
  const double a01[] = {0.049, 0.129, 0.478};
  for (int i = 0; i < 3; ++i) {
    const double got = hatzeActivity(h, 0.1, rel[i] * kOptimalLength, kOptimalLength);
    VERIFY_NEAR(got, a01[i], test::printed(1e-3));
  }
}

void TestHatzeActivation::halfActivationAtUnitRhoGamma() {
  // rho gamma = 1 gives q = (q0 + 1) / 2, at gamma = 1 / 7.2199 ~ 0.1385 for l_CE = l_opt (§4)
  const HatzeParams h;
  const double g = 1.0 / hatzeRho(h, kOptimalLength, kOptimalLength);
  QVERIFY(std::fabs(g - 0.1385) < 5e-5);
  QVERIFY(std::fabs(hatzeActivity(h, g, kOptimalLength, kOptimalLength) - 0.5025) < 1e-14);
}

void TestHatzeActivation::lengthDerivativeMatchesFiniteDifference() {
  const HatzeParams h;
  for (double g : {0.0, 0.01, 0.1, 0.3, 1.0})
    for (double rel : {0.3, 0.8, 1.0, 1.6, 2.5}) {
      const double l = rel * kOptimalLength, dl = 1e-7;
      const double fd = (hatzeActivity(h, g, l + dl, kOptimalLength) -
                         hatzeActivity(h, g, l - dl, kOptimalLength)) /
                        (2.0 * dl);
      const double an = hatzeActivityLengthDerivative_per_m(h, g, l, kOptimalLength);
      QVERIFY2(std::fabs(an - fd) <= 1e-6 * std::fabs(an) + 1e-7,
               qPrintable(QStringLiteral("gamma %1 rel %2: analytic %3, fd %4")
                              .arg(g)
                              .arg(rel)
                              .arg(an, 0, 'g', 12)
                              .arg(fd, 0, 'g', 12)));
    }
  // no calcium, no length dependence
  QCOMPARE(hatzeActivityLengthDerivative_per_m(h, 0.0, kOptimalLength, kOptimalLength), 0.0);
}

void TestHatzeActivation::calciumRelaxesExponentiallyToStimulation() {
  const HatzeParams h;
  QCOMPARE(hatzeCalciumRate_per_s(h, 1.0, 0.0), 11.3);
  QCOMPARE(hatzeCalciumRate_per_s(h, 0.4, 0.4), 0.0);
  // RK4 of the linear ODE reproduces gamma(t) = u + (gamma0 - u) e^(-m t)
  double g = 0.2;
  const double u = 0.7, dt = 1e-3;
  for (int i = 0; i < 500; ++i) {
    const double k1 = hatzeCalciumRate_per_s(h, u, g);
    const double k2 = hatzeCalciumRate_per_s(h, u, g + 0.5 * dt * k1);
    const double k3 = hatzeCalciumRate_per_s(h, u, g + 0.5 * dt * k2);
    const double k4 = hatzeCalciumRate_per_s(h, u, g + dt * k3);
    g += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  QVERIFY(std::fabs(g - (u + (0.2 - u) * std::exp(-11.3 * 0.5))) < 1e-10);
}

void TestHatzeActivation::invalidParametersThrowNamingTheField() {
  validateHatzeParams(HatzeParams{});
  struct Case {
    const char* field;
    std::function<void(HatzeParams&)> spoil;
  };
  const Case cases[] = {
      {"rate_per_s", [](HatzeParams& h) { h.rate_per_s = 0.0; }},
      {"calcium_c_mol_per_l", [](HatzeParams& h) { h.calcium_c_mol_per_l = -1e-4; }},
      {"eta_l_per_mol", [](HatzeParams& h) { h.eta_l_per_mol = NAN; }},
      {"length_pole_k", [](HatzeParams& h) { h.length_pole_k = 1.0; }},
      {"activity_min", [](HatzeParams& h) { h.activity_min = 1.0; }},
      {"exponent_nu", [](HatzeParams& h) { h.exponent_nu = -3.0; }},
  };
  for (const Case& c : cases) {
    HatzeParams h;
    c.spoil(h);
    try {
      validateHatzeParams(h);
      QFAIL(qPrintable(QStringLiteral("no throw for ") + QLatin1String(c.field)));
    } catch (const std::invalid_argument& e) {
      const QString what = QString::fromUtf8(e.what());
      QVERIFY2(what.contains(QLatin1String(c.field)) && what.contains(QLatin1String("allowed")),
               qPrintable(what));
    }
  }
}

QTEST_GUILESS_MAIN(TestHatzeActivation)
#include "test_hatze_activation.moc"
