// Parameters of the simulated 5-MSU pneumatic arm (the stand-in for the robot of Driess et al.,
// ICRA 2018). Every default is the value of shared/reference/pneumatic-robot.md ("spec"), with the
// revision of its "Independent check" section ([R]) applied. Section numbers cite the spec.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/base/field_table.h"

namespace eq {

/// Static force law used for one PAM (spec §7.2).
enum class PamForceLaw {
  Fitted,          ///< s_i·Φ(p, ε), the spec's chosen law (default for every unit)
  RealisticDmsp10  ///< Φ10, the realistic-DMSP-10 variant (spec §7.2; ε < 0: clarification 9)
};

/// One muscle-spring unit: a PAM in series with a tension-only linear spring, acting on the
/// joints through constant moment arms (spec §6 table).
struct PneumaticMsuParams {
  std::string name;                            ///< short name ("SR", "SA", "EE", "EF", "BI")
  double force_scale{1.0};                     ///< s_i, 1.00 for the 20 mm class, 0.32 for 10 mm
  double rest_length_m{0.30};                  ///< L0_i, PAM nominal (rest) length [m]
  double spring_stiffness_N_per_m{2.0e4};      ///< k_s,i of the series spring [N/m]
  double shoulder_moment_arm_m{0.0};           ///< R_i1, signed, > 0 anteverts the shoulder [m]
  double elbow_moment_arm_m{0.0};              ///< R_i2, signed, > 0 flexes the elbow [m]
  double shoulder_anchor_rad{0.0};             ///< q1 at which the path is longest [rad]
  double elbow_anchor_rad{0.0};                ///< q2 at which the path is longest [rad]
  PamForceLaw force_law{PamForceLaw::Fitted};  ///< static law of this PAM
};

/// The five units in control order SR, SA, EE, EF, BI (spec §6 table, [R] values). Moment arms
/// follow |R| = ε_max·L0/ROM except EF (chosen 50 mm) and BI's elbow arm (chosen 50 mm).
std::array<PneumaticMsuParams, 5> defaultPneumaticMsus();

/// Everything that stays fixed during a run of the pneumatic arm. SI units, except pressures,
/// which are gauge pressures in bar as in the spec.
struct PneumaticArmParams {
  // links and inertia (spec §4)
  double upper_arm_length_m{0.30};        ///< l1, shoulder axis to elbow axis [m]
  double forearm_length_m{0.30};          ///< l2, elbow axis to hand marker [m]
  double upper_arm_mass_kg{1.2};          ///< m1 [kg]
  double upper_arm_com_m{0.14};           ///< lc1, shoulder to upper-arm COM [m]
  double upper_arm_inertia_kg_m2{0.012};  ///< I1 about the COM [kg m²]
  double forearm_mass_kg{0.6};            ///< m2 [kg]
  double forearm_com_m{0.13};             ///< lc2, elbow to forearm COM [m]
  double forearm_inertia_kg_m2{0.005};    ///< I2 about the COM [kg m²]
  double gravity_m_per_s2{9.81};          ///< g, along −y (spec's −z) [m/s²]

  // joint ranges, stops and friction (spec §5, [R] elbow range)
  double shoulder_min_rad{10.0 * 0.017453292519943295};  ///< lower shoulder stop (10°) [rad]
  double shoulder_max_rad{70.0 * 0.017453292519943295};  ///< upper shoulder stop (70°) [rad]
  double elbow_min_rad{70.0 * 0.017453292519943295};     ///< lower elbow stop (70°) [rad]
  double elbow_max_rad{84.0 * 0.017453292519943295};     ///< upper elbow stop (84°) [rad]
  double stop_stiffness_Nm_per_rad{2000.0};              ///< K_stop of the one-sided penalty stops
  double stop_damping_Nm_s_per_rad{10.0};                ///< D_stop, only while moving into a stop
  double shoulder_viscous_Nm_s_per_rad{1.0};             ///< b_1, viscous joint friction
  double elbow_viscous_Nm_s_per_rad{0.3};                ///< b_2
  double shoulder_coulomb_Nm{0.030};  ///< τ_c,1 of the elastoplastic friction element
  double elbow_coulomb_Nm{0.018};     ///< τ_c,2
  double friction_element_stiffness_Nm_per_rad{100.0};  ///< k_b of both friction elements

