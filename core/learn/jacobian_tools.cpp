#include "core/learn/jacobian_tools.h"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace eq {

namespace {

void checkJacobian(const Eigen::MatrixXd& J, double singular_threshold_rel, const char* who) {
  if (J.size() == 0) throw std::invalid_argument(std::string(who) + ": J is empty");
  if (!J.allFinite()) throw std::invalid_argument(std::string(who) + ": J is not finite");
  if (!(singular_threshold_rel >= 0.0 && singular_threshold_rel < 1.0))
    throw std::invalid_argument(std::string(who) + ": singular_threshold_rel must be in [0, 1)");
}

void checkSize(const Eigen::VectorXd& v, Eigen::Index n, const char* who, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(who) + ": " + name + " has size " +
                                std::to_string(v.size()) + ", expected " + std::to_string(n));
}

// filtered inverse factors s_i / (s_i^2 + mu^2) and the SVD they belong to
struct DampedSvd {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  Eigen::VectorXd inverse_factors;
};

DampedSvd dampedSvd(const Eigen::MatrixXd& J, double singular_threshold_rel) {
  DampedSvd out{Eigen::JacobiSVD<Eigen::MatrixXd>(J, Eigen::ComputeThinU | Eigen::ComputeThinV),
                Eigen::VectorXd()};
  const Eigen::VectorXd& s = out.svd.singularValues();  // descending
  out.inverse_factors = Eigen::VectorXd::Zero(s.size());
  const double s_max = s(0);
  if (!(s_max > 0.0)) return out;  // J = 0: J^+ = 0
  // variable damping: zero while the smallest singular value stays above eps
  const double eps = singular_threshold_rel * s_max;
  const double s_min = s(s.size() - 1);
  double mu2 = 0.0;
  if (s_min < eps) {
    const double r = s_min / eps;
    mu2 = (1.0 - r * r) * eps * eps;
  }
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const double denom = s(i) * s(i) + mu2;
    out.inverse_factors(i) = denom > 0.0 ? s(i) / denom : 0.0;
  }
  return out;
}

}  // namespace

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& J, double singular_threshold_rel) {
  checkJacobian(J, singular_threshold_rel, "pseudoInverse");
  // J^+ = V diag(s / (s^2 + mu^2)) U^T
  const DampedSvd f = dampedSvd(J, singular_threshold_rel);
  return f.svd.matrixV() * f.inverse_factors.asDiagonal() * f.svd.matrixU().transpose();
}

Eigen::MatrixXd nullspaceProjector(const Eigen::MatrixXd& J, double singular_threshold_rel) {
  checkJacobian(J, singular_threshold_rel, "nullspaceProjector");
  // eq. 10: N = I - J^+ J = I - V diag(s^2 / (s^2 + mu^2)) V^T (symmetric by construction)
  const DampedSvd f = dampedSvd(J, singular_threshold_rel);
  const Eigen::VectorXd keep =
      f.inverse_factors.cwiseProduct(f.svd.singularValues());  // s^2 / (s^2 + mu^2)
  const Eigen::MatrixXd& V = f.svd.matrixV();
  return Eigen::MatrixXd::Identity(J.cols(), J.cols()) - V * keep.asDiagonal() * V.transpose();
}

Eigen::VectorXd clampToBounds(const Eigen::VectorXd& u, const StimulationBounds& bounds) {
  checkSize(bounds.u_min, u.size(), "clampToBounds", "u_min");
  checkSize(bounds.u_max, u.size(), "clampToBounds", "u_max");
  return u.cwiseMax(bounds.u_min).cwiseMin(bounds.u_max);
}

Eigen::VectorXd feedbackStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& u_tilde,
                             const Eigen::VectorXd& x_ref, const Eigen::VectorXd& x_measured,
                             double alpha, const StimulationBounds* clamp) {
  checkSize(u_tilde, J.cols(), "feedbackStep", "u_tilde");
  checkSize(x_ref, J.rows(), "feedbackStep", "x_ref");
  checkSize(x_measured, J.rows(), "feedbackStep", "x_measured");
  if (!std::isfinite(alpha)) throw std::invalid_argument("feedbackStep: alpha is not finite");
  // eq. 8: u_closed = u~ + alpha J^T (J J^T)^-1 (x_ref - x~)
  const Eigen::VectorXd u = u_tilde + alpha * (pseudoInverse(J) * (x_ref - x_measured));
  return clamp ? clampToBounds(u, *clamp) : u;
}

Eigen::VectorXd nullspaceStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& delta_a) {
  checkSize(delta_a, J.cols(), "nullspaceStep", "delta_a");
  // eq. 10: du = (I - J^T (J J^T)^-1 J) delta_a
  return nullspaceProjector(J) * delta_a;
}

Eigen::VectorXd combinedNullspaceUpdate(const Eigen::MatrixXd& J, const Eigen::VectorXd& u,
                                        const Eigen::VectorXd& x_ref, const Eigen::VectorXd& x,
                                        double feedback_gain, double nullspace_step,
                                        const Eigen::VectorXd& delta_a,
                                        const StimulationBounds* clamp) {
  checkSize(u, J.cols(), "combinedNullspaceUpdate", "u");
  checkSize(x_ref, J.rows(), "combinedNullspaceUpdate", "x_ref");
  checkSize(x, J.rows(), "combinedNullspaceUpdate", "x");
  checkSize(delta_a, J.cols(), "combinedNullspaceUpdate", "delta_a");
  if (!std::isfinite(feedback_gain) || !std::isfinite(nullspace_step))
    throw std::invalid_argument("combinedNullspaceUpdate: gains must be finite");
  // eq. 14: u + gain J^+ (x_ref - x) + step (I - J^+ J) delta_a, one SVD for both terms
  const Eigen::MatrixXd J_pinv = pseudoInverse(J);
  const Eigen::VectorXd feedback = J_pinv * (x_ref - x);
  const Eigen::VectorXd nullspace = delta_a - J_pinv * (J * delta_a);
  const Eigen::VectorXd u_next = u + feedback_gain * feedback + nullspace_step * nullspace;
  return clamp ? clampToBounds(u_next, *clamp) : u_next;
}

}  // namespace eq
