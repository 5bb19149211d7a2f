// Scripted tour for screenshots: open a project, babble N samples, evaluate the grid, reach a
// target with feedback, raise co-contraction, then save a PNG of the main window and quit.
// Driven by the session's signals (no event-loop spinning).
#pragma once

#include <Eigen/Core>
#include <QObject>
#include <QString>
#include <QTimer>

namespace eq {

class MainWindow;

class ScreenshotTour : public QObject {
  Q_OBJECT

 public:
  ScreenshotTour(MainWindow* window, QString png_path, int steps, QObject* parent = nullptr);
  /// Exit code: 0 when the PNG was written after the whole tour.
  int result() const { return result_; }

 private:
  void next();
  void shoot();
  MainWindow* window_;
  QString path_;
  int steps_;
  enum class Stage { Loading, Babbling, Evaluating, Reaching, Cocontraction, Done } stage_{Stage::Loading};
  bool saw_busy_{false};
  Eigen::Vector2d target_{Eigen::Vector2d::Zero()};
  int result_{1};
  QTimer watchdog_;
};

}  // namespace eq
