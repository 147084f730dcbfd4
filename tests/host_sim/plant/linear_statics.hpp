// A stand-in for the twin in plant unit tests: actuation = diag(b) p - diag(ks) q, K_H diagonal.
#pragma once

#include "statics.hpp"

namespace exo::plant::testing {

class LinearStatics : public Statics {
 public:
  Vec3 b{2e-7, 1.5e-7, 1e-7}, ks{0.02, 0.015, 0.005}, kh{0.0338, 0.0219, 0.0061};
  Vec3 actuation_joint_torque(const Vec3& q, const Vec3& p, const Vec3& tau_seg) const override {
    return b.cwiseProduct(p) - ks.cwiseProduct(q) + tau_seg;
  }
  Vec3 finger_stiffness_torque(const Vec3& q) const override { return kh.cwiseProduct(q); }
  bool equilibrium(const Vec3& p, const Vec3& tau_seg, const Vec3&, Vec3* q) const override {
    *q = (b.cwiseProduct(p) + tau_seg).cwiseQuotient(ks + kh);
    return true;
  }
};

}  // namespace exo::plant::testing
