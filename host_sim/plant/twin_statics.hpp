// Statics served by the double twin (host_sim/model): Eq. 10 exactly as the control law
// models it, so that the plant with its dynamics off is the law's own model.
#pragma once

#include "exo_model.hpp"
#include "statics.hpp"

namespace exo::plant {

class TwinStatics : public Statics {
 public:
  explicit TwinStatics(const Params& params) : m_(model::ExoModel::from_params(params)) {}
  Vec3 actuation_joint_torque(const Vec3& q, const Vec3& p, const Vec3& tau_seg) const override {
    return model::actuation_joint_torque(m_, q, p, tau_seg);
  }
  Vec3 finger_stiffness_torque(const Vec3& q) const override { return m_.k_h.cwiseProduct(q); }
  bool equilibrium(const Vec3& p, const Vec3& tau_seg, const Vec3& q_guess, Vec3* q) const override {
    Vec3 x = q_guess;
    if (!model::equilibrium(m_, p, tau_seg, x)) return false;
    *q = x;
    return true;
  }
  const model::ExoModel& model() const { return m_; }

 private:
  model::ExoModel m_;
};

}  // namespace exo::plant
