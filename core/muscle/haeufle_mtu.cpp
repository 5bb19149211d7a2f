// Haeufle et al. (2014) muscle-tendon unit as pure functions.
// D.F.B. Haeufle, M. Guenther, A. Bayer, S. Schmitt, "Hill-type muscle model with serial damping
// and eccentric force-velocity relation", J Biomech 47(6):1531-1536 (2014),
// doi:10.1016/j.jbiomech.2014.02.009. Equations and numerics follow shared/reference/
// muscle-model.md (§2 element laws, §3 velocity solve, §5 equilibrium, §7 pitfalls).
#include "core/muscle/haeufle_mtu.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace eq {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// floor for a directly prescribed activity: the eccentric B_rel,e -> 0 at q = 0 (§7 item 4);
// Hatze never goes below q0 = 0.005 and the reference vectors below 1e-4
constexpr double kMinActivity = 1e-6;

// interval kinds for the validation message: "(lo, hi)", "[lo, hi]", ...
enum class Bound { Open, Closed };

std::string formatBound(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// throws std::invalid_argument naming the field, its value and the allowed range
void requireInRange(const char* field, double value, double lo, Bound lo_kind, double hi,
                    Bound hi_kind) {
  const bool lo_ok = lo_kind == Bound::Open ? value > lo : value >= lo;
  const bool hi_ok = hi_kind == Bound::Open ? value < hi : value <= hi;
  if (std::isfinite(value) && lo_ok && hi_ok) return;
  std::ostringstream msg;
  msg.precision(17);
  msg << "MtuParams." << field << " = " << value << " is out of range; allowed "
      << (lo_kind == Bound::Open ? "(" : "[") << formatBound(lo) << ", " << formatBound(hi)
      << (hi_kind == Bound::Open ? ")" : "]");
  throw std::invalid_argument(msg.str());
}

void requirePositive(const char* field, double value) {
  requireInRange(field, value, 0.0, Bound::Open, kInf, Bound::Open);
}

void validatePrimary(const MtuParams& p) {
  requirePositive("max_isometric_force_N", p.max_isometric_force_N);
  requirePositive("optimal_fiber_length_m", p.optimal_fiber_length_m);
  requirePositive("width_descending", p.width_descending);
  requirePositive("width_ascending", p.width_ascending);
  requirePositive("exponent_descending", p.exponent_descending);
  requirePositive("exponent_ascending", p.exponent_ascending);
  requirePositive("hill_a_rel0", p.hill_a_rel0);
  requirePositive("hill_b_rel0_per_s", p.hill_b_rel0_per_s);
  requirePositive("eccentric_slope_factor", p.eccentric_slope_factor);
  // F_e = 1 makes B_rel,e = 0 (division by zero in F_CE); F_e < 1 flips the eccentric branch
  requireInRange("eccentric_force_factor", p.eccentric_force_factor, 1.0, Bound::Open, kInf,
                 Bound::Open);
  // K_PEE's denominator (dW_des + 1 - L_PEE0) must stay positive
  requireInRange("pee_rest_length_rel", p.pee_rest_length_rel, 0.0, Bound::Open,
                 p.width_descending + 1.0, Bound::Open);
  requirePositive("pee_exponent", p.pee_exponent);
  requireInRange("pee_force_rel", p.pee_force_rel, 0.0, Bound::Closed, kInf, Bound::Open);
  requirePositive("sde_damping_scale", p.sde_damping_scale);
  // R_SE > 0 keeps the eccentric C2 >= d R > 0 (§3)
  requireInRange("sde_min_damping_rel", p.sde_min_damping_rel, 0.0, Bound::Open, 1.0,
                 Bound::Closed);
  requirePositive("tendon_slack_length_m", p.tendon_slack_length_m);
  requirePositive("see_nonlinear_strain", p.see_nonlinear_strain);
  requirePositive("see_linear_strain", p.see_linear_strain);
  requirePositive("see_transition_force_N", p.see_transition_force_N);
}

// Hill "constants" of one force-velocity branch (Haeufle 2014, eqs. for A_rel, B_rel)
struct HillPair {
  double a;  ///< A [-]
  double b;  ///< B [1/s]
};

// inputs of the quadratic C2 v^2 + C1 v + C0 = 0 that do not depend on the branch (§3)
struct ForceState {
  double q;       ///< activity [-]
  double f_isom;  ///< F_isom [-]
  double f_pee;   ///< F_PEE [N]
  double f_see;   ///< F_SEE [N]
  double v_mtu;   ///< dl_MTU/dt [m/s]
};

struct Quadratic {
  double c2, c1, c0, disc;
};

// coefficients of the force balance after multiplying by (B l_opt - v); muscle-model.md §3
Quadratic forceBalanceQuadratic(const MtuParams& p, const ForceState& s, const HillPair& h) {
  const double f_max = p.max_isometric_force_N;
  const double d = p.sde_max_damping_Ns_per_m;
  const double r = p.sde_min_damping_rel;
  const double lb = p.optimal_fiber_length_m * h.b;
  const double pee_rel = s.f_pee / f_max;
  const double d0 = lb * d * (r + (1.0 - r) * (s.q * s.f_isom + pee_rel));
  Quadratic k{};
  k.c2 = d * (r - (h.a - pee_rel) * (1.0 - r));
  k.c1 = -k.c2 * s.v_mtu - d0 - s.f_see + s.f_pee - f_max * h.a;
  k.c0 = d0 * s.v_mtu + lb * (s.f_see - s.f_pee - f_max * s.q * s.f_isom);
  k.disc = k.c1 * k.c1 - 4.0 * k.c2 * k.c0;
  return k;
}

// (-C1 - sqrt(D)) / (2 C2) for minus_root, (-C1 + sqrt(D)) / (2 C2) otherwise, evaluated without
// cancellation (§7 item 1): s = -(C1 + sign(C1) sqrt(D)) / 2, the roots are s / C2 and C0 / s.
// Requires D >= 0.
double quadraticRoot(const Quadratic& k, bool minus_root) {
  const double sq = std::sqrt(k.disc);
  const double s = -0.5 * (k.c1 + (k.c1 < 0.0 ? -sq : sq));
  // C1 < 0 puts the minus root at C0/s; C1 >= 0 puts it at s/C2 (and the plus root vice versa)
  const bool root_is_c0_over_s = (k.c1 < 0.0) == minus_root;
  if (root_is_c0_over_s) return s != 0.0 ? k.c0 / s : 0.0;  // s = 0 only if C1 = D = 0
  if (k.c2 != 0.0) return s / k.c2;
  // C2 = 0 exactly: the quadratic is linear and -C0/C1 is the only finite root
  return k.c1 != 0.0 ? -k.c0 / k.c1 : 0.0;
}

// concentric Hill constants (Haeufle 2014, §2.4): A_rel scales with F_isom on the descending limb
HillPair concentricHill(const MtuParams& p, double fiber_length_m, double q, double f_isom) {
  const double length_factor = fiber_length_m < p.optimal_fiber_length_m ? 1.0 : f_isom;
  return {p.hill_a_rel0 * length_factor * (1.0 + 3.0 * q) / 4.0,
          p.hill_b_rel0_per_s * (3.0 + 4.0 * q) / 7.0};
}

// eccentric constants from the concentric ones: slope S_e times the concentric slope at v = 0
// and force asymptote F_e q F_isom F_max (Haeufle 2014, §2.4)
HillPair eccentricHill(const MtuParams& p, double q, double f_isom, const HillPair& con) {
  const double qf = q * f_isom;
  return {-p.eccentric_force_factor * qf, con.b * qf * (1.0 - p.eccentric_force_factor) /
                                              (p.eccentric_slope_factor * (qf + con.a))};
}

// F_CE from the Hill hyperbola with the pair in effect (Haeufle 2014, eq. for F_CE; §2.4)
double hillForce_N(const MtuParams& p, double q, double f_isom, const HillPair& h, double v_ce) {
  return p.max_isometric_force_N *
         ((q * f_isom + h.a) / (1.0 - v_ce / (h.b * p.optimal_fiber_length_m)) - h.a);
}

// the velocity solve divides by q F_isom, so floor a prescribed activity (NaN passes through)
double flooredActivity(double activity) {
  return std::isnan(activity) ? activity : std::fmax(activity, kMinActivity);
}

}  // namespace

