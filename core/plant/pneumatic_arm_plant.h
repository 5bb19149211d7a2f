// The simulated 5-MSU pneumatic arm behind the Plant seam (DESIGN.md §2), after
// shared/reference/pneumatic-robot.md ("spec"): valves -> pressures -> PAMs with hysteresis ->
// series springs -> rigid 2-link arm with gravity, friction and end stops -> noisy hand marker.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "core/base/rng.h"
#include "core/plant/arm2_dynamics.h"
#include "core/plant/plant.h"
#include "core/plant/pneumatic_arm_params.h"

namespace eq {

/// Fixed-size vector over the five units (control order SR, SA, EE, EF, BI).
using Vector5d = Eigen::Matrix<double, 5, 1>;

/// The 36 numbers the integrator advances (spec §2). Angles in the spec's convention (§3):
/// q1 from the downward vertical, positive anteversion; q2 elbow flexion.
struct PneumaticArmState {
  Eigen::Vector2d q_rad{Eigen::Vector2d::Zero()};           ///< (shoulder, elbow) [rad]
  Eigen::Vector2d qdot_rad_per_s{Eigen::Vector2d::Zero()};  ///< joint velocities [rad/s]
  Vector5d pressure_bar{Vector5d::Zero()};                  ///< gauge pressures p_i [bar]
  Vector5d pam_length_m{Vector5d::Zero()};                  ///< PAM lengths L_i [m]
  Eigen::Matrix<double, 5, 4> hysteresis_m{Eigen::Matrix<double, 5, 4>::Zero()};  ///< z_ij [m]
  Eigen::Vector2d joint_friction_rad{Eigen::Vector2d::Zero()};  ///< friction elements zb [rad]
};

/// Per-unit outputs at the current state, for diagnostics and tests.
struct PneumaticMsuOutputs {
  Vector5d force_N{Vector5d::Zero()};           ///< series-spring (= MSU) force F_i [N]
  Vector5d spring_stretch_m{Vector5d::Zero()};  ///< e_i = d_i − L_i (negative: slack) [m]
  Vector5d contraction{Vector5d::Zero()};       ///< ε_i = 1 − L_i/L0_i (dimensionless)
  Vector5d setpoint_bar{Vector5d::Zero()};      ///< p_set,i of the last held control [bar]
};

/// Plant-specific settle outcome of advanceUntilSettled (spec §13 step 3).
struct PneumaticSettleResult {
  bool settled{false};    ///< false: timed out (sample flagged unsettled)
  double elapsed_s{0.0};  ///< from the call to the settle instant (end of the quiet window) [s]
};

/// Simulated pneumatic arm of Driess et al. (ICRA 2018), as specified in pneumatic-robot.md.
/// Controls u in [0, 1]^5 in order SR, SA, EE, EF, BI; observation = measured hand position
/// (hand_x_m forward, hand_y_m up = the spec's z), with Gaussian sensor noise drawn at every
/// observe() call. Semi-implicit Euler at params.time_step_s (spec §12). Not thread-safe:
/// observe() advances the noise generator.
class PneumaticArmPlant final : public Plant {
 public:
  /// Validates `params` (throws std::invalid_argument naming the field) and computes the rest
  /// state by settling the nominal initial state under u = 0 (spec §12). Then reset(1).
  explicit PneumaticArmPlant(const PneumaticArmParams& params = {});

