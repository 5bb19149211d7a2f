// `equilibria robot-server PROJECT --port 0` as a child process for loopback tests; the port is
// read from its first line.
#pragma once

#include <QElapsedTimer>
#include <QProcess>
#include <QRegularExpression>
#include <QString>
#include <QStringList>

namespace eq_test {

class RobotServerProcess {
 public:
  RobotServerProcess(const QString& binary, const QString& project, const QStringList& extra = {}) {
    process_.start(binary, QStringList{"robot-server", project, "--port", "0"} + extra);
    QElapsedTimer t;
    t.start();
    QString out;
    const QRegularExpression re("on 127\\.0\\.0\\.1:(\\d+)");
    while (t.elapsed() < 10000) {
      process_.waitForReadyRead(100);
      out += process_.readAllStandardOutput();
      const QRegularExpressionMatch m = re.match(out);
      if (m.hasMatch()) {
        port_ = m.captured(1).toInt();
        return;
      }
    }
  }
  ~RobotServerProcess() {
    if (process_.state() != QProcess::NotRunning) {
      process_.terminate();
      if (!process_.waitForFinished(3000)) process_.kill();
      process_.waitForFinished(3000);
    }
  }
  RobotServerProcess(const RobotServerProcess&) = delete;
  RobotServerProcess& operator=(const RobotServerProcess&) = delete;
  QString address() const { return "127.0.0.1:" + QString::number(port_); }
  int port() const { return port_; }
  QProcess& process() { return process_; }

 private:
  QProcess process_;
  int port_{0};
};

}  // namespace eq_test
