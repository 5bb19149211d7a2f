// Tests for the `equilibria` CLI: exit codes and messages for good and bad input.
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {
using eq_test::Result;
Result run(const QStringList& args) { return eq_test::runEquilibria(args); }
const QString kArm = EQ_PROJECTS_DIR "/human-arm.json";
}  // namespace

class TestCli : public QObject {
  Q_OBJECT
 private slots:
  void settlePrintsTheU0Equilibrium() {
    const Result r = run({"settle", kArm, "--u", "0.23,0.1,0.1,0.1,0.2,0.1"});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("x = 0.50094 m, y = 0.00088 m"), qPrintable(r.out));
    QVERIFY(r.out.contains("EF") && r.out.contains("force [N]"));
  }
  void badStimulationsExitWithCode2_data() {
    QTest::addColumn<QString>("u");
    QTest::addColumn<QString>("message");
    QTest::newRow("count") << "0.1,0.2"
                           << "expected 6 stimulations";
    QTest::newRow("range") << "0.1,0.1,0.1,0.1,1.5,0.1"
                           << "entry 5 (SF) = 1.500000 is out of range [0, 1]";
    QTest::newRow("negative") << "-0.1,0.1,0.1,0.1,0.1,0.1"
                              << "entry 1 (EF)";
    QTest::newRow("text") << "a,b,c,d,e,f"
                          << "'a' is not a number";
  }
  void badStimulationsExitWithCode2() {
    QFETCH(QString, u);
    QFETCH(QString, message);
    const Result r = run({"settle", kArm, "--u", u});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
  }
  void badProjectFilesExitWithCode2() {
    QTemporaryDir dir;
    Result r = run({"settle", dir.path() + "/missing.json", "--u", "0,0,0,0,0,0"});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.contains("file not found"));
    QFile f(dir.path() + "/broken.json");
    f.open(QIODevice::WriteOnly);
    f.write("{ not json");
    f.close();
    r = run({"settle", f.fileName(), "--u", "0,0,0,0,0,0"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("malformed JSON"), qPrintable(r.err));
  }
  void sameSeedGivesTheSameReportBitForBit() {
    QTemporaryDir a, b;
    const QStringList common{"run",       EQ_PROJECTS_DIR "/human-arm-fast.json",
                             "--samples", "40",
                             "--set",     "evaluation.stiffness.projections=5",
                             "--set",     "evaluation.stiffness.measure_at=0,5",
                             "--out"};
    QCOMPARE(run(common + QStringList{a.path()}).code, 0);
    QCOMPARE(run(common + QStringList{b.path()}).code, 0);
    for (const char* f :
         {"dataset.csv", "grid.csv", "circle.csv", "stiffness.csv", "error_vs_samples.csv"}) {
      QFile fa(a.path() + "/" + f), fb(b.path() + "/" + f);
      QVERIFY(fa.open(QIODevice::ReadOnly) && fb.open(QIODevice::ReadOnly));
      QVERIFY2(fa.readAll() == fb.readAll(), f);
    }
    // everything in the report but the wall-clock timings is identical
    auto report = [](const QString& dir) {
      QFile f(dir + "/report.json");
      f.open(QIODevice::ReadOnly);
      QJsonObject o = QJsonDocument::fromJson(f.readAll()).object();
      o.remove("timing");
      return o;
    };
    QCOMPARE(report(a.path()), report(b.path()));
  }
  void unknownCommandExitsWithCode2() { QCOMPARE(run({"fly"}).code, 2); }
  void fastRunWritesReportAndTrainedProject() {
    QTemporaryDir dir;
    const Result r = run({"run", EQ_PROJECTS_DIR "/human-arm-fast.json", "--samples", "60", "--set",
                          "evaluation.circle_enabled=false", "--out", dir.path()});
    QCOMPARE(r.code, 0);
    for (const char* f : {"report.json", "dataset.csv", "error_vs_samples.csv", "grid.csv",
                          "circle.csv", "stiffness.csv", "trained-project.json"})
      QVERIFY2(QFile::exists(dir.path() + "/" + f), f);
    QVERIFY(r.out.contains("grid reaching error"));
    // the trained project answers reach queries
    const Result q = run({"reach", dir.path() + "/trained-project.json", "--target", "0.5,0.0"});
    QCOMPARE(q.code, 0);
    QVERIFY2(q.out.contains("reached:"), qPrintable(q.out));
  }
};

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
