// Tests for core/learn/baselines and core/learn/inverse_model: each baseline on a small problem
// whose answer is known (distal teacher inverts an invertible map, eq. 13's weighting biases a
// redundant map towards its low-stimulation branch, uniform babbling fills the box), and every
// method learning a redundant linear plant inside the babbler's loop.
#include <QtTest>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/eval/evaluation.h"
#include "core/learn/baselines.h"
#include "core/learn/inverse_model.h"
#include "tests/support/linear_plant.h"

using namespace eq;

namespace {

using eq_test::LinearPlant;

/// Two antagonist pairs: x moves with u1 - u2 and u3 - u4 (co-contraction is the nullspace).
LinearPlant antagonistPlant() {
  Eigen::MatrixXd A(2, 4);
  A << 0.20, -0.20, 0.02, -0.02,  //
      0.03, -0.03, 0.15, -0.15;
  return LinearPlant(A, Eigen::Vector2d(0.5, 0.0));
}

BabblingConfig linearConfig(int samples) {
  BabblingConfig c;
  c.samples = samples;
  c.policy.u0 = Eigen::Vector4d(0.4, 0.35, 0.4, 0.35);
  c.policy.lambda = 1.0;
  c.noise.schedule_full_until = 30;
  c.noise.schedule_zero_at = 80;
  c.targets.targets_per_pass = 80;
  c.targets.rays = 8;
  c.targets.step_m = 0.008;
  c.model.mlp.hidden_sizes = {32, 32};
  c.model.training.optimizer = OptimizerKind::Adam;
  c.model.training.learning_rate = 3e-3;
  c.settle.hold_time_s = 0.01;
  c.settle.sample_interval_s = 0.005;
  c.seed = 5;
  return c;
}

/// A ForwardModel seen only through DifferentiableMap: trainDistal then takes the row-by-row
/// path (float64 Jacobians, ForwardModel::train per minibatch), the reference of the fused one.
class OpaqueMap final : public DifferentiableMap {
 public:
  explicit OpaqueMap(const ForwardModel& f) : f_(f) {}
  int inputDim() const override { return f_.inputDim(); }
  int outputDim() const override { return f_.outputDim(); }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* J) const override {
    return f_.evaluate(u, J);
  }

 private:
  const ForwardModel& f_;
};

/// A trained-looking 6-64-64-2 forward model (random weights from a seed) and hand positions
/// around its outputs, for the distal tests.
ForwardModel distalPhi() {
  Normalisation norm;
  norm.input_offset = Eigen::VectorXd::Constant(6, 0.5);
  norm.input_scale = Eigen::VectorXd::Constant(6, 0.5);
  norm.output_offset = Eigen::Vector2d(0.5, 0.0);
  norm.output_scale = Eigen::Vector2d(0.1, 0.1);
  MlpConfig cfg;
  cfg.hidden_sizes = {64, 64};
  return ForwardModel(6, 2, cfg, norm, 21);
}

Eigen::MatrixXd handPositions(int n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd X(n, 2);
  for (int i = 0; i < n; ++i) X.row(i) << 0.5 + 0.05 * rng.normal(), 0.05 * rng.normal();
  return X;
}

InverseModel distalPi() {
  return InverseModel(Eigen::Vector2d(0.5, 0.0), 0.1, Eigen::VectorXd::Zero(6),
                      Eigen::VectorXd::Ones(6), {64, 64}, 8);
}

bool sameWeights(const MlpWeights& a, const MlpWeights& b) {
  for (size_t l = 0; l < a.W.size(); ++l)
    if (std::memcmp(a.W[l].data(), b.W[l].data(), sizeof(float) * a.W[l].size()) != 0 ||
        std::memcmp(a.b[l].data(), b.b[l].data(), sizeof(float) * a.b[l].size()) != 0)
      return false;
  return true;
}

}  // namespace

