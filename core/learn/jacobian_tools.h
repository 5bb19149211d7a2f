// Muscle-Jacobian tools of Driess et al. 2018, Sec. IV-B: pseudoinverse feedback (eq. 8), the
// nullspace projector (eq. 10) and the combined co-contraction update (eq. 14). Plant-independent
// math only; the loops that measure the plant live in core/eval.
#pragma once

#include <Eigen/Core>

namespace eq {

/// Singular values of J below this fraction of the largest one get damped (condition number
/// above 1e6). Above it the pseudoinverse is exact: J^T (J J^T)^-1.
constexpr double kJacobianSingularThresholdRel = 1e-6;

/// Box for optional clamping of stimulation updates (size m each, lower <= upper).
struct StimulationBounds {
  Eigen::VectorXd u_min;
  Eigen::VectorXd u_max;
};

/// Right pseudoinverse J^+ (m x d) of J (d x m) with variable damping (numerical filtering,
/// Maciejewski & Klein 1988, doi:10.1002/rob.4620050603): from the thin SVD J = U S V^T,
/// J^+ = V diag(s_i / (s_i^2 + mu^2)) U^T with mu^2 = 0 if s_min >= eps and
/// mu^2 = (1 - (s_min / eps)^2) eps^2 otherwise, eps = singular_threshold_rel * s_max.
/// For J of full row rank and s_min >= eps this is exactly J^T (J J^T)^-1 (eqs. 8, 10);
/// J = 0 gives 0. Throws std::invalid_argument if J is empty or not finite, or the threshold
/// is not in [0, 1).
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& J,
                              double singular_threshold_rel = kJacobianSingularThresholdRel);

/// Eq. 10: nullspace projector N = I - J^T (J J^T)^-1 J (m x m), computed as I - J^+ J with the
/// damped pseudoinverse above, so N stays bounded near singular J. Exact (symmetric, idempotent,
/// J N = 0) while s_min >= eps; in damped directions it projects only partially. Same throws.
Eigen::MatrixXd nullspaceProjector(const Eigen::MatrixXd& J,
                                   double singular_threshold_rel = kJacobianSingularThresholdRel);

/// Componentwise clamp of u into `bounds`. Throws std::invalid_argument on size mismatch.
Eigen::VectorXd clampToBounds(const Eigen::VectorXd& u, const StimulationBounds& bounds);

/// Eq. 8, pseudoinverse feedback: u~ + alpha J^+ (x_ref - x_measured), J = J(u~) (d x m),
/// positions in the map's output units (m for the arm). alpha is the step size (paper: alpha < 1;
/// 1 reaches x_ref in one step on a linear map). Clamped into `clamp` if given.
/// Throws std::invalid_argument on size mismatch or non-finite alpha.
Eigen::VectorXd feedbackStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& u_tilde,
                             const Eigen::VectorXd& x_ref, const Eigen::VectorXd& x_measured,
                             double alpha, const StimulationBounds* clamp = nullptr);

/// Eq. 10 applied: du = N(J) delta_a, the part of a stimulation change delta_a (size m) that
/// leaves the linearised position unchanged (J du = 0). Throws std::invalid_argument on sizes.
Eigen::VectorXd nullspaceStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& delta_a);

/// Eq. 14: u + feedback_gain J^+ (x_ref - x) + nullspace_step N(J) delta_a, with J = J(u) and x
/// the current (measured) position; paper values 0.5, 0.01 and delta_a = (0.1,0,0.1,0,0.1,0).
/// Clamped into `clamp` if given (clamping can move the hand; the next feedback term corrects).
/// Throws std::invalid_argument on size mismatch or non-finite gains.
Eigen::VectorXd combinedNullspaceUpdate(const Eigen::MatrixXd& J, const Eigen::VectorXd& u,
                                        const Eigen::VectorXd& x_ref, const Eigen::VectorXd& x,
                                        double feedback_gain, double nullspace_step,
                                        const Eigen::VectorXd& delta_a,
                                        const StimulationBounds* clamp = nullptr);

}  // namespace eq
