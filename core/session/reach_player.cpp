#include "core/session/reach_player.h"

#include <algorithm>

namespace eq {

ReachPlayer::ReachPlayer(QObject* parent) : QObject(parent) {
  registerSessionTypes();
  timer_.setInterval(16);
  timer_.setTimerType(Qt::PreciseTimer);
  connect(&timer_, &QTimer::timeout, this, &ReachPlayer::tick);
}

void ReachPlayer::enqueue(const ReachPhase& phase) {
  queue_.push_back(phase);
  if (!current_) startNext();
}

void ReachPlayer::clear() {
  queue_.clear();
  current_ = false;
  timer_.stop();
}

void ReachPlayer::startNext() {
  if (queue_.empty()) {
    current_ = false;
    timer_.stop();
    emit finished();
    return;
  }
  phase_ = std::move(queue_.front());
  queue_.pop_front();
  current_ = true;
  played_s_ = 0.0;
  shown_ = -1;
  clock_.start();
  if (!timer_.isActive()) timer_.start();
  tick();
}

void ReachPlayer::tick() {
  if (!current_) return;
  const int n = static_cast<int>(phase_.frames.size());
  // playback clock in simulated seconds; a long queue (a dragged path) plays faster
  const double boost = queue_.size() > 3 ? 1.0 + 0.5 * (queue_.size() - 3) : 1.0;
  played_s_ += clock_.restart() / 1000.0 * speed_ * boost;
  int index =
      speed_ <= 0.0 ? n - 1 : static_cast<int>(played_s_ / std::max(phase_.frame_interval_s, 1e-6));
  index = std::min(index, n - 1);
  if (n > 0 && index != shown_) {
    shown_ = index;
    emit frame(phase_.frames[index]);
  }
  if (n == 0 || index >= n - 1) {
    ReachPhase done = std::move(phase_);
    done.frames.clear();
    current_ = false;
    emit phaseShown(done);
    startNext();
  }
}

}  // namespace eq
