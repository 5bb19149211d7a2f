// Tests for core/learn/babbler on the real human arm (fast project variant): learning works end to
// end, failed samples are excluded, and runs are reproducible bit for bit.
#include <QtTest>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"
#include "core/plant/human_arm_plant.h"
#include "core/project/project.h"

using namespace eq;

namespace {
Project fastProject() { return loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json"); }
TargetList gridOf(const Project& p, const Babbler& b) {
  return projectEvaluationGrid(p.evaluation, b.x0(), b.trainingTargets());
}
}  // namespace

class TestBabbler : public QObject {
  Q_OBJECT
 private slots:
  void babblingLearnsToReachFarBetterThanUntrained() {
    const Project p = fastProject();
    HumanArmPlant arm(p.human_arm);
    Babbler b(arm, p.babbling);
    QVERIFY(b.initialise());
    // the model trained on the single u0 sample: the policy cannot tell targets apart
    const GridEvaluation before =
        evaluateGrid(arm, b.model(), p.babbling.policy, gridOf(p, b), p.babbling.settle, false, 3);
    b.run(p.babbling.samples);
    QCOMPARE(int(b.dataset().samples.size()), p.babbling.samples);
    const GridEvaluation after =
        evaluateGrid(arm, b.model(), p.babbling.policy, gridOf(p, b), p.babbling.settle, false, 3);
    qInfo("grid error untrained %.2f mm, after %d samples %.2f +- %.2f mm",
          before.summary.mean_error_mm, p.babbling.samples, after.summary.mean_error_mm,
          after.summary.sd_error_mm);
    QCOMPARE(after.summary.failed, 0);
    QVERIFY(after.summary.mean_error_mm < 0.25 * before.summary.mean_error_mm);
    QVERIFY(after.summary.mean_error_mm < 10.0);
  }

  void sameSeedGivesBitIdenticalDatasetAndWeights() {
    Project p = fastProject();
    p.babbling.samples = 25;
    auto runOnce = [&](Dataset* d, MlpWeights* w) {
      HumanArmPlant arm(p.human_arm);
      Babbler b(arm, p.babbling);
      QVERIFY(b.initialise());
      b.run(100);
      *d = b.dataset();
      *w = b.model().weights();
    };
    Dataset d1, d2;
    MlpWeights w1, w2;
    runOnce(&d1, &w1);
    runOnce(&d2, &w2);
    QCOMPARE(d1.samples.size(), d2.samples.size());
    for (size_t i = 0; i < d1.samples.size(); ++i) {
      QCOMPARE(d1.samples[i].u, d2.samples[i].u);
      QCOMPARE(d1.samples[i].x, d2.samples[i].x);
    }
    for (size_t l = 0; l < w1.W.size(); ++l) QCOMPARE(w1.W[l], w2.W[l]);
    // a different seed explores differently
    p.babbling.seed = p.seed = 2;
    Dataset d3;
    MlpWeights w3;
    runOnce(&d3, &w3);
    QVERIFY(d3.samples[5].u != d1.samples[5].u);
  }

  void theLearningRateScheduleFollowsTheDatasetSize() {
    // a schedule that freezes training from 8 samples on: later steps must leave the weights
    // (almost) where they are, while the constant rate keeps moving them
    Project p = fastProject();
    p.babbling.samples = 12;
    auto weightChangeOfLastStep = [&](double final_lr) {
      Project q = p;
      q.babbling.model.training.decay_from_samples = 6;
      q.babbling.model.training.decay_until_samples = 8;
      q.babbling.model.training.final_learning_rate = final_lr;
      HumanArmPlant arm(q.human_arm);
      Babbler b(arm, q.babbling);
      if (!b.initialise()) return -1.0;
      b.run(10);
      const MlpWeights before = b.model().weights();
      b.step();
      return double((b.model().weights().W[1] - before.W[1]).cwiseAbs().maxCoeff());
    };
    const double constant = weightChangeOfLastStep(0.0);
    const double frozen = weightChangeOfLastStep(1e-9 * p.babbling.model.training.learning_rate);
    qInfo("last-step weight change: constant rate %.3g, decayed to 1e-9 of it %.3g", constant,
          frozen);
    QVERIFY(constant > 1e-5);
    QVERIFY(frozen < 1e-6 * constant);
    TrainConfig c;
    c.learning_rate = 4e-3;
    c.final_learning_rate = 1e-3;
    c.decay_from_samples = 100;
    c.decay_until_samples = 300;
    QCOMPARE(learningRateAt(c, 50), 4e-3);
    QCOMPARE(learningRateAt(c, 100), 4e-3);
    QVERIFY(std::abs(learningRateAt(c, 200) - 2e-3) < 1e-15);  // geometric midpoint
    QCOMPARE(learningRateAt(c, 300), 1e-3);
    QCOMPARE(learningRateAt(c, 5000), 1e-3);
    c.final_learning_rate = 0.0;  // off
    QCOMPARE(learningRateAt(c, 5000), 4e-3);
  }

  void unsettledSampleIsMarkedAndExcludedFromTraining() {
    Project p = fastProject();
    p.babbling.settle.timeout_s = 0.25;  // far too short to settle from rest
    p.babbling.settle.hold_time_s = 0.2;
    HumanArmPlant arm(p.human_arm);
    Babbler b(arm, p.babbling);
    // u0 itself cannot settle in 0.25 s: initialise reports it
    std::string failure;
    QVERIFY(!b.initialise(&failure));
    QVERIFY2(QString::fromStdString(failure).contains("did not settle"), failure.c_str());
    // with a normal settle for u0, then a short one: samples are stored but not usable
    BabblingConfig c = p.babbling;
    c.settle = p.human_arm.settle;
    Babbler ok(arm, c);
    QVERIFY(ok.initialise());
    c.settle.timeout_s = 0.25;
    ok.setConfig(c);
    const StepReport r = ok.step();
    QVERIFY(!r.usable);
    QVERIFY(!ok.dataset().samples.back().usable);
    QCOMPARE(ok.dataset().usableCount(), 1);
  }
};

QTEST_GUILESS_MAIN(TestBabbler)
#include "test_babbler.moc"
