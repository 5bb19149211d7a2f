// Tests for core/learn/forward_model.cpp and mlp_train_step.cpp: exact Jacobian, the training
// step against float64 backpropagation (every kernel set), the same bits from every kernel set
// and team size, convergence, warm start, determinism, sigmoid output, sample weights, weight
// shape checks and deep copies.
#include <QtTest/QtTest>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/learn/forward_model.h"

Q_DECLARE_METATYPE(eq::OptimizerKind)
Q_DECLARE_METATYPE(std::string)

namespace {

Eigen::MatrixXd uniformRows(int n, int m, double lo, double hi, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  Eigen::MatrixXd u(n, m);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < m; ++k)
      u(i, k) = lo + (hi - lo) * (static_cast<double>(g() >> 11) * 0x1.0p-53);
  return u;
}

/// A smooth 6-D -> 2-D map: x = (sin u1 + u2 u3, cos(2 u4) u5 + u6^2).
Eigen::MatrixXd smoothMap(const Eigen::MatrixXd& u) {
  Eigen::MatrixXd x(u.rows(), 2);
  for (int i = 0; i < u.rows(); ++i) {
    x(i, 0) = std::sin(u(i, 0)) + u(i, 1) * u(i, 2);
    x(i, 1) = std::cos(2.0 * u(i, 3)) * u(i, 4) + u(i, 5) * u(i, 5);
  }
  return x;
}

/// A non-trivial normalisation so that the tests cover the affine input/output maps.
eq::Normalisation someNormalisation(int m, int d) {
  eq::Normalisation n;
  n.input_offset = Eigen::VectorXd::LinSpaced(m, 0.4, 0.6);
  n.input_scale = Eigen::VectorXd::LinSpaced(m, 0.3, 0.7);
  n.output_offset = Eigen::VectorXd::LinSpaced(d, -0.2, 0.3);
  n.output_scale = Eigen::VectorXd::LinSpaced(d, 0.5, 2.0);
  return n;
}

eq::MlpConfig mlp(std::vector<int> hidden,
                  eq::OutputActivation out = eq::OutputActivation::Linear) {
  eq::MlpConfig c;
  c.hidden_sizes = std::move(hidden);
  c.output_activation = out;
  return c;
}

/// Central differences of evaluate(); the net is evaluated in float64 and is piecewise linear
/// (or smooth with a sigmoid output), so with h = 1e-6 the FD error is ~1e-10 of |J| unless a
/// ReLU kink lies within h of u, which is improbable at a few random points.
Eigen::MatrixXd centralDifferences(const eq::ForwardModel& f, const Eigen::VectorXd& u, double h) {
  Eigen::MatrixXd J(f.outputDim(), f.inputDim());
  for (int i = 0; i < f.inputDim(); ++i) {
    Eigen::VectorXd up = u, um = u;
    up[i] += h;
    um[i] -= h;
    J.col(i) = (f.evaluate(up) - f.evaluate(um)) / (2.0 * h);
  }
  return J;
}

/// Gradient of the training loss sum_j w_j ||y_j - t_j||^2 / (d sum_j w_j) (normalised units)
/// with respect to every weight, by plain float64 backpropagation.
eq::MlpWeights referenceGradient(const eq::ForwardModel& f, const Eigen::MatrixXd& u,
                                 const Eigen::MatrixXd& x, const Eigen::VectorXd& w) {
  const eq::Normalisation& nm = f.normalisation();
  const eq::MlpWeights& net = f.weights();
  const int L = static_cast<int>(net.W.size());
  std::vector<Eigen::MatrixXd> a(L + 1);
  a[0] = ((u.rowwise() - nm.input_offset.transpose()).array().rowwise() /
          nm.input_scale.transpose().array())
             .matrix()
             .transpose();
  const Eigen::MatrixXd t = ((x.rowwise() - nm.output_offset.transpose()).array().rowwise() /
                             nm.output_scale.transpose().array())
                                .matrix()
                                .transpose();
  for (int l = 0; l < L; ++l) {
    a[l + 1] = (net.W[l].cast<double>() * a[l]).colwise() + net.b[l].cast<double>();
    if (l + 1 < L) a[l + 1] = a[l + 1].cwiseMax(0.0);
  }
  Eigen::MatrixXd delta = (a[L] - t) * (2.0 / (f.outputDim() * w.sum()));
  delta = delta * w.asDiagonal();
  eq::MlpWeights g = net;
  for (int l = L - 1; l >= 0; --l) {
    g.W[l] = (delta * a[l].transpose()).cast<float>();
    g.b[l] = delta.rowwise().sum().cast<float>();
    if (l > 0)
      delta = (net.W[l].cast<double>().transpose() * delta)
                  .cwiseProduct((a[l].array() > 0.0).cast<double>().matrix());
  }
  return g;
}

