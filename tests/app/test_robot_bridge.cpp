// Loopback tests of the robot bridge through the `equilibria` binary: `run --robot` against
// `robot-server` gives the in-process dataset; a server that is killed, stalls, garbles a line or
// sends an out-of-range reading, and an emergency stop, each end the run with exit code 1, a
// clear message and the data so far saved.
#include <QElapsedTimer>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include "core/plant/robot_socket.h"
#include "core/project/project.h"
#include "tests/support/robot_server_process.h"
#include "tests/support/run_equilibria.h"

namespace {

const QString kBinary = EQ_BINARY_DIR "/app/equilibria";
const QString kFast = EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";

using eq_test::Result;
Result run(const QStringList& args, int timeout_ms = 120000) {
  return eq_test::runEquilibria(args, timeout_ms);
}

// `equilibria robot-server` on a free port (tests/support/robot_server_process.h)
class Server : public eq_test::RobotServerProcess {
 public:
  explicit Server(const QStringList& extra = {}) : RobotServerProcess(kBinary, kFast, extra) {}
};

// the run options every loopback test uses: bit-identical ramps, short timeouts
QStringList robotRun(const QString& out, int samples) {
  return {"run",       kFast,
          "--samples", QString::number(samples),
          "--out",     out,
          "--set",     "plant.connection.max_rate_per_s=0",
          "--set",     "plant.connection.reply_timeout_s=2",
          "--set",     "plant.connection.connect_timeout_s=1"};
}

QString readFile(const QString& path) {
  QFile f(path);
  f.open(QIODevice::ReadOnly);
  return f.readAll();
}

int datasetRows(const QString& dir) {
  return readFile(dir + "/dataset.csv").count('\n') - 1;  // without the header
}

// the saved project loads and holds the saved rows
void checkSavedSoFar(const QString& dir, int at_least) {
  const int rows = datasetRows(dir);
  QVERIFY2(rows >= at_least, qPrintable(QString("dataset.csv has %1 rows").arg(rows)));
  const eq::Project p = eq::loadProject((dir + "/trained-project.json").toStdString());
  QCOMPARE(int(p.dataset.samples.size()), rows);
  QVERIFY(readFile(dir + "/report.json").contains("\"status\": \"failed\""));
}

// a run in the background; waits until its stderr shows `marker`
class BackgroundRun {
 public:
  explicit BackgroundRun(const QStringList& args) { process_.start(kBinary, args); }
  bool waitFor(const QString& marker, int timeout_ms = 20000) {
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < timeout_ms && process_.state() != QProcess::NotRunning) {
      process_.waitForReadyRead(20);
      err_ += process_.readAllStandardError();
      if (err_.contains(marker)) return true;
    }
    return false;
  }
  Result finish(int timeout_ms = 30000) {
    process_.waitForFinished(timeout_ms);
    err_ += process_.readAllStandardError();
    return {process_.exitCode(), process_.readAllStandardOutput(), err_};
  }

 private:
  QProcess process_;
  QString err_;
};

}  // namespace

class TestRobotBridge : public QObject {
  Q_OBJECT
 private slots:
  void runAgainstServerGivesTheInProcessDataset() {
    QTemporaryDir local, remote;
    Server server;
    QVERIFY(server.port() > 0);
    const Result a = run(robotRun(local.path(), 20));
    const Result b = run(robotRun(remote.path(), 20) + QStringList{"--robot", server.address()});
    QVERIFY2(a.code == 0, qPrintable(a.err));
    QVERIFY2(b.code == 0, qPrintable(b.err));
    QVERIFY(b.err.contains("sample 20/20"));  // a robot run reports every sample
    QCOMPARE(datasetRows(remote.path()), 20);
    QCOMPARE(readFile(remote.path() + "/dataset.csv"), readFile(local.path() + "/dataset.csv"));
    // the evaluation reaches went over the wire too
    QCOMPARE(readFile(remote.path() + "/grid.csv"), readFile(local.path() + "/grid.csv"));
  }

