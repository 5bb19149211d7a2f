// Tests for `equilibria sweep`, `sweep-task`, `sweep-status` and `collect` (app/cli_sweep*.cpp):
// a 2 x 2 x 2 sweep (lambda x sigma1 x seeds) of the fast arm on the local backend; one worker
// killed mid-run and resubmitted gives the same results as a clean sweep, and every run equals
// an ordinary `equilibria run` of its settings; the same sweep on a real one-node Slurm cluster
// (scripts/slurm-start.sh), with one array task cancelled and resubmitted, equals the local one
// bit for bit. Where Slurm cannot start, that test is skipped with the reason. Every run
// directory carries its run's manifest.json (verify re-runs it), the sweep its own.
#include <QCryptographicHash>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <csignal>

#include "tests/support/run_equilibria.h"

namespace {
using eq_test::Result;
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
const QString kScripts = EQ_PROJECTS_DIR "/../scripts";

// small runs: 40 samples, the grid at 20 and 40, no circle or stiffness evaluation
const QStringList kSweepArgs{kFast,
                             "--samples",
                             "40",
                             "--set",
                             "evaluation.evaluate_every=20",
                             "--set",
                             "evaluation.circle_enabled=false",
                             "--set",
                             "evaluation.stiffness_enabled=false",
                             "--vary",
                             "policy.lambda=0.5,1",
                             "--vary",
                             "babbling.noise.sigma1=0.033,0.067",
                             "--seeds",
                             "1-2"};

QByteArray readFile(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}
QJsonObject readJson(const QString& path) {
  return QJsonDocument::fromJson(readFile(path)).object();
}

QJsonArray sweepRuns(const QString& dir) {
  return readJson(dir + "/sweep.json").value("runs").toArray();
}

/// Every run's dataset.csv and grid.csv are the same bytes in both sweeps.
void compareRunFiles(const QString& a, const QString& b) {
  const QJsonArray runs = sweepRuns(a);
  QCOMPARE(runs.size(), sweepRuns(b).size());
  for (const QJsonValue& v : runs) {
    const QString rel = v.toObject().value("dir").toString();
    QCOMPARE(
        sweepRuns(b).at(v.toObject().value("index").toInt()).toObject().value("dir").toString(),
        rel);
    for (const char* f : {"dataset.csv", "grid.csv", "error_vs_samples.csv"}) {
      const QByteArray x = readFile(a + "/" + rel + "/" + f);
      QVERIFY2(!x.isEmpty(), qPrintable(a + "/" + rel + "/" + f));
      QVERIFY2(x == readFile(b + "/" + rel + "/" + f), qPrintable(rel + "/" + f + " differs"));
    }
  }
}

/// The pid of a task of `dir` that is babbling (its log shows the grid after 20 of 40 samples).
qint64 waitForRunningTask(const QString& dir, int timeout_ms, QString* run_dir) {
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < timeout_ms) {
    for (const QJsonValue& v : sweepRuns(dir)) {
      const QString rd = dir + "/" + v.toObject().value("dir").toString();
      const QJsonObject task = readJson(rd + "/task.json");
      if (task.value("state").toString() != "running") continue;
      if (!readFile(rd + "/task.log").contains("[   20/40]") || QFile::exists(rd + "/report.json"))
        continue;
      *run_dir = rd;
      return static_cast<qint64>(task.value("pid").toDouble());
    }
    QThread::msleep(20);
  }
  return -1;
}
}  // namespace

