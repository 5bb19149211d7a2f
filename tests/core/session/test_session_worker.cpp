// Tests for core/session/session_worker (through SessionHost, as the GUI uses it): babbling step by
// step on the worker thread, mid-run edits, project files, reaching with feedback, co-contraction,
// cancel, pause and a clean shutdown.
#include <QtTest>
#include <limits>

#include <QTemporaryDir>

#include "core/learn/baselines.h"
#include "core/session/session_host.h"

using namespace eq;

namespace {
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";

// records a worker signal on the test thread (a queued connection: the worker runs on its own
// thread, and QSignalSpy would record there)
template <typename T>
class Spy : public QObject {
 public:
  template <typename Signal>
  Spy(SessionWorker* w, Signal signal) {
    connect(w, signal, this, [this](const T& v) { items.push_back(v); });
  }
  int count() const { return static_cast<int>(items.size()); }
  bool isEmpty() const { return items.empty(); }
  const T& last() const { return items.back(); }
  const T& operator[](int i) const { return items[i]; }
  std::vector<T> items;
};

class PairSpy : public QObject {
 public:
  template <typename Signal>
  PairSpy(SessionWorker* w, Signal signal) {
    connect(w, signal, this,
            [this](const QString& a, const QString& b) { items.emplace_back(a, b); });
  }
  int count() const { return static_cast<int>(items.size()); }
  bool isEmpty() const { return items.empty(); }
  std::vector<std::pair<QString, QString>> items;
};

RunStatus lastStatus(const Spy<RunStatus>& spy) { return spy.isEmpty() ? RunStatus{} : spy.last(); }
}  // namespace

class TestSessionWorker : public QObject {
  Q_OBJECT
  std::unique_ptr<SessionHost> host_;
  std::unique_ptr<Spy<SessionSnapshot>> session_;
  std::unique_ptr<Spy<StepSnapshot>> steps_;
  std::unique_ptr<Spy<RunStatus>> status_;
  std::unique_ptr<Spy<QString>> failed_;
  SessionSnapshot opened_;

  SessionSnapshot openFast() {
    const int before = session_->count();
    host_->openProject(kFast);
    if (!QTest::qWaitFor([&] { return session_->count() > before; }, 60000)) return {};
    return session_->last();
  }
  // waits until `count` steps were reported and the worker is idle again
  bool runAndWait(int steps) {
    const int target = steps_->count() + steps;
    host_->runSteps(steps);
    return QTest::qWaitFor(
        [&] {
          return steps_->count() >= target &&
                 lastStatus(*status_).activity == RunStatus::Activity::Idle;
        },
        120000);
  }
  ReachPhase reachAndWait(const Eigen::Vector2d& x, int feedback_steps,
                          std::vector<ReachPhase>* all = nullptr) {
    Spy<ReachPhase> phases(host_->worker(), &SessionWorker::reachPhase);
    ReachRequest r;
    r.x_ref_m = x;
    r.feedback_steps = feedback_steps;
    host_->reach(r);
    const bool finished =
        QTest::qWaitFor([&] { return !phases.isEmpty() && phases.last().last; }, 30000);
    if (all) *all = phases.items;
    if (finished) return phases.last();
    ReachPhase timed_out;  // fails every error check of the callers
    timed_out.error_m = std::numeric_limits<double>::infinity();
    return timed_out;
  }

 private slots:
  void initTestCase() {
    // the session journals beside its project (issue 10); not beside the bundled ones
    qputenv("EQ_NO_JOURNAL", "1");
  }

  void init() {
    host_ = std::make_unique<SessionHost>();
    SessionWorker* w = host_->worker();
    session_ = std::make_unique<Spy<SessionSnapshot>>(w, &SessionWorker::sessionChanged);
    steps_ = std::make_unique<Spy<StepSnapshot>>(w, &SessionWorker::stepDone);
    status_ = std::make_unique<Spy<RunStatus>>(w, &SessionWorker::statusChanged);
    failed_ = std::make_unique<Spy<QString>>(w, &SessionWorker::failed);
    opened_ = openFast();
  }
  void cleanup() {
    host_->shutdown();
    session_.reset();
    steps_.reset();
    status_.reset();
    failed_.reset();
    host_.reset();
  }

