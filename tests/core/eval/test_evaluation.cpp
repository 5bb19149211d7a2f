// Tests for core/eval/evaluation against known answers: the reach statistics, grid reaching
// with an exact model on a plant whose map is linear (tests/support), and the eq. 14 walk,
// which with an exact Jacobian co-contracts without moving the hand.
#include <QtTest>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/eval/evaluation.h"
#include "tests/support/linear_plant.h"

using namespace eq;
using eq_test::LinearPlant;

namespace {

ReachResult reachOf(double error_mm, bool settled, Eigen::VectorXd u) {
  ReachResult r;
  r.error_m = 1e-3 * error_mm;
  r.settled = settled;
  r.u = std::move(u);
  return r;
}

/// Two antagonist pairs: x moves with u1 - u2 and u3 - u4; co-contraction is the nullspace.
Eigen::MatrixXd antagonists() {
  Eigen::MatrixXd A(2, 4);
  A << 0.20, -0.20, 0.02, -0.02, 0.03, -0.03, 0.15, -0.15;
  return A;
}

PolicyConfig policy4() {
  PolicyConfig p;
  p.u0 = Eigen::Vector4d(0.3, 0.3, 0.3, 0.3);
  return p;
}

}  // namespace

class TestEvaluation : public QObject {
  Q_OBJECT

 private slots:
  void theSummaryCountsAsThePaperReports() {
    std::vector<ReachResult> reaches{reachOf(1.0, true, Eigen::Vector2d(0.2, 0.4)),
                                     reachOf(2.0, true, Eigen::Vector2d(0.0, 0.6)),
                                     reachOf(6.0, true, Eigen::Vector2d(0.5, 0.5)),
                                     reachOf(50.0, false, Eigen::Vector2d(1, 1))};
    const ReachSummary s = summariseReaches(reaches);
    QCOMPARE(s.count, 4);
    QCOMPARE(s.failed, 1);  // not settled: out of the errors and the stimulation
    QVERIFY(std::abs(s.mean_error_mm - 3.0) < 1e-12);
    QVERIFY(std::abs(s.sd_error_mm - std::sqrt((4.0 + 1.0 + 9.0) / 2.0)) < 1e-12);  // n - 1
    QVERIFY(std::abs(s.median_error_mm - 2.0) < 1e-12);
    QVERIFY(std::abs(s.max_error_mm - 6.0) < 1e-12);
    QVERIFY(std::abs(s.mean_stimulation - 2.2 / 6.0) < 1e-12);
    QCOMPARE(s.zero_component_count, 1);
    // over all reaches the unsettled one counts where it ended
    GridEvaluation g;
    g.reaches = reaches;
    g.summary = s;
    const ReachSummary all = summariseAllReaches(g);
    QCOMPARE(all.failed, 1);
    QVERIFY(std::abs(all.mean_error_mm - 59.0 / 4.0) < 1e-12);
    QVERIFY(std::abs(all.median_error_mm - 4.0) < 1e-12);  // even count: mean of the middle two
  }

  void anExactModelReachesEveryGridTargetOnce() {
    const Eigen::Vector2d b(0.5, 0.0);
    LinearPlant plant(antagonists(), b);
    const LinearMap exact(antagonists(), b);
    const TargetList targets = evaluationGrid(b, 0.02, 0.02, 3, 3);
    SettleOptions settle;
    settle.hold_time_s = 0.01;
    const PolicyConfig policy = policy4();
    const PolicyFn pi = [&](const Eigen::Vector2d& x) { return solvePolicy(exact, x, policy); };
    const GridEvaluation g = evaluateGrid(plant, pi, targets, settle, false, 11);
    QCOMPARE(int(g.reaches.size()), 9);
    QCOMPARE(g.summary.failed, 0);
    QVERIFY(g.summary.max_error_mm < 1e-3);  // the constraint tolerance is 1e-6 m
    // every target once, in a shuffled order that the seed fixes
    std::vector<std::pair<double, double>> reached, wanted;
    for (const ReachResult& r : g.reaches) reached.emplace_back(r.x_ref[0], r.x_ref[1]);
    for (const Eigen::Vector2d& t : targets) wanted.emplace_back(t.x(), t.y());
    QVERIFY(reached != wanted);
    std::sort(reached.begin(), reached.end());
    std::sort(wanted.begin(), wanted.end());
    QVERIFY(reached == wanted);
    const GridEvaluation again = evaluateGrid(plant, pi, targets, settle, false, 11);
    for (size_t i = 0; i < g.reaches.size(); ++i)
      QCOMPARE(again.reaches[i].x_ref, g.reaches[i].x_ref);
  }

  void anExactJacobianCoContractsWithoutMovingTheHand() {
    const Eigen::Vector2d b(0.5, 0.0);
    LinearPlant plant(antagonists(), b);
    const LinearMap exact(antagonists(), b);
    StiffnessModulationConfig cfg;
    cfg.x_ref_m = Eigen::Vector2d(0.51, 0.005);
    cfg.delta_a = Eigen::Vector4d(0.1, 0.0, 0.1, 0.0);
    cfg.projections = 30;
    cfg.measure_at.clear();
    SettleOptions settle;
    settle.hold_time_s = 0.01;
    for (bool feedback : {true, false}) {
      const StiffnessRun run =
          evaluateStiffnessModulation(plant, exact, policy4(), cfg, settle, feedback);
      QVERIFY2(run.ok, run.message.c_str());
      QCOMPARE(int(run.iterations.size()), 31);
      QVERIFY(run.max_drift_mm < 1e-3);
      // N(J) (0.1, 0, 0.1, 0) = 0.05 (1, 1, 1, 1): every muscle gains 0.0005 a projection
      const Eigen::VectorXd du = run.iterations.back().u - run.iterations.front().u;
      QVERIFY((du - Eigen::Vector4d::Constant(30 * 0.01 * 0.05)).norm() < 1e-4);
    }
  }
};

QTEST_APPLESS_MAIN(TestEvaluation)
#include "test_evaluation.moc"
