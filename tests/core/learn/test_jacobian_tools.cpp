// Tests for core/learn/jacobian_tools.h: feedback (eq. 8), nullspace (eq. 10), combined (eq. 14).
#include <Eigen/Dense>
#include <QtTest>
#include <stdexcept>

#include "core/learn/differentiable_map.h"
#include "core/learn/jacobian_tools.h"
#include "core/base/rng.h"

namespace {

Eigen::MatrixXd randomMatrix(int rows, int cols, std::uint64_t stream) {
  eq::Rng rng(eq::Rng::deriveSeed(2018, stream));
  Eigen::MatrixXd A(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) A(i, j) = rng.uniform01() - 0.5;
  return A;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

}  // namespace

class TestJacobianTools : public QObject {
  Q_OBJECT

 private:
  const Eigen::MatrixXd J_ = randomMatrix(2, 6, 11);
  const Eigen::VectorXd delta_a_ = vec({0.1, 0.0, 0.1, 0.0, 0.1, 0.0});  // paper Sec. V-A.3

 private slots:
  void pseudoInverseEqualsTextbookFormulaForFullRank() {
    const Eigen::MatrixXd expected = J_.transpose() * (J_ * J_.transpose()).inverse();
    QVERIFY((eq::pseudoInverse(J_) - expected).norm() < 1e-12 * expected.norm());
    QVERIFY((J_ * eq::pseudoInverse(J_) - Eigen::Matrix2d::Identity()).norm() < 1e-12);
  }

  void nullspaceStepLeavesPositionUnchanged() {
    const Eigen::VectorXd du = eq::nullspaceStep(J_, delta_a_);
    QVERIFY(du.norm() > 0.01);  // not trivially zero
    QVERIFY2((J_ * du).norm() <= 1e-12 * J_.norm() * du.norm(),
             qPrintable(QString("|J du| = %1").arg((J_ * du).norm())));
  }

  void projectorIsSymmetricAndIdempotent() {
    const Eigen::MatrixXd N = eq::nullspaceProjector(J_);
    QCOMPARE(N.rows(), Eigen::Index(6));
    QVERIFY((N - N.transpose()).norm() < 1e-14);
    QVERIFY((N * N - N).norm() < 1e-13);
    QVERIFY((J_ * N).norm() < 1e-13);
    QVERIFY(std::abs(N.trace() - 4.0) < 1e-12);  // rank m - d
    const Eigen::MatrixXd textbook =
        Eigen::MatrixXd::Identity(6, 6) - J_.transpose() * (J_ * J_.transpose()).inverse() * J_;
    QVERIFY((N - textbook).norm() < 1e-12);  // eq. 10 verbatim
  }

  void nearSingularJacobianStaysBounded() {
    // second row = first row + 1e-10: condition number ~1e10, above the damping threshold
    Eigen::MatrixXd J(2, 6);
    J.row(0) = J_.row(0);
    J.row(1) = J_.row(0) + Eigen::RowVectorXd::Constant(6, 1e-10);
    const Eigen::MatrixXd P = eq::pseudoInverse(J);
    const double s_max = J.jacobiSvd().singularValues()(0);
    QVERIFY(P.allFinite());
    QVERIFY2(P.norm() < 2.0 / (eq::kJacobianSingularThresholdRel * s_max),
             qPrintable(QString("|J+| = %1").arg(P.norm())));
    const Eigen::MatrixXd N = eq::nullspaceProjector(J);
    QVERIFY(N.allFinite() && N.norm() < 3.0);
    // an exactly rank-one J still projects out its row space exactly
    Eigen::MatrixXd J1(2, 6);
    J1.row(0) = J_.row(0);
    J1.row(1) = 2.0 * J_.row(0);
    const Eigen::VectorXd du = eq::nullspaceStep(J1, delta_a_);
    QVERIFY((J1 * du).norm() < 1e-12);
    QVERIFY(eq::pseudoInverse(Eigen::MatrixXd::Zero(2, 6)).norm() == 0.0);
  }

