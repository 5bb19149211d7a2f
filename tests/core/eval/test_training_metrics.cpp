// Tests for core/eval/training_metrics.{h,cpp}: the paper's precision per batch of 100 noise-free
// training reaches (Fig. 8b) and the mean stimulation per muscle (Fig. 8c).
#include <QtTest>

#include "core/eval/training_metrics.h"

using namespace eq;

namespace {
Sample sample(double error_m, bool noisy, bool usable = true, double u = 0.5) {
  Sample s;
  s.u = Eigen::VectorXd::Constant(3, u);
  s.u_policy = s.u;
  s.x_ref = Eigen::Vector2d(0.4, -0.1);
  s.x = s.x_ref + Eigen::Vector2d(0.0, error_m);
  s.noisy = noisy;
  s.usable = usable;
  return s;
}
}  // namespace

class TestTrainingMetrics : public QObject {
  Q_OBJECT
 private slots:
  void batchesLeaveOutNoisyUnusableAndU0() {
    Dataset d;
    d.samples.push_back(sample(0.0, false));  // u0: its target is its own result
    for (int i = 1; i < 200; ++i) d.samples.push_back(sample(0.050, true));  // noisy
    for (int i = 200; i < 300; ++i) d.samples.push_back(sample(0.002, false));
    d.samples[250] = sample(0.9, false, false);  // unsettled
    for (int i = 300; i < 350; ++i) d.samples.push_back(sample(i % 2 ? 0.001 : 0.003, false));
    const std::vector<BatchPrecision> b = precisionPerBatch(d, 100);
    QCOMPARE(b.size(), size_t(2));  // 0-99 and 100-199 hold only noisy samples (and u0)
    QCOMPARE(b[0].first, 200);
    QCOMPARE(b[0].last, 300);
    QCOMPARE(b[0].count, 99);
    QVERIFY(std::abs(b[0].mean_error_mm - 2.0) < 1e-9);
    QVERIFY(std::abs(b[0].sd_error_mm) < 1e-9);
    QCOMPARE(b[1].first, 300);
    QCOMPARE(b[1].last, 350);  // a partial last batch
    QCOMPARE(b[1].count, 50);
    QVERIFY(std::abs(b[1].mean_error_mm - 2.0) < 1e-9);
    QVERIFY(std::abs(b[1].median_error_mm - 2.0) < 1e-9);
    QVERIFY(std::abs(b[1].sd_error_mm - std::sqrt(50.0 / 49.0)) < 1e-9);
    QVERIFY_EXCEPTION_THROWN(precisionPerBatch(d, 0), std::invalid_argument);
    QVERIFY(precisionPerBatch(Dataset{}, 100).empty());
  }

  void meanStimulationPerMuscleAveragesSettledReachesAndSamples() {
    std::vector<ReachResult> reaches(3);
    reaches[0].u = Eigen::Vector3d(0.1, 0.2, 0.3);
    reaches[1].u = Eigen::Vector3d(0.3, 0.4, 0.5);
    reaches[2].u = Eigen::Vector3d(1.0, 1.0, 1.0);
    reaches[0].settled = reaches[1].settled = true;  // the third did not settle
    QVERIFY((meanStimulationPerMuscle(reaches) - Eigen::Vector3d(0.2, 0.3, 0.4)).norm() < 1e-15);
    QCOMPARE(meanStimulationPerMuscle(std::vector<ReachResult>{}).size(), Eigen::Index(0));
    Dataset d;
    d.samples = {sample(0, false, true, 0.2), sample(0, true, true, 0.8),
                 sample(0, false, false, 1.0)};
    QVERIFY(std::abs(meanStimulationPerMuscle(d, true)[0] - 0.2) < 1e-15);
    QVERIFY(std::abs(meanStimulationPerMuscle(d, false)[1] - 0.5) < 1e-15);
  }
};

QTEST_GUILESS_MAIN(TestTrainingMetrics)
#include "test_training_metrics.moc"