/// Runs `body` with the kernel set `name` forced by EQ_LEARN_KERNELS ("" = the default).
template <class F>
void withKernels(const std::string& name, F body) {
  if (!name.empty()) qputenv("EQ_LEARN_KERNELS", name.c_str());
  body();
  if (!name.empty()) qunsetenv("EQ_LEARN_KERNELS");
}

/// Every kernel set the CPU runs, with a message for the ones it lacks.
std::vector<std::string> kernelSets() {
  const std::vector<std::string> sets = eq::ForwardModel::availableTrainingKernels();
  for (const char* name : {"avx512", "avx2"})
    if (std::find(sets.begin(), sets.end(), name) == sets.end())
      qInfo("this CPU cannot run the %s kernels: not tested here", name);
  return sets;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  return Eigen::Map<const Eigen::VectorXd>(v.begin(), static_cast<Eigen::Index>(v.size()));
}

bool sameWeights(const eq::MlpWeights& a, const eq::MlpWeights& b) {
  if (a.W.size() != b.W.size()) return false;
  for (std::size_t l = 0; l < a.W.size(); ++l)
    if (a.W[l] != b.W[l] || a.b[l] != b.b[l]) return false;
  return true;
}

}  // namespace

class TestForwardModel : public QObject {
  Q_OBJECT

 private slots:
  void jacobianMatchesCentralDifferences_data() {
    QTest::addColumn<int>("m");
    QTest::addColumn<int>("d");
    QTest::addColumn<int>("hidden");
    QTest::addColumn<bool>("sigmoid");
    QTest::newRow("small 3-7-5-2") << 3 << 2 << 7 << false;
    QTest::newRow("small sigmoid 2-9-9-4") << 2 << 4 << 9 << true;
    QTest::newRow("default 6-300-300-2") << 6 << 2 << 300 << false;
  }
  void jacobianMatchesCentralDifferences() {
    QFETCH(int, m);
    QFETCH(int, d);
    QFETCH(int, hidden);
    QFETCH(bool, sigmoid);
    const eq::ForwardModel f(m, d,
                             mlp({hidden, hidden}, sigmoid ? eq::OutputActivation::Sigmoid
                                                           : eq::OutputActivation::Linear),
                             someNormalisation(m, d), 11);
    const Eigen::MatrixXd points = uniformRows(5, m, 0.0, 1.0, 3);
    for (int p = 0; p < points.rows(); ++p) {
      const Eigen::VectorXd u = points.row(p).transpose();
      Eigen::MatrixXd J;
      const Eigen::VectorXd x = f.evaluate(u, &J);
      QCOMPARE(J.rows(), static_cast<Eigen::Index>(d));
      QCOMPARE(J.cols(), static_cast<Eigen::Index>(m));
      QVERIFY((x - f.evaluate(u)).norm() == 0.0);
      const Eigen::MatrixXd fd = centralDifferences(f, u, 1e-6);
      const double err = (J - fd).cwiseAbs().maxCoeff(), scale = J.cwiseAbs().maxCoeff();
      QVERIFY2(scale > 0.0, "Jacobian is identically zero");
      QVERIFY2(
          err <= 1e-6 * scale,
          qPrintable(
              QString("point %1: max |J - FD| = %2, max |J| = %3").arg(p).arg(err).arg(scale)));
    }
  }

