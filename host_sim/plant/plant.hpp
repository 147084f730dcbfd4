// The finger + exo-digit plant: pneumatics -> chamber pressures -> actuation torque through the
// contact mapping (Eq. 10's right-hand side, from Statics) -> finger rigid-body dynamics.
//
//   M(q) qdd + c(q, qd) + D qd + K_H q = J_H*^T J_R*^-T (tau_s(q) + B_R p) + tau_gravity(q)
//
// Integrated by linearly implicit Euler: the stiff spring terms (K_H, tau_s, gravity) enter
// through their Jacobian, refreshed once per advance(), so the step is stable well beyond the
// explicit limit. With plant.dynamics = 0 the joints sit at Eq. 10's equilibrium for the
// current pressures (no inertia, damping or gravity), solved by Statics::equilibrium.
#pragma once

#include <memory>

#include "finger_dynamics.hpp"
#include "pneumatics.hpp"

namespace exo::plant {

struct PlantState {
  double t_s = 0.0;
  Vec3 q = Vec3::Zero(), qd = Vec3::Zero(), qdd = Vec3::Zero();
};

class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Plant {
 public:
  Plant(const Params& params, std::shared_ptr<const Statics> statics);
  // At rest at q0, chambers at ambient, virtual time 0.
  void reset(const Vec3& q0);
  // The rest pose with every chamber at ambient (Eq. 10 with p = 0, gravity included when the
  // dynamics are on).
  Vec3 rest_pose() const;
  // Advances dt_s of virtual time under the valve drive.
  void advance(double dt_s, const ValveDrive& drive);

  const PlantState& state() const { return s_; }
  Vec3 gauge_pa() const { return pneu_.gauge_pa(s_.q); }
  Pneumatics& pneumatics() { return pneu_; }
  const Pneumatics& pneumatics() const { return pneu_; }
  const FingerBody& body() const { return body_; }
  bool dynamics_on() const { return dynamics_; }

 private:
  Vec3 spring_torque(const Vec3& q, const Vec3& p) const;  // actuation - K_H q + gravity
  Mat3 spring_stiffness(const Vec3& q, const Vec3& p) const;
  void dynamic_step(double h, const Vec3& p, const Mat3& k_eff);
  void static_step(double h);

  std::shared_ptr<const Statics> statics_;
  FingerBody body_;
  Pneumatics pneu_;
  bool dynamics_ = true;
  double step_s_ = 2e-4;
  PlantState s_;
};

}  // namespace exo::plant
