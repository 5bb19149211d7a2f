// Tests for core/learn/mlp_evaluation.cpp (through ForwardModel::evaluate): the float64 phi and
// Jacobian follow the documented summation order exactly (so no ISA can change their bits), the
// Jacobian matches finite differences, and reusing a scratch changes no bit.
// This file is compiled with -ffp-contract=off, like the code under test, so the reference
// below rounds every product and every sum on its own.
#include <QtTest>
#include <cmath>
#include <random>
#include <vector>

#include "core/learn/forward_model.h"
#include "core/learn/rng.h"

namespace {

// a trained-looking net: He weights plus non-zero biases, so that about half the units are off
eq::ForwardModel makeNet(eq::OutputActivation out) {
  eq::MlpConfig c;
  c.hidden_sizes = {37, 21};  // not multiples of 8: the padding is exercised
  c.output_activation = out;
  const eq::Normalisation norm =
      eq::normalisationFromBounds(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Ones(5),
                                  Eigen::Vector2d(-0.6, -0.3), Eigen::Vector2d(0.7, 0.4));
  eq::ForwardModel f(5, 2, c, norm, 11);
  eq::MlpWeights w = f.weights();
  std::mt19937_64 g(5);
  std::uniform_real_distribution<float> bias(-0.3f, 0.3f);
  for (auto& b : w.b)
    for (int i = 0; i < b.size(); ++i) b(i) = bias(g);
  f.setWeights(w);
  return f;
}

// the documented order: y_i = b_i + sum_j a_j W_ij, j ascending, zeros of a skipped
std::vector<double> layer(const Eigen::MatrixXf& W, const Eigen::VectorXf& b,
                          const std::vector<double>& a) {
  std::vector<double> y(W.rows());
  for (int i = 0; i < W.rows(); ++i) {
    double s = b(i);
    for (int j = 0; j < W.cols(); ++j)
      if (a[j] != 0.0) s = s + a[j] * static_cast<double>(W(i, j));
    y[i] = s;
  }
  return y;
}

// dot product in 8 interleaved partial sums (i mod 8), joined ((0+1)+(2+3))+((4+5)+(6+7))
double dot8(const std::vector<double>& r, const Eigen::MatrixXf& W, int col) {
  double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < W.rows(); ++i) s[i % 8] = s[i % 8] + r[i] * static_cast<double>(W(i, col));
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

}  // namespace

class TestMlpEvaluation : public QObject {
  Q_OBJECT

 private slots:
  void phiAndJacobianFollowTheDocumentedOrderBitForBit() {
    for (eq::OutputActivation act : {eq::OutputActivation::Linear, eq::OutputActivation::Sigmoid}) {
      const eq::ForwardModel f = makeNet(act);
      const eq::MlpWeights& w = f.weights();
      const eq::Normalisation& n = f.normalisation();
      eq::Rng rng(3);
      for (int trial = 0; trial < 20; ++trial) {
        Eigen::VectorXd u(5);
        for (int k = 0; k < 5; ++k) u(k) = rng.uniform01();
        // forward pass in the documented order
        std::vector<std::vector<double>> a(1);
        for (int k = 0; k < 5; ++k)
          a[0].push_back((u(k) - n.input_offset(k)) * (1.0 / n.input_scale(k)));
        for (std::size_t l = 0; l < w.W.size(); ++l) {
          std::vector<double> y = layer(w.W[l], w.b[l], a.back());
          if (l + 1 < w.W.size())
            for (double& v : y) v = v > 0.0 ? v : 0.0;
          else if (act == eq::OutputActivation::Sigmoid)
            for (double& v : y) v = 1.0 / (1.0 + std::exp(-v));
          a.push_back(y);
        }
        Eigen::MatrixXd J;
        const Eigen::VectorXd x = f.evaluate(u, &J);
        // exact equality (QCOMPARE on doubles would be fuzzy)
        for (int r = 0; r < 2; ++r)
          QVERIFY(x(r) == n.output_offset(r) + n.output_scale(r) * a.back()[r]);
        // reverse mode in the documented order, active units only
        for (int r = 0; r < 2; ++r) {
          std::vector<double> R(2, 0.0);
          const double yr = a.back()[r];
          R[r] = act == eq::OutputActivation::Sigmoid ? n.output_scale(r) * (yr * (1.0 - yr))
                                                      : n.output_scale(r);
          for (int l = static_cast<int>(w.W.size()) - 1; l >= 0; --l) {
            std::vector<double> next(w.W[l].cols(), 0.0);
            for (int j = 0; j < w.W[l].cols(); ++j)
              if (l == 0 || a[l][j] > 0.0) next[j] = dot8(R, w.W[l], j);
            R = next;
          }
          for (int k = 0; k < 5; ++k) QVERIFY(J(r, k) == R[k] * (1.0 / n.input_scale(k)));
        }
      }
    }
  }