  /// kind "pneumatic_arm", controls SR, SA, EE, EF, BI in [0, 1], observations hand_x_m and
  /// hand_y_m, antagonist pairs (SR, SA) and (EE, EF), unpaired {BI}; exact state;
  /// deterministic only when sensor noise and temperature drift are both off.
  PlantInfo info() const override;
  /// Copies the settled rest state (u = 0, pressures vented, hysteresis erased), sets the time
  /// to 0, reseeds the sensor noise with `seed` and, if enabled, draws the temperature drift η.
  void reset(std::uint64_t seed) override;
  /// Holds `control` (size 5, finite; clamped to [0, 1]) for `dt_s` >= 0 seconds in whole
  /// steps of time_step_s plus one shorter step for any remainder. Returns Diverged if the state
  /// became non-finite. Throws std::invalid_argument on a wrong size, NaN or negative dt_s.
  StepResult advance(const Eigen::VectorXd& control, double dt_s) override;
  /// Measured hand position [m]: true hand + N(0, sensor_noise_sd_m²) per axis, a fresh draw
  /// per call (Rng::boxMullerPair, bit-reproducible for a given seed).
  Eigen::VectorXd observe() const override;
  /// True (noise-free) hand speed |J(q)·qdot| [m/s], as the spec's settle detector uses.
  double handSpeed_m_per_s() const override;
  /// Joints, skeleton (shoulder, elbow, hand) and the five units: force_N = MSU force,
  /// activation = p/p_max, length_m = d_i (MSU length minus spring free length),
  /// fiber_length_m = PAM length, points_m = a schematic path for drawing only.
  PlantSnapshot snapshot() const override;
  /// Time since the last reset [s].
  double time_s() const override;
  /// pressuresInBand(): the valve half of the spec §13 settle criterion, so that the generic
  /// settle() requires a still hand *and* every pressure in its band for the hold time.
  bool settleReady() const override { return pressuresInBand(); }

  /// Constant external force on the hand marker [N] in (x, y); enters as J^T·F. Not part of
  /// the saved state and kept across reset(). A changed force restarts settledFor_s().
  void setExternalHandForce(const Eigen::Vector2d& force_N) override;
  /// Exact state: the 36 physical numbers, the last control (5), time, quiet time, η and the
  /// noise generator position (seed halves and draw count); 47 numbers in all.
  Eigen::VectorXd saveState() const override;
  /// Restores a saveState() vector exactly, including the noise stream. Throws
  /// std::invalid_argument on a wrong size or non-finite entries.
  void restoreState(const Eigen::VectorXd& state) override;

  /// The parameters this plant was built with.
  const PneumaticArmParams& params() const { return params_; }
  /// The current integrator state.
  const PneumaticArmState& state() const { return x_; }
  /// Per-unit forces, spring stretches, contractions and set points now.
  PneumaticMsuOutputs msuOutputs() const;
  /// True hand position [m] (no noise).
  Eigen::Vector2d trueHand_m() const;
  /// True when every pressure is inside its band for the last held control (spec §13 step 3).
  bool pressuresInBand() const;
  /// How long [s] the spec's settle condition (hand speed < settle_speed_threshold_m_per_s and
  /// pressuresInBand) has held continuously, counted per integration step.
  double settledFor_s() const { return quiet_s_; }
  /// Holds `control` until settledFor_s() >= settle_hold_s (the exact spec §13 criterion, step
  /// resolution) or `timeout_s` (default settle_timeout_s) has passed since the call. Returns
  /// at once if already settled under this control. The state is then the spec's §13 sample.
  PneumaticSettleResult advanceUntilSettled(const Eigen::VectorXd& control, double timeout_s = -1);
  /// How long the initial u = 0 settle of the constructor took (spec §14 item 3: 0.44 s) [s].
  double restSettleTime_s() const { return rest_settle_time_s_; }

 private:
  void checkedSetControl(const Eigen::VectorXd& control);
  void step(double h);
  Eigen::Matrix2d handJacobian() const;
  Eigen::Vector2d nextStandardNormals() const;  // Box-Muller pair

  PneumaticArmParams params_;
  Arm2Params arm_;  // the rigid two-link part of params_, for core/plant/arm2_dynamics
  PneumaticArmState x_;
  PneumaticArmState rest_;
  double rest_quiet_s_{0.0};
  double rest_settle_time_s_{0.0};
  Vector5d u_{Vector5d::Zero()};
  Vector5d setpoint_bar_{Vector5d::Zero()};
  Eigen::Vector2d external_force_N_{Eigen::Vector2d::Zero()};
  double time_s_{0.0};
  double quiet_s_{0.0};
  double drift_{0.0};  // η of spec §11
  // precomputed per unit: moment arms (5x2), hysteresis stiffness (5x4), damping b_m [N·s/m]
  Eigen::Matrix<double, 5, 2> moment_arm_m_;
  Eigen::Matrix<double, 5, 4> hysteresis_k_N_per_m_;
  Vector5d damping_N_s_per_m_;
  // sensor noise stream; mutable because observe() is const and draws a fresh sample
  std::uint64_t seed_{1};
  mutable Rng rng_;
  mutable std::uint64_t draws_{0};
};

}  // namespace eq
