// A robot run (`run --robot` against `robot-server` on loopback, the pneumatic fast project)
// killed with SIGKILL and resumed: the same dataset as an uninterrupted run in process, and no
// sample of the journal is measured on the robot again.
#include <QElapsedTimer>
#include <QFile>
#include <QMap>
#include <QProcess>
#include <QRandomGenerator>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/robot_server_process.h"
#include "tests/support/run_equilibria.h"

namespace {

const QString kBinary = EQ_BINARY_DIR "/app/equilibria";
const QString kFast = EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";

QStringList robotRun(const QString& out) {
  return {"run",       kFast,
          "--samples", "40",
          "--out",     out,
          "--set",     "plant.connection.max_rate_per_s=0",  // bit-identical to the run in process
          "--set",     "plant.connection.reply_timeout_s=5",
          "--set",     "plant.connection.connect_timeout_s=2"};
}

QByteArray readFile(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

}  // namespace

class TestRobotResume : public QObject {
  Q_OBJECT

 private slots:
  void killedRobotRunResumesWithoutMeasuringAgain() {
    QTemporaryDir local, remote;
    const eq_test::Result ref = eq_test::runEquilibria(robotRun(local.path()));
    QVERIFY2(ref.code == 0, qPrintable(ref.err));
    eq_test::RobotServerProcess server(kBinary, kFast);
    QVERIFY(server.port() > 0);
    QRandomGenerator random(7);
    QMap<int, int> measured;  // sample number -> times measured on the robot (not replayed)
    const QRegularExpression line("sample (\\d+)/40: [^\\n]*");
    int kills = 0;
    for (int attempt = 0; attempt < 30; ++attempt) {
      QProcess p;
      p.start(kBinary,
              robotRun(remote.path()) + QStringList{"--robot", server.address(), "--resume"});
      QVERIFY(p.waitForStarted());
      QString err;
      const int kill_after = 2 + static_cast<int>(random.bounded(6));  // samples measured
      int live = 0;
      bool finished = false;
      while (!finished) {
        finished = p.waitForFinished(5);
        err += p.readAllStandardError();
        live = 0;
        for (auto it = line.globalMatch(err); it.hasNext();)
          live += it.next().captured(0).contains("from the journal") ? 0 : 1;
        if (!finished && kills < 5 && live >= kill_after) {
          p.kill();
          p.waitForFinished();
          err += p.readAllStandardError();
          ++kills;
          break;
        }
      }
      for (auto it = line.globalMatch(err); it.hasNext();) {
        const QRegularExpressionMatch m = it.next();
        if (!m.captured(0).contains("from the journal")) ++measured[m.captured(1).toInt()];
      }
      if (finished && p.exitStatus() == QProcess::NormalExit) {
        QVERIFY2(p.exitCode() == 0, qPrintable(err));
        break;
      }
    }
    QCOMPARE(kills, 5);
    QCOMPARE(readFile(remote.path() + "/dataset.csv"), readFile(local.path() + "/dataset.csv"));
    // no sample reported as measured twice: the journal's samples were replayed, not sent to
    // the robot again (the one in flight at a kill is measured again but was never reported, and
    // one journalled just before a kill may be replayed without having been reported)
    int reported = 0;
    for (int n = 2; n <= 40; ++n) {
      QVERIFY2(measured.value(n) <= 1, qPrintable(QString("sample %1 measured twice").arg(n)));
      reported += measured.value(n);
    }
    QVERIFY(reported >= 39 - kills);
  }
};

QTEST_GUILESS_MAIN(TestRobotResume)
#include "test_robot_resume.moc"