  void jacobianMatchesCentralDifferences() {
    const eq::ForwardModel f = makeNet(eq::OutputActivation::Sigmoid);
    Eigen::VectorXd u = Eigen::VectorXd::Constant(5, 0.4);
    Eigen::MatrixXd J;
    f.evaluate(u, &J);
    for (int k = 0; k < 5; ++k) {
      const double h = 1e-7;
      Eigen::VectorXd up = u, um = u;
      up(k) += h;
      um(k) -= h;
      const Eigen::VectorXd fd = (f.evaluate(up) - f.evaluate(um)) / (2 * h);
      QVERIFY2((fd - J.col(k)).norm() < 1e-6 * (1.0 + J.col(k).norm()),
               qPrintable(QString("column %1").arg(k)));
    }
  }

  // The policy's constraint gradient is this J (solvePolicy hands it to SLSQP row for row): on
  // the paper's 6-300-300-2 size, where the blocked kernels run their full 32-row blocks, every
  // column agrees with central differences. phi is piecewise linear, so a difference that
  // straddles a ReLU kink is off; those are rare at h = 1e-7 and are counted, not hidden.
  void jacobianOfThePaperSizeNetMatchesCentralDifferences() {
    eq::MlpConfig c;
    c.hidden_sizes = {300, 300};
    const eq::Normalisation norm =
        eq::normalisationFromBounds(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6),
                                    Eigen::Vector2d(-0.65, -0.65), Eigen::Vector2d(0.65, 0.65));
    eq::ForwardModel f(6, 2, c, norm, 17);
    eq::MlpWeights w = f.weights();
    std::mt19937_64 g(23);
    std::uniform_real_distribution<float> bias(-0.2f, 0.2f);
    for (auto& b : w.b)
      for (int i = 0; i < b.size(); ++i) b(i) = bias(g);
    f.setWeights(w);
    eq::Rng rng(4);
    int columns = 0, off = 0;
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd u(6);
      for (int k = 0; k < 6; ++k) u(k) = rng.uniform01();
      Eigen::MatrixXd J;
      f.evaluate(u, &J);
      QVERIFY(J.allFinite() && J.norm() > 0.0);
      for (int k = 0; k < 6; ++k) {
        const double h = 1e-7;
        Eigen::VectorXd up = u, um = u;
        up(k) += h;
        um(k) -= h;
        const Eigen::VectorXd fd = (f.evaluate(up) - f.evaluate(um)) / (2 * h);
        ++columns;
        if ((fd - J.col(k)).norm() > 1e-6 * (1.0 + J.col(k).norm())) ++off;
      }
    }
    QVERIFY2(off <= columns / 50,
             qPrintable(QString("%1 of %2 columns off").arg(off).arg(columns)));
  }

  void reusingAScratchChangesNoBit() {
    const eq::ForwardModel f = makeNet(eq::OutputActivation::Linear);
    const auto scratch = f.makeScratch();
    QVERIFY(scratch != nullptr);
    eq::Rng rng(9);
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd u(5);
      for (int k = 0; k < 5; ++k) u(k) = rng.uniform01();
      Eigen::MatrixXd J_fresh, J_reused;
      const Eigen::VectorXd x_fresh = f.evaluate(u, &J_fresh);
      // phi first, then phi and J at the same point: the second call skips the forward pass
      const Eigen::VectorXd x_phi = f.evaluateReusing(u, nullptr, scratch.get());
      const Eigen::VectorXd x_both = f.evaluateReusing(u, &J_reused, scratch.get());
      QVERIFY(x_phi == x_fresh && x_both == x_fresh);
      QVERIFY(J_reused == J_fresh);
    }
  }
};

QTEST_GUILESS_MAIN(TestMlpEvaluation)
#include "test_mlp_evaluation.moc"
