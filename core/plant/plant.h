// The Plant seam (DESIGN.md §2): everything the learner knows of a body goes through here.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace eq {

/// Outcome of holding a stimulation for a while. Expected failures are values, not exceptions.
enum class StepStatus { Ok, SolverFailed, Diverged, Disconnected, Stopped };

/// Human-readable name of a status ("ok", "solver_failed", ...).
const char* stepStatusName(StepStatus s);
/// True for the statuses that end a session (Disconnected, Stopped): the plant cannot be used
/// any more, so a run should stop and keep its data rather than retry.
inline bool isFatalStatus(StepStatus s) {
  return s == StepStatus::Disconnected || s == StepStatus::Stopped;
}

struct StepResult {
  StepStatus status{StepStatus::Ok};
  double time_s{0.0};   ///< plant time after the step
  std::string message;  ///< why it failed (solver flag name, ...), empty when ok
  bool ok() const { return status == StepStatus::Ok; }
};

/// Static description of a plant: control and observation names and bounds.
struct PlantInfo {
  std::string kind;                            ///< "human_arm", "pneumatic_arm", "remote", ...
  std::vector<std::string> control_names;      ///< paper order, e.g. EF, EE, BiF, BiE, SF, SE
  std::vector<std::string> observation_names;  ///< "hand_x_m", "hand_y_m"
  Eigen::VectorXd control_min;                 ///< per control, normalised units
  Eigen::VectorXd control_max;
  /// antagonist pairs (indices into the controls) for exploration noise; unpaired controls are
  /// listed in `unpaired_controls`.
  std::vector<std::pair<int, int>> antagonist_pairs;
  std::vector<int> unpaired_controls;
  bool has_exact_state{false};  ///< supports saveState/restoreState and external hand forces
  bool is_deterministic{true};  ///< false when observations carry sensor noise or real time
  int controlCount() const { return static_cast<int>(control_names.size()); }
};

/// One drawable segment chain point-by-point (shoulder, elbow, hand) plus muscle lines.
struct MusclePathSnapshot {
  std::string name;
  std::vector<Eigen::Vector2d> points_m;  ///< polyline of the muscle's path (for drawing)
  double activation{0.0};                 ///< CE activity in [0, 1] (drawing colour)
  double force_N{0.0};
  double length_m{0.0};        ///< MTU length
  double fiber_length_m{0.0};  ///< CE length (0 where not applicable)
  double stimulation{0.0};
};

/// A copyable value for views, plots and reports.
struct PlantSnapshot {
  double time_s{0.0};
  Eigen::VectorXd joint_angles_rad;
  Eigen::VectorXd joint_velocities_rad_per_s;
  std::vector<Eigen::Vector2d> skeleton_points_m;  ///< shoulder, elbow, hand
  Eigen::Vector2d hand_m{Eigen::Vector2d::Zero()};
  Eigen::Vector2d hand_velocity_m_per_s{Eigen::Vector2d::Zero()};
  Eigen::Vector2d external_hand_force_N{Eigen::Vector2d::Zero()};
  std::vector<MusclePathSnapshot> muscles;
};

/// A body held at constant stimulation. Implementations: HumanArmPlant, PneumaticArmPlant,
/// RemotePlant. The learner sees only this interface.
class Plant {
 public:
  virtual ~Plant() = default;
  virtual PlantInfo info() const = 0;
  /// Back to the rest state (u = 0, settled). `seed` reseeds any sensor noise.
  virtual void reset(std::uint64_t seed) = 0;
  /// Holds `control` (clamped to the bounds) for `dt_s` seconds.
  virtual StepResult advance(const Eigen::VectorXd& control, double dt_s) = 0;
  /// Measured hand position [m] (with sensor noise where the plant has it).
  virtual Eigen::VectorXd observe() const = 0;
  /// Hand speed [m/s] as the settle detector should see it.
  virtual double handSpeed_m_per_s() const = 0;
  virtual PlantSnapshot snapshot() const = 0;
  /// Extra settle condition besides a still hand (e.g. pressures inside the valve dead band of
  /// the pneumatic arm); settle() requires it for the whole hold window.
  virtual bool settleReady() const { return true; }
  /// Plant time since the last reset [s].
  virtual double time_s() const = 0;
  /// A latched failure that ends the session (RemotePlant: connection lost, timeout, malformed
  /// or out-of-range reply, emergency stop); status Ok while healthy. observe() cannot return a
  /// status, so settle() checks this after observing. Simulations never fail this way.
  virtual StepResult fault() const { return {}; }

  // optional capabilities (info().has_exact_state)
  /// Applies a constant external force on the hand [N]; throws std::logic_error if unsupported.
  virtual void setExternalHandForce(const Eigen::Vector2d& force_N);
  /// Opaque exact state, restorable with restoreState.
  virtual Eigen::VectorXd saveState() const;
  virtual void restoreState(const Eigen::VectorXd& state);
  /// Simulations with an exact static solve may move a settled state onto the exact equilibrium
  /// for `control` (removing the residual creep of a finite settle). Returns false when the plant
  /// has no such solve or it did not converge near the current state (state then unchanged).
  virtual bool polishEquilibrium(const Eigen::VectorXd& control);
};

}  // namespace eq
