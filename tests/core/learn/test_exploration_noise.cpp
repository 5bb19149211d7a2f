// Tests for core/learn/exploration_noise.h (eqs. 11-12); the Rng has tests/core/base/test_rng.cpp.
#include <Eigen/Dense>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/learn/exploration_noise.h"
#include "core/base/rng.h"

class TestExplorationNoise : public QObject {
  Q_OBJECT

 private slots:
  // ---- eq. 12 -------------------------------------------------------------------------------
  void antagonistBlockHasPaperEigenvectors() {
    const double s1 = 1.0 / 15, s2 = 1.0 / 30;
    const Eigen::Matrix2d C = eq::antagonistCovariance(s1, s2);
    const Eigen::Vector2d opposed(-1.0, 1.0), together(1.0, 1.0);
    QVERIFY((C * opposed - s1 * s1 * opposed).norm() < 1e-17);
    QVERIFY((C * together - s2 * s2 * together).norm() < 1e-17);
    QCOMPARE(C(0, 1), C(1, 0));
    QVERIFY(std::abs(C(0, 0) - (s1 * s1 + s2 * s2) / 2) < 1e-17);
    QVERIFY(std::abs(C(0, 1) - (s2 * s2 - s1 * s1) / 2) < 1e-17);
    QVERIFY(C(0, 1) < 0.0);  // sigma1 > sigma2: antagonists anti-correlated
  }