  void opensAProjectAndInitialisesTheLearner() {
    QVERIFY(opened_.initialised);
    QCOMPARE(int(opened_.samples.size()), 1);  // the u0 sample
    QCOMPARE(int(opened_.training_targets.size()), 120);
    QCOMPARE(int(opened_.grid_targets.size()), 16);
    QCOMPARE(opened_.info.controlCount(), 6);
    QVERIFY((opened_.x0_m - opened_.u0_posture.hand_m).norm() < 1e-6);
    QVERIFY(opened_.settings.dataset.samples.empty());  // settings only
    QCOMPARE(opened_.file_path, kFast);
  }

  void reportsEveryStepOfARunWithAnEstimateOfTimeLeft() {
    QVERIFY(runAndWait(20));
    QCOMPARE(steps_->count(), 20);
    for (int i = 0; i < 20; ++i) {
      const StepSnapshot s = (*steps_)[i];
      QCOMPARE(s.samples, 2 + i);
      QCOMPARE(s.run_done, i + 1);
      QCOMPARE(s.run_total, 20);
      QCOMPARE(s.report.u.size(), 6);
      QCOMPARE(s.report.u_policy.size(), 6);
      QVERIFY(s.eta_s >= 0);
      QVERIFY((s.plant.hand_m - s.sample.x.head<2>()).norm() < 1e-9);
    }
    QCOMPARE((*steps_)[19].eta_s, 0.0);
  }

  void editDuringARunAppliesAtTheNextStepAndIsInTheHistory() {
    Spy<HistoryEntry> history(host_->worker(), &SessionWorker::historyAppended);
    Spy<Project> settings(host_->worker(), &SessionWorker::settingsChanged);
    host_->runSteps(40);
    QVERIFY(QTest::qWaitFor([&] { return steps_->count() >= 3; }, 30000));
    host_->applySetting("babbling.noise.sigma1", 0.05);
    QVERIFY(QTest::qWaitFor([&] { return !settings.isEmpty(); }, 30000));
    QCOMPARE(settings.last().babbling.noise.sigma1, 0.05);
    QVERIFY(QTest::qWaitFor(
        [&] {
          return lastStatus(*status_).activity == RunStatus::Activity::Idle &&
                 steps_->count() >= 40;
        },
        60000));
    bool found = false;
    for (const HistoryEntry& e : history.items) {
      if (e.event != "setting") continue;
      found = true;
      QVERIFY(e.samples > 3 && e.samples < 41);  // applied between steps of the run
      QVERIFY(QString::fromStdString(e.note).contains("babbling.noise.sigma1"));
    }
    QVERIFY(found);
  }

  void invalidSettingIsRefusedAndTheOldValueKept() {
    Spy<Project> settings(host_->worker(), &SessionWorker::settingsChanged);
    host_->applySetting("policy.lambda", -1.0);
    QVERIFY(QTest::qWaitFor([&] { return !failed_->isEmpty(); }, 10000));
    QVERIFY(failed_->last().contains("allowed range"));
    QVERIFY(QTest::qWaitFor([&] { return !settings.isEmpty(); }, 10000));
    QCOMPARE(settings.last().babbling.policy.lambda, 1.0);
  }

  void networkSizeChangeRebuildsAndRetrains() {
    QVERIFY(runAndWait(10));
    Spy<Project> settings(host_->worker(), &SessionWorker::settingsChanged);
    host_->applySetting("model.hidden_sizes", QJsonArray{32, 16});
    QVERIFY(QTest::qWaitFor([&] { return !settings.isEmpty(); }, 30000));
    QCOMPARE(settings.last().babbling.model.mlp.hidden_sizes, (std::vector<int>{32, 16}));
    QVERIFY(runAndWait(5));  // and babbling goes on with the new network
  }

