// Tests for `equilibria compare` and `equilibria figures` (app/cli_compare.cpp,
// app/cli_figures.cpp): a CI-sized comparison (two methods, one seed, small budget) writes its
// table and files, and the figures of it and of a short run are exported as PNG and PDF.
#include <QImage>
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
Result run(const QStringList& args) { return eq_test::runEquilibria(args); }
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";

QByteArray readFile(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// Sample records in each run's journal under DIR/runs (0 for a run without one yet).
std::vector<int> journalSamples(const QString& dir, const QStringList& runs) {
  std::vector<int> n;
  for (const QString& r : runs)
    n.push_back(readFile(dir + "/runs/" + r + "/journal.eqj").count("\"type\":\"sample\""));
  return n;
}

/// compare.json without what differs between two equal comparisons (wall and CPU times).
QJsonObject compareNumbers(const QString& dir);

QJsonObject readJson(const QString& path) {
  QFile f(path);
  f.open(QIODevice::ReadOnly);
  return QJsonDocument::fromJson(f.readAll()).object();
}

QJsonObject compareNumbers(const QString& dir) {
  QJsonObject o = readJson(dir + "/compare.json");
  for (const char* k : {"wall_s", "sum_of_run_s", "cpu_s"}) o.remove(k);
  QJsonArray runs;
  for (const QJsonValue& v : o.value("runs").toArray()) {
    QJsonObject r = v.toObject();
    r.remove("timing");
    runs.append(r);
  }
  o.insert("runs", runs);
  return o;
}

/// A PNG that opens, has the asked size and is not blank (several distinct colours).
bool looksLikeAFigure(const QString& path) {
  QImage img(path);
  if (img.isNull() || img.width() < 400 || img.height() < 300) return false;
  QSet<QRgb> colours;
  for (int y = 0; y < img.height(); y += 7)
    for (int x = 0; x < img.width(); x += 7) colours.insert(img.pixel(x, y));
  return colours.size() > 5;
}
}  // namespace

class TestCompare : public QObject {
  Q_OBJECT
 private:
  QTemporaryDir dir_;
  QString compareDir() const { return dir_.path() + "/cmp"; }

 private slots:
  void ciSizedCompareWritesTableAndFiles() {
    QElapsedTimer t;
    t.start();
    const Result r =
        run({"compare", kFast, "--methods", "ours,uniform", "--seeds", "3", "--samples", "60",
             "--set", "evaluation.evaluate_every=30", "--out", compareDir()});
    qInfo("compare took %.1f s", t.elapsed() / 1000.0);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(t.elapsed() < 60000);
    QVERIFY2(r.out.contains("| ours (lambda = 1) |") && r.out.contains("| uniform babbling |"),
             qPrintable(r.out));
    QVERIFY(r.out.contains("1.6 +- 1.1") &&
            r.out.contains("87.8 +- 48.3"));  // the paper beside ours
    for (const char* f : {"compare.json", "summary.md", "summary.csv", "error_vs_samples.csv",
                          "runs/ours-seed3/grid.csv", "runs/ours-seed3/dataset.csv",
                          "runs/uniform-seed3/error_vs_samples.csv"})
      QVERIFY2(QFile::exists(compareDir() + "/" + f), f);
    const QJsonObject report = readJson(compareDir() + "/compare.json");
    QCOMPARE(report.value("format").toString(), QString("equilibria-compare"));
    QCOMPARE(report.value("runs").toArray().size(), 2);
    for (const QJsonValue& v : report.value("runs").toArray()) {
      const QJsonObject o = v.toObject();
      QVERIFY(o.value("ok").toBool());
      QCOMPARE(o.value("samples").toInt(), 60);
      QCOMPARE(o.value("error_vs_samples").toArray().size(), 2);  // at 30 and 60 samples
    }
    const QJsonArray summary = report.value("summary").toArray();
    QCOMPARE(summary.size(), 2);
    QCOMPARE(summary.at(0).toObject().value("method").toString(), QString("ours"));
    QVERIFY(!report.value("checks").toArray().isEmpty());
  }

