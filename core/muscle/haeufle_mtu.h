// Haeufle et al. (2014) Hill-type muscle-tendon unit: CE, PEE, SEE, SDE with an eccentric branch.
// D.F.B. Haeufle, M. Guenther, A. Bayer, S. Schmitt, J Biomech 47(6):1531-1536,
// doi:10.1016/j.jbiomech.2014.02.009. Equations as in shared/reference/muscle-model.md §2-§3.
// Conventions: SI units, positive velocity = lengthening, forces positive in tension.
#pragma once

#include <functional>

namespace eq {

/// Parameters of one MTU. Primary values are user-facing; derived constants are filled in by
/// `deriveMtuConstants` and must not be edited by hand.
struct MtuParams {
  // contractile element
  double max_isometric_force_N{1420.0};  ///< F_max
  double optimal_fiber_length_m{0.092};  ///< l_CE,opt
  double width_descending{0.45};         ///< Delta W_des [-]
  double width_ascending{0.45};          ///< Delta W_asc [-]
  double exponent_descending{1.5};       ///< nu_CE,des [-]
  double exponent_ascending{3.0};        ///< nu_CE,asc [-]
  double hill_a_rel0{0.2};               ///< A_rel,0 [-]
  double hill_b_rel0_per_s{2.0};         ///< B_rel,0 [1/s]
  double eccentric_slope_factor{2.0};    ///< S_e [-]
  double eccentric_force_factor{1.5};    ///< F_e [-]
  // parallel elastic element
  double pee_rest_length_rel{0.95};  ///< L_PEE,0 = l_PEE,0 / l_CE,opt [-]
  double pee_exponent{2.5};          ///< nu_PEE [-]
  double pee_force_rel{2.0};         ///< F_PEE / F_max at l_CE = (1 + dW_des) l_opt [-]
  // serial damping element
  double sde_damping_scale{0.3};     ///< D_SE [-]
  double sde_min_damping_rel{0.01};  ///< R_SE [-]
  // serial elastic element
  double tendon_slack_length_m{0.172};   ///< l_SEE,0
  double see_nonlinear_strain{0.0425};   ///< Delta U_SEE,nll [-]
  double see_linear_strain{0.017};       ///< Delta U_SEE,l [-]
  double see_transition_force_N{568.0};  ///< Delta F_SEE,0

  // derived (deriveMtuConstants)
  double pee_rest_length_m{0.0};             ///< l_PEE,0
  double pee_stiffness{0.0};                 ///< K_PEE [N / m^nu_PEE]
  double sde_max_damping_Ns_per_m{0.0};      ///< d_SE,max
  double see_nonlinear_end_length_m{0.0};    ///< l_SEE,nll
  double see_exponent{0.0};                  ///< nu_SEE = dU_nll / dU_l
  double see_nonlinear_stiffness{0.0};       ///< K_SEE,nl [N / m^nu_SEE]
  double see_linear_stiffness_N_per_m{0.0};  ///< K_SEE,l
};

/// Fills the derived constants of `p` from its primary values (muscle-model.md §2, §6).
/// Throws std::invalid_argument naming the field if a primary value is out of range.
void deriveMtuConstants(MtuParams& p);

/// The 2014 paper's example muscle `mus01` (muscle-model.md §6), derived constants filled in.
MtuParams haeufleExampleMuscle2014();
/// The authors' generic 2019 standard set with the given F_max, l_opt, l_SEE,0 (Delta F_SEE,0 =
/// 0.4 F_max), derived constants filled in.
MtuParams haeufleGenericMuscle2019(double max_isometric_force_N, double optimal_fiber_length_m,
                                   double tendon_slack_length_m);

/// CE isometric force-length factor F_isom(l_CE) in (0, 1]; descending limb for l_CE >= l_opt.
double isometricForceLengthFactor(const MtuParams& p, double fiber_length_m);
/// PEE force [N] (0 below l_PEE,0).
double parallelElasticForce_N(const MtuParams& p, double fiber_length_m);
/// SEE force [N] for a signed tendon length (0 when slack); C1 at l_SEE,nll.
double serialElasticForce_N(const MtuParams& p, double tendon_length_m);

/// CE force [N] of the Hill force-velocity relation at a prescribed fiber velocity [m/s]
/// (muscle-model.md §2.4), on the concentric (`eccentric_branch` false) or eccentric hyperbola.
/// Both branches give F_max q F_isom at zero velocity; evaluateMtu picks the branch itself.
/// `activity` is floored at 1e-6 as in evaluateMtu.
double contractileForce_N(const MtuParams& p, double fiber_length_m, double fiber_velocity_m_per_s,
                          double activity, bool eccentric_branch);

/// Which force-velocity branch produced the CE velocity.
enum class MtuBranch { Concentric, Eccentric, ConcentricNoRoot, EccentricNoRoot };

/// Everything one evaluation of the MTU gives.
struct MtuResult {
  double fiber_velocity_m_per_s{0.0};  ///< dl_CE/dt (the ODE right-hand side)
  double mtu_force_N{0.0};             ///< F_SEE + F_SDE
  double see_force_N{0.0};
  double pee_force_N{0.0};
  double ce_force_N{0.0};
  double sde_force_N{0.0};
  double isometric_factor{0.0};  ///< F_isom
  MtuBranch branch{MtuBranch::Concentric};
};

/// Solves the force balance for dl_CE/dt and returns all element forces (muscle-model.md §3),
/// with the cancellation-free root and the negative-discriminant guard (§7 items 1-2).
/// `activity` is the CE activity q (Hatze output), expected in (0, 1]; values below 1e-6 are
/// raised to 1e-6 (the eccentric branch degenerates at q = 0, muscle-model.md §7 item 4).
/// `signed_tendon_length` true: l_SEE = l_MTU - l_CE (the arm model, slack tendon gives 0 force);
/// false: |l_MTU - l_CE| exactly as the authors' 2014 Matlab function (reference vectors).
MtuResult evaluateMtu(const MtuParams& p, double fiber_length_m, double mtu_length_m,
                      double mtu_velocity_m_per_s, double activity,
                      bool signed_tendon_length = true);

/// Isometric fiber length [m]: the root of F_SEE(l_MTU - l_CE) = F_max q F_isom + F_PEE on
/// (0, l_MTU - l_SEE,0], found by bracketing to ~1e-13 m (muscle-model.md §5).
/// `activity_of_length` gives q at a trial l_CE (e.g. Hatze steady state at gamma = u).
/// Returns a negative value when l_MTU <= l_SEE,0 (no equilibrium with tension exists), or when
/// l_MTU exceeds l_SEE,0 by so little that F_SEE(l_MTU) < F_max q F_isom(0) (~1e-7 N).
double isometricFiberLength_m(
    const MtuParams& p, double mtu_length_m,
    const std::function<double(double fiber_length_m)>& activity_of_length);

}  // namespace eq
