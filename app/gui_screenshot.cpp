#include "app/gui_screenshot.h"

#include <QApplication>
#include <QDir>
#include <QDockWidget>
#include <QGuiApplication>
#include <QPixmap>
#include <QProcess>
#include <QPushButton>
#include <QSlider>
#include <QStandardPaths>
#include <cstdio>

#include "app/main_window.h"
#include "widgets/arm_view.h"
#include "widgets/cocontraction_panel.h"
#include "widgets/stiffness_ellipse_plot.h"

namespace eq {

ScreenshotTour::ScreenshotTour(MainWindow* window, QString png_path, int steps, double hold_s,
                               QObject* parent)
    : QObject(parent), window_(window), path_(std::move(png_path)), steps_(steps), hold_s_(hold_s) {
  SessionWorker* w = window->session()->worker();
  connect(window, &MainWindow::sessionReady, this, [this] {
    if (stage_ != Stage::Loading) return;
    stage_ = Stage::Babbling;
    // a target inside the explored star, about 4 cm from x0 (the hand at u0 after loading);
    // the robot's star is 2 cm across: a quarter of the distance
    const bool small = window_->plantKind() != "human_arm";
    target_ = window_->armView()->snapshot().hand_m +
              (small ? Eigen::Vector2d(0.006, 0.004) : Eigen::Vector2d(0.03, 0.025));
    // once the views have drawn the new session and the worker is idle again
    QTimer::singleShot(shots_dir_.isEmpty() ? 0 : 1000, this, [this] {
      shootStage("startup");
      window_->session()->runSteps(steps_);
    });
  });
  connect(w, &SessionWorker::stepDone, this, [this](const StepSnapshot&) {
    // mid-babbling: half of the run done, the plots half filled
    if (stage_ == Stage::Babbling && ++steps_seen_ == std::max(1, steps_ / 2) && !babbling_shot_) {
      babbling_shot_ = true;
      QTimer::singleShot(100, this, [this] { shootStage("babbling"); });
    }
  });
  connect(window, &MainWindow::loadFailed, this, [this](const QString& message) {
    std::fprintf(stderr, "screenshot: %s\n", message.toLocal8Bit().constData());
    shoot();
  });
  connect(w, &SessionWorker::statusChanged, this, [this](const RunStatus& s) {
    if (stage_ != Stage::Babbling) return;
    if (s.busy()) saw_busy_ = true;
    if (saw_busy_ && s.activity == RunStatus::Activity::Idle) {
      stage_ = Stage::Evaluating;
      window_->session()->evaluateGrid();
    }
  });
  connect(w, &SessionWorker::evaluationDone, this, [this](const EvaluationSnapshot& e) {
    if (stage_ != Stage::Evaluating || e.during_babbling) return;
    stage_ = Stage::Reaching;
    emit window_->armView()->targetClicked(QPointF(target_.x(), target_.y()));
  });
  connect(window, &MainWindow::reachShown, this, [this] {
    if (stage_ != Stage::Reaching) return;
    QTimer::singleShot(600, this, [this] {
      shootStage("reach");
      stage_ = Stage::Cocontraction;
      window_->cocontractionPanel()->levelSlider()->setValue(60);
    });
  });
  connect(w, &SessionWorker::nullspaceChanged, this, [this](const NullspaceState& s) {
    if (stage_ == Stage::Stiffen && s.done && !s.stiffen_outcome.empty()) {
      // stiffness on command: the panel's outcome line in view
      if (auto* dock = window_->findChild<QDockWidget*>("dock_cocontraction")) dock->raise();
      QTimer::singleShot(600, this, [this] {
        shootStage("stiffen");
        afterCocontraction();
      });
      return;
    }
    if (stage_ != Stage::Cocontraction || !s.done || s.requested == 0) return;
    if (!shots_dir_.isEmpty()) {  // the stage shots also press Stiffen (its default request)
      QTimer::singleShot(600, this, [this] {
        stage_ = Stage::Stiffen;
        window_->cocontractionPanel()->stiffenButton()->click();
      });
      return;
    }
    QTimer::singleShot(600, this, &ScreenshotTour::afterCocontraction);  // let the plots redraw
  });
  // the evaluations a user can watch: the circle drawn by the hand, the ellipses batch by batch
  connect(w, &SessionWorker::evaluationDone, this, [this](const EvaluationSnapshot& e) {
    if (stage_ == Stage::Circle && e.kind == EvaluationSnapshot::Kind::Circle)
      QTimer::singleShot(2500, this, [this] {  // half of the 5 s circle played
        shootStage("circle");
        startStiffness();
      });
  });
  connect(w, &SessionWorker::failed, this, [this](const QString& message) {
    if (stage_ != Stage::Circle && stage_ != Stage::Stiffness) return;
    std::fprintf(stderr, "screenshot: %s\n", message.toLocal8Bit().constData());
    if (stage_ == Stage::Circle)
      startStiffness();
    else
      shoot();
  });
  if (auto* plot = window->findChild<StiffnessEllipsePlot*>())
    connect(plot, &StiffnessEllipsePlot::referencesPlayed, this, [this] {
      if (stage_ != Stage::Stiffness) return;
      shootStage("stiffness");
      stage_ = Stage::Done;
      shoot();
    });
  watchdog_.setSingleShot(true);
  watchdog_.setInterval(600000);
  connect(&watchdog_, &QTimer::timeout, this, [this] {
    std::fprintf(stderr, "screenshot: the tour timed out; saving what is shown\n");
    shoot();
  });
  watchdog_.start();
}

void ScreenshotTour::afterCocontraction() {
  // the evaluations only when stage shots are asked for and the project has them on
  const Project& p = window_->currentSettings();
  if (shots_dir_.isEmpty()) {
    stage_ = Stage::Done;
    return shoot();
  }
  if (p.evaluation.circle_enabled) {
    stage_ = Stage::Circle;
    window_->session()->evaluateCircle();
  } else {
    startStiffness();
  }
}

void ScreenshotTour::startStiffness() {
  if (!window_->currentSettings().evaluation.stiffness_enabled) {
    stage_ = Stage::Done;
    return shoot();
  }
  stage_ = Stage::Stiffness;
  // the History tab in front: the circle's and the stiffness's results land there
  if (auto* history = window_->findChild<QDockWidget*>("dock_history")) history->raise();
  window_->session()->evaluateStiffness();
}

void ScreenshotTour::shootStage(const QString& name) {
  if (shots_dir_.isEmpty()) return;
  QDir().mkpath(shots_dir_);
  const QString file = shots_dir_ + "/" + shots_prefix_ + name + ".png";
  // on X11 the screen as a user sees it (menus, dialogs, frames); else the window's own pixels
  const bool x11 = QGuiApplication::platformName() == "xcb";
  const QString import = QStandardPaths::findExecutable("import");
  bool ok = false;
  if (x11 && !import.isEmpty()) ok = QProcess::execute(import, {"-window", "root", file}) == 0;
  if (!ok) ok = window_->grab().save(file);
  std::printf("%s: %s\n", ok ? "shot" : "shot failed", file.toLocal8Bit().constData());
  std::fflush(stdout);
}

void ScreenshotTour::shoot() {
  const bool complete = stage_ == Stage::Done;
  stage_ = Stage::Done;
  watchdog_.stop();
  const QPixmap shot = window_->grab();
  if (shot.save(path_)) {
    std::printf("screenshot: %s (%dx%d)\n", path_.toLocal8Bit().constData(), shot.width(),
                shot.height());
    result_ = complete ? 0 : 1;
  } else {
    std::fprintf(stderr, "screenshot: cannot write %s\n", path_.toLocal8Bit().constData());
    result_ = 1;
  }
  std::fflush(stdout);
  if (panels_dir_.isEmpty()) return finish();
  QDir().mkpath(panels_dir_);
  docks_ = window_->findChildren<QDockWidget*>();  // once: raise() reorders the children
  shootPanel(0);
}

void ScreenshotTour::shootPanel(int index) {
  // one dock after the other: raise its tab, let it lay out and draw, grab it
  if (index >= docks_.size()) return finish();
  docks_[index]->raise();
  QTimer::singleShot(150, this, [this, index] {
    QDockWidget* dock = docks_[index];
    const QString file = panels_dir_ + "/" + dock->objectName().remove("dock_") + ".png";
    if (dock->grab().save(file)) std::printf("panel: %s\n", file.toLocal8Bit().constData());
    shootPanel(index + 1);
  });
}

void ScreenshotTour::finish() {
  std::fflush(stdout);
  QTimer::singleShot(static_cast<int>(1000 * hold_s_), this, [this] {
    window_->setPromptOnClose(false);
    window_->close();
    QApplication::exit(result_);
  });
}

}  // namespace eq
