#include "core/plant/arm2_dynamics.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

namespace eq {
namespace {

void requirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(field) + ": " + std::to_string(v) +
                                " is out of range (must be > 0)");
}
void requireNonNegative(double v, const char* field) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string(field) + ": " + std::to_string(v) +
                                " is out of range (must be >= 0)");
}

}  // namespace

void validateArm2Params(const Arm2Params& p) {
  requirePositive(p.upper_arm_length_m, "upper_arm_length_m");
  requirePositive(p.forearm_length_m, "forearm_length_m");
  requirePositive(p.upper_arm_mass_kg, "upper_arm_mass_kg");
  requirePositive(p.forearm_mass_kg, "forearm_mass_kg");
  requireNonNegative(p.upper_arm_com_m, "upper_arm_com_m");
  requireNonNegative(p.forearm_com_m, "forearm_com_m");
  requirePositive(p.upper_arm_inertia_kg_m2, "upper_arm_inertia_kg_m2");
  requirePositive(p.forearm_inertia_kg_m2, "forearm_inertia_kg_m2");
  requireNonNegative(p.gravity_m_per_s2, "gravity_m_per_s2");
  requireNonNegative(p.limit_stiffness_Nm_per_rad, "limit_stiffness_Nm_per_rad");
  requireNonNegative(p.limit_damping_Nms_per_rad, "limit_damping_Nms_per_rad");
  requireNonNegative(p.joint_damping_Nms_per_rad, "joint_damping_Nms_per_rad");
  for (int j = 0; j < 2; ++j)
    if (!(p.joint_min_rad[j] < p.joint_max_rad[j]))
      throw std::invalid_argument("joint_limits[" + std::to_string(j) +
                                  "]: min must be below max");
}

// arm-model.md §4
Eigen::Matrix2d arm2MassMatrix(const Arm2Params& p, double elbow_rad) {
  const double m2 = p.forearm_mass_kg, l1 = p.upper_arm_length_m, r2 = p.forearm_com_m;
  const double c2 = std::cos(elbow_rad);
  Eigen::Matrix2d M;
  M(0, 0) = p.upper_arm_inertia_kg_m2 + p.forearm_inertia_kg_m2 +
            p.upper_arm_mass_kg * p.upper_arm_com_m * p.upper_arm_com_m +
            m2 * (l1 * l1 + r2 * r2 + 2.0 * l1 * r2 * c2);
  M(0, 1) = p.forearm_inertia_kg_m2 + m2 * (r2 * r2 + l1 * r2 * c2);
  M(1, 0) = M(0, 1);
  M(1, 1) = p.forearm_inertia_kg_m2 + m2 * r2 * r2;
  return M;
}

Eigen::Vector2d arm2CoriolisTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q,
                                      const Eigen::Vector2d& qd) {
  const double h = p.forearm_mass_kg * p.upper_arm_length_m * p.forearm_com_m * std::sin(q[1]);
  return {-h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), h * qd[0] * qd[0]};
}

Eigen::Vector2d arm2GravityTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q) {
  const double g = p.gravity_m_per_s2;
  const double s12 = std::sin(q[0] + q[1]);
  const double g2 = g * p.forearm_mass_kg * p.forearm_com_m * s12;
  const double g1 = g * (p.upper_arm_mass_kg * p.upper_arm_com_m +
                         p.forearm_mass_kg * p.upper_arm_length_m) * std::sin(q[0]) + g2;
  return {g1, g2};
}

Eigen::Matrix2d arm2GravityStiffness_Nm_per_rad(const Arm2Params& p, const Eigen::Vector2d& q) {
  const double g = p.gravity_m_per_s2;
  const double k12 = g * p.forearm_mass_kg * p.forearm_com_m * std::cos(q[0] + q[1]);
  const double k1 = g * (p.upper_arm_mass_kg * p.upper_arm_com_m +
                         p.forearm_mass_kg * p.upper_arm_length_m) * std::cos(q[0]);
  Eigen::Matrix2d K;
  K << k1 + k12, k12, k12, k12;
  return K;
}