  void evaluateAndPredictBatchMatchAHandWrittenForwardPass() {
    const eq::Normalisation norm = someNormalisation(6, 2);
    const eq::ForwardModel f(6, 2, mlp({8, 5}), norm, 5);
    const eq::MlpWeights& w = f.weights();
    const Eigen::MatrixXd u = uniformRows(7, 6, -0.5, 1.5, 8);
    const Eigen::MatrixXd batch = f.predictBatch(u);
    for (int i = 0; i < u.rows(); ++i) {
      Eigen::VectorXd a =
          (u.row(i).transpose() - norm.input_offset).cwiseQuotient(norm.input_scale);
      a = (w.W[0].cast<double>() * a + w.b[0].cast<double>()).cwiseMax(0.0);
      a = (w.W[1].cast<double>() * a + w.b[1].cast<double>()).cwiseMax(0.0);
      a = w.W[2].cast<double>() * a + w.b[2].cast<double>();
      const Eigen::VectorXd expected = norm.output_offset + norm.output_scale.cwiseProduct(a);
      QVERIFY((f.evaluate(u.row(i).transpose()) - expected).norm() <=
              1e-12 * (1 + expected.norm()));
      QVERIFY((batch.row(i).transpose() - expected).norm() <= 1e-12 * (1 + expected.norm()));
    }
  }

  void heInitialisationHasTheRightSpread() {
    const eq::ForwardModel f(6, 2, eq::MlpConfig{}, eq::Normalisation{}, 1);
    const Eigen::MatrixXf& W = f.weights().W[1];  // 300 x 300, fan-in 300
    const double mean = W.cast<double>().mean();
    const double sd = std::sqrt((W.cast<double>().array() - mean).square().mean());
    // 90,000 draws: standard errors are 0.33 % of sd for the mean and 0.24 % for sd
    QVERIFY(std::abs(mean) < 0.02 * std::sqrt(2.0 / 300.0));
    QVERIFY(std::abs(sd / std::sqrt(2.0 / 300.0) - 1.0) < 0.02);
    QVERIFY(f.weights().b[1].isZero(0.0f));
    QCOMPARE(f.forwardMacsPerSample(), 92400LL);
  }

  void oneFullBatchStepFollowsTheExactGradient_data() {
    QTest::addColumn<int>("n");
    QTest::addColumn<bool>("weighted");
    QTest::addColumn<std::string>("kernels");
    for (const std::string& kernels : kernelSets())
      for (int n : {1, 7, 32, 45, 70}) {
        const char* k = kernels.c_str();
        QTest::newRow(qPrintable(QString("n=%1 %2").arg(n).arg(k))) << n << false << kernels;
        if (n == 45)
          QTest::newRow(qPrintable(QString("n=45 weighted %1").arg(k))) << n << true << kernels;
      }
  }
  void oneFullBatchStepFollowsTheExactGradient() {
    // hidden sizes 37 and 9 exercise every register-tile remainder and the narrow-layer path
    QFETCH(int, n);
    QFETCH(bool, weighted);
    QFETCH(std::string, kernels);
    const Eigen::MatrixXd u = uniformRows(n, 6, 0.0, 1.0, 91), x = smoothMap(u);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
    if (weighted) w = uniformRows(n, 1, 0.0, 3.0, 92).col(0);
    eq::ForwardModel f(6, 2, mlp({37, 9}), someNormalisation(6, 2), 15);
    const eq::MlpWeights before = f.weights();
    const eq::MlpWeights g = referenceGradient(f, u, x, w);
    eq::TrainConfig cfg;
    cfg.epochs = 1;
    cfg.batch_size = n;
    cfg.learning_rate = 0.1;
    std::mt19937_64 rng(1);
    withKernels(kernels, [&] { f.train(u, x, cfg, rng, weighted ? &w : nullptr); });
    // (W_before - W_after) / lr is the float32 gradient up to ~ulp(W) / (lr |g|) ~ 1e-6 relative
    // (measured 2e-6); an indexing or padding error would be O(1)
    for (std::size_t l = 0; l < g.W.size(); ++l) {
      const Eigen::MatrixXf stepW = (before.W[l] - f.weights().W[l]) / 0.1f;
      const Eigen::VectorXf stepb = (before.b[l] - f.weights().b[l]) / 0.1f;
      const float scale = std::max(g.W[l].cwiseAbs().maxCoeff(), g.b[l].cwiseAbs().maxCoeff());
      const float err =
          std::max((stepW - g.W[l]).cwiseAbs().maxCoeff(), (stepb - g.b[l]).cwiseAbs().maxCoeff());
      QVERIFY2(
          err <= 1e-4f * scale,
          qPrintable(
              QString("layer %1: max error %2 of max gradient %3").arg(l + 1).arg(err).arg(scale)));
    }
  }