class TestSweep : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir tmp_;
  QString clean_;  // the clean local sweep, the reference of the later tests

 private slots:
  void planHasStableIdsFromTheEffectiveSettings() {
    const QString a = tmp_.path() + "/plan-a", b = tmp_.path() + "/plan-b";
    Result r = eq_test::runEquilibria(QStringList{"sweep"} + kSweepArgs +
                                      QStringList{"--out", a, "--dry-run"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    // the same settings given in another order (axes swapped) give the same set of ids
    r = eq_test::runEquilibria(
        {"sweep", kFast, "--seeds", "1,2", "--samples", "40", "--vary",
         "babbling.noise.sigma1=0.033,0.067", "--vary", "policy.lambda=0.5:1:0.5", "--set",
         "evaluation.stiffness_enabled=false", "--set", "evaluation.circle_enabled=false", "--set",
         "evaluation.evaluate_every=20", "--out", b, "--dry-run"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QSet<QString> ids_a, ids_b;
    for (const QJsonValue& v : sweepRuns(a)) ids_a.insert(v.toObject().value("id").toString());
    for (const QJsonValue& v : sweepRuns(b)) ids_b.insert(v.toObject().value("id").toString());
    QCOMPARE(ids_a.size(), 8);  // 2 x 2 x 2, all different
    QCOMPARE(ids_a, ids_b);
    // each run's project holds exactly its settings
    for (const QJsonValue& v : sweepRuns(a)) {
      const QJsonObject run = v.toObject();
      const QJsonObject p = readJson(a + "/" + run.value("dir").toString() + "/project.json");
      const QJsonObject setting = run.value("setting").toObject();
      QCOMPARE(p.value("policy").toObject().value("lambda").toDouble(),
               setting.value("policy.lambda").toString().toDouble());
      QCOMPARE(p.value("babbling").toObject().value("noise").toObject().value("sigma1").toDouble(),
               setting.value("babbling.noise.sigma1").toString().toDouble());
      QCOMPARE(p.value("seed").toDouble(), run.value("seed").toDouble());
      QCOMPARE(p.value("babbling").toObject().value("samples").toInt(), 40);
    }
    // a different setting gives a different id
    r = eq_test::runEquilibria(
        {"sweep", kFast, "--samples", "41", "--out", tmp_.path() + "/plan-c", "--dry-run"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(!ids_a.contains(
        sweepRuns(tmp_.path() + "/plan-c").at(0).toObject().value("id").toString()));
  }

  void badInputIsAUsageError() {
    Result r = eq_test::runEquilibria(
        {"sweep", kFast, "--out", tmp_.path() + "/bad", "--vary", "policy.lambda"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("--vary policy.lambda"), qPrintable(r.err));
    r = eq_test::runEquilibria(
        {"sweep", kFast, "--out", tmp_.path() + "/bad", "--vary", "policy.lambda=-1"});
    QCOMPARE(r.code, 2);  // the project's own validation names the field and range
    QVERIFY2(r.err.contains("lambda"), qPrintable(r.err));
    r = eq_test::runEquilibria({"sweep", kFast, "--out", tmp_.path() + "/bad", "--seeds", "3-1"});
    QCOMPARE(r.code, 2);
    r = eq_test::runEquilibria({"sweep-status", tmp_.path() + "/nothing"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("sweep.json"), qPrintable(r.err));
  }

  void localSweepRunsEveryRunLikeAnOrdinaryRun() {
    clean_ = tmp_.path() + "/clean";
    QElapsedTimer t;
    t.start();
    Result r = eq_test::runEquilibria(QStringList{"sweep"} + kSweepArgs +
                                      QStringList{"--out", clean_, "--jobs", "2"});
    qInfo("clean 2x2x2 sweep took %.1f s", t.elapsed() / 1000.0);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = eq_test::runEquilibria({"sweep-status", clean_});
    QVERIFY2(r.out.contains("8 runs: 8 done"), qPrintable(r.out));
    r = eq_test::runEquilibria({"collect", clean_});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("8 of 8 runs finished"), qPrintable(r.out));
    const QList<QByteArray> rows = readFile(clean_ + "/collect/runs.csv").trimmed().split('\n');
    QCOMPARE(rows.size(), 9);
    for (int i = 1; i < rows.size(); ++i)
      QVERIFY2(rows[i].contains(",done,40,"), rows[i].constData());
    for (int k = 1; k <= 4; ++k) {  // one compare table per setting, 2 seeds each
      const QJsonObject cmp = readJson(clean_ + QString("/collect/setting-%1/compare.json").arg(k));
      QCOMPARE(cmp.value("summary").toArray().at(0).toObject().value("runs").toInt(), 2);
      QVERIFY(
          QFile::exists(clean_ +
                        QString("/collect/setting-%1/figures/fig6a_error_vs_samples.png").arg(k)) ||
          !QDir(clean_ + QString("/collect/setting-%1/figures").arg(k))
               .entryList({"*.png"})
               .isEmpty());
    }
    // every run directory has its run's manifest, recorded in the sweep's manifest
    QVERIFY2(r.out.contains("manifests: 8 of 8 finished runs covered"), qPrintable(r.out));
    const QJsonObject sm = readJson(clean_ + "/manifest.json");
    QCOMPARE(sm.value("format").toString(), QString("equilibria-sweep-manifest"));
    QCOMPARE(sm.value("runs_with_manifest").toInt(), 8);
    QCOMPARE(sm.value("sweep").toObject().value("sha256").toString().toLatin1(),
             QCryptographicHash::hash(readFile(clean_ + "/sweep.json"), QCryptographicHash::Sha256)
                 .toHex());
    const QJsonArray sm_runs = sm.value("runs").toArray();
    QCOMPARE(sm_runs.size(), 8);
    for (const QJsonValue& v : sm_runs) {
      const QJsonObject e = v.toObject();
      const QString rd = clean_ + "/" + e.value("dir").toString();
      QCOMPARE(e.value("state").toString(), QString("done"));
      QCOMPARE(e.value("manifest_sha256").toString().toLatin1(),
               QCryptographicHash::hash(readFile(rd + "/manifest.json"), QCryptographicHash::Sha256)
                   .toHex());
      // the run's inputs and task state are not results: a re-run does not write them
      for (const QJsonValue& f : readJson(rd + "/manifest.json").value("files").toArray()) {
        const QString path = f.toObject().value("path").toString();
        QVERIFY2(path != "project.json" && path != "task.json", qPrintable(rd + ": " + path));
      }
    }
    // verify re-runs a sweep's run from its manifest; the sweep's own manifest is not a run's
    const QString run0_dir =
        clean_ + "/" + sweepRuns(clean_).at(0).toObject().value("dir").toString();
    r = eq_test::runEquilibria({"verify", run0_dir});
    QVERIFY2(r.code == 0 && r.out.contains("same bits"), qPrintable(r.out + r.err));
    r = eq_test::runEquilibria({"verify", clean_});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("a sweep's manifest"), qPrintable(r.err));
    // independent truth: run 0 is what `equilibria run` computes with the same settings
    const QJsonObject run0 = sweepRuns(clean_).at(0).toObject();
    const QString plain = tmp_.path() + "/plain";
    QStringList args{"run", kFast, "--out", plain};
    for (const QJsonValue& o : run0.value("overrides").toArray()) args << "--set" << o.toString();
    r = eq_test::runEquilibria(args);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    for (const char* f : {"dataset.csv", "grid.csv"})
      QVERIFY2(readFile(plain + "/" + f) ==
                   readFile(clean_ + "/" + run0.value("dir").toString() + "/" + f),
               f);
  }

  void killedWorkerIsResubmittedAndCollectEqualsACleanSweep() {
    QVERIFY(!clean_.isEmpty());
    const QString dir = tmp_.path() + "/killed";
    QProcess sweep;
    sweep.start(EQ_BINARY_DIR "/app/equilibria",
                QStringList{"sweep"} + kSweepArgs + QStringList{"--out", dir, "--jobs", "2"});
    QVERIFY(sweep.waitForStarted());
    QString killed_dir;
    const qint64 pid = waitForRunningTask(dir, 120000, &killed_dir);
    QVERIFY2(pid > 0, "no worker seen mid-run");
    QCOMPARE(::kill(static_cast<pid_t>(pid), SIGKILL), 0);
    QVERIFY(sweep.waitForFinished(300000));
    QCOMPARE(sweep.exitCode(), 1);  // one run failed, the others finished
    Result r = eq_test::runEquilibria({"sweep-status", dir});
    QVERIFY2(r.out.contains("8 runs: 7 done, 0 running, 0 queued, 1 failed"), qPrintable(r.out));
    // collect works on the partial sweep and names what is missing
    r = eq_test::runEquilibria({"collect", dir});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("7 of 8 runs finished") && r.out.contains("## Failed runs") &&
                 r.out.contains(QFileInfo(killed_dir).fileName()),
             qPrintable(r.out));
    r = eq_test::runEquilibria({"sweep", dir, "--resubmit-failed"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("7 done, 0 running or queued, 1 to run"), qPrintable(r.err));
    r = eq_test::runEquilibria({"collect", dir});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(readFile(dir + "/collect/runs.csv"), readFile(clean_ + "/collect/runs.csv"));
    compareRunFiles(clean_, dir);
    // the resubmitted run has its manifest too, with the clean run's result hashes
    QVERIFY2(r.out.contains("manifests: 8 of 8 finished runs covered"), qPrintable(r.out));
    const QJsonArray a = readJson(dir + "/manifest.json").value("runs").toArray();
    const QJsonArray b = readJson(clean_ + "/manifest.json").value("runs").toArray();
    QCOMPARE(a.size(), b.size());
    for (int i = 0; i < a.size(); ++i)
      QVERIFY2(a[i].toObject().value("results_sha256") == b[i].toObject().value("results_sha256"),
               qPrintable(a[i].toObject().value("id").toString()));
  }

  void slurmSweepWithACancelledTaskEqualsTheLocalOne() {
    if (!qEnvironmentVariableIsSet("EQ_TEST_SLURM"))
      QSKIP("the Slurm backend is tested by the CTest test test_sweep_slurm");
    const QString state = tmp_.path() + "/slurm-cluster";
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (!env.contains("EQ_SLURM_PORT"))
      env.insert("EQ_SLURM_PORT", "16817");  // beside any cluster already running here
    QProcess start;
    start.setProcessEnvironment(env);
    start.start("bash", {kScripts + "/slurm-start.sh", state});
    if (!start.waitForFinished(60000) || start.exitCode() != 0)
      QSKIP(qPrintable("Slurm cannot start on this machine, the Slurm backend is not tested: " +
                       QString::fromUtf8(start.readAllStandardError()).trimmed()));
    env.insert("SLURM_CONF", state + "/slurm.conf");
    struct Stop {
      QString script, state;
      ~Stop() { QProcess::execute("bash", {script, state}); }
    } stop{kScripts + "/slurm-stop.sh", state};
    if (clean_.isEmpty()) {  // run alone: the local reference first
      clean_ = tmp_.path() + "/clean";
      const Result r = eq_test::runEquilibria(QStringList{"sweep"} + kSweepArgs +
                                              QStringList{"--out", clean_, "--jobs", "2"});
      QVERIFY2(r.code == 0, qPrintable(r.err));
      QVERIFY2(eq_test::runEquilibria({"collect", clean_}).code == 0, "collect failed");
    }
    auto slurm = [&](const QString& program, const QStringList& args) {
      QProcess p;
      p.setProcessEnvironment(env);
      p.start(program, args);
      p.waitForFinished(30000);
      return QString::fromUtf8(p.readAllStandardOutput()).trimmed();
    };
    auto waitUntilQueueEmpty = [&](const QString& job) {
      QElapsedTimer t;
      t.start();
      while (t.elapsed() < 240000 && !slurm("squeue", {"-h", "-j", job}).isEmpty())
        QThread::msleep(200);
      return slurm("squeue", {"-h", "-j", job}).isEmpty();
    };

    const QString dir = tmp_.path() + "/slurm";
    Result r = eq_test::runEquilibria(
        QStringList{"sweep"} + kSweepArgs +
            QStringList{"--out", dir, "--backend", "slurm", "--mem", "300M", "--time", "00:10:00"},
        60000, env);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString job = r.out.trimmed();
    QVERIFY2(QFile::exists(dir + "/sweep.sbatch") &&
                 readFile(dir + "/sweep.sbatch").contains("--array=0-7"),
             qPrintable(job));
    // cancel one array task while it babbles
    QString cancelled_dir;
    QElapsedTimer t;
    t.start();
    int task = -1;
    while (task < 0 && t.elapsed() < 120000) {
      for (const QJsonValue& v : sweepRuns(dir)) {
        const QString rd = dir + "/" + v.toObject().value("dir").toString();
        if (readJson(rd + "/task.json").value("state").toString() == "running" &&
            !QFile::exists(rd + "/report.json")) {
          task = v.toObject().value("index").toInt();
          cancelled_dir = rd;
          break;
        }
      }
      QThread::msleep(20);
    }
    QVERIFY2(task >= 0, "no array task seen running");
    slurm("scancel", {QString("%1_%2").arg(job).arg(task)});
    QVERIFY2(waitUntilQueueEmpty(job), "the job array did not finish");
    r = eq_test::runEquilibria({"sweep-status", dir}, 60000, env);
    QVERIFY2(r.out.contains("7 done, 0 running, 0 queued, 1 failed"), qPrintable(r.out));
    // resubmit: a new job for the one task, which resumes or redoes its run
    r = eq_test::runEquilibria({"sweep", dir, "--resubmit-failed"}, 60000, env);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString job2 = r.out.trimmed();
    QVERIFY2(job2 != job && !job2.isEmpty(), qPrintable(r.out));
    QVERIFY2(readJson(dir + "/sweep.json")
                     .value("slurm_submissions")
                     .toArray()
                     .last()
                     .toObject()
                     .value("array")
                     .toString() == QString::number(task),
             "resubmitted the wrong tasks");
    QVERIFY2(waitUntilQueueEmpty(job2), "the resubmitted task did not finish");
    r = eq_test::runEquilibria({"collect", dir}, 120000, env);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(readFile(dir + "/collect/runs.csv"), readFile(clean_ + "/collect/runs.csv"));
    compareRunFiles(clean_, dir);
    QCOMPARE(readJson(cancelled_dir + "/task.json").value("attempt").toInt(), 2);
  }
};

QTEST_GUILESS_MAIN(TestSweep)
#include "test_sweep.moc"
