// The control policy pi(x_ref) of Driess et al. 2018, eq. 4: a constrained least-stimulation
// problem on a learned forward model, solved by SLSQP (NLopt LD_SLSQP, Kraft 1988).
#pragma once

#include <Eigen/Core>
#include <string>

#include "core/base/field_table.h"
#include "core/learn/differentiable_map.h"

namespace eq {

/// Settings of the policy problem (eq. 4) and of its solver.
struct PolicyConfig {
  double lambda{1.0};                   ///< regularisation weight of ||u - u0||^2 (eq. 4a), >= 0
  Eigen::VectorXd weight_diag;          ///< W = diag(weight_diag) >= 0 (eq. 4a); empty => W = I
  Eigen::VectorXd u0;                   ///< regulariser centre and default start (size m, required)
  Eigen::VectorXd u_min, u_max;         ///< box (eq. 4c); empty => 0 and 1 for every component
  double constraint_tolerance_m{1e-6};  ///< |phi(u) - x_ref|_inf below which (4b) counts as met
  int max_iterations{200};              ///< cap on objective evaluations by SLSQP, > 0
  double xtol_rel{1e-8};                ///< SLSQP relative step tolerance, >= 0
};

/// Outcome of one policy solve. An unreachable target or a solver stop is a status, not an
/// exception: `u` then holds the best point seen (feasible with least cost, else least violation).
struct PolicyResult {
  Eigen::VectorXd u;                 ///< stimulation, inside [u_min, u_max]
  Eigen::VectorXd predicted_x;       ///< phi(u), size d (metres for the arm)
  double constraint_violation_m{0};  ///< |phi(u) - x_ref|_inf
  bool constraint_met{false};        ///< violation <= constraint_tolerance_m
  double cost{0};                    ///< ||u||_W^2 + lambda ||u - u0||^2 at u
  int iterations{0};                 ///< objective evaluations counted by NLopt
  int evaluations{0};                ///< calls of phi.evaluate, the final check included
  int jacobian_evaluations{0};       ///< of those, the calls that also computed J
  int polish_steps{0};               ///< accepted constraint corrections after SLSQP (0..5)
  std::string status;                ///< NLopt result name, e.g. "xtol_reached", "roundoff_limited"
  double solve_time_s{0};            ///< wall time of the whole call
};

/// The settings table of PolicyConfig (project file section "policy"; core/base/field_table.h).
const std::vector<Field<PolicyConfig>>& policyFields();

/// Throws std::invalid_argument naming the field if `cfg` does not fit a map with `m` inputs:
/// u0 size m; weight_diag, u_min, u_max size 0 or m; weight_diag >= 0; lambda >= 0 and finite;
/// u_min <= u_max; every value in the range of policyFields().
void validatePolicyConfig(const PolicyConfig& cfg, int m);

/// Lower and upper bounds of `cfg` with the [0, 1] default filled in (size m each).
Eigen::VectorXd policyLowerBounds(const PolicyConfig& cfg, int m);
Eigen::VectorXd policyUpperBounds(const PolicyConfig& cfg, int m);

/// Objective of eq. 4a, ||u||_W^2 + lambda ||u - u0||^2 (dimensionless for u in [0, 1]).
/// If `gradient` is non-null it receives 2 W u + 2 lambda (u - u0). Sizes are not checked.
double policyCost(const PolicyConfig& cfg, const Eigen::VectorXd& u,
                  Eigen::VectorXd* gradient = nullptr);

/// Solves eq. 4: argmin ||u||_W^2 + lambda ||u - u0||^2 s.t. phi(u) = x_ref, u_min <= u <= u_max,
/// with NLopt LD_SLSQP, analytic gradients and the d-dimensional equality constraint as one
/// mconstraint (tolerance constraint_tolerance_m per component). Starts at `start` if given, else
/// at u0 (clamped into the box). If SLSQP stops with the violation above the tolerance (ReLU
/// kinks can stall it near 1e-6 m), up to 5 polish steps follow: the least-||du||_(W+lambda I)
/// change meeting the linearised (4b) on the components inside the box, each kept only if it
/// lowers the violation. NLopt stops (roundoff_limited, forced_stop, failure) and
/// exceptions thrown by phi are caught and reported in `status` ("failure: <message>").
/// Throws std::invalid_argument for a bad config, a wrong x_ref / start size or a map with d < 1.
PolicyResult solvePolicy(const DifferentiableMap& phi, const Eigen::VectorXd& x_ref,
                         const PolicyConfig& cfg, const Eigen::VectorXd* start = nullptr);

/// Eq. 7: the exact minimiser of eq. 6 (the policy QP with (4b) linearised at u_tilde, bounds
/// ignored):  u* = u~ + P (x_ref - phi(u~)) + (I - P J)(W_l^-1 lambda u0 - u~),
/// P = W_l^-1 J^T (J W_l^-1 J^T)^-1, W_l = W + lambda I, J = J(u~) (d x m), x_tilde = phi(u~).
/// For a linear map this is the solution of eq. 4 whenever the bounds are inactive.
/// Throws std::invalid_argument on size mismatches or if W + lambda I is not positive definite,
/// std::runtime_error if J W_l^-1 J^T is singular (J without full row rank).
Eigen::VectorXd linearisedPolicyStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& x_tilde,
                                     const Eigen::VectorXd& u_tilde, const Eigen::VectorXd& x_ref,
                                     const PolicyConfig& cfg);

/// Eq. 7 around u_tilde on a map: evaluates phi(u_tilde) and J(u_tilde) once, then
/// linearisedPolicyStep. Same throws; also std::invalid_argument for a bad config.
Eigen::VectorXd closedFormLinearisedPolicy(const DifferentiableMap& phi,
                                           const Eigen::VectorXd& x_ref, const PolicyConfig& cfg,
                                           const Eigen::VectorXd& u_tilde);

}  // namespace eq
