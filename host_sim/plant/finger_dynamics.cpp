#include "finger_dynamics.hpp"

#include <cmath>
#include <stdexcept>

#include "param_vec3.hpp"

namespace exo::plant {
namespace {

using Vec2 = Eigen::Vector2d;
using Jac = Eigen::Matrix<double, 2, 3>;

Vec3 absolute_angles(const Vec3& q) { return Vec3(q[0], q[0] + q[1], q[0] + q[1] + q[2]); }

// Arm k of the chain to the centre of link i: full links before it, half of link i.
double arm(const FingerBody& b, int k, int link) {
  return k < link ? 2.0 * b.half_length_m[k] : b.half_length_m[k];
}

Jac com_jacobian(const FingerBody& b, const Vec3& q, int link) {
  const Vec3 phi = absolute_angles(q);
  Jac j = Jac::Zero();
  for (int k = 0; k <= link; ++k) {
    const Vec2 perp(-std::sin(phi[k]), std::cos(phi[k]));
    for (int col = 0; col <= k; ++col) j.col(col) += arm(b, k, link) * perp;
  }
  return j;
}

// Centre acceleration at qdd = 0 (the centripetal part, Jdot qd).
Vec2 com_bias_acceleration(const FingerBody& b, const Vec3& q, const Vec3& qd, int link) {
  const Vec3 phi = absolute_angles(q), w = absolute_angles(qd);
  Vec2 a = Vec2::Zero();
  for (int k = 0; k <= link; ++k)
    a -= arm(b, k, link) * w[k] * w[k] * Vec2(std::cos(phi[k]), std::sin(phi[k]));
  return a;
}


}  // namespace

FingerBody FingerBody::from_params(const Params& p) {
  FingerBody b;
  b.half_length_m = param_vec3(p, "finger.link_half_length_m");
  b.mass_kg = param_vec3(p, "rnea.finger_link_mass_kg") + param_vec3(p, "rnea.block_mass_kg") +
              param_vec3(p, "rnea.silicone_mass_kg");
  for (int i = 0; i < 3; ++i)  // a slender link of length 2 l about its centre
    b.inertia_kg_m2[i] = b.mass_kg[i] * std::pow(2.0 * b.half_length_m[i], 2) / 12.0;
  b.damping_nm_s_per_rad = param_vec3(p, "plant.joint_damping_nm_s_per_rad");
  const auto g = p.vec("plant.gravity_base_m_per_s2");
  if (g.size() != 2) throw std::invalid_argument("plant.gravity_base_m_per_s2 needs 2 values");
  b.gravity_m_per_s2 = Vec2(g[0], g[1]);
  return b;
}

Mat3 mass_matrix(const FingerBody& b, const Vec3& q) {
  Mat3 m = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    const Jac j = com_jacobian(b, q, i);
    Vec3 jw = Vec3::Zero();
    jw.head(i + 1).setOnes();  // link i turns with every joint up to i
    m += b.mass_kg[i] * j.transpose() * j + b.inertia_kg_m2[i] * jw * jw.transpose();
  }
  return m;
}

Vec3 velocity_torque(const FingerBody& b, const Vec3& q, const Vec3& qd) {
  // planar chain: the angular Jacobians are constant, only the centres contribute
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    c += b.mass_kg[i] * com_jacobian(b, q, i).transpose() * com_bias_acceleration(b, q, qd, i);
  return c;
}

Vec3 gravity_torque(const FingerBody& b, const Vec3& q) {
  Vec3 t = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    t += b.mass_kg[i] * com_jacobian(b, q, i).transpose() * b.gravity_m_per_s2;
  return t;
}

Eigen::Vector2d com_position(const FingerBody& b, const Vec3& q, int link) {
  const Vec3 phi = absolute_angles(q);
  Vec2 p = Vec2::Zero();
  for (int k = 0; k <= link; ++k) p += arm(b, k, link) * Vec2(std::cos(phi[k]), std::sin(phi[k]));
  return p;
}

Eigen::Vector2d com_velocity(const FingerBody& b, const Vec3& q, const Vec3& qd, int link) {
  return com_jacobian(b, q, link) * qd;
}

Eigen::Vector2d com_acceleration(const FingerBody& b, const Vec3& q, const Vec3& qd, const Vec3& qdd,
                                 int link) {
  return com_jacobian(b, q, link) * qdd + com_bias_acceleration(b, q, qd, link);
}

}  // namespace exo::plant
