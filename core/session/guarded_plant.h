// A Plant decorator for the session worker: it can abort whatever loop is driving the plant
// (settle, evaluations, stiffness probes) by answering StepStatus::Stopped, and it can record
// snapshots of the transient at a fixed simulated frame rate for the reach animation.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/plant/plant.h"

namespace eq {

class GuardedPlant final : public Plant {
 public:
  /// Takes ownership of `inner` (not null).
  explicit GuardedPlant(std::unique_ptr<Plant> inner);

  /// While `abort` returns true, advance() does nothing and returns StepStatus::Stopped.
  /// An empty function never aborts.
  void setAbort(std::function<bool()> abort) { abort_ = std::move(abort); }
  /// Starts recording a snapshot every `interval_s` of plant time (and one now); stop with
  /// takeFrames(), which also returns the frames with a final snapshot appended.
  void startRecording(double interval_s);
  std::vector<PlantSnapshot> takeFrames();
  bool recording() const { return recording_; }
  Plant& inner() { return *inner_; }

  PlantInfo info() const override { return inner_->info(); }
  void reset(std::uint64_t seed) override { inner_->reset(seed); }
  StepResult advance(const Eigen::VectorXd& control, double dt_s) override;
  Eigen::VectorXd observe() const override { return inner_->observe(); }
  double handSpeed_m_per_s() const override { return inner_->handSpeed_m_per_s(); }
  PlantSnapshot snapshot() const override { return inner_->snapshot(); }
  bool settleReady() const override { return inner_->settleReady(); }
  double time_s() const override { return inner_->time_s(); }
  StepResult fault() const override { return inner_->fault(); }
  void setExternalHandForce(const Eigen::Vector2d& force_N) override {
    inner_->setExternalHandForce(force_N);
  }
  Eigen::VectorXd saveState() const override { return inner_->saveState(); }
  void restoreState(const Eigen::VectorXd& state) override { inner_->restoreState(state); }
  bool polishEquilibrium(const Eigen::VectorXd& control) override {
    return inner_->polishEquilibrium(control);
  }

 private:
  std::unique_ptr<Plant> inner_;
  std::function<bool()> abort_;
  bool recording_{false};
  double frame_interval_s_{1.0 / 60};
  double next_frame_s_{0.0};
  std::vector<PlantSnapshot> frames_;
};

}  // namespace eq