void deriveMtuConstants(MtuParams& p) {
  validatePrimary(p);
  // PEE (Haeufle 2014, eq. for K_PEE): F_PEE = F_PEE,rel F_max at l_CE = (1 + dW_des) l_opt
  p.pee_rest_length_m = p.pee_rest_length_rel * p.optimal_fiber_length_m;
  p.pee_stiffness =
      p.pee_force_rel *
      (p.max_isometric_force_N /
       std::pow(p.optimal_fiber_length_m * (p.width_descending + 1.0 - p.pee_rest_length_rel),
                p.pee_exponent));
  // SDE maximum damping d_SE,max = D_SE F_max A_rel,0 / (l_opt B_rel,0)  [N s/m]
  p.sde_max_damping_Ns_per_m = p.sde_damping_scale * (p.max_isometric_force_N * p.hill_a_rel0) /
                               (p.optimal_fiber_length_m * p.hill_b_rel0_per_s);
  // SEE: non-linear toe up to l_SEE,nll, then linear; nu_SEE chosen so F_SEE is C1 (§2.3)
  p.see_nonlinear_end_length_m = (1.0 + p.see_nonlinear_strain) * p.tendon_slack_length_m;
  p.see_exponent = p.see_nonlinear_strain / p.see_linear_strain;
  p.see_nonlinear_stiffness =
      p.see_transition_force_N /
      std::pow(p.see_nonlinear_strain * p.tendon_slack_length_m, p.see_exponent);
  p.see_linear_stiffness_N_per_m =
      p.see_transition_force_N / (p.see_linear_strain * p.tendon_slack_length_m);
}

