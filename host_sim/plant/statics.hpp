// The quasi-static exo-digit/finger balance the plant is built on (Alam et al. 2023, Eq. 10):
//   K_H q = J_H*^T J_R*^-T (tau_s(q) + B_R p + tau_seg)
// The right-hand side is the actuation torque the soft exo-digit puts on the finger joints
// through the contact mapping. The plant adds the finger's rigid-body dynamics to it; with the
// dynamics off it solves the balance itself. The double twin (host_sim/model) implements this.
#pragma once

#include <Eigen/Dense>

namespace exo::plant {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

class Statics {
 public:
  virtual ~Statics() = default;
  // J_H*^T J_R*^-T (tau_s(q) + B_R p + tau_seg), N*m at the finger joints; p gauge, Pa.
  virtual Vec3 actuation_joint_torque(const Vec3& q, const Vec3& p_pa, const Vec3& tau_seg) const = 0;
  // K_H q, N*m.
  virtual Vec3 finger_stiffness_torque(const Vec3& q) const = 0;
  // The q solving Eq. 10 for p, starting from q_guess; false when it did not converge.
  virtual bool equilibrium(const Vec3& p_pa, const Vec3& tau_seg, const Vec3& q_guess, Vec3* q) const = 0;
};

}  // namespace exo::plant
