// PAM force law, valve controller and hysteresis constants (spec = pneumatic-robot.md).
#include "core/plant/pam_force.h"

#include <algorithm>
#include <cmath>

namespace eq {

namespace {

constexpr double kDegToRad = 0.017453292519943295;

// realistic-DMSP-10 variant Φ10 (spec §7.2, fitted to the S9 10 mm map)
constexpr double kPhi10Slope_N_per_bar = 89.0;
constexpr double kPhi10ZeroSlopeContraction = 0.32;
constexpr double kPhi10Offset_N = 200.0;
constexpr double kPhi10MembraneContraction = 0.04;

// |R| = ε_max·L0/ROM, the matched-stroke rule of spec §6 (ε_max = 0.25 [P])
double matchedMomentArm_m(double rest_length_m, double rom_deg) {
  return 0.25 * rest_length_m / (rom_deg * kDegToRad);
}

}  // namespace

std::array<PneumaticMsuParams, 5> defaultPneumaticMsus() {
  // spec §6 table with the [R] revision: anchors are the corner where each path is longest
  const double shoulder_rom_deg = 60.0, elbow_rom_deg = 14.0;
  const double q1_lo = 10.0 * kDegToRad, q1_hi = 70.0 * kDegToRad;
  const double q2_lo = 70.0 * kDegToRad, q2_hi = 84.0 * kDegToRad;
  std::array<PneumaticMsuParams, 5> m;
  // SR: shoulder retroversion, 10 mm class, R = −59.68 mm
  m[0] = {"SR", 0.32, 0.250, 1.0e4, -matchedMomentArm_m(0.250, shoulder_rom_deg), 0.0, q1_hi, 0.0};
  // SA: shoulder anteversion, 20 mm class, R = +71.62 mm
  m[1] = {"SA", 1.00, 0.300, 2.0e4, matchedMomentArm_m(0.300, shoulder_rom_deg), 0.0, q1_lo, 0.0};
  // EE: elbow extension, 10 mm class, L0 120 mm, R = −122.78 mm [R]
  m[2] = {"EE", 0.32, 0.120, 2.0e4, 0.0, -matchedMomentArm_m(0.120, elbow_rom_deg), 0.0, q2_hi};
  // EF: elbow flexion, 10 mm class, L0 200 mm, chosen R = +50 mm [C; R]
  m[3] = {"EF", 0.32, 0.200, 2.0e4, 0.0, 0.050, 0.0, q2_lo};
  // BI: biarticular; R_52 = 50 mm [C], R_51 = (0.25·L0 − R_52·ROM_elbow)/ROM_shoulder = 71.89 mm
  const double bi_elbow_m = 0.050;
  const double bi_shoulder_m =
      (0.25 * 0.350 - bi_elbow_m * elbow_rom_deg * kDegToRad) / (shoulder_rom_deg * kDegToRad);
  m[4] = {"BI", 0.32, 0.350, 1.0e4, bi_shoulder_m, bi_elbow_m, q1_lo, q2_lo};
  return m;
}

double pamStaticForce_N(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                        double pressure_bar, double contraction, double drift) {
  // numerical guard on ε (spec §7.2)
  const double e = std::clamp(contraction, params.pam_contraction_min, params.pam_contraction_max);
  // passive stretch beyond nominal length, k_1·|ε| + k_2·ε² (ε < 0 only)
  const double stretch_N =
      e < 0.0 ? params.pam_stretch_linear_N * -e + params.pam_stretch_quadratic_N * e * e : 0.0;
  if (msu.force_law == PamForceLaw::RealisticDmsp10) {
    // Φ10 replaces s·Φ; for ε < 0 the stretch term is s·(k_1|ε| + k_2ε²) (clarification 9)
    const double active_N = kPhi10Slope_N_per_bar * (1.0 + drift) * pressure_bar *
                            (1.0 - e / kPhi10ZeroSlopeContraction);
    if (e >= 0.0) return active_N - kPhi10Offset_N * std::tanh(e / kPhi10MembraneContraction);
    return active_N + msu.force_scale * stretch_N;
  }
  // Φ = A0·p·(1 − ε/ε_A) − B(ε), scaled by the size class s_i (spec §7.2)
  const double active_N = params.pam_pressure_slope_N_per_bar * (1.0 + drift) * pressure_bar *
                          (1.0 - e / params.pam_zero_slope_contraction);
  const double membrane_N =
      e >= 0.0 ? params.pam_membrane_offset_N * std::tanh(e / params.pam_membrane_contraction)
               : -stretch_N;
  return msu.force_scale * (active_N - membrane_N);
}

double pamFreeContraction(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                          double pressure_bar) {
  if (pressure_bar <= 0.0) return 0.0;
  double lo = 0.0, hi = params.pam_contraction_max;
  if (pamStaticForce_N(params, msu, pressure_bar, hi) >= 0.0) return hi;
  // the force falls monotonically with ε >= 0: bisect its sign change
  while (hi - lo > 1e-12) {
    const double mid = 0.5 * (lo + hi);
    (pamStaticForce_N(params, msu, pressure_bar, mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double pressureSetpoint_bar(const PneumaticArmParams& params, double u) {
  return params.max_pressure_bar * std::clamp(u, 0.0, 1.0);
}

double valvePressureRate_bar_per_s(const PneumaticArmParams& params, double setpoint_bar,
                                   double pressure_bar) {
  // exhaust held open at p_set = 0: full venting (spec §10)
  if (setpoint_bar == 0.0) return -pressure_bar / params.valve_vent_time_constant_s;
  const double error_bar = setpoint_bar - pressure_bar;
  if (error_bar > params.valve_dead_band_bar) return error_bar / params.valve_fill_time_constant_s;
  if (-error_bar > params.valve_dead_band_bar) return error_bar / params.valve_vent_time_constant_s;
  // all valves closed inside the dead band
  return 0.0;
}

bool pressureInBand(const PneumaticArmParams& params, double setpoint_bar, double pressure_bar) {
  if (setpoint_bar == 0.0) return pressure_bar < params.valve_dead_band_bar;
  return std::abs(pressure_bar - setpoint_bar) <= params.valve_dead_band_bar;
}

double hysteresisStiffness_N_per_m(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                                   int j) {
  return params.hysteresis_weights[j] * params.hysteresis_friction_ratio * msu.force_scale *
         params.pam_pressure_slope_N_per_bar * params.max_pressure_bar /
         (params.hysteresis_presliding_ratios[j] * msu.rest_length_m);
}

double hysteresisPresliding_m(const PneumaticArmParams& params, const PneumaticMsuParams& msu,
                              int j, double pressure_bar) {
  return params.hysteresis_presliding_ratios[j] * msu.rest_length_m * std::max(pressure_bar, 0.0) /
         params.max_pressure_bar;
}

}  // namespace eq
