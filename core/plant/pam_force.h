// Pure functions of the pneumatic arm's actuators: PAM static force law, valve/pressure
// controller and the Maxwell-slip hysteresis constants. Sections cite
// shared/reference/pneumatic-robot.md ("spec").
#pragma once

#include "core/plant/pneumatic_arm_params.h"

namespace eq {

/// Static PAM force [N] of unit `msu` at gauge pressure `pressure_bar` [bar] and contraction
/// `contraction` = 1 − L/L0 (dimensionless, clamped to [pam_contraction_min, pam_contraction_max]).
/// Fitted law (spec §7.2): s·(A0·(1 + drift)·p·(1 − ε/ε_A) − B(ε)), with B = B_m·tanh(ε/ε_B) for
/// ε ≥ 0 and B = −(k_1·|ε| + k_2·ε²) for ε < 0. `drift` is the temperature factor η of §11
/// (0 = off). Negative values mean the PAM cannot hold a positive spring force (it lengthens).
/// The RealisticDmsp10 law replaces s·Φ by Φ10 (spec §7.2 and clarification 9).
double pamStaticForce_N(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                        double pressure_bar, double contraction, double drift = 0.0);

/// Free contraction (dimensionless) at `pressure_bar`: the root of pamStaticForce_N = 0 in
/// [0, pam_contraction_max], found by bisection to 1e-12; 0 at p <= 0 (spec §7.3 table).
double pamFreeContraction(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                          double pressure_bar);

/// Pressure set point [bar] for stimulation `u` (clamped to [0, 1]): max_pressure_bar·u (spec §10).
double pressureSetpoint_bar(const PneumaticArmParams& params, double u);

/// dp/dt [bar/s] of the valve controller (spec §10): full venting when the set point is 0,
/// first-order filling/venting outside the dead band ±δ_p, zero inside it.
double valvePressureRate_bar_per_s(const PneumaticArmParams& params, double setpoint_bar,
                                   double pressure_bar);

/// True when `pressure_bar` counts as settled for `setpoint_bar` (spec §13 step 3):
/// |p − p_set| <= δ_p, or p < δ_p when p_set = 0.
bool pressureInBand(const PneumaticArmParams& params, double setpoint_bar, double pressure_bar);

/// Stiffness k_ij [N/m] of hysteresis element `j` (0..3) of unit `msu` (spec §9):
/// w_j·μ_h·s_i·A0·p_max / (d_j·L0_i). Not scaled by the temperature drift (clarification 8).
double hysteresisStiffness_N_per_m(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                                   int j);

/// Presliding range δ_ij(p) [m] of hysteresis element `j` at `pressure_bar` (spec §9):
/// d_j·L0_i·max(p, 0)/p_max.
double hysteresisPresliding_m(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                              int j, double pressure_bar);

}  // namespace eq