  // muscle-spring units (spec §6)
  std::array<PneumaticMsuParams, 5> msus{defaultPneumaticMsus()};

  // PAM static force law Φ (spec §7.2); forces are for the 20 mm class, scaled by s_i
  double pam_pressure_slope_N_per_bar{278.0};   ///< A0
  double pam_membrane_offset_N{300.0};          ///< B_m, plateau of the pressure threshold
  double pam_membrane_contraction{0.04};        ///< ε_B, saturation contraction of the offset
  double pam_zero_slope_contraction{0.318807};  ///< ε_A, where the pressure slope reaches zero
  double pam_stretch_linear_N{7470.0};          ///< k_1, passive stretch for ε < 0
  double pam_stretch_quadratic_N{2.13e5};       ///< k_2, passive stretch for ε < 0
  double pam_contraction_min{-0.05};            ///< lower numerical guard on ε (spec §7.2)
  double pam_contraction_max{0.30};             ///< upper numerical guard on ε

  // PAM length state (spec §8): b_m,i = pam_damping_N_s_per_m · s_i
  double pam_damping_N_s_per_m{200.0};  ///< internal damper of the 20 mm class [N·s/m]

  // Maxwell-slip hysteresis, friction proportional to pressure (spec §9)
  double hysteresis_friction_ratio{0.0025};                                        ///< μ_h
  std::array<double, 4> hysteresis_presliding_ratios{0.001, 0.002, 0.004, 0.008};  ///< d_j
  std::array<double, 4> hysteresis_weights{0.25, 0.25, 0.25, 0.25};                ///< w_j

  // pressure dynamics and valve controller (spec §10); p_max is also §9's p_max
  double max_pressure_bar{5.0};             ///< set point at u = 1 [bar]
  double valve_fill_time_constant_s{0.15};  ///< τ_in
  double valve_vent_time_constant_s{0.20};  ///< τ_out
  double valve_dead_band_bar{0.005};        ///< δ_p, also the "vented" level of spec §13

  // sensor (spec §11)
  double sensor_noise_sd_m{0.0007};  ///< σ per axis of the measured hand position [m]
  double temperature_drift_sd{0.0};  ///< sd of η (A0 ← A0·(1 + η), drawn per reset); 0 = off

  // integration (spec §12)
  double time_step_s{0.00025};  ///< semi-implicit Euler step [s]

  // recommended settle criterion (spec §13 step 3), for SettleOptions
  double settle_speed_threshold_m_per_s{0.001};  ///< true hand speed below this ...
  double settle_hold_s{0.3};                     ///< ... continuously for this long [s]
  double settle_timeout_s{6.0};                  ///< flag the sample unsettled after this [s]
};

/// Throws std::invalid_argument naming the first bad field, its value and the allowed range,
/// e.g. "PneumaticArmParams.msus[2].rest_length_m = -0.1 is out of range (0, 10]".
void validatePneumaticArmParams(const PneumaticArmParams& params);

/// The settings tables of the pneumatic arm (project "plant" object of kind "pneumatic_arm"):
/// one group per JSON object (links, joints, pam, hysteresis, valves, sensor, integration) and
/// the fields of each of the five units (plant.msus[i]; name and force_law are read by hand).
/// validatePneumaticArmParams checks these ranges; nothing else states them.
const std::vector<FieldGroup<PneumaticArmParams>>& pneumaticArmFieldGroups();
const std::vector<Field<PneumaticMsuParams>>& pneumaticMsuFields();

}  // namespace eq