  void robotRunReportsThePapersFig8Numbers() {
    // precision per batch of 100 noise-free samples (8b) and mean stimulation per muscle (8c)
    QTemporaryDir dir;
    const Result r = run({"run", kFast, "--samples", "250", "--out", dir.path()});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("8.0 +- 4.0"), qPrintable(r.out));  // the paper's robot result
    QVERIFY(r.out.contains("training precision, samples 100-199"));
    QVERIFY(r.out.contains("BI"));
    const QJsonObject report =
        QJsonDocument::fromJson(readFile(dir.path() + "/report.json").toUtf8()).object();
    QCOMPARE(report.value("status").toString(), QString("ok"));
    const QJsonArray batches =
        report.value("precision_per_batch").toObject().value("batches").toArray();
    QCOMPARE(batches.size(), 3);  // 1-99 (noise-free after sample 30), 100-199, 200-249
    QCOMPARE(batches[0].toObject().value("count").toInt(), 70);
    QCOMPARE(batches[1].toObject().value("first_sample").toInt(), 100);
    QVERIFY(batches[2].toObject().value("mean_error_mm").toDouble() < 8.0);
    const QJsonObject stim = report.value("mean_stimulation_per_muscle").toObject();
    QCOMPARE(stim.value("muscles").toArray().size(), 5);
    QCOMPARE(stim.value("grid").toArray().size(), 5);
    QVERIFY(readFile(dir.path() + "/precision_per_batch.csv").startsWith("first_sample,"));
    QVERIFY(readFile(dir.path() + "/stimulation_per_muscle.csv").contains("BI,"));
    QCOMPARE(readFile(dir.path() + "/training_targets.csv").count('\n'), 33);  // 8 rays x 2 x 2
    QVERIFY(report.value("grid").toObject().value("mean_error_mm").toDouble() < 8.0);
  }

  void killedServerEndsTheRunWithTheDataSaved() {
    QTemporaryDir dir;
    Server server;
    BackgroundRun r(robotRun(dir.path(), 400) + QStringList{"--robot", server.address()});
    QVERIFY(r.waitFor("sample 5/"));
    server.process().kill();
    const Result res = r.finish();
    QCOMPARE(res.code, 1);
    QVERIFY2(res.err.contains("robot 127.0.0.1:" + QString::number(server.port())),
             qPrintable(res.err));
    QVERIFY2(res.err.contains("connection lost"), qPrintable(res.err));
    QVERIFY2(res.err.contains("the run ended early"), qPrintable(res.err));
    checkSavedSoFar(dir.path(), 5);
  }

  void stalledServerIsReportedAtConnection() {
    // a fake robot that accepts the connection and never answers
    eq::ListenSocket silent;
    silent.listenOn("127.0.0.1", 0);
    QTemporaryDir dir;
    QElapsedTimer t;
    t.start();
    const Result res = run(robotRun(dir.path(), 20) +
                           QStringList{"--robot", "127.0.0.1:" + QString::number(silent.port())});
    QCOMPARE(res.code, 1);
    QVERIFY2(res.err.contains("no reply to 'hello' within 1 s"), qPrintable(res.err));
    QVERIFY(t.elapsed() < 10000);
  }

  void brokenServerEndsTheRunWithTheDataSaved_data() {
    QTest::addColumn<QString>("fault");
    QTest::addColumn<QString>("message");
    QTest::newRow("stalled") << "stall@1500"
                             << "no reply to 'set' within 0.5";
    QTest::newRow("garbled line") << "garble@1500"
                                  << "malformed reply to 'set'";
    QTest::newRow("out-of-range reply")
        << "out-of-range@1500"
        << "reply to 'read' out of range: hand_x_m = 1000 is outside [-2, 2]";
    QTest::newRow("died") << "die@1500"
                          << "connection lost";
  }
  void brokenServerEndsTheRunWithTheDataSaved() {
    QFETCH(QString, fault);
    QFETCH(QString, message);
    QTemporaryDir dir;
    Server server({"--inject-fault", fault});
    const Result res =
        run(robotRun(dir.path(), 60) + QStringList{"--robot", server.address(), "--set",
                                                   "plant.connection.reply_timeout_s=0.5"});
    QCOMPARE(res.code, 1);
    QVERIFY2(res.err.contains(message), qPrintable(res.err));
    QVERIFY2(res.err.contains("samples so far are saved in"), qPrintable(res.err));
    checkSavedSoFar(dir.path(), 3);  // ~285 requests per sample: the fault hits sample 5 or 6
  }

  void emergencyStopEndsTheRunWithTheDataSaved() {
    QTemporaryDir dir;
    Server server;
    BackgroundRun r(robotRun(dir.path(), 400) + QStringList{"--robot", server.address()});
    QVERIFY(r.waitFor("sample 3/"));
    const Result stop = run({"estop", server.address()});
    QCOMPARE(stop.code, 0);
    QVERIFY2(stop.out.contains("stopped"), qPrintable(stop.out));
    const Result res = r.finish();
    QCOMPARE(res.code, 1);
    // the stop lands during a 'set' or, between samples, on the next 'reset'
    QVERIFY2(res.err.contains(QRegularExpression("refused '(set|reset)': stopped: emergency stop")),
             qPrintable(res.err));
    checkSavedSoFar(dir.path(), 3);
  }

  void estopWithoutARobotFailsClearly() {
    eq::ListenSocket probe;
    probe.listenOn("127.0.0.1", 0);
    const int port = probe.port();
    probe.close();  // nothing listens there now
    const Result res = run({"estop", "127.0.0.1:" + QString::number(port), "--timeout", "0.5"});
    QCOMPARE(res.code, 1);
    QVERIFY2(res.err.contains("NOT STOPPED") && res.err.contains("cannot connect"),
             qPrintable(res.err));
    QCOMPARE(run({"estop", "nowhere"}).code, 2);
  }

  void robotServerRefusesToServeARemotePlant() {
    QTemporaryDir dir;
    QFile f(dir.path() + "/remote.json");
    f.open(QIODevice::WriteOnly);
    f.write(R"({"format": "equilibria-project", "schema_version": 1,
               "plant": {"kind": "remote", "controls": ["a", "b"]},
               "policy": {"u0": [0.1, 0.1]}})");
    f.close();
    const Result res = run({"robot-server", f.fileName(), "--port", "0"});
    QCOMPARE(res.code, 2);
    QVERIFY2(res.err.contains("serves a simulated plant"), qPrintable(res.err));
  }
};

QTEST_GUILESS_MAIN(TestRobotBridge)
#include "test_robot_bridge.moc"
