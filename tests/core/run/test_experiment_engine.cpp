// Tests for core/run/experiment_engine.h: the evaluation schedule, the one summary rule, the
// ETA model, and a resume from a cut journal that ends with the bits of an uninterrupted run.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <cstring>

#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "core/run/experiment_engine.h"
#include "core/run/run_journal.h"

namespace {

bool sameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

bool sameWeights(const eq::MlpWeights& a, const eq::MlpWeights& b) {
  if (a.W.size() != b.W.size()) return false;
  for (std::size_t l = 0; l < a.W.size(); ++l) {
    if (a.W[l].size() != b.W[l].size() || a.b[l].size() != b.b[l].size()) return false;
    if (std::memcmp(a.W[l].data(), b.W[l].data(), sizeof(float) * a.W[l].size()) != 0) return false;
    if (std::memcmp(a.b[l].data(), b.b[l].data(), sizeof(float) * a.b[l].size()) != 0) return false;
  }
  return true;
}

eq::Project smallProject(const char* file, int samples, int every) {
  eq::Project p = eq::loadProject(std::string(EQ_PROJECTS_DIR "/") + file);
  p = eq::applyOverride(p, "babbling.samples=" + std::to_string(samples), file);
  p = eq::applyOverride(p, "evaluation.evaluate_every=" + std::to_string(every), file);
  return p;
}

}  // namespace

class TestExperimentEngine : public QObject {
  Q_OBJECT

 private slots:
  void etaModelsTheQuadraticTrainingCost() {
    // training sample k costs c k: from 0 to n it took c n^2 / 2, the rest costs c (N^2 - n^2) / 2
    const double c = 1e-4;
    const int n = 1100, N = 1200;
    const double train_s = c * n * n / 2.0;
    QCOMPARE(eq::estimateRemaining_s(0, n, N, train_s, 0.0),
             c * (double(N) * N - double(n) * n) / 2.0);
    // the case: 11 s left at 1100 / 1200 when training dominates (a linear model said 5)
    QVERIFY(std::abs(eq::estimateRemaining_s(0, 1100, 1200, 60.0, 0.0) - 11.40) < 0.01);
    // the rest of the work is the same per sample: linear
    QCOMPARE(eq::estimateRemaining_s(100, 300, 500, 0.0, 20.0), 20.0);
    // a resumed run extrapolates from its own start only
    QCOMPARE(eq::estimateRemaining_s(100, 200, 300, 30.0, 0.0),
             30.0 * (300.0 * 300 - 200.0 * 200) / (200.0 * 200 - 100.0 * 100));
    QCOMPARE(eq::estimateRemaining_s(50, 50, 100, 1.0, 1.0), -1.0);  // nothing measured yet
    QCOMPARE(eq::estimateRemaining_s(0, 100, 100, 1.0, 1.0), 0.0);
  }

  void gridIsEvaluatedEveryKSamplesWithTheOneSummaryRule() {
    const eq::Project p = smallProject("human-arm-fast.json", 24, 8);
    const std::unique_ptr<eq::Plant> plant = eq::makePlant(p);
    eq::ExperimentEngine engine(*plant, p);
    QVERIFY(engine.initialise());
    std::vector<int> evaluated_at;
    engine.runToEnd([&](const eq::EngineStep& s) {
      if (s.evaluated) {
        evaluated_at.push_back(s.report.n);
        // the one rule: every reach counts, unsettled ones where the timeout left the hand
        const eq::ReachSummary all = eq::summariseAllReaches(s.grid);
        if (s.summary.mean_error_mm != all.mean_error_mm) return false;
      }
      return true;
    });
    QCOMPARE(evaluated_at, (std::vector<int>{8, 16, 24}));
    QCOMPARE(static_cast<int>(engine.curve().size()), 3);
    QVERIFY(engine.finished());
    // the final grid at the last curve point is the same evaluation again (not a new point)
    const eq::FinalEvaluations f = engine.evaluateFinal();
    QCOMPARE(static_cast<int>(engine.curve().size()), 3);
    QCOMPARE(f.grid_summary.mean_error_mm, engine.curve().back().grid.mean_error_mm);
    QCOMPARE(f.grid_summary.count, static_cast<int>(engine.grid().size()));
    const eq::RunProgress pr = engine.progress();
    QCOMPARE(pr.samples, 24);
    QCOMPARE(pr.eta_s, 0.0);
  }