  void everyKernelSetGivesTheSameBits_data() {
    QTest::addColumn<eq::OptimizerKind>("kind");
    QTest::addColumn<bool>("sigmoid");
    QTest::newRow("sgd") << eq::OptimizerKind::Sgd << false;
    QTest::newRow("momentum") << eq::OptimizerKind::Momentum << false;
    QTest::newRow("adam") << eq::OptimizerKind::Adam << false;
    QTest::newRow("adam, sigmoid output, weighted") << eq::OptimizerKind::Adam << true;
  }
  void everyKernelSetGivesTheSameBits() {
    // one arithmetic (mlp_kernels.h): the trained weights and losses are equal to the bit
    QFETCH(eq::OptimizerKind, kind);
    QFETCH(bool, sigmoid);
    const Eigen::MatrixXd u = uniformRows(90, 6, 0.0, 1.0, 93), x = smoothMap(u);
    const Eigen::VectorXd w = uniformRows(90, 1, 0.0, 2.0, 94).col(0);
    eq::TrainConfig cfg;
    cfg.optimizer = kind;
    cfg.learning_rate = kind == eq::OptimizerKind::Adam ? 1e-3 : 0.01;
    cfg.epochs = 3;
    cfg.weight_decay = 1e-3;
    cfg.batch_size = 20;
    const eq::MlpConfig net =
        mlp({300, 45, 9}, sigmoid ? eq::OutputActivation::Sigmoid : eq::OutputActivation::Linear);
    const eq::ForwardModel init(6, 2, net, someNormalisation(6, 2), 16);
    std::vector<eq::MlpWeights> trained;
    std::vector<double> losses;
    const std::vector<std::string> sets = kernelSets();
    for (const std::string& k : sets) {
      eq::ForwardModel f = init;
      std::mt19937_64 rng(2);
      withKernels(
          k, [&] { losses.push_back(f.train(u, x, cfg, rng, sigmoid ? &w : nullptr).final_loss); });
      trained.push_back(f.weights());
    }
    QVERIFY(!sameWeights(trained.front(), init.weights()));
    for (std::size_t i = 1; i < sets.size(); ++i) {
      QVERIFY2(sameWeights(trained[i], trained[0]),
               qPrintable(QString::fromStdString(sets[i] + " and " + sets[0] + " differ")));
      QCOMPARE(losses[i], losses[0]);
    }
  }

  void trainingReducesLossOnASmoothFunction_data() {
    QTest::addColumn<eq::OptimizerKind>("kind");
    QTest::addColumn<double>("lr");
    QTest::newRow("sgd") << eq::OptimizerKind::Sgd << 0.05;
    QTest::newRow("momentum") << eq::OptimizerKind::Momentum << 0.01;
    QTest::newRow("adam") << eq::OptimizerKind::Adam << 1e-3;
  }
  void trainingReducesLossOnASmoothFunction() {
    QFETCH(eq::OptimizerKind, kind);
    QFETCH(double, lr);
    const Eigen::MatrixXd u = uniformRows(400, 6, 0.0, 1.0, 21), x = smoothMap(u);
    eq::ForwardModel f(6, 2, mlp({64, 64}), someNormalisation(6, 2), 2);
    const double mse0 = f.meanSquaredError(u, x);
    eq::TrainConfig cfg;
    cfg.optimizer = kind;
    cfg.learning_rate = lr;
    cfg.epochs = 60;
    std::mt19937_64 rng(4);
    const eq::TrainStats st = f.train(u, x, cfg, rng);
    const double mse1 = f.meanSquaredError(u, x);
    QCOMPARE(st.sample_epochs, 400LL * 60);
    QCOMPARE(st.minibatch_steps, 13LL * 60);
    QVERIFY2(st.final_loss < 0.02 * st.initial_loss,
             qPrintable(QString("loss %1 -> %2").arg(st.initial_loss).arg(st.final_loss)));
    QVERIFY2(mse1 < 0.02 * mse0, qPrintable(QString("mse %1 -> %2").arg(mse0).arg(mse1)));
    // held-out points: the fit generalises
    const Eigen::MatrixXd v = uniformRows(200, 6, 0.0, 1.0, 22);
    QVERIFY(f.meanSquaredError(v, smoothMap(v)) < 0.05 * mse0);
  }