MtuParams haeufleExampleMuscle2014() {
  // muscle_param_mus01.m of the 2014 ESM (muscle-model.md §6, column mus01)
  MtuParams p;
  p.max_isometric_force_N = 1420.0;
  p.optimal_fiber_length_m = 0.092;
  p.width_descending = 0.35;
  p.width_ascending = 0.35;
  p.exponent_descending = 1.5;
  p.exponent_ascending = 3.0;
  p.hill_a_rel0 = 0.25;
  p.hill_b_rel0_per_s = 2.25;
  p.eccentric_slope_factor = 2.0;
  p.eccentric_force_factor = 1.5;
  p.pee_rest_length_rel = 0.9;
  p.pee_exponent = 2.5;
  p.pee_force_rel = 2.0;
  p.sde_damping_scale = 0.3;
  p.sde_min_damping_rel = 0.01;
  p.tendon_slack_length_m = 0.172;
  p.see_nonlinear_strain = 0.0425;
  p.see_linear_strain = 0.017;
  p.see_transition_force_N = 568.0;
  deriveMtuConstants(p);
  return p;
}

MtuParams haeufleGenericMuscle2019(double max_isometric_force_N, double optimal_fiber_length_m,
                                   double tendon_slack_length_m) {
  // Library_mtu_simulink_mtu_standard_parameters.m (muscle-model.md §6, column generic 2019)
  MtuParams p;
  p.max_isometric_force_N = max_isometric_force_N;
  p.optimal_fiber_length_m = optimal_fiber_length_m;
  p.width_descending = 0.45;
  p.width_ascending = 0.45;
  p.exponent_descending = 1.5;
  p.exponent_ascending = 3.0;
  p.hill_a_rel0 = 0.2;
  p.hill_b_rel0_per_s = 2.0;
  p.eccentric_slope_factor = 2.0;
  p.eccentric_force_factor = 1.5;
  p.pee_rest_length_rel = 0.95;
  p.pee_exponent = 2.5;
  p.pee_force_rel = 2.0;
  p.sde_damping_scale = 0.3;
  p.sde_min_damping_rel = 0.01;
  p.tendon_slack_length_m = tendon_slack_length_m;
  p.see_nonlinear_strain = 0.0425;
  p.see_linear_strain = 0.017;
  p.see_transition_force_N = 0.4 * max_isometric_force_N;
  deriveMtuConstants(p);
  return p;
}

