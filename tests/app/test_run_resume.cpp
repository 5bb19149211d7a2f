// `equilibria run --resume` end to end: runs killed with SIGKILL at random moments (and while a
// grid evaluation runs, inside a checkpoint write, and with a torn last journal record) resume
// to the bits of a run that was never stopped, from a checkpoint or by a full replay; a torn or
// corrupt checkpoint falls back to the one before or to a full replay; SIGINT / SIGTERM stop
// cleanly; the --resume contract of the sweep tools.
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRandomGenerator>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <csignal>

#include "tests/support/run_equilibria.h"

namespace {

const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
const QString kBinary = EQ_BINARY_DIR "/app/equilibria";
// 60 samples with the grid every 20: long enough to be killed often, short enough for CTest
const QStringList kSettings{"--samples", "60", "--set", "evaluation.evaluate_every=20"};

QByteArray readFile(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

QStringList runArgs(const QString& out, int seed, bool resume, int checkpoint_every = -1) {
  QStringList a{"run", kFast, "--out", out, "--seed", QString::number(seed)};
  a += kSettings;
  if (resume) a << "--resume";
  if (checkpoint_every >= 0) a << "--checkpoint-every" << QString::number(checkpoint_every);
  return a;
}

/// Temporary files of checkpoint writes in `dir` (a kill inside a write leaves one behind).
QStringList checkpointTemporaries(const QString& dir) {
  return QDir(dir).entryList(QStringList{".checkpoint-*.eq-tmp-*"}, QDir::Files | QDir::Hidden);
}

/// Sample records and whether the last record is a sample that completes a multiple of 20
/// (the grid evaluation after it is running or due).
struct JournalState {
  int samples{0};
  bool grid_pending{false};
};
JournalState journalState(const QString& path) {
  JournalState s;
  int last_grid_at = -1;
  for (const QByteArray& line : readFile(path).split('\n')) {
    if (line.contains("\"type\":\"sample\"")) ++s.samples;
    if (line.contains("\"type\":\"grid\"")) last_grid_at = s.samples;
  }
  s.grid_pending = s.samples > 0 && s.samples % 20 == 0 && last_grid_at != s.samples;
  return s;
}

/// The numbers of report.json without the parts that differ between runs (wall times, journal).
QJsonObject reportNumbers(const QString& dir) {
  QJsonObject o = QJsonDocument::fromJson(readFile(dir + "/report.json")).object();
  o.remove("timing");
  o.remove("journal");
  return o;
}

/// What report.json says about the journal and the resume.
QJsonObject reportJournal(const QString& dir) {
  return QJsonDocument::fromJson(readFile(dir + "/report.json"))
      .object()
      .value("journal")
      .toObject();
}

/// Starts a run of `seed` in `dir` and kills it (SIGKILL) once its journal holds `samples`.
void runAndKillAt(const QString& dir, int seed, int samples, int checkpoint_every) {
  QProcess p;
  p.start(kBinary, runArgs(dir, seed, false, checkpoint_every));
  QVERIFY(p.waitForStarted());
  while (journalState(dir + "/journal.eqj").samples < samples && !p.waitForFinished(2)) {
  }
  QCOMPARE(p.state(), QProcess::Running);
  p.kill();
  p.waitForFinished();
}

/// The files a resumed run must share with the uninterrupted one, bit for bit.
void compareWithReference(const QString& dir, const QString& ref) {
  for (const char* name :
       {"dataset.csv", "trained-project.json", "error_vs_samples.csv", "grid.csv"}) {
    QVERIFY(!readFile(ref + "/" + name).isEmpty());
    QVERIFY2(readFile(dir + "/" + name) == readFile(ref + "/" + name), name);
  }
  QCOMPARE(reportNumbers(dir), reportNumbers(ref));
}

}  // namespace

class TestRunResume : public QObject {
  Q_OBJECT