class TestBaselines : public QObject {
  Q_OBJECT
 private slots:
  void residualGradientsMatchTheJacobian() {
    // batched float32 pass through a ForwardModel vs its exact float64 Jacobian, and a LinearMap
    Normalisation norm;
    norm.input_offset = Eigen::VectorXd::Constant(6, 0.5);
    norm.input_scale = Eigen::VectorXd::Constant(6, 0.5);
    norm.output_offset = Eigen::Vector2d(0.5, 0.0);
    norm.output_scale = Eigen::Vector2d(0.1, 0.1);
    MlpConfig cfg;
    cfg.hidden_sizes = {24, 24};
    const ForwardModel phi(6, 2, cfg, norm, 9);
    Rng rng(4);
    Eigen::MatrixXd U(5, 6), X(5, 2);
    for (int i = 0; i < U.size(); ++i) U.data()[i] = rng.uniform01();
    for (int i = 0; i < X.rows(); ++i) X.row(i) << 0.5 + 0.1 * rng.normal(), 0.1 * rng.normal();
    const Eigen::Vector2d w(100.0, 50.0);
    Eigen::MatrixXd R;
    const Eigen::MatrixXd G = residualGradients(phi, U, X, w, &R);
    for (int i = 0; i < U.rows(); ++i) {
      Eigen::MatrixXd J;
      const Eigen::VectorXd r = phi.evaluate(U.row(i).transpose(), &J) - X.row(i).transpose();
      QVERIFY((R.row(i).transpose() - r).norm() < 1e-5);
      const Eigen::VectorXd g = J.transpose() * w.cwiseProduct(r);
      QVERIFY2((G.row(i).transpose() - g).norm() < 1e-4 * (1.0 + g.norm()),
               qPrintable(QString("row %1: %2 vs %3").arg(i).arg(G.row(i).norm()).arg(g.norm())));
    }
    const LinearMap lin(Eigen::MatrixXd::Identity(2, 6), Eigen::Vector2d::Zero());
    const Eigen::MatrixXd GL = residualGradients(lin, U, X, w);
    QVERIFY((GL.row(0).head(2).transpose() -
             w.cwiseProduct(U.row(0).head(2).transpose() - X.row(0).transpose()))
                .norm() < 1e-12);
  }

  void distalTeacherInvertsAKnownInvertibleMap() {
    // phi(u) = A u + b, A invertible: phi(pi(x)) = x has the unique answer A^-1 (x - b)
    Eigen::Matrix2d A;
    A << 0.30, -0.10,  //
        0.05, 0.25;
    const Eigen::Vector2d b(0.35, -0.08);
    const LinearMap phi(A, b);
    InverseModel pi(A * Eigen::Vector2d(0.5, 0.5) + b, 0.1, Eigen::Vector2d::Zero(),
                    Eigen::Vector2d::Ones(), {64, 64}, 3);
    Eigen::MatrixXd X(121, 2);
    for (int i = 0; i < 11; ++i)
      for (int j = 0; j < 11; ++j)
        X.row(11 * i + j) = (A * Eigen::Vector2d(0.15 + 0.07 * i, 0.15 + 0.07 * j) + b).transpose();
    TrainConfig cfg;
    cfg.epochs = 2000;
    cfg.optimizer = OptimizerKind::Adam;
    cfg.learning_rate = 1e-3;
    std::mt19937_64 rng(1);
    const TrainStats s = pi.trainDistal(phi, X, cfg, rng, Eigen::Vector2d(0.1, 0.1));
    qInfo("distal loss %.3g -> %.3g", s.initial_loss, s.final_loss);
    QVERIFY(s.final_loss < 1e-3 * s.initial_loss);
    double worst_u = 0.0, worst_x_mm = 0.0;
    for (double a : {0.2, 0.43, 0.61, 0.8})
      for (double c : {0.22, 0.5, 0.77}) {
        const Eigen::Vector2d u_true(a, c);
        const Eigen::Vector2d x = A * u_true + b;
        const Eigen::VectorXd u = pi.evaluate(x);
        worst_u = std::max(worst_u, (u - u_true).norm());
        worst_x_mm = std::max(worst_x_mm, 1e3 * (phi.evaluate(u, nullptr) - x).norm());
      }
    qInfo("distal teacher: worst |pi(x) - A^-1(x - b)| = %.4f, worst |phi(pi(x)) - x| = %.2f mm",
          worst_u, worst_x_mm);
    QVERIFY(worst_u < 0.015);
    QVERIFY(worst_x_mm < 3.0);
  }

