#include "core/session/guarded_plant.h"

#include <cassert>

namespace eq {

GuardedPlant::GuardedPlant(std::unique_ptr<Plant> inner) : inner_(std::move(inner)) {
  assert(inner_);
}

void GuardedPlant::startRecording(double interval_s) {
  recording_ = true;
  frame_interval_s_ = interval_s > 0 ? interval_s : 1.0 / 60;
  frames_.clear();
  frames_.push_back(inner_->snapshot());
  next_frame_s_ = inner_->time_s() + frame_interval_s_;
}

std::vector<PlantSnapshot> GuardedPlant::takeFrames() {
  if (recording_) frames_.push_back(inner_->snapshot());  // after a polish, the exact equilibrium
  recording_ = false;
  return std::move(frames_);
}

StepResult GuardedPlant::advance(const Eigen::VectorXd& control, double dt_s) {
  if (abort_ && abort_()) {
    StepResult r;
    r.status = StepStatus::Stopped;
    r.time_s = inner_->time_s();
    r.message = "stopped by the user";
    return r;
  }
  const StepResult r = inner_->advance(control, dt_s);
  // one frame per interval of simulated time, sampled at the end of the step that crosses it
  if (recording_ && inner_->time_s() >= next_frame_s_ - 1e-12) {
    frames_.push_back(inner_->snapshot());
    while (next_frame_s_ <= inner_->time_s() + 1e-12) next_frame_s_ += frame_interval_s_;
  }
  return r;
}

}  // namespace eq