  void failedLoadLeavesTheSessionUntouched() {
    QVERIFY(runAndWait(5));
    QTemporaryDir dir;
    const QString bad = dir.filePath("bad.json");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(
        "{\"format\": \"equilibria-project\", \"schema_version\": 1, \"policy\": {\"lambda\": "
        "-3}}");
    f.close();
    PairSpy failed(host_->worker(), &SessionWorker::loadFailed);
    host_->openProject(bad);
    QVERIFY(QTest::qWaitFor([&] { return !failed.isEmpty(); }, 10000));
    QCOMPARE(failed.items.back().first, bad);
    QVERIFY(failed.items.back().second.contains("policy.lambda"));
    QCOMPARE(session_->count(), 1);  // no new session
    // the old one goes on where it was
    QVERIFY(runAndWait(1));
    QCOMPARE(steps_->last().samples, 7);
  }

  void saveThenLoadRoundTripsExactly() {
    QVERIFY(runAndWait(12));
    host_->applySetting("policy.lambda", 0.5);
    QTemporaryDir dir;
    const QString a = dir.filePath("a.json"), b = dir.filePath("b.json");
    Spy<QString> saved(host_->worker(), &SessionWorker::saved);
    host_->saveProject(a);
    QVERIFY(QTest::qWaitFor([&] { return saved.count() == 1; }, 10000));
    host_->openProject(a);
    QVERIFY(QTest::qWaitFor([&] { return session_->count() == 2; }, 30000));
    const SessionSnapshot loaded = session_->last();
    QCOMPARE(int(loaded.samples.size()), 13);
    QCOMPARE(loaded.settings.babbling.policy.lambda, 0.5);
    QCOMPARE(loaded.file_path, a);
    host_->saveProject(b);
    QVERIFY(QTest::qWaitFor([&] { return saved.count() == 2; }, 10000));
    QFile fa(a), fb(b);
    QVERIFY(fa.open(QIODevice::ReadOnly) && fb.open(QIODevice::ReadOnly));
    const QByteArray da = fa.readAll(), db = fb.readAll();
    QVERIFY(da.size() > 1000);
    QVERIFY2(da == db, "a saved, loaded and saved again project differs from the first save");
    // the loaded network predicts exactly what the saved one did
    const Project pa = loadProject(a.toStdString()), pb = loadProject(b.toStdString());
    QVERIFY(pa.network && pb.network);
    for (size_t l = 0; l < pa.network->W.size(); ++l) QCOMPARE(pa.network->W[l], pb.network->W[l]);
  }

  void reachWithFeedbackEndsWithinAMillimetre() {
    QVERIFY(runAndWait(50));
    const Eigen::Vector2d target = opened_.x0_m + Eigen::Vector2d(0.03, 0.025);
    std::vector<ReachPhase> phases;
    // eq. 8 contracts the error step by step (about 0.5 per step here, from tens of mm after 50
    // samples of the fast arm): 8 steps bring it under a millimetre
    const ReachPhase last = reachAndWait(target, 8, &phases);
    QVERIFY(!phases.empty());
    QVERIFY(phases.front().reachable);
    QVERIFY(phases.front().frames.size() > 10);  // the transient, for the animation
    QStringList errors_mm;
    for (const ReachPhase& p : phases) errors_mm << QString::number(1e3 * p.error_m, 'f', 3);
    qInfo("hand error per phase (mm): %s", qPrintable(errors_mm.join(", ")));
    QVERIFY2(last.error_m < 1e-3, qPrintable(QString("%1 mm").arg(1e3 * last.error_m)));
    QVERIFY((last.frames.back().hand_m - target).norm() < 1e-3);
    QVERIFY(last.error_m <= phases.front().error_m);
    for (size_t k = 1; k < phases.size(); ++k) QVERIFY(phases[k].error_m < phases[k - 1].error_m);
  }