  void fusedDistalStepFollowsTheRowByRowGradient() {
    // the same minibatches through the fused float32 step and the float64 Jacobian path: one
    // epoch of SGD from the same weights must give the same weights up to float rounding
    const ForwardModel phi = distalPhi();
    const OpaqueMap opaque(phi);
    const Eigen::MatrixXd X = handPositions(75, 3);  // 2 full minibatches and a short one
    TrainConfig cfg;
    cfg.epochs = 1;
    cfg.learning_rate = 0.05;
    cfg.threads = 1;
    InverseModel fused = distalPi(), reference = distalPi();
    std::mt19937_64 rng_a(11), rng_b(11);
    const Eigen::Vector2d x_scale(0.1, 0.1);  // phi's output scale, the fused path's default
    const TrainStats a = fused.trainDistal(phi, X, cfg, rng_a);
    const TrainStats b = reference.trainDistal(opaque, X, cfg, rng_b, x_scale);
    QCOMPARE(a.minibatch_steps, 3LL);
    QCOMPARE(b.minibatch_steps, 3LL);
    QVERIFY2(rng_a() == rng_b(), "the two paths drew different amounts from rng");
    QVERIFY2(std::abs(a.final_loss - b.final_loss) < 1e-5 * b.final_loss,
             qPrintable(QString("loss %1 vs %2").arg(a.final_loss).arg(b.final_loss)));
    const InverseModel untrained = distalPi();
    const MlpWeights& w0 = untrained.network().weights();
    const MlpWeights& wa = fused.network().weights();
    const MlpWeights& wb = reference.network().weights();
    double moved = 0.0, differ = 0.0;
    for (size_t l = 0; l < wa.W.size(); ++l) {
      moved = std::max(moved, double((wb.W[l] - w0.W[l]).cwiseAbs().maxCoeff()));
      differ = std::max(differ, double((wa.W[l] - wb.W[l]).cwiseAbs().maxCoeff()));
    }
    qInfo("one distal epoch: weights moved up to %.3g, fused vs row by row differ by %.3g", moved,
          differ);
    QVERIFY(moved > 1e-4);
    QVERIFY(differ < 1e-3 * moved);
  }

  void distalAndWeightedGiveTheSameBitsWithEveryKernelSetAndTeamSize() {
    const ForwardModel phi = distalPhi();
    const Eigen::MatrixXd X = handPositions(100, 4);
    Eigen::MatrixXd U(100, 6);
    Rng r(6);
    for (int i = 0; i < U.size(); ++i) U.data()[i] = r.uniform01();
    TrainConfig cfg;
    cfg.epochs = 3;
    cfg.optimizer = OptimizerKind::Adam;
    cfg.learning_rate = 1e-3;
    const QByteArray saved = qgetenv("EQ_LEARN_KERNELS");
    MlpWeights ref_distal, ref_weighted;
    bool first = true;
    for (const std::string& set : ForwardModel::availableTrainingKernels())
      for (int threads : {1, 2}) {
        qputenv("EQ_LEARN_KERNELS", set.c_str());
        cfg.threads = threads;
        InverseModel d = distalPi(), w = distalPi();
        std::mt19937_64 rng_d(1), rng_w(1);
        const TrainStats sd = d.trainDistal(phi, X, cfg, rng_d);
        w.trainWeighted(X, U, cfg, rng_w);
        QCOMPARE(sd.threads, std::thread::hardware_concurrency() >= 2 ? threads : 1);
        if (first) {
          ref_distal = d.network().weights();
          ref_weighted = w.network().weights();
          first = false;
          continue;
        }
        QVERIFY2(sameWeights(d.network().weights(), ref_distal),
                 qPrintable(QString("distal: %1, %2 threads").arg(set.c_str()).arg(threads)));
        QVERIFY2(sameWeights(w.network().weights(), ref_weighted),
                 qPrintable(QString("weighted: %1, %2 threads").arg(set.c_str()).arg(threads)));
        qInfo("%s, %d thread(s): same bits", set.c_str(), threads);
      }
    if (saved.isEmpty())
      qunsetenv("EQ_LEARN_KERNELS");
    else
      qputenv("EQ_LEARN_KERNELS", saved);
  }

