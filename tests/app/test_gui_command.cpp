// Tests for `equilibria gui` (app/gui_command.cpp) as a process: no display -> a message and exit
// code 2 (the CLI keeps its behaviour); --screenshot renders the workbench offscreen to a PNG.
#include <QImage>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {
using eq_test::Result;
/// Without any display; `offscreen` gives Qt the offscreen platform.
Result run(const QStringList& args, bool offscreen) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.remove("DISPLAY");
  env.remove("WAYLAND_DISPLAY");
  env.remove("QT_QPA_PLATFORM");
  if (offscreen) env.insert("QT_QPA_PLATFORM", "offscreen");
  return eq_test::runEquilibria(args, 300000, env);
}
const QString kFast = EQ_PROJECTS_DIR "/human-arm-fast.json";
}  // namespace

class TestGuiCommand : public QObject {
  Q_OBJECT
 private slots:
  void withoutADisplayTheWorkbenchSaysSoAndExitsWith2() {
    const Result r = run({"gui", kFast}, false);
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("no display"), qPrintable(r.err));
  }
  void withoutADisplayNoArgumentsStillPrintsTheUsage() {
    const Result r = run({}, false);
    QCOMPARE(r.code, 2);
    QVERIFY(r.out.contains("usage: equilibria"));
    QVERIFY(r.out.contains("gui [PROJECT]"));
  }
  void screenshotRendersTheWorkbenchAfterAShortRun() {
    QTemporaryDir dir;
    const QString png = dir.filePath("shot.png");
    const Result r = run({"gui", kFast, "--screenshot", png, "--steps", "30", "--size", "1280x800",
                          "--panels", dir.filePath("panels")},
                         true);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("screenshot: " + png));
    const QImage image(png);
    QCOMPARE(image.size(), QSize(1280, 800));
    QVERIFY(QFileInfo::exists(dir.filePath("panels/workspace.png")));
    QVERIFY(QFileInfo::exists(dir.filePath("panels/parameters.png")));
  }
  void badSizeIsRefused() {
    const Result r = run({"gui", kFast, "--screenshot", "x.png", "--size", "huge"}, true);
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.contains("--size"));
  }
};

QTEST_GUILESS_MAIN(TestGuiCommand)
#include "test_gui_command.moc"