  // SIGINT mid-comparison: both parallel runs finish their sample in flight, report.json says
  // "interrupted" with the command that resumes, exit 130; a second SIGINT stops at once; and
  // --resume then ends with the bits of a comparison that was never stopped
  void stopSignalsStopEveryRunCleanlyAndResumeGivesTheSameBits() {
    const QStringList args{
        "compare", kFast,       "--methods", "ours,uniform", "--seeds",
        "3",       "--samples", "150",       "--set",        "evaluation.evaluate_every=30",
        "--jobs",  "2"};
    const QStringList runs{"ours-seed3", "uniform-seed3"};
    const QString ref = dir_.path() + "/cmp-ref", stopped = dir_.path() + "/cmp-stopped";
    Result r = run(args + QStringList{"--out", ref});
    QVERIFY2(r.code == 0, qPrintable(r.err));

    // 1. one SIGINT once both runs have a few samples in their journals
    auto startAndWait = [&](QProcess& p, const QStringList& extra, int at_least) {
      p.start(EQ_BINARY_DIR "/app/equilibria", args + QStringList{"--out", stopped} + extra);
      if (!p.waitForStarted()) return false;
      while (!p.waitForFinished(5)) {
        const std::vector<int> n = journalSamples(stopped, runs);
        if (n[0] >= at_least && n[1] >= at_least) return true;
      }
      return false;  // finished before it could be stopped
    };
    QProcess first;
    QVERIFY2(startAndWait(first, {}, 5), "the comparison ended before it could be stopped");
    ::kill(static_cast<pid_t>(first.processId()), SIGINT);
    QVERIFY(first.waitForFinished(120000));
    const QString err = first.readAllStandardError();
    QCOMPARE(first.exitStatus(), QProcess::NormalExit);
    QCOMPARE(first.exitCode(), 130);
    const QJsonObject report = readJson(stopped + "/report.json");
    QCOMPARE(report.value("status").toString(), QString("interrupted"));
    QVERIFY(report.value("resume").toString().endsWith("--resume"));
    QVERIFY2(err.contains("to continue it: equilibria compare") && err.contains("--resume"),
             qPrintable(err));
    QVERIFY(!QFile::exists(stopped + "/compare.json"));  // no summary of unfinished runs
    const std::vector<int> at_stop = journalSamples(stopped, runs);
    for (const QJsonValue& v : report.value("runs").toArray()) {
      const QJsonObject o = v.toObject();
      QCOMPARE(o.value("status").toString(), QString("interrupted"));
      QVERIFY(o.value("samples").toInt() > 0 && o.value("samples").toInt() < 150);
      // every sample of the run is in its journal, whole (the last byte ends a record)
      const QString journal = stopped + "/" + o.value("dir").toString() + "/journal.eqj";
      QVERIFY(readFile(journal).endsWith('\n'));
      QCOMPARE(int(readFile(journal).count("\"type\":\"sample\"")), o.value("samples").toInt());
    }

    // 2. resumed, then two SIGINTs: the second stops it at once (killed by the signal). Two
    // signals sent before the first is delivered merge into one, and a process that stops within
    // the pause has nothing left to kill: then it is resumed and tried again
    bool killed_by_second = false;
    for (int attempt = 0; attempt < 6 && !killed_by_second; ++attempt) {
      const std::vector<int> before = journalSamples(stopped, runs);
      QProcess second;
      if (!startAndWait(second, {"--resume"}, std::max(before[0], before[1]) + 3)) break;
      ::kill(static_cast<pid_t>(second.processId()), SIGINT);
      QThread::msleep(static_cast<unsigned long>(5 + 10 * attempt));
      ::kill(static_cast<pid_t>(second.processId()), SIGINT);
      QVERIFY(second.waitForFinished(120000));
      killed_by_second = second.exitStatus() == QProcess::CrashExit;
      if (!killed_by_second) QCOMPARE(second.exitCode(), 130);  // the first one stopped it
    }
    QVERIFY2(killed_by_second, "no second SIGINT arrived while the first was being handled");

    // 3. resumed to the end: the same files as the comparison never stopped
    r = run(args + QStringList{"--out", stopped, "--resume"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(!QFile::exists(stopped + "/report.json"));  // the interrupted report is gone
    for (const QString& run_dir : runs)
      for (const char* f : {"dataset.csv", "error_vs_samples.csv", "grid.csv"}) {
        const QString a = ref + "/runs/" + run_dir + "/" + f;
        const QString b = stopped + "/runs/" + run_dir + "/" + f;
        QVERIFY2(!readFile(a).isEmpty() && readFile(a) == readFile(b), qPrintable(b));
      }
    QCOMPARE(compareNumbers(stopped), compareNumbers(ref));
  }

  void badMethodIsAUsageError() {
    const Result r =
        run({"compare", kFast, "--methods", "ours,dstal", "--out", dir_.path() + "/bad"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("unknown method 'dstal'") && r.err.contains("distal"),
             qPrintable(r.err));
  }

  void figuresOfARunAndACompareAreExported() {
    const QString run_dir = dir_.path() + "/run", figs = dir_.path() + "/figs";
    Result r = run({"run", kFast, "--samples", "60", "--set", "evaluation.stiffness.projections=4",
                    "--set", "evaluation.stiffness.measure_at=0,4", "--out", run_dir});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = run({"figures", run_dir, compareDir(), "--out", figs});
    QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
    for (const char* f :
         {"fig4a_grid_reaching", "fig4b_circle", "fig5a_samples", "fig5b_elbow_stimulation",
          "fig6a_error_vs_samples", "fig6b_accuracy_stimulation", "fig7a_stiffness_ellipses",
          "fig7b_stimulation_force"}) {
      QVERIFY2(looksLikeAFigure(figs + "/" + f + ".png"), f);
      QVERIFY2(QFileInfo(figs + "/" + f + ".pdf").size() > 1000, f);
    }
    QFile index(figs + "/README.md");
    QVERIFY(index.open(QIODevice::ReadOnly));
    const QString text = index.readAll();
    QVERIFY2(text.contains("fig6b_accuracy_stimulation.png") && text.contains("Fig. 4a"),
             qPrintable(text));
    QVERIFY(QFile::exists(figs + "/index.html"));
  }

  void figuresOfANonReportIsAUsageError() {
    const Result r = run({"figures", dir_.path(), "--out", dir_.path() + "/none"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("neither a run directory"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCompare)
#include "test_compare.moc"