  void covarianceIsBlockDiagonalWithUnpairedVariance() {
    eq::NoiseConfig cfg;  // paper: 1/15, 1/30; unpaired derived
    const Eigen::MatrixXd S = eq::noiseCovariance(5, {{0, 1}, {3, 4}}, cfg);
    const Eigen::Matrix2d C = eq::antagonistCovariance(cfg.sigma1, cfg.sigma2);
    QCOMPARE(S(0, 1), C(0, 1));
    QCOMPARE(S(4, 3), C(1, 0));
    QCOMPARE(S(3, 3), C(0, 0));
    QCOMPARE(S(2, 2), C(0, 0));  // derived unpaired variance = paired marginal variance
    QCOMPARE(S(0, 2), 0.0);
    QCOMPARE(S(1, 3), 0.0);
    cfg.unpaired_sigma = 0.1;
    QVERIFY(std::abs(eq::noiseCovariance(5, {{0, 1}, {3, 4}}, cfg)(2, 2) - 0.01) < 1e-17);
    QVERIFY_EXCEPTION_THROWN(eq::noiseCovariance(5, {{0, 1}, {1, 2}}, cfg), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(eq::noiseCovariance(5, {{0, 5}}, cfg), std::invalid_argument);
  }

  void sampleCovarianceMatchesEq12() {
    // 1e5 draws; the second moment estimate of entry (i,j) has standard error
    // sqrt((S_ii S_jj + S_ij^2) / N) for Gaussian data (Isserlis); we allow 5 of them per entry
    // (15 distinct entries: chance of a false failure ~1e-5, and the seed is fixed anyway)
    eq::NoiseConfig cfg;
    const Eigen::MatrixXd S = eq::noiseCovariance(5, {{0, 1}, {3, 4}}, cfg);
    const Eigen::MatrixXd L = eq::covarianceFactor(S);
    QVERIFY((L * L.transpose() - S).norm() < 1e-15);
    eq::Rng rng(eq::Rng::deriveSeed(2018, 3));
    const int N = 100000;
    Eigen::MatrixXd second = Eigen::MatrixXd::Zero(5, 5);
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(5);
    for (int k = 0; k < N; ++k) {
      const Eigen::VectorXd x = eq::sampleNoise(L, rng);
      second += x * x.transpose();
      mean += x;
    }
    second /= N;
    mean /= N;
    for (int i = 0; i < 5; ++i) {
      QVERIFY(std::abs(mean(i)) < 5.0 * std::sqrt(S(i, i) / N));
      for (int j = 0; j < 5; ++j) {
        const double se = std::sqrt((S(i, i) * S(j, j) + S(i, j) * S(i, j)) / N);
        QVERIFY2(std::abs(second(i, j) - S(i, j)) < 5.0 * se,
                 qPrintable(QString("entry (%1,%2): %3 vs %4, se %5")
                                .arg(i)
                                .arg(j)
                                .arg(second(i, j))
                                .arg(S(i, j))
                                .arg(se)));
      }
    }
  }

  void semidefiniteCovarianceStillFactors() {
    eq::NoiseConfig cfg;
    cfg.sigma2 = 0.0;  // rank-deficient block
    const Eigen::MatrixXd S = eq::noiseCovariance(2, {{0, 1}}, cfg);
    const Eigen::MatrixXd L = eq::covarianceFactor(S);
    QVERIFY((L * L.transpose() - S).norm() < 1e-15);
    QVERIFY(eq::covarianceFactor(Eigen::MatrixXd::Zero(3, 3)).norm() == 0.0);
    Eigen::Matrix2d bad;
    bad << 1.0, 0.5, 0.0, 1.0;
    QVERIFY_EXCEPTION_THROWN(eq::covarianceFactor(bad), std::invalid_argument);
  }

  // ---- eq. 11 schedule ----------------------------------------------------------------------
  void betaScheduleFollowsPaper_data() {
    QTest::addColumn<int>("n");
    QTest::addColumn<double>("beta");
    QTest::newRow("0") << 0 << 1.0;
    QTest::newRow("99") << 99 << 1.0;
    QTest::newRow("100") << 100 << 1.0;
    QTest::newRow("200") << 200 << std::sqrt(1e-3);
    QTest::newRow("299") << 299 << std::pow(1e-3, 199.0 / 200.0);
    QTest::newRow("300") << 300 << 0.0;
    QTest::newRow("1000") << 1000 << 0.0;
  }
  void betaScheduleFollowsPaper() {
    QFETCH(int, n);
    QFETCH(double, beta);
    QVERIFY2(std::abs(eq::noiseScale(n, eq::NoiseConfig{}) - beta) < 1e-15,
             qPrintable(QString("beta(%1) = %2").arg(n).arg(eq::noiseScale(n, eq::NoiseConfig{}))));
  }

  void robotScheduleIsFirstSamplesOnly() {
    eq::NoiseConfig robot;
    robot.sigma1 = 0.3;
    robot.sigma2 = 0.14;
    robot.schedule_enabled = false;
    robot.noisy_samples_limit = 200;
    QCOMPARE(eq::noiseScale(0, robot), 1.0);
    QCOMPARE(eq::noiseScale(199, robot), 1.0);
    QCOMPARE(eq::noiseScale(200, robot), 0.0);
    robot.noisy_samples_limit = -1;
    QCOMPARE(eq::noiseScale(5000, robot), 1.0);
    QVERIFY_EXCEPTION_THROWN(eq::noiseScale(-1, robot), std::invalid_argument);
    eq::NoiseConfig bad;
    bad.schedule_zero_at = 50;  // before schedule_full_until = 100
    QVERIFY_EXCEPTION_THROWN(eq::noiseScale(0, bad), std::invalid_argument);
  }

  void explorationNoiseAdvancesStreamEvenWhenSilent() {
    const Eigen::MatrixXd L =
        eq::covarianceFactor(eq::noiseCovariance(6, {{0, 1}, {2, 3}, {4, 5}}, eq::NoiseConfig{}));
    eq::Rng a(7), b(7);
    const Eigen::VectorXd silent = eq::explorationNoise(L, 400, eq::NoiseConfig{}, a);
    QCOMPARE(silent.norm(), 0.0);
    eq::sampleNoise(L, b);
    QCOMPARE(a.nextU64(), b.nextU64());
    eq::Rng c(9), d(9);
    const Eigen::VectorXd full = eq::explorationNoise(L, 10, eq::NoiseConfig{}, c);
    QVERIFY((full - eq::sampleNoise(L, d)).norm() == 0.0);
  }
};

QTEST_GUILESS_MAIN(TestExplorationNoise)
#include "test_exploration_noise.moc"