double isometricForceLengthFactor(const MtuParams& p, double fiber_length_m) {
  // F_isom = exp(-|(l_rel - 1) / dW|^nu), descending limb including l_opt (Haeufle 2014, §2.1)
  const bool descending = fiber_length_m >= p.optimal_fiber_length_m;
  const double width = descending ? p.width_descending : p.width_ascending;
  const double exponent = descending ? p.exponent_descending : p.exponent_ascending;
  return std::exp(
      -std::pow(std::fabs((fiber_length_m / p.optimal_fiber_length_m - 1.0) / width), exponent));
}

double parallelElasticForce_N(const MtuParams& p, double fiber_length_m) {
  // F_PEE = K_PEE (l_CE - l_PEE,0)^nu_PEE; the >= test keeps the base non-negative (§7 item 6)
  if (fiber_length_m >= p.pee_rest_length_m)
    return p.pee_stiffness * std::pow(fiber_length_m - p.pee_rest_length_m, p.pee_exponent);
  return 0.0;
}

double serialElasticForce_N(const MtuParams& p, double tendon_length_m) {
  // Haeufle 2014 SEE: slack, power-law toe (open on both ends), linear from l_SEE,nll on
  if (tendon_length_m >= p.see_nonlinear_end_length_m)
    return p.see_transition_force_N +
           p.see_linear_stiffness_N_per_m * (tendon_length_m - p.see_nonlinear_end_length_m);
  if (tendon_length_m > p.tendon_slack_length_m)
    return p.see_nonlinear_stiffness *
           std::pow(tendon_length_m - p.tendon_slack_length_m, p.see_exponent);
  return 0.0;
}

double contractileForce_N(const MtuParams& p, double fiber_length_m, double fiber_velocity_m_per_s,
                          double activity, bool eccentric_branch) {
  const double q = flooredActivity(activity);
  const double f_isom = isometricForceLengthFactor(p, fiber_length_m);
  HillPair hill = concentricHill(p, fiber_length_m, q, f_isom);
  if (eccentric_branch) hill = eccentricHill(p, q, f_isom, hill);
  return hillForce_N(p, q, f_isom, hill, fiber_velocity_m_per_s);
}

MtuResult evaluateMtu(const MtuParams& p, double fiber_length_m, double mtu_length_m,
                      double mtu_velocity_m_per_s, double activity, bool signed_tendon_length) {
  assert(fiber_length_m > 0.0);
  const double f_max = p.max_isometric_force_N;

  // length-dependent element forces; the 2014 Matlab function uses |l_MTU - l_CE| (§7 item 8)
  const double tendon_length_m = signed_tendon_length ? mtu_length_m - fiber_length_m
                                                      : std::fabs(mtu_length_m - fiber_length_m);
  ForceState s{};
  s.q = flooredActivity(activity);
  s.f_isom = isometricForceLengthFactor(p, fiber_length_m);
  s.f_pee = parallelElasticForce_N(p, fiber_length_m);
  s.f_see = serialElasticForce_N(p, tendon_length_m);
  s.v_mtu = mtu_velocity_m_per_s;

  HillPair hill = concentricHill(p, fiber_length_m, s.q, s.f_isom);

  // step 1 of §3: the "minus" root of the concentric quadratic, v = 0 if it has no real root
  MtuResult out;
  double v_ce = 0.0;
  Quadratic k = forceBalanceQuadratic(p, s, hill);
  if (k.disc < 0.0) {
    out.branch = MtuBranch::ConcentricNoRoot;
  } else {
    v_ce = quadraticRoot(k, true);
    out.branch = MtuBranch::Concentric;
  }

  // step 2: a strictly positive concentric root means lengthening, so redo it on the eccentric
  // hyperbola; the eccentric pair stays in effect even if this root comes out <= 0, as in the
  // authors' code
  if (v_ce > 0.0) {
    hill = eccentricHill(p, s.q, s.f_isom, hill);
    k = forceBalanceQuadratic(p, s, hill);
    if (k.disc < 0.0) {
      v_ce = 0.0;
      out.branch = MtuBranch::EccentricNoRoot;
    } else {
      v_ce = quadraticRoot(k, false);
      out.branch = MtuBranch::Eccentric;
    }
  }

  // step 3: element forces with the pair in effect; F_SDE scales with F_CE + F_PEE (§2.5)
  const double f_ce = hillForce_N(p, s.q, s.f_isom, hill, v_ce);
  const double f_sde =
      p.sde_max_damping_Ns_per_m *
      ((1.0 - p.sde_min_damping_rel) * (f_ce + s.f_pee) / f_max + p.sde_min_damping_rel) *
      (mtu_velocity_m_per_s - v_ce);
  out.fiber_velocity_m_per_s = v_ce;
  out.see_force_N = s.f_see;
  out.pee_force_N = s.f_pee;
  out.ce_force_N = f_ce;
  out.sde_force_N = f_sde;
  out.mtu_force_N = s.f_see + f_sde;
  out.isometric_factor = s.f_isom;
  return out;
}

