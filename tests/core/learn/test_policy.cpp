// Tests for core/learn/policy.h: SLSQP policy (eq. 4) against the closed form (eq. 7) and KKT.
#include <Eigen/Dense>
#include <QtTest>
#include <cmath>
#include <stdexcept>

#include "core/learn/differentiable_map.h"
#include "core/learn/policy.h"
#include "core/base/rng.h"

namespace {

// A = random 2 x 6 with entries in [-0.5, 0.5], b fixed; seed chosen once, conditioning checked
Eigen::MatrixXd randomA() {
  eq::Rng rng(eq::Rng::deriveSeed(2018, 7));
  Eigen::MatrixXd A(2, 6);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 6; ++j) A(i, j) = rng.uniform01() - 0.5;
  return A;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

eq::PolicyConfig baseConfig(double lambda, bool weighted) {
  eq::PolicyConfig cfg;
  cfg.lambda = lambda;
  cfg.u0 = vec({0.4, 0.5, 0.45, 0.55, 0.5, 0.6});
  if (weighted) cfg.weight_diag = vec({1.0, 2.0, 0.5, 1.5, 1.0, 3.0});
  return cfg;
}

// KKT residual of eq. 4 at u for a map with Jacobian J: stationarity with bound multipliers
// (free components: grad f + J^T mu = 0; at u_min: >= 0; at u_max: <= 0), mu by least squares
double kktResidual(const eq::PolicyConfig& cfg, const Eigen::MatrixXd& J, const Eigen::VectorXd& u,
                   double active_tol = 1e-7) {
  Eigen::VectorXd g;
  eq::policyCost(cfg, u, &g);
  const Eigen::VectorXd lo = eq::policyLowerBounds(cfg, 6), hi = eq::policyUpperBounds(cfg, 6);
  std::vector<int> free_idx;
  for (int i = 0; i < u.size(); ++i)
    if (u(i) > lo(i) + active_tol && u(i) < hi(i) - active_tol) free_idx.push_back(i);
  Eigen::MatrixXd Jf(J.rows(), static_cast<Eigen::Index>(free_idx.size()));
  Eigen::VectorXd gf(static_cast<Eigen::Index>(free_idx.size()));
  for (std::size_t k = 0; k < free_idx.size(); ++k) {
    Jf.col(static_cast<Eigen::Index>(k)) = J.col(free_idx[k]);
    gf(static_cast<Eigen::Index>(k)) = g(free_idx[k]);
  }
  const Eigen::VectorXd mu = Jf.transpose().colPivHouseholderQr().solve(-gf);
  const Eigen::VectorXd r = g + J.transpose() * mu;
  double worst = 0.0;
  for (int i = 0; i < u.size(); ++i) {
    if (u(i) <= lo(i) + active_tol)
      worst = std::max(worst, -r(i));  // needs r >= 0
    else if (u(i) >= hi(i) - active_tol)
      worst = std::max(worst, r(i));  // needs r <= 0
    else
      worst = std::max(worst, std::abs(r(i)));
  }
  return worst;
}

// phi(u) = A u + b + 0.05 sin(3 u) summed into x: smooth, mildly nonlinear
class WavyMap final : public eq::DifferentiableMap {
 public:
  WavyMap(Eigen::MatrixXd A, Eigen::VectorXd b) : A_(std::move(A)), b_(std::move(b)) {}
  int inputDim() const override { return 6; }
  int outputDim() const override { return 2; }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* J) const override {
    const Eigen::ArrayXd s = (3.0 * u.array()).sin(), c = (3.0 * u.array()).cos();
    Eigen::VectorXd x = A_ * u + b_;
    x(0) += 0.05 * s.head(3).sum();
    x(1) += 0.05 * s.tail(3).sum();
    if (J) {
      *J = A_;
      for (int j = 0; j < 3; ++j) (*J)(0, j) += 0.15 * c(j);
      for (int j = 3; j < 6; ++j) (*J)(1, j) += 0.15 * c(j);
    }
    return x;
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

// counts calls of evaluate on the map it wraps
class CountingMap final : public eq::DifferentiableMap {
 public:
  explicit CountingMap(const eq::DifferentiableMap& inner) : inner_(inner) {}
  int inputDim() const override { return inner_.inputDim(); }
  int outputDim() const override { return inner_.outputDim(); }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* J) const override {
    ++calls;
    return inner_.evaluate(u, J);
  }
  mutable int calls{0};

 private:
  const eq::DifferentiableMap& inner_;
};

class ThrowingMap final : public eq::DifferentiableMap {
 public:
  int inputDim() const override { return 6; }
  int outputDim() const override { return 2; }
  Eigen::VectorXd evaluate(const Eigen::VectorXd&, Eigen::MatrixXd*) const override {
    throw std::runtime_error("model not trained");
  }
};

class NanMap final : public eq::DifferentiableMap {
 public:
  int inputDim() const override { return 6; }
  int outputDim() const override { return 2; }
  Eigen::VectorXd evaluate(const Eigen::VectorXd&, Eigen::MatrixXd* J) const override {
    if (J) *J = Eigen::MatrixXd::Constant(2, 6, std::nan(""));
    return Eigen::Vector2d(std::nan(""), 0.0);
  }
};

}  // namespace