  void weightingOfEq13FavoursTheLowStimulationBranch() {
    // x = u1 - u2: each x was reached on a low branch u = (x, 0) and a high one (x + c, c)
    const double c = 0.6;
    Eigen::MatrixXd X(82, 1), U(82, 2);
    for (int i = 0; i < 41; ++i) {
      const double x = 0.1 + 0.01 * i;
      X(2 * i, 0) = X(2 * i + 1, 0) = x;
      U.row(2 * i) << x, 0.0;
      U.row(2 * i + 1) << x + c, c;
    }
    TrainConfig cfg;
    cfg.epochs = 600;
    cfg.optimizer = OptimizerKind::Adam;
    cfg.learning_rate = 2e-3;
    auto trained = [&](bool weighted) {
      InverseModel pi(Eigen::VectorXd::Constant(1, 0.3), 0.2, Eigen::Vector2d::Zero(),
                      Eigen::Vector2d::Ones(), {32, 32}, 7);
      std::mt19937_64 rng(2);
      const Eigen::VectorXd ones = Eigen::VectorXd::Ones(82);
      pi.trainWeighted(X, U, cfg, rng, weighted ? nullptr : &ones);
      return pi;
    };
    const InverseModel weighted = trained(true), plain = trained(false);
    for (double x : {0.15, 0.3, 0.45}) {
      // eq. 13's minimiser at x is the weighted mean of the two branches
      const double w_low = std::exp(-x * x), w_high = std::exp(-(x + c) * (x + c) - c * c);
      const double cc_expected = w_high * c / (w_low + w_high);
      const Eigen::VectorXd uw = weighted.evaluate(Eigen::VectorXd::Constant(1, x));
      const Eigen::VectorXd up = plain.evaluate(Eigen::VectorXd::Constant(1, x));
      qInfo("x = %.2f: co-contraction weighted %.3f (eq. 13 optimum %.3f), unweighted %.3f (0.300)",
            x, uw[1], cc_expected, up[1]);
      QVERIFY(std::abs(uw[1] - cc_expected) < 0.03);
      QVERIFY(std::abs(up[1] - 0.5 * c) < 0.03);
      QVERIFY(uw[1] < 0.5 * c - 0.1);               // much nearer the low branch than the high one
      QVERIFY(std::abs(uw[0] - uw[1] - x) < 0.03);  // still reaches x
      QVERIFY(uw.sum() < up.sum() - 0.15);          // less stimulation than plain regression
    }
    const Eigen::VectorXd w = lowStimulationWeights(U.topRows(2));
    QCOMPARE(w[0], std::exp(-0.01));
    QCOMPARE(w[1], std::exp(-(0.7 * 0.7 + 0.36)));
  }

