// Tests for core/base/rng.h: the one random source (reproducibility, streams, state).
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "core/base/rng.h"

class TestRng : public QObject {
  Q_OBJECT

 private slots:
  void engineIsTheStandardMersenneTwister() {
    // C++ standard [rand.predef]: the 10000th output of a default mt19937_64 is this number
    eq::Rng rng(5489);
    std::uint64_t x = 0;
    for (int i = 0; i < 10000; ++i) x = rng.nextU64();
    QCOMPARE(x, std::uint64_t(9981545732273789042ULL));
  }

  void sameSeedGivesSameSequence() {
    eq::Rng a(42), b(42);
    for (int i = 0; i < 1000; ++i) {
      QCOMPARE(a.uniform01(), b.uniform01());
      QCOMPARE(a.normal(), b.normal());
      QCOMPARE(a.uniformInt(37), b.uniformInt(37));
    }
    std::vector<int> p(50), q(50);
    std::iota(p.begin(), p.end(), 0);
    q = p;
    a.shuffle(p);
    b.shuffle(q);
    QVERIFY(p == q);
    std::vector<int> sorted = p;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 50; ++i) QCOMPARE(sorted[static_cast<std::size_t>(i)], i);  // permutation
    eq::Rng copy = a;  // copies include the cached normal deviate
    QCOMPARE(copy.normal(), a.normal());
  }

  void differentStreamsDiffer() {
    QCOMPARE(eq::Rng::deriveSeed(1, 0), eq::Rng::deriveSeed(1, 0));
    QVERIFY(eq::Rng::deriveSeed(1, 0) != eq::Rng::deriveSeed(1, 1));
    QVERIFY(eq::Rng::deriveSeed(1, 0) != eq::Rng::deriveSeed(2, 0));
    eq::Rng a(eq::Rng::deriveSeed(1, 0)), b(eq::Rng::deriveSeed(1, 1));
    int equal = 0;
    for (int i = 0; i < 100; ++i) equal += a.nextU64() == b.nextU64() ? 1 : 0;
    QCOMPARE(equal, 0);
    // pinned values (splitmix64 checked independently): a change here changes every project's
    // random streams, so saved runs would no longer reproduce
    QCOMPARE(eq::Rng::deriveSeed(1, 0), std::uint64_t(0xbfef8030ddc2d772ULL));
    QCOMPARE(eq::Rng(1).uniform01(), 0.13387664401253263);
  }

  void distributionsHaveTheirMoments() {
    eq::Rng rng(eq::Rng::deriveSeed(2018, 5));
    const int N = 100000;
    double sum = 0, sum2 = 0, usum = 0;
    int counts[4] = {0, 0, 0, 0};
    for (int i = 0; i < N; ++i) {
      const double z = rng.normal();
      sum += z;
      sum2 += z * z;
      const double u = rng.uniform01();
      QVERIFY(u >= 0.0 && u < 1.0);
      usum += u;
      ++counts[rng.uniformInt(4)];
    }
    // 5 standard errors: mean 1/sqrt(N), variance sqrt(2/N), uniform mean sqrt(1/12/N)
    QVERIFY(std::abs(sum / N) < 5.0 / std::sqrt(N));
    QVERIFY(std::abs(sum2 / N - 1.0) < 5.0 * std::sqrt(2.0 / N));
    QVERIFY(std::abs(usum / N - 0.5) < 5.0 * std::sqrt(1.0 / 12.0 / N));
    for (int c : counts) QVERIFY(std::abs(c - N / 4) < 5.0 * std::sqrt(N * 0.25 * 0.75));
    QVERIFY_EXCEPTION_THROWN(rng.uniformInt(0), std::invalid_argument);
  }

  void boxMullerPairFollowsTheFormulaOnTheStandardEngine() {
    // independent truth: the textbook Box-Muller on std::mt19937_64's exactly specified outputs
    for (const auto kind : {eq::BoxMullerUniform::kOpen01, eq::BoxMullerUniform::kOpenClosed01}) {
      const double offset = kind == eq::BoxMullerUniform::kOpen01 ? 0.5 : 1.0;
      eq::Rng rng(77);
      std::mt19937_64 reference(77);
      for (int i = 0; i < 1000; ++i) {
        const double u1 = (static_cast<double>(reference() >> 11) + offset) / 9007199254740992.0;
        const double u2 = (static_cast<double>(reference() >> 11) + offset) / 9007199254740992.0;
        const double r = 0.3 * std::sqrt(-2.0 * std::log(u1));
        const double t = 2.0 * 3.141592653589793 * u2;
        const auto [a, b] = rng.boxMullerPair(0.3, kind);
        QCOMPARE(a, r * std::cos(t));
        QCOMPARE(b, r * std::sin(t));
      }
      QCOMPARE(rng.nextU64(), reference());  // exactly two engine outputs per pair
    }
  }

  void boxMullerPairHasItsMoments() {
    eq::Rng rng(eq::Rng::deriveSeed(2018, eq::RandomStream::kExplorationNoise));
    const int pairs = 50000, n = 2 * pairs;
    double sum = 0, sum2 = 0, cross = 0;
    for (int i = 0; i < pairs; ++i) {
      const auto [a, b] = rng.boxMullerPair(2.0, eq::BoxMullerUniform::kOpenClosed01);
      QVERIFY(std::isfinite(a) && std::isfinite(b));
      sum += a + b;
      sum2 += a * a + b * b;
      cross += a * b;
    }
    // N(0, 4): mean within 5 standard errors (2/sqrt(n)); variance 4 +- 5 * 4 sqrt(2/n);
    // the two values of a pair are independent: E[ab] = 0 +- 5 * 4 / sqrt(pairs)
    QVERIFY(std::abs(sum / n) < 5.0 * 2.0 / std::sqrt(n));
    QVERIFY(std::abs(sum2 / n - 4.0) < 5.0 * 4.0 * std::sqrt(2.0 / n));
    QVERIFY(std::abs(cross / pairs) < 5.0 * 4.0 / std::sqrt(pairs));
  }

  void uniformIsFlatOverTenBins() {
    // chi-square with 9 degrees of freedom: P(chi2 > 27.88) = 0.001
    eq::Rng rng(eq::Rng::deriveSeed(3, eq::RandomStream::kTraining));
    const int n = 100000;
    int bins[10] = {0};
    for (int i = 0; i < n; ++i) ++bins[static_cast<int>(rng.uniform01() * 10.0)];
    double chi2 = 0;
    for (int b : bins) chi2 += (b - n / 10.0) * (b - n / 10.0) / (n / 10.0);
    QVERIFY2(chi2 < 27.88, qPrintable(QString("chi2 = %1").arg(chi2)));
  }

  void stateRoundTripContinuesTheExactStream() {
    eq::Rng a(eq::Rng::deriveSeed(5, eq::RandomStream::kExplorationNoise));
    for (int i = 0; i < 1234; ++i) a.nextU64();
    a.normal();  // leaves a cached deviate: the state must carry it
    const std::string saved = a.state();
    eq::Rng b(999);
    b.setState(saved);
    QCOMPARE(b.state(), saved);
    QCOMPARE(b.normal(), a.normal());  // the cached one
    for (int i = 0; i < 1000; ++i) {
      QCOMPARE(b.nextU64(), a.nextU64());
      QCOMPARE(b.normal(), a.normal());
      QCOMPARE(b.uniformInt(17), a.uniformInt(17));
    }
    // and a state with no cached deviate
    eq::Rng c(11);
    c.setState(eq::Rng(4).state());
    eq::Rng d(4);
    for (int i = 0; i < 100; ++i) QCOMPARE(c.normal(), d.normal());
  }

  void malformedStateIsRefusedAndLeavesTheStream() {
    eq::Rng a(8), reference(8);
    QVERIFY_EXCEPTION_THROWN(a.setState(""), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(a.setState("1 2 3"), std::invalid_argument);
    std::string bad_flag = eq::Rng(2).state();
    bad_flag[bad_flag.rfind(' ') - 1] = '7';  // the cached-deviate flag must be 0 or 1
    QVERIFY_EXCEPTION_THROWN(a.setState(bad_flag), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(a.setState(eq::Rng(2).state() + " x"), std::invalid_argument);
    QCOMPARE(a.nextU64(), reference.nextU64());  // unchanged by the refused states
  }

  void discardSkipsEngineOutputs() {
    eq::Rng a(21), b(21);
    a.discard(500);
    for (int i = 0; i < 500; ++i) b.nextU64();
    QCOMPARE(a.nextU64(), b.nextU64());
  }

  void namedStreamsAreDistinctAndPinned() {
    using eq::RandomStream;
    const RandomStream all[] = {RandomStream::kNetworkWeights, RandomStream::kExplorationNoise,
                                RandomStream::kTraining,       RandomStream::kGridEvaluation,
                                RandomStream::kInverseModel,   RandomStream::kUniformBabbling,
                                RandomStream::kSettleBenchmark};
    std::set<std::uint64_t> seeds;
    for (RandomStream s : all) seeds.insert(eq::Rng::deriveSeed(1, s));
    QCOMPARE(seeds.size(), std::size(all));
    // the numbers are part of every saved run's reproducibility: renumbering changes all bits
    QCOMPARE(static_cast<int>(RandomStream::kNetworkWeights), 1);
    QCOMPARE(static_cast<int>(RandomStream::kExplorationNoise), 2);
    QCOMPARE(static_cast<int>(RandomStream::kTraining), 3);
    QCOMPARE(static_cast<int>(RandomStream::kGridEvaluation), 7);
    QCOMPARE(static_cast<int>(RandomStream::kInverseModel), 11);
    QCOMPARE(static_cast<int>(RandomStream::kUniformBabbling), 12);
    QCOMPARE(static_cast<int>(RandomStream::kSettleBenchmark), 99);
    QCOMPARE(eq::Rng::deriveSeed(1, RandomStream::kGridEvaluation), eq::Rng::deriveSeed(1, 7));
  }
};

QTEST_GUILESS_MAIN(TestRng)
#include "test_rng.moc"
