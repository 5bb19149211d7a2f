// Tests for the writes of `run` and `bench` (app/run_files.cpp, core/project/atomic_file): a
// write that fails is exit 1 with the path and the OS error, everything else is still written
// and the report says what is missing; the previous run's files survive; a symbolic link in
// the output directory is not written through; no temporary file is left (issue 16.1, 16.2).
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {
using eq_test::Result;
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
// a short run: 20 samples, no circle, no stiffness, no grid during babbling
QStringList shortRun(const QString& out) {
  return {"run",       kFast,
          "--samples", "20",
          "--set",     "evaluation.circle_enabled=false",
          "--set",     "evaluation.stiffness_enabled=false",
          "--set",     "evaluation.evaluate_every=0",
          "--out",     out};
}
QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}
QJsonObject report(const QString& dir) {
  return QJsonDocument::fromJson(readAll(dir + "/report.json")).object();
}
QStringList temporaries(const QString& dir) {
  QStringList out;
  for (const QString& n : QDir(dir).entryList(QDir::Files | QDir::Hidden | QDir::System))
    if (n.contains(".eq-tmp-")) out << n;
  return out;
}
// `equilibria ARGS` with the file-size limit of `blocks` KiB: writes beyond it fail (EFBIG)
Result runWithFileSizeLimit(int blocks, const QStringList& args) {
  QProcess p;
  QStringList quoted;
  for (const QString& a : args) quoted << "'" + a + "'";
  p.start("bash", {"-c", QString("trap '' XFSZ; ulimit -f %1; exec '%2' %3")
                             .arg(blocks)
                             .arg(EQ_BINARY_DIR "/app/equilibria", quoted.join(' '))});
  p.waitForFinished(300000);
  return {p.exitCode(), p.readAllStandardOutput(), p.readAllStandardError()};
}
}  // namespace

class TestRunFiles : public QObject {
  Q_OBJECT
 private slots:
  void benchJsonThatCannotBeWrittenIsExit1() {
    // --quick --no-peer: the write is what is tested (the full bench runs the project too)
    const Result r = eq_test::runEquilibria(
        {"bench", kFast, "--quick", "--no-peer", "--settles", "1", "--json", "/proc/x.json"});
    QVERIFY2(r.code == 1, qPrintable(r.out + r.err));
    QVERIFY2(r.err.contains("/proc/x.json: cannot create a temporary file in /proc ("),
             qPrintable(r.err));
  }
  void aSymlinkInTheOutputDirIsNotWrittenThroughAndTheRestIs() {
    QTemporaryDir out, elsewhere;
    const QString precious = elsewhere.path() + "/precious.csv";
    QFile f(precious);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("keep me\n");
    f.close();
    QVERIFY(QFile::link(precious, out.path() + "/dataset.csv"));
    const Result r = eq_test::runEquilibria(shortRun(out.path()));
    QVERIFY2(r.code == 1, qPrintable(r.err));
    QVERIFY2(r.err.contains("not written: " + out.path() + "/dataset.csv: is a symbolic link"),
             qPrintable(r.err));
    QCOMPARE(readAll(precious), QByteArray("keep me\n"));
    // everything else of the run is there, and the report says what is missing
    for (const char* name : {"grid.csv", "trained-project.json", "report.json"})
      QVERIFY2(QFile::exists(out.path() + "/" + name), name);
    const QJsonObject rep = report(out.path());
    QCOMPARE(rep.value("status").toString(), QString("incomplete"));
    QCOMPARE(rep.value("unwritten_files").toArray().size(), 1);
    QVERIFY(rep.value("unwritten_files").toArray()[0].toString().contains("dataset.csv"));
    QCOMPARE(rep.value("samples").toInt(), 20);
  }
  void aFullDiskKeepsThePreviousRunAndSaysWhatIsMissing() {
    QTemporaryDir out;
    const Result first = eq_test::runEquilibria(shortRun(out.path()));
    QVERIFY2(first.code == 0, qPrintable(first.err));
    const QByteArray trained = readAll(out.path() + "/trained-project.json");
    QVERIFY(trained.size() > 64 * 1024);  // bigger than the limit below
    // 64 KiB per file: the CSVs fit, the trained project does not
    const Result r = runWithFileSizeLimit(64, shortRun(out.path()) << "--seed"
                                                                   << "2");
    QVERIFY2(r.code == 1, qPrintable(r.err));
    QVERIFY2(
        r.err.contains(out.path() + "/trained-project.json: cannot be written (File too large)"),
        qPrintable(r.err));
    QCOMPARE(readAll(out.path() + "/trained-project.json"), trained);  // the previous one
    const QJsonObject rep = report(out.path());
    QCOMPARE(rep.value("seed").toInt(), 2);  // this run's report, written after the failure
    QCOMPARE(rep.value("status").toString(), QString("incomplete"));
    QVERIFY(temporaries(out.path()).isEmpty());
  }
};

QTEST_GUILESS_MAIN(TestRunFiles)
#include "test_run_files.moc"