 private slots:
  void killedRunsResumeToTheSameBits() {
    QRandomGenerator random(2018);  // fixed: the test repeats its kill schedule
    int kills = 0, grid_kills = 0, checkpoint_kills = 0, torn = 0, from_checkpoint = 0;
    // seeds 1 and 2 checkpoint every 10 samples and resume from checkpoints; seed 3 has none and
    // replays its whole journal; seed 1's reference run has none: checkpoints change no bit
    for (int seed : {1, 2, 3}) {
      const int every = seed == 3 ? 0 : 10;
      QTemporaryDir ref, killed;
      const eq_test::Result r =
          eq_test::runEquilibria(runArgs(ref.path(), seed, false, seed == 1 ? 0 : every));
      QVERIFY2(r.code == 0, qPrintable(r.err));
      const QString journal = killed.path() + "/journal.eqj";
      int seed_kills = 0;
      for (int attempt = 0; attempt < 40; ++attempt) {
        // every third kill while a grid evaluation runs, with checkpoints every third inside a
        // checkpoint write (the test hook holds each write half done for 300 ms), the others
        // after a random number of new samples (progress, not wall time: the schedule holds on
        // a fast or a loaded machine) plus a random few milliseconds, so that kills land in
        // settling, training and writes
        const bool at_grid = seed_kills < 7 && seed_kills % 3 == 1;
        const bool at_checkpoint = every > 0 && seed_kills < 7 && seed_kills % 3 == 2;
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        if (at_checkpoint) env.insert("EQ_CHECKPOINT_WRITE_DELAY_MS", "300");
        p.setProcessEnvironment(env);
        p.start(kBinary, runArgs(killed.path(), seed, attempt > 0, every));
        QVERIFY(p.waitForStarted());
        const QStringList old_temporaries = checkpointTemporaries(killed.path());
        const int start_samples = journalState(journal).samples;
        const int new_samples = 1 + static_cast<int>(random.bounded(5));
        const int extra_ms = static_cast<int>(random.bounded(40));
        bool killed_it = false;
        while (seed_kills < 7 && !p.waitForFinished(2)) {
          const JournalState now = journalState(journal);
          const bool grid_now = at_grid && now.grid_pending;
          bool writing_now = false;
          if (at_checkpoint)
            for (const QString& t : checkpointTemporaries(killed.path()))
              writing_now = writing_now || !old_temporaries.contains(t);
          const bool due = at_grid         ? grid_now || now.samples >= start_samples + 25
                           : at_checkpoint ? writing_now || now.samples >= start_samples + 25
                                           : now.samples >= start_samples + new_samples;
          if (due) {
            if (!grid_now && !writing_now) QThread::msleep(static_cast<unsigned long>(extra_ms));
            p.kill();  // SIGKILL
            p.waitForFinished();
            killed_it = true;
            grid_kills += grid_now ? 1 : 0;
            checkpoint_kills += writing_now ? 1 : 0;
            break;
          }
        }
        if (!killed_it) {
          // it may have finished inside the loop above (waitForFinished is false once it has)
          QVERIFY(p.state() == QProcess::NotRunning || p.waitForFinished(300000));
          QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
          break;
        }
        ++seed_kills;
        // a kill inside a journal write leaves a torn record: emulate one now and then
        if (seed_kills % 4 == 0 && QFile::exists(journal)) {
          QFile f(journal);
          QVERIFY(f.open(QIODevice::Append));
          f.write("0badc0de {\"type\":\"sample\",\"index\":");
          ++torn;
        }
      }
      kills += seed_kills;
      QCOMPARE(seed_kills, 7);
      // the same dataset, weights, history and report numbers as the run never stopped
      compareWithReference(killed.path(), ref.path());
      // the last resume: from a checkpoint when there are any
      const QJsonObject j = reportJournal(killed.path());
      if (every == 0) QCOMPARE(j.value("resumed_from_checkpoint").toInt(), 0);
      from_checkpoint += j.value("resumed_from_checkpoint").toInt() > 0 ? 1 : 0;
    }
    qInfo(
        "survived %d SIGKILLs (%d during a grid evaluation, %d inside a checkpoint write, %d "
        "with a torn last record; %d of 2 last resumes from a checkpoint)",
        kills, grid_kills, checkpoint_kills, torn, from_checkpoint);
    QVERIFY(kills >= 20);
    QVERIFY(grid_kills >= 3);
    QVERIFY(checkpoint_kills >= 3);
  }