  void modelWithoutHiddenLayersLearnsAnAffineMap() {
    // no hidden layer: phi is affine, so training must recover A and the Jacobian is A
    Eigen::MatrixXd A(2, 3);
    A << 0.5, -1.0, 2.0, 1.5, 0.25, -0.75;
    const eq::LinearMap truth(A, vec({0.1, -0.2}));
    const Eigen::MatrixXd u = uniformRows(200, 3, 0.0, 1.0, 95);
    Eigen::MatrixXd x(200, 2);
    for (int i = 0; i < 200; ++i)
      x.row(i) = truth.evaluate(u.row(i).transpose(), nullptr).transpose();
    eq::ForwardModel f(3, 2, mlp({}), someNormalisation(3, 2), 17);
    eq::TrainConfig cfg;
    cfg.optimizer = eq::OptimizerKind::Adam;
    cfg.learning_rate = 0.01;
    cfg.epochs = 150;
    std::mt19937_64 rng(3);
    f.train(u, x, cfg, rng);
    Eigen::MatrixXd J;
    f.evaluate(vec({0.3, 0.6, 0.9}), &J);
    QVERIFY2((J - A).cwiseAbs().maxCoeff() < 1e-3,
             qPrintable(QString("|J - A| = %1").arg((J - A).cwiseAbs().maxCoeff())));
  }

  void warmStartContinuesFromThePreviousLoss() {
    const Eigen::MatrixXd u = uniformRows(300, 6, 0.0, 1.0, 31), x = smoothMap(u);
    eq::ForwardModel f(6, 2, mlp({64, 64}), someNormalisation(6, 2), 3);
    eq::TrainConfig cfg;
    cfg.optimizer = eq::OptimizerKind::Momentum;
    std::mt19937_64 rng(5);
    const eq::TrainStats first = f.train(u, x, cfg, rng);
    const eq::TrainStats second = f.train(u, x, cfg, rng);
    QVERIFY(first.final_loss < 0.1 * first.initial_loss);
    QVERIFY2(second.initial_loss < 1.5 * first.final_loss,
             qPrintable(QString("second call starts at %1, first ended at %2")
                            .arg(second.initial_loss)
                            .arg(first.final_loss)));
    QVERIFY(second.final_loss < first.final_loss);
  }

  void twoCallsEqualOneCallWithTheOptimiserStateKept_data() {
    QTest::addColumn<eq::OptimizerKind>("kind");
    QTest::newRow("momentum") << eq::OptimizerKind::Momentum;
    QTest::newRow("adam") << eq::OptimizerKind::Adam;
  }
  void twoCallsEqualOneCallWithTheOptimiserStateKept() {
    QFETCH(eq::OptimizerKind, kind);
    const Eigen::MatrixXd u = uniformRows(100, 6, 0.0, 1.0, 41), x = smoothMap(u);
    eq::ForwardModel once(6, 2, mlp({16, 16}), eq::Normalisation{}, 6), twice = once;
    eq::TrainConfig cfg;
    cfg.optimizer = kind;
    cfg.learning_rate = kind == eq::OptimizerKind::Adam ? 1e-3 : 0.01;
    cfg.epochs = 10;
    std::mt19937_64 rng_a(9), rng_b(9);
    twice.train(u, x, cfg, rng_a);
    twice.train(u, x, cfg, rng_a);
    cfg.epochs = 20;
    once.train(u, x, cfg, rng_b);
    QVERIFY(sameWeights(once.weights(), twice.weights()));
    // dropping the state (setWeights) makes the second call differ
    eq::ForwardModel reset(6, 2, mlp({16, 16}), eq::Normalisation{}, 6);
    std::mt19937_64 rng_c(9);
    cfg.epochs = 10;
    reset.train(u, x, cfg, rng_c);
    reset.setWeights(eq::MlpWeights(reset.weights()));
    reset.train(u, x, cfg, rng_c);
    QVERIFY(!sameWeights(once.weights(), reset.weights()));
  }

