// Plays the simulated transients of reaches (ReachPhase frames) on the GUI thread at real time or
// a chosen speed: the arm moves with its real dynamics, whatever the worker's simulation speed.
#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>
#include <deque>

#include "core/session/session_types.h"

namespace eq {

class ReachPlayer : public QObject {
  Q_OBJECT

 public:
  explicit ReachPlayer(QObject* parent = nullptr);
  /// Playback speed: 1 = real time, 0.25 = slow motion, 4 = fast; <= 0 shows each phase's last
  /// frame at once.
  void setSpeed(double factor) { speed_ = factor; }
  double speed() const { return speed_; }
  bool playing() const { return current_ || !queue_.empty(); }

 public slots:
  /// Queues a phase; playback starts at once if nothing is playing.
  void enqueue(const eq::ReachPhase& phase);
  /// Drops the queue (a new project, a cancel).
  void clear();

 signals:
  void frame(const eq::PlantSnapshot& snapshot);
  /// After the last frame of a phase was shown (frames are dropped from the copy).
  void phaseShown(const eq::ReachPhase& phase);
  /// The queue ran empty.
  void finished();

 private:
  void tick();
  void startNext();

  double speed_{1.0};
  std::deque<ReachPhase> queue_;
  bool current_{false};
  ReachPhase phase_;
  QElapsedTimer clock_;
  double played_s_{0.0};
  int shown_{-1};
  QTimer timer_;
};

}  // namespace eq