  void feedbackStepWithUnitGainReachesTargetOnLinearMap() {
    const eq::LinearMap phi(J_, vec({0.5, 0.0}));
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(6, 0.3);
    Eigen::MatrixXd J;
    const Eigen::VectorXd x = phi.evaluate(u, &J);
    const Eigen::VectorXd x_ref = x + vec({0.01, -0.005});
    const Eigen::VectorXd u_next = eq::feedbackStep(J, u, x_ref, x, 1.0);
    QVERIFY((phi.evaluate(u_next, nullptr) - x_ref).norm() < 1e-14);
    // alpha = 0.5 covers half the distance
    const Eigen::VectorXd u_half = eq::feedbackStep(J, u, x_ref, x, 0.5);
    QVERIFY((phi.evaluate(u_half, nullptr) - (x + 0.5 * (x_ref - x))).norm() < 1e-14);
    // the step is the minimum-norm one: orthogonal to the nullspace
    QVERIFY((eq::nullspaceProjector(J) * (u_next - u)).norm() < 1e-14);
  }

  void feedbackStepClampsToBoundsWhenAsked() {
    const eq::StimulationBounds box{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6)};
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(6, 0.01);
    const Eigen::VectorXd far = vec({5.0, -5.0});
    const Eigen::VectorXd free = eq::feedbackStep(J_, u, far, Eigen::Vector2d::Zero(), 1.0);
    const Eigen::VectorXd clamped =
        eq::feedbackStep(J_, u, far, Eigen::Vector2d::Zero(), 1.0, &box);
    QVERIFY(free.minCoeff() < 0.0 || free.maxCoeff() > 1.0);
    QVERIFY(clamped.minCoeff() >= 0.0 && clamped.maxCoeff() <= 1.0);
    QVERIFY((clamped - eq::clampToBounds(free, box)).norm() == 0.0);
  }

  void combinedUpdateAddsFeedbackAndNullspaceTerms() {
    // eq. 14 with the paper's gains: each term checked on its own, then their sum
    const eq::LinearMap phi(J_, vec({0.5, 0.0}));
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(6, 0.3);
    const Eigen::VectorXd x = phi.evaluate(u, nullptr);
    const Eigen::VectorXd x_ref = x + vec({0.004, 0.002});
    const Eigen::VectorXd u_next =
        eq::combinedNullspaceUpdate(J_, u, x_ref, x, 0.5, 0.01, delta_a_);
    const Eigen::VectorXd expected = u + 0.5 * eq::pseudoInverse(J_) * (x_ref - x) +
                                     0.01 * eq::nullspaceProjector(J_) * delta_a_;
    QVERIFY((u_next - expected).norm() < 1e-15);
    // on a linear map the hand moves exactly half way; the nullspace part does not move it
    QVERIFY((phi.evaluate(u_next, nullptr) - (x + 0.5 * (x_ref - x))).norm() < 1e-14);
    // with x = x_ref only co-contraction changes: repeated steps keep the hand in place
    Eigen::VectorXd v = u;
    for (int k = 0; k < 100; ++k)
      v = eq::combinedNullspaceUpdate(J_, v, x, phi.evaluate(v, nullptr), 0.5, 0.01, delta_a_);
    QVERIFY((phi.evaluate(v, nullptr) - x).norm() < 1e-13);
    QVERIFY((v - u).norm() > 0.05);
    // clamped variant stays in the box
    const eq::StimulationBounds box{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Constant(6, 0.3)};
    const Eigen::VectorXd c =
        eq::combinedNullspaceUpdate(J_, u, x_ref, x, 0.5, 1.0, delta_a_, &box);
    QVERIFY(c.maxCoeff() <= 0.3 && c.minCoeff() >= 0.0);
  }

  void wrongSizesThrow() {
    QVERIFY_EXCEPTION_THROWN(eq::nullspaceStep(J_, Eigen::VectorXd::Zero(5)),
                             std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(
        eq::feedbackStep(J_, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(3),
                         Eigen::VectorXd::Zero(2), 1.0),
        std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(eq::pseudoInverse(Eigen::MatrixXd()), std::invalid_argument);
  }
};

QTEST_GUILESS_MAIN(TestJacobianTools)
#include "test_jacobian_tools.moc"
