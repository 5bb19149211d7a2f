#include <QApplication>
#include <cstdlib>

#include "app/cli.h"

namespace eq::cli {

std::unique_ptr<QCoreApplication> makeApplication(int& argc, char** argv, bool gui) {
  if (!gui) return std::make_unique<QCoreApplication>(argc, argv);
  // figures and screenshots must also work on a machine without a display
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY") && !std::getenv("QT_QPA_PLATFORM"))
    setenv("QT_QPA_PLATFORM", "offscreen", 1);
  return std::make_unique<QApplication>(argc, argv);
}

}  // namespace eq::cli