  void resumeFromACutJournalGivesTheSameBits_data() {
    QTest::addColumn<QString>("project");
    QTest::addColumn<int>("cut_after");  // samples in the journal when the run was "killed"
    QTest::newRow("human arm, between evaluations") << "human-arm-fast.json" << 13;
    QTest::newRow("human arm, before a pending grid") << "human-arm-fast.json" << 16;
    QTest::newRow("pneumatic, noisy plant") << "pneumatic-robot-fast.json" << 11;
  }
  void resumeFromACutJournalGivesTheSameBits() {
    QFETCH(QString, project);
    QFETCH(int, cut_after);
    const eq::Project p = smallProject(project.toUtf8().constData(), 24, 8);
    QTemporaryDir dir;
    const std::string path = dir.filePath("journal.eqj").toStdString();
    // the uninterrupted run, journalled
    const std::unique_ptr<eq::Plant> plant_a = eq::makePlant(p);
    eq::ExperimentEngine a(*plant_a, p);
    {
      eq::JournalWriter journal(path, eq::journalSettings(p), "ours");
      a.attachJournal(&journal);
      QVERIFY(a.initialise());
      a.runToEnd();
      a.attachJournal(nullptr);
    }
    const eq::JournalContents whole = eq::readJournal(path);
    QCOMPARE(static_cast<int>(whole.samples.size()), 24);
    QCOMPARE(static_cast<int>(whole.curve.size()), 3);
    // "kill" it: keep the header, the first cut_after samples and the curve points before them
    eq::JournalContents cut = whole;
    cut.samples.resize(static_cast<std::size_t>(cut_after));
    cut.curve.clear();
    for (const auto& point : whole.curve)
      if (point.first < cut_after) cut.curve.push_back(point);
    const std::unique_ptr<eq::Plant> plant_b = eq::makePlant(p);
    eq::ExperimentEngine b(*plant_b, p);
    b.replay(cut);
    QVERIFY(b.initialise());
    QCOMPARE(b.pendingReplay(), cut_after - 1);
    b.runToEnd();
    QCOMPARE(b.pendingReplay(), 0);
    const eq::Dataset& da = a.babbler().dataset();
    const eq::Dataset& db = b.babbler().dataset();
    QCOMPARE(db.samples.size(), da.samples.size());
    for (std::size_t i = 0; i < da.samples.size(); ++i) {
      QVERIFY2(sameBits(da.samples[i].u, db.samples[i].u), qPrintable(QString("u of %1").arg(i)));
      QVERIFY2(sameBits(da.samples[i].x, db.samples[i].x), qPrintable(QString("x of %1").arg(i)));
      QCOMPARE(da.samples[i].usable, db.samples[i].usable);
    }
    QVERIFY(sameWeights(a.babbler().model().weights(), b.babbler().model().weights()));
    QCOMPARE(b.curve().size(), a.curve().size());
    for (std::size_t i = 0; i < a.curve().size(); ++i) {
      QCOMPARE(b.curve()[i].samples, a.curve()[i].samples);
      QCOMPARE(b.curve()[i].grid.mean_error_mm, a.curve()[i].grid.mean_error_mm);
    }
  }

  void aJournalOfOtherSettingsDivergesAndIsRefused() {
    const eq::Project p = smallProject("human-arm-fast.json", 12, 0);
    const std::unique_ptr<eq::Plant> plant = eq::makePlant(p);
    eq::ExperimentEngine a(*plant, p);
    QVERIFY(a.initialise());
    a.runToEnd();
    eq::JournalContents recorded;
    recorded.samples = a.babbler().dataset().samples;
    // the same samples replayed under another regularisation: the policy differs at sample 1
    const eq::Project other = eq::applyOverride(p, "policy.lambda=0", "test");
    const std::unique_ptr<eq::Plant> plant_b = eq::makePlant(other);
    eq::ExperimentEngine strict(*plant_b, other);
    strict.replay(recorded, true);
    QVERIFY(strict.initialise());
    QVERIFY_EXCEPTION_THROWN(strict.stepOnce(), std::runtime_error);
    // not strict (a saved project's dataset): kept as recorded, counted
    eq::ExperimentEngine lenient(*plant_b, other);
    lenient.replay(recorded, false);
    QVERIFY(lenient.initialise());
    lenient.runToEnd();
    QVERIFY(lenient.divergedSamples() > 0);
    QVERIFY(sameBits(lenient.babbler().dataset().samples[5].x, recorded.samples[5].x));
  }
};

QTEST_GUILESS_MAIN(TestExperimentEngine)
#include "test_experiment_engine.moc"
