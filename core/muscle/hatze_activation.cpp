// Hatze (1977/78) activation dynamics in the form of the Haeufle group's 2019 Simulink library
// (subsystem ActivationDynamicsHatze), parameters after Kistemaker et al. (2006),
// J Neurophysiol 95:2898. Equations: shared/reference/muscle-model.md §4.
#include "core/muscle/hatze_activation.h"

#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace eq {

namespace {

// throws std::invalid_argument naming the field, its value and the allowed range
void requireHatze(bool ok, const char* field, double value, const char* range) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream msg;
  msg.precision(17);
  msg << "HatzeParams." << field << " = " << value << " is out of range; allowed " << range;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void validateHatzeParams(const HatzeParams& h) {
  requireHatze(h.rate_per_s > 0.0, "rate_per_s", h.rate_per_s, "(0, inf)");
  requireHatze(h.calcium_c_mol_per_l > 0.0, "calcium_c_mol_per_l", h.calcium_c_mol_per_l,
               "(0, inf)");
  requireHatze(h.eta_l_per_mol > 0.0, "eta_l_per_mol", h.eta_l_per_mol, "(0, inf)");
  // k > 1 keeps rho positive on 0 < l_rel < k
  requireHatze(h.length_pole_k > 1.0, "length_pole_k", h.length_pole_k, "(1, inf)");
  requireHatze(h.activity_min >= 0.0 && h.activity_min < 1.0, "activity_min", h.activity_min,
               "[0, 1)");
  requireHatze(h.exponent_nu > 0.0, "exponent_nu", h.exponent_nu, "(0, inf)");
}

double hatzeRho(const HatzeParams& h, double fiber_length_m, double optimal_fiber_length_m) {
  // the library forms l_rel with a gain block 1/l_opt; the operation order below reproduces its
  // Fcn expression bit for bit (checked against haeufle_activation_vectors.csv)
  const double l_rel = fiber_length_m * (1.0 / optimal_fiber_length_m);
  // rho has a pole at l_rel = k and is negative beyond it (§4)
  assert(l_rel < h.length_pole_k);
  return h.calcium_c_mol_per_l * h.eta_l_per_mol * (h.length_pole_k - 1.0) /
         (h.length_pole_k - l_rel) * l_rel;
}

double hatzeActivity(const HatzeParams& h, double calcium, double fiber_length_m,
                     double optimal_fiber_length_m) {
  // q = (q0 + (rho gamma)^nu) / (1 + (rho gamma)^nu) (Hatze 1977; muscle-model.md §4)
  const double x =
      std::pow(hatzeRho(h, fiber_length_m, optimal_fiber_length_m) * calcium, h.exponent_nu);
  return (h.activity_min + x) / (1.0 + x);
}

double hatzeActivityLengthDerivative_per_m(const HatzeParams& h, double calcium,
                                           double fiber_length_m, double optimal_fiber_length_m) {
  // without calcium q = q0 at every length (also avoids 0^(nu-1) for nu < 1)
  if (calcium == 0.0) return 0.0;
  // with x = (rho gamma)^nu: dq/dx = (1 - q0) / (1 + x)^2, dx/dl_CE = nu (rho gamma)^(nu-1) gamma
  // drho/dl_CE, and drho/dl_CE = c eta (k - 1) k / ((k - l_rel)^2 l_opt)
  const double k = h.length_pole_k;
  const double inv_l_opt = 1.0 / optimal_fiber_length_m;
  const double l_rel = fiber_length_m * inv_l_opt;
  assert(l_rel < k);
  const double c_eta = h.calcium_c_mol_per_l * h.eta_l_per_mol * (k - 1.0);
  const double rho = c_eta / (k - l_rel) * l_rel;
  const double rho_gamma = rho * calcium;
  const double x = std::pow(rho_gamma, h.exponent_nu);
  const double drho_dl = c_eta * k / ((k - l_rel) * (k - l_rel)) * inv_l_opt;
  const double dx_dl = h.exponent_nu * std::pow(rho_gamma, h.exponent_nu - 1.0) * calcium * drho_dl;
  return (1.0 - h.activity_min) / ((1.0 + x) * (1.0 + x)) * dx_dl;
}

double hatzeCalciumRate_per_s(const HatzeParams& h, double stimulation, double calcium) {
  // first-order calcium kinetics d(gamma)/dt = m (u - gamma) (Hatze 1977)
  return h.rate_per_s * (stimulation - calcium);
}

}  // namespace eq