  void sameSeedAndDataGiveBitIdenticalWeights() {
    const Eigen::MatrixXd u = uniformRows(150, 6, 0.0, 1.0, 51), x = smoothMap(u);
    auto run = [&](std::uint64_t init_seed, std::uint64_t shuffle_seed) {
      eq::ForwardModel f(6, 2, eq::MlpConfig{}, someNormalisation(6, 2), init_seed);
      std::mt19937_64 rng(shuffle_seed);
      eq::TrainConfig cfg;
      cfg.epochs = 3;
      f.train(u, x, cfg, rng);
      return f.weights();
    };
    const eq::MlpWeights a = run(7, 8), b = run(7, 8);
    QVERIFY(sameWeights(a, b));
    QVERIFY(!sameWeights(a, run(70, 8)));  // other init
    QVERIFY(!sameWeights(a, run(7, 80)));  // other shuffles
    // reinitialise(seed) is a fresh model with that seed
    eq::ForwardModel f(6, 2, eq::MlpConfig{}, someNormalisation(6, 2), 99);
    f.reinitialise(7);
    QVERIFY(
        sameWeights(f.weights(),
                    eq::ForwardModel(6, 2, eq::MlpConfig{}, someNormalisation(6, 2), 7).weights()));
  }

  void twoThreadsGiveTheSameBitsAsOne_data() {
    QTest::addColumn<eq::OptimizerKind>("kind");
    QTest::addColumn<int>("batch");
    QTest::newRow("sgd, batch 32") << eq::OptimizerKind::Sgd << 32;
    QTest::newRow("momentum, batch 50 (two chunks)") << eq::OptimizerKind::Momentum << 50;
    QTest::newRow("adam, batch 17") << eq::OptimizerKind::Adam << 17;
  }
  void twoThreadsGiveTheSameBitsAsOne() {
    // each thread owns a block of rows of each layer and the blocks' sums are added in the same
    // order by one thread or two: results must be equal to the bit, for every kernel set and for
    // widths that do not split evenly (70 and 40 against tiles of 12 and 16)
    QFETCH(eq::OptimizerKind, kind);
    QFETCH(int, batch);
    const Eigen::MatrixXd u = uniformRows(130, 6, 0.0, 1.0, 61), x = smoothMap(u);
    const eq::MlpConfig net = mlp({70, 40});
    if (std::thread::hardware_concurrency() < 2) QSKIP("one core: train() stays on one thread");
    eq::TrainConfig cfg;
    cfg.optimizer = kind;
    cfg.learning_rate = kind == eq::OptimizerKind::Adam ? 1e-3 : 0.01;
    cfg.weight_decay = 1e-4;
    cfg.epochs = 4;
    cfg.batch_size = batch;
    std::vector<int> used;
    auto run = [&](int threads) -> eq::MlpWeights {
      eq::ForwardModel f(6, 2, net, someNormalisation(6, 2), 12);
      std::mt19937_64 rng(3);
      cfg.threads = threads;
      used.push_back(f.train(u, x, cfg, rng).threads);
      return f.weights();
    };
    for (const std::string& k : kernelSets()) {
      used.clear();
      eq::MlpWeights one, two;
      withKernels(k, [&] { one = run(1), two = run(2); });
      QCOMPARE(used, (std::vector<int>{1, 2}));
      QVERIFY2(sameWeights(one, two), k.c_str());
    }
    const eq::MlpWeights one = run(1);
    QVERIFY(!sameWeights(one, eq::ForwardModel(6, 2, net, someNormalisation(6, 2), 12).weights()));
  }

