// `equilibria gui [PROJECT]`: the desktop workbench (DESIGN.md §5). With --screenshot FILE it runs
// a short scripted tour and saves a PNG of the main window (works offscreen, without a display).
#include <cstdlib>

#include "app/cli.h"

#ifdef EQ_HAVE_GUI
#include <QApplication>
#include <QDir>
#include <QFileInfo>
#include <QGuiApplication>
#include <QScreen>
#include <QSettings>
#include <QTemporaryDir>
#include <algorithm>
#include <memory>

#include "app/gui_screenshot.h"
#include "app/main_window.h"

#endif

namespace eq::cli {

bool displayAvailable() { return std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY"); }

const CommandSpec kGuiCommand{
    "gui",
    "[PROJECT]",
    0,
    1,
    "the desktop workbench (default: projects/human-arm.json); --screenshot runs a short tour "
    "and saves a PNG, no display needed",
    guiCommand,
    true,
    {{"--screenshot", "FILE.png", "run a short scripted tour and save it"},
     {"--steps", "N", "steps of the tour"},
     {"--size", "WxH", "window size of the screenshot"},
     {"--panels", "DIR", "also save every panel here"},
     {"--hold", "S", "keep the window open S seconds"},
     {"--shots", "DIR", "also save each stage of the tour here"},
     {"--shot-prefix", "P", "file name prefix of those stages"}}};

#ifndef EQ_HAVE_GUI
bool guiAvailable() { return false; }
int guiCommand(const std::vector<std::string>&) {
  throw UsageError("this build has no workbench GUI (configured with -DEQ_BUILD_GUI=OFF)");
}
#else
bool guiAvailable() { return true; }

int guiCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{"--screenshot", "--steps", "--size",       "--hold",
                                               "--panels",     "--shots", "--shot-prefix"};
  std::string file = positional(args, value_options);
  const std::string screenshot = optionValue(args, "--screenshot");
  const std::string steps_text = optionValue(args, "--steps");
  const std::string size_text = optionValue(args, "--size");
  if (screenshot.empty() && !displayAvailable() && QGuiApplication::platformName() == "offscreen")
    throw UsageError(
        "no display (DISPLAY / WAYLAND_DISPLAY unset): the workbench needs one; "
        "use --screenshot FILE to render it offscreen");
  QCoreApplication::setOrganizationName("Equilibria");
  QCoreApplication::setApplicationName("Equilibria");
  QCoreApplication::setApplicationVersion(EQ_VERSION);
  QGuiApplication::setDesktopFileName("equilibria");
  if (file.empty()) file = (eq::MainWindow::projectsDir() + "/human-arm.json").toStdString();
  const QString path = QFileInfo(QString::fromStdString(file)).absoluteFilePath();

  // a scripted screenshot starts from the default layout, not the user's saved one
  QTemporaryDir settings_dir;
  if (!screenshot.empty())
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir.path());
  int width = 1600, height = 1000;
  if (!size_text.empty()) {
    const QStringList wh = QString::fromStdString(size_text).split('x');
    if (wh.size() != 2 || wh[0].toInt() < 320 || wh[1].toInt() < 240)
      throw UsageError("--size: expected WIDTHxHEIGHT, e.g. 1600x1000");
    width = wh[0].toInt();
    height = wh[1].toInt();
  }
  eq::MainWindow window;
  if (size_text.empty()) {
    // the default fits the screen, status bar included (1366 x 768 laptops)
    const QRect screen = QGuiApplication::primaryScreen()->availableGeometry();
    width = std::min(width, screen.width());
    height = std::min(height, screen.height() - 40);  // the window frame and title bar
  }
  if (!screenshot.empty() || !QSettings().contains("window/geometry")) window.resize(width, height);
  std::unique_ptr<eq::ScreenshotTour> tour;
  if (!screenshot.empty()) {
    const int steps = steps_text.empty() ? 120 : std::stoi(steps_text);
    window.setPromptOnClose(false);
    // a scripted tour is not the user's work: no journal beside the project, no recovery offer
    window.session()->setJournaling(false);
    const std::string hold = optionValue(args, "--hold");
    tour = std::make_unique<eq::ScreenshotTour>(&window, QString::fromStdString(screenshot), steps,
                                                hold.empty() ? 0.0 : std::stod(hold));
    tour->setPanelsDir(QString::fromStdString(optionValue(args, "--panels")));
    tour->setShotsDir(QString::fromStdString(optionValue(args, "--shots")),
                      QString::fromStdString(optionValue(args, "--shot-prefix")));
  }
  if (!screenshot.empty()) window.move(0, 0);  // a screen capture shows the whole window
  window.show();
  window.openProject(path);
  return QApplication::exec();
}
#endif

}  // namespace eq::cli
