// Scripted tour for screenshots: open a project, babble N samples, evaluate the grid, reach a
// target with feedback, raise co-contraction, then save a PNG of the main window and quit.
// Driven by the session's signals (no event-loop spinning).
#pragma once

#include <Eigen/Core>
#include <QList>
#include <QObject>
#include <QString>
#include <QTimer>

class QDockWidget;

namespace eq {

class MainWindow;

class ScreenshotTour : public QObject {
  Q_OBJECT

 public:
  /// `hold_s`: keep the window open that long after the PNG is saved (for an X screen capture).
  ScreenshotTour(MainWindow* window, QString png_path, int steps, double hold_s = 0.0,
                 QObject* parent = nullptr);
  /// Also saves every dock panel (its tab raised) as DIR/<panel>.png after the main shot.
  void setPanelsDir(const QString& dir) { panels_dir_ = dir; }
  /// Exit code: 0 when the PNG was written after the whole tour.
  int result() const { return result_; }

 private:
  void next();
  void shoot();
  void shootPanel(int index);
  void finish();
  QString panels_dir_;
  QList<QDockWidget*> docks_;
  MainWindow* window_;
  QString path_;
  int steps_;
  double hold_s_;
  enum class Stage { Loading, Babbling, Evaluating, Reaching, Cocontraction, Done } stage_{Stage::Loading};
  bool saw_busy_{false};
  Eigen::Vector2d target_{Eigen::Vector2d::Zero()};
  int result_{1};
  QTimer watchdog_;
};

}  // namespace eq