  void normalisationFromBoundsMapsTheBoxToPlusMinusOne() {
    const eq::Normalisation n = eq::normalisationFromBounds(vec({0, -1}), vec({1, 3}),
                                                            vec({-0.5, 0, 2}), vec({0.5, 0.2, 4}));
    QVERIFY(n.input_offset == vec({0.5, 1.0}));
    QVERIFY(n.input_scale == vec({0.5, 2.0}));
    QVERIFY(n.output_offset == vec({0.0, 0.1, 3.0}));
    QVERIFY(n.output_scale == vec({0.5, 0.1, 1.0}));
    QVERIFY_EXCEPTION_THROWN(
        eq::normalisationFromBounds(vec({0, 1}), vec({1, 1}), vec({0, 0}), vec({1, 1})),
        std::invalid_argument);
    // identity by default: empty vectors
    const eq::ForwardModel f(2, 3, mlp({}), eq::Normalisation{}, 1);
    QVERIFY(f.normalisation().input_scale == vec({1, 1}));
    QVERIFY(f.normalisation().output_offset == vec({0, 0, 0}));
  }

  void sigmoidOutputStaysInTheUnitInterval() {
    // an inverse model x (2-D) -> u in [0,1]^6, targets touching 0 and 1
    const Eigen::MatrixXd x = uniformRows(200, 2, -1.0, 1.0, 61);
    Eigen::MatrixXd u =
        (0.5 + 0.7 * x.col(0).array().sin()).cwiseMax(0.0).cwiseMin(1.0).matrix().replicate(1, 6);
    u.col(1) = 1.0 - u.col(0).array();
    eq::ForwardModel inv(2, 6, mlp({32, 32}, eq::OutputActivation::Sigmoid), eq::Normalisation{},
                         4);
    eq::TrainConfig cfg;
    cfg.optimizer = eq::OptimizerKind::Adam;
    cfg.learning_rate = 3e-3;
    cfg.epochs = 40;
    std::mt19937_64 rng(1);
    const eq::TrainStats st = inv.train(x, u, cfg, rng);
    QVERIFY(st.final_loss < 0.2 * st.initial_loss);
    const Eigen::MatrixXd p = inv.predictBatch(uniformRows(500, 2, -3.0, 3.0, 62));
    QVERIFY(p.allFinite());
    QVERIFY2(p.minCoeff() > 0.0 && p.maxCoeff() < 1.0,
             qPrintable(QString("range [%1, %2]").arg(p.minCoeff()).arg(p.maxCoeff())));
  }

  void zeroWeightSampleDoesNotInfluenceTraining() {
    const Eigen::MatrixXd u = uniformRows(70, 6, 0.0, 1.0, 71);
    Eigen::MatrixXd x = smoothMap(u);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(70);
    w[13] = 0.0;
    w[40] = 2.5;
    auto run = [&](const Eigen::MatrixXd& targets, const Eigen::VectorXd& weights) {
      eq::ForwardModel f(6, 2, mlp({32, 32}), someNormalisation(6, 2), 12);
      std::mt19937_64 rng(13);
      eq::TrainConfig cfg;
      cfg.epochs = 5;
      const eq::TrainStats st = f.train(u, targets, cfg, rng, &weights);
      return std::make_pair(f.weights(), st.final_loss);
    };
    const auto base = run(x, w);
    Eigen::MatrixXd outlier = x;
    outlier.row(13) << 1e3, -1e3;  // an absurd target on the zero-weight sample
    const auto moved = run(outlier, w);
    QVERIFY(sameWeights(base.first, moved.first));
    QCOMPARE(base.second, moved.second);
    w[13] = 1.0;  // with weight it does matter
    QVERIFY(!sameWeights(base.first, run(outlier, w).first));
  }