double isometricFiberLength_m(
    const MtuParams& p, double mtu_length_m,
    const std::function<double(double fiber_length_m)>& activity_of_length) {
  // a slack tendon cannot balance any CE tension: no equilibrium (§5)
  const double upper = mtu_length_m - p.tendon_slack_length_m;
  if (!(upper > 0.0)) return -1.0;

  // residual of the isometric force balance, r(l_CE) = F_SEE - F_max q F_isom - F_PEE (§5);
  // r < 0 at the upper end (slack tendon) and r > 0 towards l_CE -> 0 unless l_MTU is within a
  // hair of l_SEE,0
  auto residual = [&](double l_ce) {
    const double q = activity_of_length(l_ce);
    return serialElasticForce_N(p, mtu_length_m - l_ce) -
           p.max_isometric_force_N * q * isometricForceLengthFactor(p, l_ce) -
           parallelElasticForce_N(p, l_ce);
  };

  // Brent's method (inverse quadratic / secant steps, bisection fallback) on [0, upper]
  constexpr double kTolerance_m = 1e-13;
  constexpr int kMaxIterations = 200;
  const double eps = std::numeric_limits<double>::epsilon();
  double a = 0.0, fa = residual(a);
  double b = upper, fb = residual(b);
  if (fb == 0.0) return b;
  // no sign change: l_MTU within a hair of l_SEE,0 (F_SEE(l_MTU) below F_max q F_isom(0), so r < 0
  // on the whole bracket) or a non-finite activity; either way there is no equilibrium
  if (!(fa > 0.0) || !(fb < 0.0)) return -1.0;

  double c = a, fc = fa;
  double step = b - a, prev_step = step;
  for (int it = 0; it < kMaxIterations; ++it) {
    // keep b the best estimate and [b, c] the bracket
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      step = prev_step = b - a;
    }
    if (std::fabs(fc) < std::fabs(fb)) {
      std::swap(b, c);
      std::swap(fb, fc);
      a = c;
      fa = fc;
    }
    const double tol = 2.0 * eps * std::fabs(b) + 0.5 * kTolerance_m;
    const double half = 0.5 * (c - b);
    if (std::fabs(half) <= tol || fb == 0.0) return b;

    if (std::fabs(prev_step) >= tol && std::fabs(fa) > std::fabs(fb)) {
      // interpolate: secant if only two distinct points, inverse quadratic otherwise
      double num, den;
      const double sb = fb / fa;
      if (a == c) {
        num = 2.0 * half * sb;
        den = 1.0 - sb;
      } else {
        const double qa = fa / fc, rb = fb / fc;
        num = sb * (2.0 * half * qa * (qa - rb) - (b - a) * (rb - 1.0));
        den = (qa - 1.0) * (rb - 1.0) * (sb - 1.0);
      }
      if (num > 0.0)
        den = -den;
      else
        num = -num;
      // accept the interpolation only if it stays well inside the bracket and shrinks fast
      if (2.0 * num <
          std::fmin(3.0 * half * den - std::fabs(tol * den), std::fabs(prev_step * den))) {
        prev_step = step;
        step = num / den;
      } else {
        step = prev_step = half;
      }
    } else {
      step = prev_step = half;
    }
    a = b;
    fa = fb;
    b += std::fabs(step) > tol ? step : (half > 0.0 ? tol : -tol);
    fb = residual(b);
  }
  return b;
}

}  // namespace eq
