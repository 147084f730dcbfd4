// Rigid-body dynamics of the planar three-link finger: each phalanx (with its exo segment and
// IMU board) a rigid body of mass m_i and inertia I_i about its centre, which is the contact
// point of Eq. 4-7 (distance l_i from its proximal joint). Gravity is a fixed vector in the
// finger base frame. Free functions on a constant model (Pinocchio style).
//   M(q) qdd + c(q, qd) + D qd = tau_gravity(q) + tau_joint
#pragma once

#include "params.hpp"
#include "statics.hpp"

namespace exo::plant {

struct FingerBody {
  Vec3 half_length_m;       // l_i (finger.link_half_length_m)
  Vec3 mass_kg;             // m_i: phalanx + block + soft segment of [rnea]
  Vec3 inertia_kg_m2;       // I_i about the centre of mass
  Vec3 damping_nm_s_per_rad;
  Eigen::Vector2d gravity_m_per_s2;  // in the base frame
  static FingerBody from_params(const Params& p);
};

Mat3 mass_matrix(const FingerBody& b, const Vec3& q);
// Coriolis and centripetal torques c(q, qd).
Vec3 velocity_torque(const FingerBody& b, const Vec3& q, const Vec3& qd);
// Generalised force of gravity on the joints.
Vec3 gravity_torque(const FingerBody& b, const Vec3& q);

// Kinematics of the centres of mass (base frame), for the sensor models.
Eigen::Vector2d com_position(const FingerBody& b, const Vec3& q, int link);
// Velocity of the centre of `link` (base frame).
Eigen::Vector2d com_velocity(const FingerBody& b, const Vec3& q, const Vec3& qd, int link);
Eigen::Vector2d com_acceleration(const FingerBody& b, const Vec3& q, const Vec3& qd, const Vec3& qdd,
                                 int link);

}  // namespace exo::plant