  void setWeightsChecksShapesAndNamesTheLayer() {
    eq::ForwardModel f(6, 2, eq::MlpConfig{}, eq::Normalisation{}, 1);
    eq::MlpWeights w = f.weights();
    w.W[1].resize(300, 299);
    try {
      f.setWeights(w);
      QFAIL("no exception for a 300x299 layer-2 matrix");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains("layer 2"), e.what());
      QVERIFY2(QString(e.what()).contains("300x300"), e.what());
    }
    w = f.weights();
    w.b[2].resize(3);
    QVERIFY_EXCEPTION_THROWN(f.setWeights(w), std::invalid_argument);
    w = f.weights();
    w.W.pop_back();
    QVERIFY_EXCEPTION_THROWN(f.setWeights(w), std::invalid_argument);
    // a valid replacement takes effect in evaluate
    w = f.weights();
    w.b[2] << 1.0f, -2.0f;
    w.W[2].setZero();
    f.setWeights(w);
    QVERIFY(f.evaluate(Eigen::VectorXd::Constant(6, 0.3)) == vec({1, -2}));
  }

  void trainingLeavesDenormalArithmeticOn() {
    // train() flushes denormals while it runs (speed) and must restore the caller's mode
    const Eigen::MatrixXd u = uniformRows(40, 6, 0.0, 1.0, 97), x = smoothMap(u);
    eq::ForwardModel f(6, 2, mlp({8}), {}, 1);
    eq::TrainConfig cfg;
    cfg.optimizer = eq::OptimizerKind::Adam;
    std::mt19937_64 rng(1);
    f.train(u, x, cfg, rng);
    volatile float tiny = 1e-37f;
    tiny = tiny * 0.01f;
    QCOMPARE(std::fpclassify(tiny), FP_SUBNORMAL);
  }

  void badSizesAreRejected() {
    QVERIFY_EXCEPTION_THROWN(eq::ForwardModel(0, 2, eq::MlpConfig{}, {}, 1), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(eq::ForwardModel(6, 2, mlp({300, 0}), {}, 1), std::invalid_argument);
    eq::Normalisation bad = someNormalisation(6, 2);
    bad.input_scale[2] = 0.0;
    QVERIFY_EXCEPTION_THROWN(eq::ForwardModel(6, 2, eq::MlpConfig{}, bad, 1),
                             std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(eq::ForwardModel(6, 2, eq::MlpConfig{}, someNormalisation(5, 2), 1),
                             std::invalid_argument);
    eq::ForwardModel f(6, 2, mlp({4}), {}, 1);
    QVERIFY_EXCEPTION_THROWN(f.evaluate(Eigen::VectorXd::Zero(5)), std::invalid_argument);
    std::mt19937_64 rng(1);
    const Eigen::MatrixXd u = Eigen::MatrixXd::Zero(4, 6);
    QVERIFY_EXCEPTION_THROWN(f.train(u, Eigen::MatrixXd::Zero(3, 2), {}, rng),
                             std::invalid_argument);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(4);
    QVERIFY_EXCEPTION_THROWN(f.train(u, Eigen::MatrixXd::Zero(4, 2), {}, rng, &zero),
                             std::invalid_argument);
    const eq::TrainStats none = f.train(Eigen::MatrixXd(0, 6), Eigen::MatrixXd(0, 2), {}, rng);
    QCOMPARE(none.minibatch_steps, 0LL);
  }

  void copyIsDeep() {
    const Eigen::MatrixXd u = uniformRows(64, 6, 0.0, 1.0, 81), x = smoothMap(u);
    eq::ForwardModel original(6, 2, mlp({16, 16}), someNormalisation(6, 2), 14);
    eq::TrainConfig cfg;
    cfg.optimizer = eq::OptimizerKind::Momentum;
    std::mt19937_64 rng(2);
    original.train(u, x, cfg, rng);
    const eq::MlpWeights before = original.weights();
    const Eigen::VectorXd probe = Eigen::VectorXd::Constant(6, 0.4);
    const Eigen::VectorXd y_before = original.evaluate(probe);
    eq::ForwardModel copy(original);
    eq::ForwardModel assigned(6, 2, mlp({3}), {}, 1);
    assigned = original;
    QVERIFY(sameWeights(copy.weights(), before));
    std::mt19937_64 rng_copy(3), rng_assigned(3);
    copy.train(u, x, cfg, rng_copy);
    assigned.train(u, x, cfg, rng_assigned);
    QVERIFY(sameWeights(original.weights(), before));
    QVERIFY(original.evaluate(probe) == y_before);
    QVERIFY(!sameWeights(copy.weights(), before));
    QVERIFY(sameWeights(copy.weights(), assigned.weights()));  // optimiser state copied too
    eq::ForwardModel moved(std::move(copy));
    QVERIFY(sameWeights(moved.weights(), assigned.weights()));
  }
};

QTEST_GUILESS_MAIN(TestForwardModel)
#include "test_forward_model.moc"
