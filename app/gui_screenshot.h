// Scripted tour for screenshots: open a project, babble N samples, evaluate the grid, reach a
// target with feedback, raise co-contraction, then save a PNG of the main window and quit.
// With a shots directory it also saves the stages a new user meets (startup, mid-babbling, the
// reach, the circle evaluation playing, the stiffness ellipses) and plays the circle and
// stiffness evaluations where the project has them on. Driven by the session's signals (no
// event-loop spinning).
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
  /// Saves DIR/<prefix>startup.png, babbling, reach, circle, stiffness: the whole X screen
  /// through ImageMagick's `import -window root` when on X11 with `import` installed (what a
  /// user sees), else the window's own rendering.
  void setShotsDir(const QString& dir, const QString& prefix) {
    shots_dir_ = dir;
    shots_prefix_ = prefix;
  }
  /// Exit code: 0 when the PNG was written after the whole tour.
  int result() const { return result_; }

 private:
  void next();
  void shoot();
  void shootStage(const QString& name);
  void afterCocontraction();
  void startStiffness();
  void shootPanel(int index);
  void finish();
  QString panels_dir_, shots_dir_, shots_prefix_;
  bool babbling_shot_{false};
  int steps_seen_{0};
  QList<QDockWidget*> docks_;
  MainWindow* window_;
  QString path_;
  int steps_;
  double hold_s_;
  enum class Stage {
    Loading,
    Babbling,
    Evaluating,
    Reaching,
    Cocontraction,
    Stiffen,
    Circle,
    Stiffness,
    Done
  };
  Stage stage_{Stage::Loading};
  bool saw_busy_{false};
  Eigen::Vector2d target_{Eigen::Vector2d::Zero()};
  int result_{1};
  QTimer watchdog_;
};

}  // namespace eq
