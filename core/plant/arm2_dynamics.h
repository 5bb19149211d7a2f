// Rigid two-link arm in the sagittal plane under gravity (arm-model.md §2-§5).
// Origin at the shoulder, x forward, y up; q1 from the downward vertical, q2 relative elbow angle.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/base/field_table.h"

namespace eq {

/// Segment parameters; inertias are about each segment's centre of mass.
struct Arm2Params {
  double upper_arm_length_m{0.309};           ///< l1
  double forearm_length_m{0.333};             ///< l2 (elbow to hand)
  double upper_arm_mass_kg{1.82};             ///< m1
  double forearm_mass_kg{1.43};               ///< m2
  double upper_arm_com_m{0.135};              ///< r1, shoulder -> COM
  double forearm_com_m{0.165};                ///< r2, elbow -> COM
  double upper_arm_inertia_kg_m2{0.0178305};  ///< I1 about the COM (0.051 - m1 r1^2)
  double forearm_inertia_kg_m2{0.0180683};    ///< I2 about the COM (0.057 - m2 r2^2)
  double gravity_m_per_s2{9.81};
  Eigen::Vector2d joint_min_rad{-0.7853981633974483, 0.0};               ///< (-45 deg, 0 deg)
  Eigen::Vector2d joint_max_rad{2.6179938779914944, 2.705260340591211};  ///< (150 deg, 155 deg)
  double limit_stiffness_Nm_per_rad{500.0};  ///< one-sided spring outside the range
  double limit_damping_Nms_per_rad{5.0};     ///< acts only outside the range
  double joint_damping_Nms_per_rad{0.0};     ///< viscous joint damping (none in the sources)
};

/// The settings table of Arm2Params (project "plant.skeleton" of a human arm).
const std::vector<Field<Arm2Params>>& arm2Fields();

/// Throws std::invalid_argument naming the field if a value is out of the range of
/// arm2Fields() or a joint's min is not below its max.
void validateArm2Params(const Arm2Params& p);

/// M(q) [kg m^2], depends on the elbow angle only.
Eigen::Matrix2d arm2MassMatrix(const Arm2Params& p, double elbow_rad);
/// Coriolis/centrifugal vector c(q, qdot) [N m].
Eigen::Vector2d arm2CoriolisTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q_rad,
                                      const Eigen::Vector2d& qdot_rad_per_s);
/// Gravity torque G(q) [N m] (enters the equation of motion as -G).
Eigen::Vector2d arm2GravityTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q_rad);
/// dG/dq [N m / rad].
Eigen::Matrix2d arm2GravityStiffness_Nm_per_rad(const Arm2Params& p, const Eigen::Vector2d& q_rad);
/// One-sided spring-damper joint limit torque [N m] (zero inside the range).
Eigen::Vector2d arm2LimitTorque_Nm(const Arm2Params& p, const Eigen::Vector2d& q_rad,
                                   const Eigen::Vector2d& qdot_rad_per_s);
/// Elbow position [m].
Eigen::Vector2d arm2ElbowPosition_m(const Arm2Params& p, const Eigen::Vector2d& q_rad);
/// Hand position [m].
Eigen::Vector2d arm2HandPosition_m(const Arm2Params& p, const Eigen::Vector2d& q_rad);
/// Hand Jacobian d(hand)/dq [m/rad].
Eigen::Matrix2d arm2HandJacobian(const Arm2Params& p, const Eigen::Vector2d& q_rad);
/// Total mechanical energy (kinetic + potential, potential zero at the shoulder) [J].
double arm2MechanicalEnergy_J(const Arm2Params& p, const Eigen::Vector2d& q_rad,
                              const Eigen::Vector2d& qdot_rad_per_s);
/// Elbow-down inverse kinematics (q2 >= 0); returns false if the target is out of reach.
bool arm2InverseKinematics(const Arm2Params& p, const Eigen::Vector2d& hand_m,
                           Eigen::Vector2d* q_rad);
/// qddot from M qddot + c + G = tau (tau includes muscles, limits, external forces) [rad/s^2].
Eigen::Vector2d arm2Acceleration_rad_per_s2(const Arm2Params& p, const Eigen::Vector2d& q_rad,
                                            const Eigen::Vector2d& qdot_rad_per_s,
                                            const Eigen::Vector2d& joint_torque_Nm);

}  // namespace eq
