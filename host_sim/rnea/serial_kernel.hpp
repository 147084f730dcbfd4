// Algorithm 1 of Colorado et al. (seeds/000), in Featherstone's body-frame form, on a scalar
// S: double for one knot, Lanes<W> for W knots in lock-step (batch.cpp).
//
// The paper's listing multiplies V_{i-1} by R^T P and forgets the velocity-product term of the
// joint motion; here the forward pass is
//   v_i = X_i v_{i-1} + S_i qd_i,   a_i = X_i a_{i-1} + S_i qdd_i + v_i x (S_i qd_i),
// with a_0 = -g (gravity as a base acceleration), and the backward pass
//   f_i = I_i a_i + v_i x* (I_i v_i) + X_{i+1}^* f_{i+1},   tau_i = S_i^T f_i.
#pragma once

#include <vector>

#include "lanes.hpp"
#include "model.hpp"
#include "spatial.hpp"

namespace exo::rnea {

template <class S>
struct SerialScratch {
  std::vector<Pose<S>> pose;    // pose of joint i's frame in its parent's, at q
  std::vector<Force<S>> force;  // body force, then the total force carried by joint i
  std::vector<S> sin_q, cos_q;
  void resize(int n) {
    pose.resize(n);
    force.resize(n);
    sin_q.resize(n);
    cos_q.resize(n);
  }
};

// Pose of the joint frame in its parent at q (s, c: sin q, cos q, used by revolute joints).
template <class S>
inline Pose<S> joint_pose(const KernelJoint& k, const S& q, const S& s, const S& c) {
  Pose<S> x;
  if (k.type == JointType::Revolute) {
    for (int e = 0; e < 9; ++e) x.R.m[e] = c * k.A.m[e] + k.B.m[e] + s * k.C.m[e];
    x.p = lift<S>(k.p);
  } else {
    for (int e = 0; e < 9; ++e) x.R.m[e] = S(k.A.m[e]);
    x.p = lift<S>(k.p) + q * lift<S>(k.axis_p);
  }
  return x;
}

// The joint's own motion: S qd added to the carried velocity v (revolute: angular, prismatic:
// linear), then the acceleration term S qdd + v x (S qd) with v the joint's full velocity.
template <class S>
inline void add_joint_velocity(bool revolute, const V3<S>& s_qd, Motion<S>& v) {
  if (revolute)
    v.w = v.w + s_qd;
  else
    v.v = v.v + s_qd;
}
template <class S>
inline Motion<S> joint_acceleration(bool revolute, const V3<S>& axis, const S& qdd, const V3<S>& s_qd,
                                    const Motion<S>& v) {
  const V3<S> along = qdd * axis + cross(v.w, s_qd);
  if (revolute) return {along, cross(v.v, s_qd)};
  return {{S(0.0), S(0.0), S(0.0)}, along};
}

// The body's own force f = I a + v x* (I v), with I = (mass, h = m c, Ibar about the origin);
// T is double (one body for all lanes) or S itself (a different body per lane).
template <class S, class T>
inline Force<S> body_force_of(const T& mass, const V3<T>& h_, const M3<T>& Ibar, const Motion<S>& v,
                              const Motion<S>& a) {
  const V3<S> h{S(h_.x), S(h_.y), S(h_.z)};
  const V3<S> L = mul(Ibar, v.w) + cross(h, v.v);
  const V3<S> P = mass * v.v - cross(h, v.w);
  const V3<S> La = mul(Ibar, a.w) + cross(h, a.v);
  const V3<S> Pa = mass * a.v - cross(h, a.w);
  return {La + cross(v.w, L) + cross(v.v, P), Pa + cross(v.w, P)};
}
template <class S>
inline Force<S> body_force(const KernelJoint& k, const Motion<S>& v, const Motion<S>& a) {
  return body_force_of(k.mass, k.h, k.Ibar, v, a);
}

// q, qd, qdd, tau: element i at [i * stride] (stride 1 for one knot).
template <class S>
void rnea_serial_kernel(const Model& model, SerialScratch<S>& ws, const S* q, const S* qd,
                        const S* qdd, S* tau) {
  const std::vector<KernelJoint>& joints = model.kernel();
  const int n = model.nv();
  const V3<double> g{model.gravity.x(), model.gravity.y(), model.gravity.z()};
  Motion<S> v{lift<S>({0, 0, 0}), lift<S>({0, 0, 0})};
  Motion<S> a{lift<S>({0, 0, 0}), lift<S>({-g.x, -g.y, -g.z})};
  sincos_affine(nullptr, nullptr, q, ws.sin_q.data(), ws.cos_q.data(), n);  // SIMD across joints
  for (int i = 0; i < n; ++i) {
    const KernelJoint& k = joints[i];
    const Pose<S> x = joint_pose(k, q[i], ws.sin_q[i], ws.cos_q[i]);
    v = motion_to_child(x, v);
    a = motion_to_child(x, a);
    const V3<S> axis = lift<S>(k.axis);
    const V3<S> s_qd = qd[i] * axis;
    const bool revolute = k.type == JointType::Revolute;
    add_joint_velocity(revolute, s_qd, v);
    a = a + joint_acceleration(revolute, axis, qdd[i], s_qd, v);
    ws.pose[i] = x;
    ws.force[i] = body_force(k, v, a);
  }
  for (int i = n - 1; i >= 0; --i) {
    const Force<S>& f = ws.force[i];
    const V3<S> axis = lift<S>(joints[i].axis);
    tau[i] = joints[i].type == JointType::Revolute ? dot(axis, f.n) : dot(axis, f.f);
    if (i > 0) ws.force[i - 1] = ws.force[i - 1] + force_to_parent(ws.pose[i], f);
  }
}

}  // namespace exo::rnea
