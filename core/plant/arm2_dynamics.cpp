#include "core/plant/arm2_dynamics.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

namespace eq {
const std::vector<Field<Arm2Params>>& arm2Fields() {
  using A = Arm2Params;
  static const std::vector<Field<A>> table{
      field("upper_arm_length_m", &A::upper_arm_length_m, 1e-3, 5.0, "m", "l1"),
      field("forearm_length_m", &A::forearm_length_m, 1e-3, 5.0, "m", "l2, elbow to hand"),
      field("upper_arm_mass_kg", &A::upper_arm_mass_kg, 1e-3, 1e3, "kg", "m1"),
      field("forearm_mass_kg", &A::forearm_mass_kg, 1e-3, 1e3, "kg", "m2"),
      field("upper_arm_com_m", &A::upper_arm_com_m, 0.0, 5.0, "m", "r1, shoulder to COM"),
      field("forearm_com_m", &A::forearm_com_m, 0.0, 5.0, "m", "r2, elbow to COM"),
      field("upper_arm_inertia_kg_m2", &A::upper_arm_inertia_kg_m2, 1e-6, 100.0, "kg m^2",
            "I1 about the COM"),
      field("forearm_inertia_kg_m2", &A::forearm_inertia_kg_m2, 1e-6, 100.0, "kg m^2",
            "I2 about the COM"),
      field("gravity_m_per_s2", &A::gravity_m_per_s2, 0.0, 100.0, "m/s^2", "g"),
      field("joint_min_deg", &A::joint_min_rad, -360, 360, "deg",
            "lower end of the joint range (shoulder, elbow)")
          .inDegrees(),
      field("joint_max_deg", &A::joint_max_rad, -360, 360, "deg",
            "upper end of the joint range (shoulder, elbow)")
          .inDegrees(),
      field("limit_stiffness_Nm_per_rad", &A::limit_stiffness_Nm_per_rad, 0.0, 1e6, "Nm/rad",
            "one-sided spring outside the range"),
      field("limit_damping_Nms_per_rad", &A::limit_damping_Nms_per_rad, 0.0, 1e4, "Nm s/rad",
            "damping outside the range"),
      field("joint_damping_Nms_per_rad", &A::joint_damping_Nms_per_rad, 0.0, 1e4, "Nm s/rad",
            "viscous joint damping"),
  };
  return table;
}

void validateArm2Params(const Arm2Params& p) {
  checkFields(arm2Fields(), p, "skeleton");
  for (int j = 0; j < 2; ++j)
    if (!(p.joint_min_rad[j] < p.joint_max_rad[j]))
      throw std::invalid_argument("joint_limits[" + std::to_string(j) + "]: min must be below max");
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
  const double g1 =
      g * (p.upper_arm_mass_kg * p.upper_arm_com_m + p.forearm_mass_kg * p.upper_arm_length_m) *
          std::sin(q[0]) +
      g2;
  return {g1, g2};
}

Eigen::Matrix2d arm2GravityStiffness_Nm_per_rad(const Arm2Params& p, const Eigen::Vector2d& q) {
  const double g = p.gravity_m_per_s2;
  const double k12 = g * p.forearm_mass_kg * p.forearm_com_m * std::cos(q[0] + q[1]);
  const double k1 =
      g * (p.upper_arm_mass_kg * p.upper_arm_com_m + p.forearm_mass_kg * p.upper_arm_length_m) *
      std::cos(q[0]);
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

bool arm2InverseKinematics(const Arm2Params& p, const Eigen::Vector2d& hand, Eigen::Vector2d* q) {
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
                                            const Eigen::Vector2d& qd, const Eigen::Vector2d& tau) {
  const Eigen::Vector2d rhs = tau - arm2CoriolisTorque_Nm(p, q, qd) - arm2GravityTorque_Nm(p, q) -
                              p.joint_damping_Nms_per_rad * qd;
  // 2x2 solve in closed form: M is symmetric positive definite
  const Eigen::Matrix2d M = arm2MassMatrix(p, q[1]);
  const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
  return {(M(1, 1) * rhs[0] - M(0, 1) * rhs[1]) / det, (M(0, 0) * rhs[1] - M(1, 0) * rhs[0]) / det};
}

}  // namespace eq
