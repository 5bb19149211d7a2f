// GUI responsiveness while babbling runs (issue #5): the workbench window is up with every live
// plot, the worker babbles on its own thread, and a 10 ms timer on the GUI thread measures how
// late it fires. Prints the lateness percentiles; exits 1 if the 99th percentile is >= 50 ms.
//
//   bench_gui_latency [PROJECT] [--seconds S] [--json FILE]
#include <QApplication>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSettings>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "app/main_window.h"

int main(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("DISPLAY") && !qEnvironmentVariableIsSet("QT_QPA_PLATFORM"))
    qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  QTemporaryDir settings_dir;
  QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir.path());
  QString project = EQ_PROJECTS_DIR "/human-arm-fast.json", json;
  double seconds = 20;
  const QStringList args = app.arguments();
  for (int i = 1; i < args.size(); ++i) {
    if (args[i] == "--seconds" && i + 1 < args.size())
      seconds = args[++i].toDouble();
    else if (args[i] == "--json" && i + 1 < args.size())
      json = args[++i];
    else
      project = args[i];
  }

  eq::MainWindow window;
  window.setPromptOnClose(false);
  window.resize(1600, 1000);
  window.show();
  std::vector<double> late_ms;
  int steps = 0, runs = 0;
  QElapsedTimer clock, since_tick;
  QTimer tick;
  tick.setTimerType(Qt::PreciseTimer);
  tick.setInterval(10);
  QObject::connect(&tick, &QTimer::timeout, [&] {
    late_ms.push_back(std::max(0.0, since_tick.nsecsElapsed() / 1e6 - 10.0));
    since_tick.start();
    if (clock.elapsed() > seconds * 1000) {
      tick.stop();
      window.close();
      app.quit();
    }
  });
  eq::SessionWorker* w = window.session()->worker();
  // babble to the budget, then reset and babble again, for the whole measurement
  QObject::connect(w, &eq::SessionWorker::stepDone, &window, [&](const eq::StepSnapshot& s) {
    ++steps;
    if (s.samples >= s.budget && tick.isActive()) {
      ++runs;
      window.session()->resetLearner();
      window.session()->runToBudget();
    }
  });
  QObject::connect(&window, &eq::MainWindow::sessionReady, [&] {
    if (clock.isValid()) return;  // a reset
    window.session()->runToBudget();
    clock.start();
    since_tick.start();
    tick.start();
  });
  window.openProject(project);
  app.exec();

  std::sort(late_ms.begin(), late_ms.end());
  auto pct = [&](double p) {
    return late_ms.empty()
               ? 0.0
               : late_ms[std::min(late_ms.size() - 1, size_t(p / 100 * late_ms.size()))];
  };
  const double p99 = pct(99);
  std::printf("GUI event-loop latency while babbling (%s, %.0f s, %d babbling steps, %d resets)\n",
              qPrintable(project), seconds, steps, runs);
  std::printf(
      "  timer lateness over %zu ticks of 10 ms: median %.2f ms, p90 %.2f ms, p99 %.2f ms, max "
      "%.2f ms\n",
      late_ms.size(), pct(50), pct(90), p99, late_ms.empty() ? 0.0 : late_ms.back());
  std::printf("  target: p99 < 50 ms -> %s\n", p99 < 50 ? "ok" : "FAILED");
  if (!json.isEmpty()) {
    QFile f(json);
    if (f.open(QIODevice::WriteOnly))
      f.write(QJsonDocument(QJsonObject{{"benchmark", "gui_latency"},
                                        {"project", project},
                                        {"seconds", seconds},
                                        {"steps", steps},
                                        {"ticks", int(late_ms.size())},
                                        {"median_ms", pct(50)},
                                        {"p90_ms", pct(90)},
                                        {"p99_ms", p99},
                                        {"max_ms", late_ms.empty() ? 0.0 : late_ms.back()}})
                  .toJson());
  }
  return p99 < 50 ? 0 : 1;
}
