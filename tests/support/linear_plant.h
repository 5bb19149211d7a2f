// Test fixture: a plant without dynamics, x = A clamp(u, 0, 1) + b at once. Antagonist pairs
// (0, 1), (2, 3), ... for the exploration noise.
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/plant/plant.h"

namespace eq_test {

class LinearPlant final : public eq::Plant {
 public:
  LinearPlant(Eigen::MatrixXd A, Eigen::VectorXd b) : A_(std::move(A)), b_(std::move(b)) {
    x_ = b_;
  }
  eq::PlantInfo info() const override {
    eq::PlantInfo i;
    i.kind = "linear";
    for (int k = 0; k < A_.cols(); ++k) i.control_names.push_back("u" + std::to_string(k + 1));
    i.observation_names = {"hand_x_m", "hand_y_m"};
    i.control_min = Eigen::VectorXd::Zero(A_.cols());
    i.control_max = Eigen::VectorXd::Ones(A_.cols());
    for (int k = 0; k + 1 < A_.cols(); k += 2) i.antagonist_pairs.emplace_back(k, k + 1);
    return i;
  }
  void reset(std::uint64_t) override { x_ = b_, t_ = 0.0; }
  eq::StepResult advance(const Eigen::VectorXd& u, double dt) override {
    x_ = A_ * u.cwiseMax(0.0).cwiseMin(1.0) + b_;
    t_ += dt;
    return {eq::StepStatus::Ok, t_, ""};
  }
  Eigen::VectorXd observe() const override { return x_; }
  double handSpeed_m_per_s() const override { return 0.0; }
  eq::PlantSnapshot snapshot() const override {
    eq::PlantSnapshot s;
    s.hand_m = x_.head<2>();
    return s;
  }
  double time_s() const override { return t_; }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_, x_;
  double t_{0.0};
};

}  // namespace eq_test
