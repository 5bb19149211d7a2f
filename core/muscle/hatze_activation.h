// Hatze (1977/78) activation dynamics as wired in the Haeufle group's 2019 Simulink library,
// parameters after Kistemaker et al. (2006), J Neurophysiol 95:2898 (muscle-model.md §4).
#pragma once

namespace eq {

/// Hatze parameters (standard values of the authors' library).
struct HatzeParams {
  double rate_per_s{11.3};              ///< m: d(gamma)/dt = m (u - gamma)
  double calcium_c_mol_per_l{1.37e-4};  ///< c
  double eta_l_per_mol{5.27e4};         ///< eta
  double length_pole_k{2.9};            ///< k (rho is singular at l_rel = k)
  double activity_min{0.005};           ///< q0, activity at gamma = 0
  double exponent_nu{3.0};              ///< nu
};

/// Throws std::invalid_argument naming the field if a value is out of range.
void validateHatzeParams(const HatzeParams& h);

/// rho(l_CE) = c eta (k - 1) l_rel / (k - l_rel) with l_rel = l_CE * (1 / l_opt).
double hatzeRho(const HatzeParams& h, double fiber_length_m, double optimal_fiber_length_m);
/// Activity q(gamma, l_CE) = (q0 + (rho gamma)^nu) / (1 + (rho gamma)^nu), in [q0, 1).
double hatzeActivity(const HatzeParams& h, double calcium, double fiber_length_m,
                     double optimal_fiber_length_m);
/// d(activity)/d(l_CE) at fixed gamma (for analytic Jacobians and static stiffness).
double hatzeActivityLengthDerivative_per_m(const HatzeParams& h, double calcium,
                                           double fiber_length_m, double optimal_fiber_length_m);
/// d(gamma)/dt = m (u - gamma)  [1/s].
double hatzeCalciumRate_per_s(const HatzeParams& h, double stimulation, double calcium);

}  // namespace eq
