#include "app/gui_screenshot.h"

#include <QApplication>
#include <QDir>
#include <QDockWidget>
#include <QPixmap>
#include <QSlider>
#include <cstdio>

#include "app/main_window.h"
#include "widgets/arm_view.h"
#include "widgets/cocontraction_panel.h"

namespace eq {

ScreenshotTour::ScreenshotTour(MainWindow* window, QString png_path, int steps, double hold_s,
                               QObject* parent)
    : QObject(parent), window_(window), path_(std::move(png_path)), steps_(steps), hold_s_(hold_s) {
  SessionWorker* w = window->session()->worker();
  connect(window, &MainWindow::sessionReady, this, [this] {
    if (stage_ != Stage::Loading) return;
    stage_ = Stage::Babbling;
    // a target inside the explored star, about 4 cm from x0 (the hand at u0 after loading)
    target_ = window_->armView()->snapshot().hand_m + Eigen::Vector2d(0.03, 0.025);
    window_->session()->runSteps(steps_);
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
    stage_ = Stage::Cocontraction;
    window_->cocontractionPanel()->levelSlider()->setValue(60);
  });
  connect(w, &SessionWorker::nullspaceChanged, this, [this](const NullspaceState& s) {
    if (stage_ != Stage::Cocontraction || !s.done || s.requested == 0) return;
    stage_ = Stage::Done;
    QTimer::singleShot(600, this, &ScreenshotTour::shoot);  // let the plots redraw
  });
  watchdog_.setSingleShot(true);
  watchdog_.setInterval(180000);
  connect(&watchdog_, &QTimer::timeout, this, [this] {
    std::fprintf(stderr, "screenshot: the tour timed out; saving what is shown\n");
    shoot();
  });
  watchdog_.start();
}

void ScreenshotTour::shoot() {
  const bool complete = stage_ == Stage::Done;
  stage_ = Stage::Done;
  watchdog_.stop();
  const QPixmap shot = window_->grab();
  if (shot.save(path_)) {
    std::printf("screenshot: %s (%dx%d)\n", path_.toLocal8Bit().constData(), shot.width(), shot.height());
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
