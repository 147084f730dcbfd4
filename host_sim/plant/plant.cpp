#include "plant.hpp"

#include <cmath>

namespace exo::plant {

Plant::Plant(const Params& params, std::shared_ptr<const Statics> statics)
    : statics_(std::move(statics)),
      body_(FingerBody::from_params(params)),
      pneu_(PneumaticParams::from_params(params)),
      dynamics_(params.scalar("plant.dynamics") != 0.0),
      step_s_(params.scalar("plant.step_s")) {
  if (!(step_s_ > 0.0 && step_s_ <= 0.005)) throw PlantError("plant.step_s must be in (0, 5 ms]");
  reset(Vec3::Zero());
}

void Plant::reset(const Vec3& q0) {
  pneu_.reset(q0);
  s_ = PlantState{};
  s_.q = q0;
}

Vec3 Plant::spring_torque(const Vec3& q, const Vec3& p) const {
  return statics_->actuation_joint_torque(q, p, Vec3::Zero()) - statics_->finger_stiffness_torque(q) +
         gravity_torque(body_, q);
}

Mat3 Plant::spring_stiffness(const Vec3& q, const Vec3& p) const {
  // K_eff = -d(spring_torque)/dq by central differences
  constexpr double h = 1e-6;
  Mat3 k = Mat3::Zero();
  for (int j = 0; j < 3; ++j) {
    Vec3 dq = Vec3::Zero();
    dq[j] = h;
    k.col(j) = -(spring_torque(q + dq, p) - spring_torque(q - dq, p)) / (2.0 * h);
  }
  return k;
}

Vec3 Plant::rest_pose() const {
  Vec3 q = Vec3::Zero();
  if (!statics_->equilibrium(Vec3::Zero(), Vec3::Zero(), q, &q))
    throw PlantError("no equilibrium with the chambers at ambient");
  if (!dynamics_) return q;
  for (int it = 0; it < 50; ++it) {  // Newton on the full spring balance, gravity included
    const Vec3 f = spring_torque(q, Vec3::Zero());
    if (f.norm() < 1e-12) break;
    q += spring_stiffness(q, Vec3::Zero()).partialPivLu().solve(f);
  }
  return q;
}

void Plant::dynamic_step(double h, const Vec3& p, const Mat3& k_eff) {
  const Vec3 v0 = s_.qd;
  const Mat3 d = body_.damping_nm_s_per_rad.asDiagonal();
  const Vec3 f0 = spring_torque(s_.q, p) - d * v0 - velocity_torque(body_, s_.q, v0);
  // (M + h D + h^2 K) dv = h (f0 - h K v0);  q1 = q0 + h v1
  const Mat3 a = mass_matrix(body_, s_.q) + h * d + h * h * k_eff;
  const Vec3 dv = a.partialPivLu().solve(h * (f0 - h * k_eff * v0));
  s_.qd = v0 + dv;
  s_.qdd = dv / h;
  s_.q += h * s_.qd;
}

void Plant::static_step(double h) {
  // The pressures depend on q through the chamber volumes (a sealed chamber loses pressure as
  // it bends), strongly enough that q = equilibrium(p(q)) need not contract: solve
  // K_H q = actuation(q, p(q)) by damped Newton, from the twin's equilibrium at today's p.
  auto residual = [&](const Vec3& q) -> Vec3 {
    return statics_->actuation_joint_torque(q, pneu_.gauge_pa(q), Vec3::Zero()) -
           statics_->finger_stiffness_torque(q);
  };
  Vec3 q = s_.q;
  Vec3 guess = q;
  if (statics_->equilibrium(pneu_.gauge_pa(q), Vec3::Zero(), q, &guess) &&
      residual(guess).norm() < residual(q).norm())
    q = guess;
  Vec3 r = residual(q);
  for (int it = 0; it < 40 && r.norm() > 1e-15; ++it) {
    Mat3 j = Mat3::Zero();
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = 1e-7;
      j.col(c) = (residual(q + e) - residual(q - e)) / 2e-7;
    }
    const Vec3 dq = j.partialPivLu().solve(-r);
    double scale = 1.0;
    Vec3 q_new = q + dq, r_new = residual(q_new);
    for (int k = 0; k < 20 && !(r_new.norm() < r.norm()); ++k) {
      scale *= 0.5;
      q_new = q + scale * dq;
      r_new = residual(q_new);
    }
    if (!(r_new.norm() < r.norm())) break;  // at the rounding floor
    q = q_new;
    r = r_new;
  }
  if (!(r.norm() < 1e-9)) throw PlantError("Eq. 10 has no equilibrium for the current chamber contents");
  // Quasi-static: the rate is what the step moved (the gyros integrate it back to q exactly);
  // accelerations are not part of the model, and differencing the jumps a valve opening makes
  // would show the accelerometers spikes no finger has.
  s_.qd = (q - s_.q) / h;
  s_.qdd = Vec3::Zero();
  s_.q = q;
}

void Plant::advance(double dt_s, const ValveDrive& drive) {
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / step_s_ - 1e-9)));
  const double h = dt_s / n;
  const Mat3 k_eff = dynamics_ ? spring_stiffness(s_.q, gauge_pa()) : Mat3::Zero();
  for (int i = 0; i < n; ++i) {
    pneu_.step(s_.t_s + i * h, h, drive, s_.q);
    if (dynamics_) dynamic_step(h, gauge_pa(), k_eff);
    else static_step(h);
    if (!s_.q.allFinite()) throw PlantError("plant state became non-finite");
  }
  s_.t_s += dt_s;
}

}  // namespace exo::plant
