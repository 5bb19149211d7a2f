// JSON <-> PneumaticArmParams for project files (the simulated robot as data:
// shared/reference/pneumatic-robot.md as a file), and the robot-bridge settings of any plant.
#pragma once

#include <QJsonObject>
#include <string>
#include <vector>

#include "core/plant/pneumatic_arm_params.h"
#include "core/plant/robot_connection.h"
#include "core/plant/settle.h"
#include "core/project/json_reader.h"

namespace eq {

/// Reads the "plant" object of a pneumatic-arm project (kind "pneumatic_arm"). Groups and keys
/// (every PneumaticArmParams field; a missing key keeps the spec's default):
///   links: upper_arm_length_m, forearm_length_m, upper_arm_mass_kg, upper_arm_com_m,
///     upper_arm_inertia_kg_m2, forearm_mass_kg, forearm_com_m, forearm_inertia_kg_m2,
///     gravity_m_per_s2
///   joints: shoulder_min_deg, shoulder_max_deg, elbow_min_deg, elbow_max_deg,
///     stop_stiffness_Nm_per_rad, stop_damping_Nm_s_per_rad, shoulder_viscous_Nm_s_per_rad,
///     elbow_viscous_Nm_s_per_rad, shoulder_coulomb_Nm, elbow_coulomb_Nm,
///     friction_element_stiffness_Nm_per_rad
///   msus: exactly 5 objects (control order) with name, force_scale, rest_length_m,
///     spring_stiffness_N_per_m, shoulder_moment_arm_m, elbow_moment_arm_m,
///     shoulder_anchor_deg, elbow_anchor_deg, force_law ("fitted" | "realistic_dmsp10")
///   pam: pressure_slope_N_per_bar, membrane_offset_N, membrane_contraction,
///     zero_slope_contraction, stretch_linear_N, stretch_quadratic_N, contraction_min,
///     contraction_max, damping_N_s_per_m   (PneumaticArmParams.pam_*)
///   hysteresis: friction_ratio, presliding_ratios [4], weights [4]
///   valves: max_pressure_bar, fill_time_constant_s, vent_time_constant_s, dead_band_bar
///   sensor: noise_sd_m, temperature_drift_sd
///   integration: time_step_s
///   settle: the SettleOptions of every reach (speed_threshold_m_per_s, hold_time_s,
///     timeout_s, sample_interval_s, polish_static); speed, hold and timeout are also the
///     params' settle_* fields (spec §13: 1 mm/s for 0.3 s, timeout 6 s).
/// Throws ProjectError naming file, field, value and allowed range.
PneumaticArmParams pneumaticArmFromJson(JsonReader& plant, SettleOptions* settle);
/// The "plant" object (kind "pneumatic_arm") with every field; `settle` as read.
QJsonObject pneumaticArmToJson(const PneumaticArmParams& p, const SettleOptions& settle);

/// The settle options a pneumatic arm gets when its file has no "settle" object: the spec's
/// criterion sampled every 5 ms, no static polish.
SettleOptions defaultPneumaticSettle(const PneumaticArmParams& p);

/// plant.connection (optional for every kind; required use for kind "remote"): host, port,
/// connect_timeout_s, reply_timeout_s, reset_timeout_s, watchdog_s, max_rate_per_s.
RobotConnection robotConnectionFromJson(JsonReader r);
QJsonObject robotConnectionToJson(const RobotConnection& c);

}  // namespace eq
