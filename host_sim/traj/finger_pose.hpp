// Fingertip pose of the planar finger (Alam et al. 2023, Eq. 1-3) and its inverse, flexion-positive.
//   x = 2 l1 c1 + 2 l2 c12 + l3 c123,  y = 2 l1 s1 + 2 l2 s12 + l3 s123,  theta = q1 + q2 + q3
// Pose (x m, y m, theta rad). The trajectory module needs the pose Jacobian and its rate term to
// turn a smooth pose curve into smooth joint rates and accelerations.
#pragma once

#include <Eigen/Dense>

namespace exo::traj {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct FingerGeometry {
  Vec3 half_length_m;  // l_i of Eq. 1-2 (link length = 2 l_i)
};

Vec3 pose_of(const FingerGeometry& g, const Vec3& q);
Mat3 pose_jacobian(const FingerGeometry& g, const Vec3& q);
// d/dt(J) * qd: the pose acceleration when qdd = 0.
Vec3 pose_jacobian_rate_times(const FingerGeometry& g, const Vec3& q, const Vec3& qd);
// Flexion-positive branch (q2 >= 0). Returns false when the pose is out of reach.
bool joints_of(const FingerGeometry& g, const Vec3& pose, Vec3* q);

}  // namespace exo::traj