  void unreachableTargetIsReportedAsSuch() {
    QVERIFY(runAndWait(10));
    const ReachPhase p = reachAndWait({2.0, 2.0}, 0);
    QVERIFY(!p.reachable);
    QVERIFY(p.model_gap_m > 0.5);
    QVERIFY(p.last);
  }

  void nullspaceUpdateRaisesCoContractionAndHoldsTheHand() {
    QVERIFY(runAndWait(50));
    const Eigen::Vector2d target = opened_.x0_m + Eigen::Vector2d(0.02, 0.0);
    Spy<NullspaceState> states(host_->worker(), &SessionWorker::nullspaceChanged);
    reachAndWait(target, 4);
    QVERIFY(QTest::qWaitFor([&] { return !states.isEmpty(); }, 10000));
    const NullspaceState start = states.last();
    QVERIFY(start.hasStiffness());
    NullspaceRequest r;
    r.delta_a = Eigen::VectorXd::Zero(6);
    r.delta_a << 0.1, 0, 0.1, 0, 0.1, 0;
    r.projections = 40;
    host_->nullspace(r);
    QVERIFY(QTest::qWaitFor(
        [&] {
          const NullspaceState s = states.last();
          return s.done && s.requested == 40;
        },
        30000));
    const NullspaceState end = states.last();
    QCOMPARE(end.projections, 40);
    QVERIFY(end.u.sum() > start.u.sum() + 0.05);
    QVERIFY2(end.drift_mm < 3.0, qPrintable(QString::number(end.drift_mm)));
    QVERIFY(end.hasStiffness());
    QVERIFY(end.stiffness->eigenvalues_N_per_m[1] > start.stiffness->eigenvalues_N_per_m[1]);
  }

  void onlyTheLatestNullspaceRequestIsCarriedOut() {
    QVERIFY(runAndWait(20));
    Spy<NullspaceState> states(host_->worker(), &SessionWorker::nullspaceChanged);
    NullspaceRequest r;
    r.delta_a = Eigen::VectorXd::Constant(6, 0.05);
    for (int level = 10; level <= 100; level += 10) {
      r.projections = level;
      host_->nullspace(r);
    }
    QVERIFY(QTest::qWaitFor(
        [&] { return !states.isEmpty() && states.last().done && states.last().requested == 100; },
        30000));
    int done = 0;
    for (const NullspaceState& s : states.items) done += s.done ? 1 : 0;
    QVERIFY(done <= 2);  // superseded requests do not finish
  }

  void gridEvaluationEveryKSamplesFeedsTheErrorCurve() {
    Spy<EvaluationSnapshot> evaluations(host_->worker(), &SessionWorker::evaluationDone);
    QVERIFY(runAndWait(49));  // 50 samples with the u0 one; the project evaluates every 50
    QCOMPARE(evaluations.count(), 1);
    const EvaluationSnapshot e = evaluations.last();
    QVERIFY(e.during_babbling);
    QCOMPARE(e.samples, 50);
    QCOMPARE(e.grid.summary.count, 16);
  }

  void evaluationsFromTheGuiReportResults() {
    QVERIFY(runAndWait(30));
    Spy<EvaluationSnapshot> evaluations(host_->worker(), &SessionWorker::evaluationDone);
    host_->evaluateGrid();
    host_->evaluateCircle();
    host_->evaluateStiffness();
    QVERIFY(QTest::qWaitFor([&] { return evaluations.count() == 3; }, 120000));
    QCOMPARE(evaluations[0].kind, EvaluationSnapshot::Kind::Grid);
    const EvaluationSnapshot circle = evaluations[1];
    QVERIFY(circle.circle.ok && !circle.circle.hand_m.empty());
    const EvaluationSnapshot st = evaluations[2];
    QVERIFY(st.with_feedback.ok && st.without_feedback.ok);
    QVERIFY(!st.with_feedback.ellipses.empty());
  }

