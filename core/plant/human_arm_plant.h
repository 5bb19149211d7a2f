// The sagittal 2-joint, 6-MTU human arm (arm-model.md): Haeufle MTUs with Hatze activation on a
// rigid two-link arm under gravity, integrated with CVODE (BDF). 16 states:
// (q1, q2, qdot1, qdot2, l_CE[6], gamma[6]).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "core/plant/cvode_integrator.h"
#include "core/plant/human_arm_params.h"
#include "core/plant/plant.h"

namespace eq {

/// Exact static equilibrium of the arm for a stimulation (every muscle isometric, gamma = u).
struct ArmStaticEquilibrium {
  bool converged{false};
  Eigen::Vector2d q_rad{Eigen::Vector2d::Zero()};
  Eigen::Vector2d hand_m{Eigen::Vector2d::Zero()};
  Eigen::VectorXd fiber_length_m;
  Eigen::VectorXd force_N;
  Eigen::VectorXd activity;
  double residual_Nm{0.0};  ///< |net joint torque| at the solution
  int iterations{0};
};

/// Per-muscle values of one evaluation of the right-hand side, for snapshots and tests.
struct ArmMuscleState {
  Eigen::VectorXd mtu_length_m, mtu_velocity_m_per_s, fiber_length_m, fiber_velocity_m_per_s,
      activity, force_N;
  Eigen::Vector2d muscle_torque_Nm{Eigen::Vector2d::Zero()};
};

class HumanArmPlant final : public Plant {
 public:
  static constexpr int kJoints = 2;
  /// Validates the parameters (std::invalid_argument naming the field) and finds the rest
  /// equilibrium (u = 0); throws std::runtime_error if there is none.
  explicit HumanArmPlant(HumanArmParams params);
  ~HumanArmPlant() override;

  PlantInfo info() const override;
  void reset(std::uint64_t seed = 0) override;
  StepResult advance(const Eigen::VectorXd& control, double dt_s) override;
  Eigen::VectorXd observe() const override;
  double handSpeed_m_per_s() const override;
  PlantSnapshot snapshot() const override;
  double time_s() const override { return time_s_; }
  void setExternalHandForce(const Eigen::Vector2d& force_N) override;
  Eigen::VectorXd saveState() const override;
  void restoreState(const Eigen::VectorXd& state) override;
  bool polishEquilibrium(const Eigen::VectorXd& control) override;

  const HumanArmParams& params() const { return params_; }
  int muscleCount() const { return static_cast<int>(params_.muscles.size()); }
  int stateSize() const { return 4 + 2 * muscleCount(); }
  /// Full state vector (q, qdot, l_CE, gamma).
  const Eigen::VectorXd& state() const { return state_; }
  /// Sets the full state directly (tests, energy checks); the integrator restarts there.
  void setState(const Eigen::VectorXd& state);
  /// State at posture q at rest with every muscle isometric for stimulation u (gamma = u).
  Eigen::VectorXd consistentState(const Eigen::Vector2d& q_rad, const Eigen::VectorXd& u) const;
  /// Right-hand side ydot = f(y, u, external force) without integrating.
  void rightHandSide(const Eigen::VectorXd& y, const Eigen::VectorXd& u,
                     const Eigen::Vector2d& hand_force_N, double* ydot,
                     ArmMuscleState* muscles = nullptr) const;
  /// Newton solve of the static torque balance from `q_guess` (arm-model.md §11, §15.2 e).
  ArmStaticEquilibrium staticEquilibrium(
      const Eigen::VectorXd& u, const Eigen::Vector2d& q_guess,
      const Eigen::Vector2d& hand_force_N = Eigen::Vector2d::Zero()) const;
  /// Static hand stiffness [N/m] by central differences of the static solve under small hand
  /// forces (gamma held at u, muscles re-equilibrating; arm-model.md §12.5, §15.2 c-d).
  Eigen::Matrix2d staticHandStiffness_N_per_m(const Eigen::VectorXd& u,
                                              const Eigen::Vector2d& q_guess,
                                              double probe_force_N = 0.01) const;
  /// The rest equilibrium found at construction.
  const ArmStaticEquilibrium& restEquilibrium() const { return rest_; }
  CvodeStats integratorStats() const;

 private:
  Eigen::VectorXd clampControl(const Eigen::VectorXd& control) const;
  void restartIntegrator();

  HumanArmParams params_;
  ArmStaticEquilibrium rest_;
  Eigen::VectorXd rest_state_;
  Eigen::VectorXd state_;
  Eigen::VectorXd control_;
  Eigen::Vector2d hand_force_N_{Eigen::Vector2d::Zero()};
  double time_s_{0.0};
  bool needs_restart_{true};
  std::unique_ptr<CvodeIntegrator> integrator_;
};

}  // namespace eq