  void aResumeUsesTheNewestCheckpointAndReplaysOnlyTheSamplesAfterIt() {
    QTemporaryDir ref, dir;
    QCOMPARE(eq_test::runEquilibria(runArgs(ref.path(), 8, false, 0)).code, 0);
    runAndKillAt(dir.path(), 8, 35, 10);
    const int in_journal = journalState(dir.path() + "/journal.eqj").samples;
    const eq_test::Result r = eq_test::runEquilibria(runArgs(dir.path(), 8, true, 10));
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("continuing from the checkpoint at sample"), qPrintable(r.err));
    const QJsonObject j = reportJournal(dir.path());
    const int at = j.value("resumed_from_checkpoint").toInt();
    // the newest complete checkpoint: the last multiple of 10 (or the one before, if the kill
    // came inside the write of the last)
    QVERIFY2(at >= in_journal / 10 * 10 - 10 && at <= in_journal && at % 10 == 0 && at >= 30,
             qPrintable(QString("checkpoint %1 of %2 samples").arg(at).arg(in_journal)));
    QCOMPARE(j.value("replayed_samples").toInt(), in_journal - at);
    QVERIFY(j.value("replayed_samples").toInt() <= 20);
    compareWithReference(dir.path(), ref.path());
  }

  void aTornOrCorruptCheckpointFallsBackToThePreviousOrAFullReplay() {
    QTemporaryDir ref;
    QCOMPARE(eq_test::runEquilibria(runArgs(ref.path(), 9, false, 0)).code, 0);
    // the newest checkpoint corrupt: the one before it
    {
      QTemporaryDir dir;
      runAndKillAt(dir.path(), 9, 45, 20);  // checkpoints at 20 (slot 1) and 40 (slot 0)
      const QString newest = dir.path() + "/checkpoint-0.eqc";
      QVERIFY(QFile::exists(newest) && QFile::exists(dir.path() + "/checkpoint-1.eqc"));
      QByteArray bytes = readFile(newest);
      bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x04);
      QFile f(newest);
      QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
      f.write(bytes);
      f.close();
      const eq_test::Result r = eq_test::runEquilibria(runArgs(dir.path(), 9, true, 20));
      QVERIFY2(r.code == 0, qPrintable(r.err));
      QVERIFY2(r.err.contains("checkpoint-0.eqc: the state fails its checksum; not used"),
               qPrintable(r.err));
      QCOMPARE(reportJournal(dir.path()).value("resumed_from_checkpoint").toInt(), 20);
      compareWithReference(dir.path(), ref.path());
    }
    // the newest torn and the other one corrupt: a full replay
    {
      QTemporaryDir dir;
      runAndKillAt(dir.path(), 9, 45, 20);
      const int in_journal = journalState(dir.path() + "/journal.eqj").samples;
      QFile torn(dir.path() + "/checkpoint-0.eqc");
      QVERIFY(torn.resize(torn.size() - 100));
      QByteArray bytes = readFile(dir.path() + "/checkpoint-1.eqc");
      bytes[3] = static_cast<char>(bytes[3] ^ 0x01);  // in the header's CRC
      QFile f(dir.path() + "/checkpoint-1.eqc");
      QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
      f.write(bytes);
      f.close();
      const eq_test::Result r = eq_test::runEquilibria(runArgs(dir.path(), 9, true, 20));
      QVERIFY2(r.code == 0, qPrintable(r.err));
      QVERIFY2(r.err.contains("checkpoint-0.eqc: the state is") && r.err.contains("(torn)"),
               qPrintable(r.err));
      QVERIFY2(r.err.contains("checkpoint-1.eqc: the header fails its checksum"),
               qPrintable(r.err));
      const QJsonObject j = reportJournal(dir.path());
      QCOMPARE(j.value("resumed_from_checkpoint").toInt(), 0);
      QCOMPARE(j.value("replayed_samples").toInt(), in_journal);
      compareWithReference(dir.path(), ref.path());
    }
  }

  void stopSignalsStopCleanlyAndSayHowToResume_data() {
    QTest::addColumn<int>("signal_number");
    QTest::addColumn<int>("exit_code");
    QTest::newRow("SIGINT") << int(SIGINT) << 130;
    QTest::newRow("SIGTERM") << int(SIGTERM) << 143;
  }
  void stopSignalsStopCleanlyAndSayHowToResume() {
    QFETCH(int, signal_number);
    QFETCH(int, exit_code);
    QTemporaryDir ref, dir;
    QCOMPARE(eq_test::runEquilibria(runArgs(ref.path(), 4, false)).code, 0);
    QProcess p;
    p.start(kBinary, runArgs(dir.path(), 4, false));
    QVERIFY(p.waitForStarted());
    while (journalState(dir.path() + "/journal.eqj").samples < 10 && !p.waitForFinished(5)) {
    }
    QCOMPARE(p.state(), QProcess::Running);
    ::kill(static_cast<pid_t>(p.processId()), signal_number);
    QVERIFY(p.waitForFinished(120000));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), exit_code);
    const QString err = p.readAllStandardError();
    QVERIFY2(err.contains("--resume"), qPrintable(err));
    const QJsonObject report =
        QJsonDocument::fromJson(readFile(dir.path() + "/report.json")).object();
    QCOMPARE(report.value("status").toString(), QString("interrupted"));
    const int stopped_at = report.value("samples").toInt();
    QVERIFY(stopped_at >= 10 && stopped_at < 60);
    QCOMPARE(journalState(dir.path() + "/journal.eqj").samples, stopped_at);
    const eq_test::Result resumed = eq_test::runEquilibria(runArgs(dir.path(), 4, true));
    QVERIFY2(resumed.code == 0, qPrintable(resumed.err));
    QCOMPARE(readFile(dir.path() + "/dataset.csv"), readFile(ref.path() + "/dataset.csv"));
    QCOMPARE(readFile(dir.path() + "/trained-project.json"),
             readFile(ref.path() + "/trained-project.json"));
  }

  void resumeContract() {
    QTemporaryDir dir;
    // no journal: a new run, and it says so
    eq_test::Result r = eq_test::runEquilibria(runArgs(dir.path(), 5, true));
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("holds no journal; starting a new run"), qPrintable(r.err));
    QCOMPARE(QJsonDocument::fromJson(readFile(dir.path() + "/report.json"))
                 .object()
                 .value("status")
                 .toString(),
             QString("ok"));
    // a finished run: exit 0 without redoing it
    const QByteArray report = readFile(dir.path() + "/report.json");
    r = eq_test::runEquilibria(runArgs(dir.path(), 5, true));
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains("is finished"), qPrintable(r.err));
    QCOMPARE(readFile(dir.path() + "/report.json"), report);
    // other settings: refused, naming what differs
    r = eq_test::runEquilibria(runArgs(dir.path(), 6, true));
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("seed: 5 in the journal, 6 now"), qPrintable(r.err));
  }

  void compareResumesUnfinishedRunsAndSkipsFinishedOnes() {
    QTemporaryDir ref, dir;
    const QStringList options{
        "--methods", "ours,uniform", "--seeds", "1",     "--samples",
        "40",        "--jobs",       "1",       "--set", "evaluation.evaluate_every=20"};
    QCOMPARE(
        eq_test::runEquilibria(QStringList{"compare", kFast, "--out", ref.path()} + options).code,
        0);
    QProcess p;
    p.start(kBinary, QStringList{"compare", kFast, "--out", dir.path()} + options);
    QVERIFY(p.waitForStarted());
    // kill it inside the second run (uniform), when the first (ours) is finished
    const QString second = dir.path() + "/runs/uniform-seed1/journal.eqj";
    while (journalState(second).samples < 15 && !p.waitForFinished(5)) {
    }
    QCOMPARE(p.state(), QProcess::Running);
    p.kill();
    p.waitForFinished();
    const eq_test::Result r = eq_test::runEquilibria(
        QStringList{"compare", kFast, "--out", dir.path(), "--resume"} + options);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("[ours seed 1] finished before; not run again"), qPrintable(r.err));
    QVERIFY2(r.err.contains("[uniform seed 1] resuming"), qPrintable(r.err));
    QCOMPARE(readFile(dir.path() + "/summary.csv"), readFile(ref.path() + "/summary.csv"));
    QCOMPARE(readFile(dir.path() + "/runs/uniform-seed1/dataset.csv"),
             readFile(ref.path() + "/runs/uniform-seed1/dataset.csv"));
  }

  void aTrainedProjectContinuesItsDataset() {
    // 30 samples saved, then continued to 60: the same bits as 60 in one go
    QTemporaryDir first, second, ref;
    QStringList a{"run", kFast,       "--out", first.path(), "--seed",
                  "7",   "--samples", "30",    "--set",      "evaluation.evaluate_every=20"};
    QCOMPARE(eq_test::runEquilibria(a).code, 0);
    QCOMPARE(eq_test::runEquilibria(runArgs(ref.path(), 7, false)).code, 0);
    QStringList b{
        "run", first.path() + "/trained-project.json", "--out", second.path(), "--samples", "60"};
    const eq_test::Result r = eq_test::runEquilibria(b);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("continuing the 30 samples"), qPrintable(r.err));
    QCOMPARE(readFile(second.path() + "/dataset.csv"), readFile(ref.path() + "/dataset.csv"));
  }
};

QTEST_GUILESS_MAIN(TestRunResume)
#include "test_run_resume.moc"
