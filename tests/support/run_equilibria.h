// Runs the built `equilibria` binary for the CLI tests and collects its exit code and output.
#pragma once

#include <QProcess>
#include <QProcessEnvironment>
#include <QString>
#include <QStringList>

namespace eq_test {

struct Result {
  int code{-1};
  QString out, err;
};

/// `equilibria ARGS` in `env` (default: this process's), waiting at most `timeout_ms`. A run
/// that does not finish in time is killed and reported with code -1.
inline Result runEquilibria(
    const QStringList& args, int timeout_ms = 300000,
    const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment()) {
  QProcess p;
  p.setProcessEnvironment(env);
  p.start(EQ_BINARY_DIR "/app/equilibria", args);
  if (!p.waitForFinished(timeout_ms)) {
    p.kill();
    p.waitForFinished();
    return {-1, p.readAllStandardOutput(), p.readAllStandardError() + "\n(timed out)"};
  }
  return {p.exitCode(), p.readAllStandardOutput(), p.readAllStandardError()};
}

}  // namespace eq_test
