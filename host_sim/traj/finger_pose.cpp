#include "finger_pose.hpp"

#include <cmath>

namespace exo::traj {
namespace {

// Lever arms of Eq. 1-2 along the absolute angles q1, q1+q2, q1+q2+q3.
Vec3 arms(const FingerGeometry& g) {
  return Vec3(2.0 * g.half_length_m[0], 2.0 * g.half_length_m[1], g.half_length_m[2]);
}

Vec3 absolute_angles(const Vec3& q) { return Vec3(q[0], q[0] + q[1], q[0] + q[1] + q[2]); }

}  // namespace

Vec3 pose_of(const FingerGeometry& g, const Vec3& q) {
  const Vec3 a = arms(g), phi = absolute_angles(q);
  Vec3 p(0.0, 0.0, phi[2]);
  for (int k = 0; k < 3; ++k) {
    p[0] += a[k] * std::cos(phi[k]);
    p[1] += a[k] * std::sin(phi[k]);
  }
  return p;
}

Mat3 pose_jacobian(const FingerGeometry& g, const Vec3& q) {
  const Vec3 a = arms(g), phi = absolute_angles(q);
  Mat3 j = Mat3::Zero();
  for (int col = 0; col < 3; ++col) {
    for (int k = col; k < 3; ++k) {  // joint `col` moves every arm from `col` outwards
      j(0, col) -= a[k] * std::sin(phi[k]);
      j(1, col) += a[k] * std::cos(phi[k]);
    }
    j(2, col) = 1.0;
  }
  return j;
}

Vec3 pose_jacobian_rate_times(const FingerGeometry& g, const Vec3& q, const Vec3& qd) {
  const Vec3 a = arms(g), phi = absolute_angles(q), phid = absolute_angles(qd);
  Vec3 r = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    r[0] -= a[k] * phid[k] * phid[k] * std::cos(phi[k]);
    r[1] -= a[k] * phid[k] * phid[k] * std::sin(phi[k]);
  }
  return r;
}

bool joints_of(const FingerGeometry& g, const Vec3& pose, Vec3* q) {
  const Vec3 a = arms(g);
  const double wx = pose[0] - a[2] * std::cos(pose[2]);
  const double wy = pose[1] - a[2] * std::sin(pose[2]);
  const double c2 = (wx * wx + wy * wy - a[0] * a[0] - a[1] * a[1]) / (2.0 * a[0] * a[1]);
  if (!(c2 >= -1.0 && c2 <= 1.0)) return false;
  const double q2 = std::acos(c2);
  const double q1 = std::atan2(wy, wx) - std::atan2(a[1] * std::sin(q2), a[0] + a[1] * c2);
  *q = Vec3(q1, q2, pose[2] - q1 - q2);
  return true;
}

}  // namespace exo::traj
