// Test fixture: a plant with a linear static map and first-order lag, x' = (A u + b + C f - x)
// / tau, integrated exactly for piecewise-constant u and hand force f (compliance C = K^-1).
// Its equilibria, settle times, step responses and stiffness are known in closed form.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/plant/plant.h"

namespace eq_test {

class LagPlant final : public eq::Plant {
 public:
  LagPlant(Eigen::MatrixXd A, Eigen::Vector2d b, double tau_s,
           Eigen::Matrix2d stiffness_N_per_m = Eigen::Matrix2d::Identity() * 100.0)
      : A_(std::move(A)), b_(b), tau_s_(tau_s), K_(stiffness_N_per_m) {
    reset(0);
  }
  eq::PlantInfo info() const override {
    eq::PlantInfo i;
    i.kind = "lag";
    for (int k = 0; k < A_.cols(); ++k) i.control_names.push_back("u" + std::to_string(k + 1));
    i.observation_names = {"hand_x_m", "hand_y_m"};
    i.control_min = Eigen::VectorXd::Zero(A_.cols());
    i.control_max = Eigen::VectorXd::Ones(A_.cols());
    i.has_exact_state = true;
    return i;
  }
  void reset(std::uint64_t) override { x_ = b_, v_.setZero(), t_ = 0.0, f_.setZero(); }
  eq::StepResult advance(const Eigen::VectorXd& u, double dt) override {
    const Eigen::Vector2d goal = equilibrium(u);
    const Eigen::Vector2d next = goal + (x_ - goal) * std::exp(-dt / tau_s_);
    v_ = (goal - next) / tau_s_;
    x_ = next;
    t_ += dt;
    return {eq::StepStatus::Ok, t_, ""};
  }
  Eigen::VectorXd observe() const override { return x_; }
  double handSpeed_m_per_s() const override { return v_.norm(); }
  eq::PlantSnapshot snapshot() const override {
    eq::PlantSnapshot s;
    s.hand_m = x_;
    return s;
  }
  double time_s() const override { return t_; }
  void setExternalHandForce(const Eigen::Vector2d& f) override { f_ = f; }
  Eigen::VectorXd saveState() const override {
    Eigen::VectorXd s(5);
    s << x_, v_, t_;
    return s;
  }
  void restoreState(const Eigen::VectorXd& s) override {
    x_ = s.head<2>(), v_ = s.segment<2>(2), t_ = s[4];
  }
  /// The equilibrium under stimulation u (clamped to [0, 1]) and the current hand force.
  Eigen::Vector2d equilibrium(const Eigen::VectorXd& u) const {
    return A_ * u.cwiseMax(0.0).cwiseMin(1.0) + b_ + K_.inverse() * f_;
  }
  const Eigen::MatrixXd& A() const { return A_; }

 private:
  Eigen::MatrixXd A_;
  Eigen::Vector2d b_, x_, v_, f_{Eigen::Vector2d::Zero()};
  double tau_s_;
  Eigen::Matrix2d K_;
  double t_{0.0};
};

}  // namespace eq_test