class TestPolicy : public QObject {
  Q_OBJECT

 private:
  const Eigen::MatrixXd A_ = randomA();
  const Eigen::VectorXd b_ = vec({0.5, 0.0});

 private slots:
  void testMatrixIsWellConditioned() {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A_);
    const double cond = svd.singularValues()(0) / svd.singularValues()(1);
    QVERIFY2(cond < 10.0, qPrintable(QString("cond %1").arg(cond)));
  }

  void linearMapMatchesClosedFormEq7_data() {
    QTest::addColumn<double>("lambda");
    QTest::addColumn<bool>("weighted");
    QTest::newRow("lambda 1, W = I") << 1.0 << false;
    QTest::newRow("lambda 0.3, W = I") << 0.3 << false;
    QTest::newRow("lambda 1, W diag") << 1.0 << true;
    QTest::newRow("lambda 0.3, W diag") << 0.3 << true;
  }
  void linearMapMatchesClosedFormEq7() {
    QFETCH(double, lambda);
    QFETCH(bool, weighted);
    const eq::LinearMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(lambda, weighted);
    // a target near the unconstrained minimiser so that the box stays inactive
    const Eigen::VectorXd u_free =
        (cfg.lambda * cfg.u0)
            .cwiseQuotient(
                (weighted ? cfg.weight_diag : Eigen::VectorXd::Ones(6)).array().matrix() +
                Eigen::VectorXd::Constant(6, cfg.lambda));
    const Eigen::VectorXd x_ref = A_ * (u_free + vec({0.03, -0.02, 0.01, 0.02, -0.03, 0.01})) + b_;
    const Eigen::VectorXd u_closed = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, cfg.u0);
    QVERIFY2(u_closed.minCoeff() > 0.02 && u_closed.maxCoeff() < 0.98, "bounds must be inactive");

    const eq::PolicyResult r = eq::solvePolicy(phi, x_ref, cfg);
    QVERIFY2(r.constraint_met, qPrintable(QString::fromStdString(r.status)));
    QVERIFY2((r.u - u_closed).lpNorm<Eigen::Infinity>() < 1e-6,
             qPrintable(QString("|u - u_eq7| = %1, status %2")
                            .arg((r.u - u_closed).lpNorm<Eigen::Infinity>())
                            .arg(QString::fromStdString(r.status))));
    QVERIFY(kktResidual(cfg, A_, r.u) < 1e-6);
    QVERIFY((A_ * r.u + b_ - x_ref).lpNorm<Eigen::Infinity>() < 1e-9);
    QVERIFY((r.predicted_x - (A_ * r.u + b_)).norm() < 1e-15);
    QVERIFY(std::abs(r.cost - eq::policyCost(cfg, r.u)) < 1e-15);
    QVERIFY(r.evaluations >= 1);
    QVERIFY(r.iterations >= 1);
    QVERIFY(r.solve_time_s >= 0.0);
  }

  void closedFormOnLinearMapIsIndependentOfLinearisationPoint() {
    const eq::LinearMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(0.3, true);
    const Eigen::VectorXd x_ref = vec({0.52, 0.03});
    const Eigen::VectorXd a = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, cfg.u0);
    const Eigen::VectorXd b =
        eq::closedFormLinearisedPolicy(phi, x_ref, cfg, Eigen::VectorXd::Zero(6));
    QVERIFY((a - b).norm() < 1e-12);
    QVERIFY((A_ * a + b_ - x_ref).norm() < 1e-12);
  }

  void closedFormWithLambdaZeroIsMinimumNorm() {
    // W = I, lambda = 0: u* = A^+ (x_ref - b)
    const eq::LinearMap phi(A_, b_);
    eq::PolicyConfig cfg = baseConfig(0.0, false);
    const Eigen::VectorXd x_ref = vec({0.55, -0.02});
    const Eigen::VectorXd u = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, cfg.u0);
    const Eigen::VectorXd expected =
        A_.transpose() * (A_ * A_.transpose()).ldlt().solve(x_ref - b_);
    QVERIFY((u - expected).norm() < 1e-12);
  }

  void activeBoundsAreRespectedWithConstraintMet() {
    const eq::LinearMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(0.3, false);
    // far along +x: the closed form of eq. 7 leaves the box
    const Eigen::VectorXd corner = (A_.row(0).transpose().array() > 0.0).cast<double>().matrix();
    const Eigen::VectorXd x_ref = A_ * (0.9 * corner) + b_;  // reachable: u = 0.9 corner
    const Eigen::VectorXd u_closed = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, cfg.u0);
    QVERIFY2(u_closed.minCoeff() < 0.0 || u_closed.maxCoeff() > 1.0, "bounds must be active");

    const eq::PolicyResult r = eq::solvePolicy(phi, x_ref, cfg);
    QVERIFY2(r.constraint_met, qPrintable(QString::fromStdString(r.status)));
    QVERIFY(r.u.minCoeff() >= 0.0 && r.u.maxCoeff() <= 1.0);
    QVERIFY(r.constraint_violation_m <= cfg.constraint_tolerance_m);
    QVERIFY2(kktResidual(cfg, A_, r.u) < 1e-5,
             qPrintable(QString("KKT residual %1").arg(kktResidual(cfg, A_, r.u))));
  }

  void unreachableTargetIsReportedNotThrown() {
    const eq::LinearMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(1.0, false);
    // x_0 over u in [0,1]^6 is at most b_0 + sum max(A_0j, 0); go 0.1 beyond
    const double x0_max = b_(0) + A_.row(0).cwiseMax(0.0).sum();
    const Eigen::VectorXd x_ref = vec({x0_max + 0.1, 0.0});
    eq::PolicyResult r;
    try {
      r = eq::solvePolicy(phi, x_ref, cfg);
    } catch (const std::exception& e) {
      QFAIL(e.what());
    }
    QVERIFY(!r.constraint_met);
    QVERIFY(r.constraint_violation_m >= 0.1 - 1e-9);
    QVERIFY(r.u.minCoeff() >= 0.0 && r.u.maxCoeff() <= 1.0);
    QVERIFY((r.predicted_x - (A_ * r.u + b_)).norm() < 1e-12);
    QVERIFY(!r.status.empty());
  }

  void nonlinearMapSatisfiesKktAndMatchesIteratedEq7() {
    const WavyMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(1.0, false);
    const Eigen::VectorXd x_ref =
        phi.evaluate(cfg.u0 + vec({0.05, -0.05, 0.02, 0.0, 0.03, -0.02}), nullptr);
    const eq::PolicyResult r = eq::solvePolicy(phi, x_ref, cfg);
    QVERIFY2(r.constraint_met, qPrintable(QString::fromStdString(r.status)));
    Eigen::MatrixXd J;
    phi.evaluate(r.u, &J);
    QVERIFY(kktResidual(cfg, J, r.u) < 1e-6);
    // the fixed point of eq. 7 (a Gauss-Newton SQP) is the same local optimum
    Eigen::VectorXd u = cfg.u0;
    for (int k = 0; k < 50; ++k) u = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, u);
    QVERIFY2((u - r.u).lpNorm<Eigen::Infinity>() < 1e-6,
             qPrintable(QString("%1").arg((u - r.u).lpNorm<Eigen::Infinity>())));
  }

  void earlyStopIsPolishedOntoTheConstraint() {
    // two SLSQP evaluations are not enough; the polish steps still meet (4b)
    const WavyMap phi(A_, b_);
    eq::PolicyConfig cfg = baseConfig(1.0, false);
    cfg.max_iterations = 2;
    const Eigen::VectorXd x_ref =
        phi.evaluate(cfg.u0 + vec({0.1, -0.1, 0.05, 0.0, 0.1, -0.1}), nullptr);
    const eq::PolicyResult r = eq::solvePolicy(phi, x_ref, cfg);
    QCOMPARE(QString::fromStdString(r.status), QString("maxeval_reached"));
    QVERIFY(r.polish_steps >= 1);
    QVERIFY2(r.constraint_met, qPrintable(QString("violation %1").arg(r.constraint_violation_m)));
    QVERIFY((phi.evaluate(r.u, nullptr) - x_ref).lpNorm<Eigen::Infinity>() <= 1e-6);
  }

  void startPointIsUsedAndEvaluationsAreCounted() {
    const eq::LinearMap phi(A_, b_);
    const eq::PolicyConfig cfg = baseConfig(1.0, false);
    const Eigen::VectorXd x_ref =
        A_ * (0.5 * cfg.u0 + vec({0.02, 0.0, -0.02, 0.0, 0.01, 0.0})) + b_;
    const Eigen::VectorXd start = eq::closedFormLinearisedPolicy(phi, x_ref, cfg, cfg.u0);
    QVERIFY2(start.minCoeff() > 0.02 && start.maxCoeff() < 0.98, "bounds must be inactive");
    const eq::PolicyResult warm = eq::solvePolicy(phi, x_ref, cfg, &start);
    const eq::PolicyResult cold = eq::solvePolicy(phi, x_ref, cfg);
    QVERIFY(warm.constraint_met && cold.constraint_met);
    QVERIFY((warm.u - start).norm() < 1e-7);
    QVERIFY(warm.evaluations <= cold.evaluations);
    const WavyMap wavy(A_, b_);
    const CountingMap counted(wavy);
    const eq::PolicyResult r = eq::solvePolicy(counted, x_ref, cfg);
    QCOMPARE(r.evaluations, counted.calls);
  }

  void throwingOrNanMapGivesFailureStatus() {
    const eq::PolicyConfig cfg = baseConfig(1.0, false);
    const ThrowingMap thrower;
    eq::PolicyResult r = eq::solvePolicy(thrower, vec({0.5, 0.0}), cfg);
    QVERIFY2(r.status.find("model not trained") != std::string::npos, r.status.c_str());
    QVERIFY(!r.constraint_met);
    QCOMPARE(r.u.size(), Eigen::Index(6));
    const NanMap nan_map;
    r = eq::solvePolicy(nan_map, vec({0.5, 0.0}), cfg);
    QVERIFY2(r.status.rfind("failure", 0) == 0, r.status.c_str());
    QVERIFY(!r.constraint_met);
  }

  void badConfigThrowsNamingTheField_data() {
    QTest::addColumn<QString>("field");
    QTest::newRow("u0") << "u0";
    // ranges are named by the project-file key (the policy's settings table): "weights"
    QTest::newRow("weight_diag") << "weights";
    QTest::newRow("u_min") << "u_min";
    QTest::newRow("lambda") << "lambda";
    QTest::newRow("max_iterations") << "max_iterations";
    QTest::newRow("constraint_tolerance_m") << "constraint_tolerance_m";
  }
  void badConfigThrowsNamingTheField() {
    QFETCH(QString, field);
    eq::PolicyConfig cfg = baseConfig(1.0, false);
    if (field == "u0") cfg.u0 = Eigen::VectorXd::Zero(5);
    if (field == "weights") cfg.weight_diag = Eigen::VectorXd::Constant(6, -1.0);
    if (field == "u_min") cfg.u_min = Eigen::VectorXd::Zero(3);
    if (field == "lambda") cfg.lambda = -1.0;
    if (field == "max_iterations") cfg.max_iterations = 0;
    if (field == "constraint_tolerance_m") cfg.constraint_tolerance_m = 0.0;
    const eq::LinearMap phi(A_, b_);
    try {
      eq::solvePolicy(phi, vec({0.5, 0.0}), cfg);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains(field), e.what());
    }
  }

  void wrongTargetSizeThrows() {
    const eq::LinearMap phi(A_, b_);
    QVERIFY_EXCEPTION_THROWN(eq::solvePolicy(phi, vec({0.5}), baseConfig(1.0, false)),
                             std::invalid_argument);
  }
};

QTEST_GUILESS_MAIN(TestPolicy)
#include "test_policy.moc"