  void uniformBabblingFillsTheBoxWithoutNoise() {
    LinearPlant plant = antagonistPlant();
    MethodLearner learner(plant, linearConfig(401), Method::UniformBabbling);
    QVERIFY(learner.initialise());
    learner.babbler().run(1000);
    const Dataset& d = learner.babbler().dataset();
    QCOMPARE(int(d.samples.size()), 401);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(4), sq = Eigen::VectorXd::Zero(4);
    for (size_t i = 1; i < d.samples.size(); ++i) {
      const Sample& s = d.samples[i];
      QCOMPARE(s.u, s.u_policy);  // no exploration noise on top
      QVERIFY(!s.noisy);
      QVERIFY(s.u.minCoeff() >= 0.0 && s.u.maxCoeff() <= 1.0);
      sum += s.u;
      sq += s.u.cwiseProduct(s.u);
    }
    const double n = 400.0;
    for (int k = 0; k < 4; ++k) {
      const double mean = sum[k] / n, var = sq[k] / n - mean * mean;
      QVERIFY2(std::abs(mean - 0.5) < 0.05, qPrintable(QString::number(mean)));
      QVERIFY2(std::abs(var - 1.0 / 12) < 0.015, qPrintable(QString::number(var)));
    }
  }

  void methodConfigsApplyTheAblations() {
    const BabblingConfig base = linearConfig(10);
    QCOMPARE(methodConfig(base, Method::Lambda0).policy.lambda, 0.0);
    QCOMPARE(methodConfig(base, Method::Ours).policy.lambda, 1.0);
    const BabblingConfig quiet = methodConfig(base, Method::NoNoise);
    QCOMPARE(quiet.noise.sigma1, 0.0);
    QCOMPARE(quiet.noise.sigma2, 0.0);
    QCOMPARE(parseMethod("distal"), Method::DistalTeacher);
    QCOMPARE(parseMethod("distal_reached"), Method::DistalReachedOnly);
    bool threw = false;
    try {
      parseMethod("dstal");
    } catch (const std::invalid_argument& e) {
      threw = QString(e.what()).contains(
          "known: ours, distal, distal_reached, weighted, uniform, lambda0");
    }
    QVERIFY(threw);
  }

  void everyMethodLearnsARedundantLinearPlantInsideTheLoop_data() {
    QTest::addColumn<QString>("method");
    QTest::addColumn<double>("max_error_mm");
    QTest::newRow("ours") << "ours" << 2.5;
    QTest::newRow("lambda0") << "lambda0" << 6.0;
    QTest::newRow("distal") << "distal" << 3.0;
    QTest::newRow("weighted") << "weighted" << 8.0;
  }
  void everyMethodLearnsARedundantLinearPlantInsideTheLoop() {
    QFETCH(QString, method);
    QFETCH(double, max_error_mm);
    LinearPlant plant = antagonistPlant();
    MethodLearner learner(plant, linearConfig(240), parseMethod(method.toStdString()));
    QVERIFY(learner.initialise());
    const TargetList grid = evaluationGrid(learner.babbler().x0(), 0.03, 0.03, 4, 4);
    const PolicyFn pi = [&](const Eigen::Vector2d& x) { return learner.policy(x); };
    const SettleOptions settle = learner.config().settle;
    const GridEvaluation before = evaluateGrid(plant, pi, grid, settle, false, 1);
    learner.babbler().run(1000);
    const GridEvaluation after = evaluateGrid(plant, pi, grid, settle, false, 1);
    qInfo("%s: grid error %.2f -> %.2f mm, mean u %.3f, %d of 16 with a zero component",
          qPrintable(method), before.summary.mean_error_mm, after.summary.mean_error_mm,
          after.summary.mean_stimulation, after.summary.zero_component_count);
    QVERIFY(after.summary.mean_error_mm < max_error_mm);
    QVERIFY(after.summary.mean_error_mm < 0.3 * before.summary.mean_error_mm);
    // lambda = 0 drives antagonists to zero (paper Sec. V-A.2); lambda = 1 keeps co-contraction
    if (method == "lambda0") QVERIFY(after.summary.zero_component_count >= 12);
    if (method == "ours") QCOMPARE(after.summary.zero_component_count, 0);
    QCOMPARE(learner.inverseModel() != nullptr, method == "distal" || method == "weighted");
  }
};

QTEST_GUILESS_MAIN(TestBaselines)
#include "test_baselines.moc"