  void comparisonBabblesEveryMethodAndEvaluatesIt() {
    host_->applySetting("babbling.samples", 25.0);
    Spy<EvaluationSnapshot> evaluations(host_->worker(), &SessionWorker::evaluationDone);
    host_->compareMethods();
    QVERIFY(QTest::qWaitFor([&] { return evaluations.count() == 1; }, 300000));
    const EvaluationSnapshot& e = evaluations.last();
    QCOMPARE(e.kind, EvaluationSnapshot::Kind::Compare);
    QCOMPARE(e.methods.size(), allMethods().size());
    for (const MethodResult& m : e.methods) {
      QVERIFY2(m.ok, m.message.c_str());
      QCOMPARE(m.samples, 25);
      QCOMPARE(m.grid.count, 16);
      QVERIFY(m.grid.mean_error_mm > 0);
    }
    QCOMPARE(e.methods.front().name, std::string("ours"));
    QCOMPARE(lastStatus(*status_).activity, RunStatus::Activity::Idle);
  }

  void cancelStopsAComparison() {
    host_->compareMethods();
    QVERIFY(QTest::qWaitFor(
        [&] { return lastStatus(*status_).activity == RunStatus::Activity::Evaluating; }, 30000));
    host_->cancel();
    QVERIFY(QTest::qWaitFor([&] { return !failed_->isEmpty(); }, 60000));
    QVERIFY(failed_->last().contains("cancelled"));
    QVERIFY(QTest::qWaitFor(
        [&] { return lastStatus(*status_).activity == RunStatus::Activity::Idle; }, 30000));
  }

  void pauseHoldsTheRunAndResumeFinishesIt() {
    host_->runSteps(30);
    QVERIFY(QTest::qWaitFor([&] { return steps_->count() >= 2; }, 30000));
    host_->pause();
    QVERIFY(QTest::qWaitFor(
        [&] { return lastStatus(*status_).activity == RunStatus::Activity::Paused; }, 30000));
    const int at_pause = steps_->count();
    QTest::qWait(300);
    QCOMPARE(steps_->count(), at_pause);
    host_->resume();
    QVERIFY(QTest::qWaitFor(
        [&] {
          return steps_->count() == 30 &&
                 lastStatus(*status_).activity == RunStatus::Activity::Idle;
        },
        60000));
  }

  void cancelStopsARunToTheBudget() {
    host_->runToBudget();
    QVERIFY(QTest::qWaitFor([&] { return steps_->count() >= 3; }, 30000));
    host_->cancel();
    QVERIFY(QTest::qWaitFor(
        [&] { return lastStatus(*status_).activity == RunStatus::Activity::Idle; }, 30000));
    const int n = steps_->count();
    QVERIFY(n < 199);
    QTest::qWait(200);
    QCOMPARE(steps_->count(), n);
    QVERIFY(runAndWait(2));  // the session stays usable
  }

  void resetDropsTheDatasetAndStartsFromU0() {
    QVERIFY(runAndWait(5));
    host_->resetLearner();
    QVERIFY(QTest::qWaitFor([&] { return session_->count() == 2; }, 30000));
    const SessionSnapshot s = session_->last();
    QCOMPARE(int(s.samples.size()), 1);
    QCOMPARE(s.settings.history.back().event, std::string("reset"));
  }

  void shutdownDuringARunIsClean() {
    host_->runToBudget();
    QVERIFY(QTest::qWaitFor([&] { return steps_->count() >= 2; }, 30000));
    host_->shutdown();
    QVERIFY(!host_->running());
    QVERIFY(host_->worker() == nullptr);
    host_->step();  // requests after shutdown are ignored
  }
};

QTEST_GUILESS_MAIN(TestSessionWorker)
#include "test_session_worker.moc"