// arm-model.md §5: stiff one-sided spring-damper outside the range
Eigen::Vector2d arm2LimitTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q,
                                   const Eigen::Vector2d& qd) {
  Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  for (int j = 0; j < 2; ++j) {
    if (q[j] < p.joint_min_rad[j])
      tau[j] = p.limit_stiffness_Nm_per_rad * (p.joint_min_rad[j] - q[j]) -
               p.limit_damping_Nms_per_rad * qd[j];
    else if (q[j] > p.joint_max_rad[j])
      tau[j] = -p.limit_stiffness_Nm_per_rad * (q[j] - p.joint_max_rad[j]) -
               p.limit_damping_Nms_per_rad * qd[j];
  }
  return tau;
}

Eigen::Vector2d arm2ElbowPosition_m(const Arm2Params& p, const Eigen::Vector2d& q) {
  return {p.upper_arm_length_m * std::sin(q[0]), -p.upper_arm_length_m * std::cos(q[0])};
}

Eigen::Vector2d arm2HandPosition_m(const Arm2Params& p, const Eigen::Vector2d& q) {
  const double a = q[0] + q[1];
  return {p.upper_arm_length_m * std::sin(q[0]) + p.forearm_length_m * std::sin(a),
          -p.upper_arm_length_m * std::cos(q[0]) - p.forearm_length_m * std::cos(a)};
}

Eigen::Matrix2d arm2HandJacobian(const Arm2Params& p, const Eigen::Vector2d& q) {
  const double l1 = p.upper_arm_length_m, l2 = p.forearm_length_m, a = q[0] + q[1];
  Eigen::Matrix2d J;
  J << l1 * std::cos(q[0]) + l2 * std::cos(a), l2 * std::cos(a),
       l1 * std::sin(q[0]) + l2 * std::sin(a), l2 * std::sin(a);
  return J;
}

double arm2MechanicalEnergy_J(const Arm2Params& p, const Eigen::Vector2d& q,
                              const Eigen::Vector2d& qd) {
  const double kinetic = 0.5 * qd.dot(arm2MassMatrix(p, q[1]) * qd);
  const double a = q[0] + q[1];
  const double potential =
      -p.gravity_m_per_s2 *
      (p.upper_arm_mass_kg * p.upper_arm_com_m * std::cos(q[0]) +
       p.forearm_mass_kg * (p.upper_arm_length_m * std::cos(q[0]) + p.forearm_com_m * std::cos(a)));
  return kinetic + potential;
}

bool arm2InverseKinematics(const Arm2Params& p, const Eigen::Vector2d& hand,
                           Eigen::Vector2d* q) {
  const double l1 = p.upper_arm_length_m, l2 = p.forearm_length_m;
  const double c2 = (hand.squaredNorm() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c2 < -1.0 || c2 > 1.0) return false;
  const double q2 = std::acos(c2);
  const double phi = std::atan2(hand.x(), -hand.y());
  (*q)[0] = phi - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  (*q)[1] = q2;
  return true;
}

Eigen::Vector2d arm2Acceleration_rad_per_s2(const Arm2Params& p, const Eigen::Vector2d& q,
                                            const Eigen::Vector2d& qd,
                                            const Eigen::Vector2d& tau) {
  const Eigen::Vector2d rhs = tau - arm2CoriolisTorque_Nm(p, q, qd) - arm2GravityTorque_Nm(p, q) -
                              p.joint_damping_Nms_per_rad * qd;
  // 2x2 solve in closed form: M is symmetric positive definite
  const Eigen::Matrix2d M = arm2MassMatrix(p, q[1]);
  const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  return {(M(1, 1) * rhs[0] - M(0, 1) * rhs[1]) / det,
          (M(0, 0) * rhs[1] - M(1, 0) * rhs[0]) / det};
}

}  // namespace eq
