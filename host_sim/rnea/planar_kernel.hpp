// RNEA for a chain whose joint axes are all parallel (the finger and the soft exo-digit):
// 3-component motions (w, vx, vy) and forces (n, fx, fy) in each joint's planar frame. Exact,
// not an approximation: offsets along the axis, products of inertia with it and gravity along
// it only load the joints out of plane, which no joint torque sees. On S = Lanes<W> this runs
// W knots per instruction, sin/cos included.
#pragma once

#include <vector>

#include "lanes.hpp"
#include "model.hpp"

namespace exo::rnea {

template <class S>
struct PlanarScratch {
  std::vector<S> c, s, n, fx, fy;  // per joint: rotation into the parent, then force carried
  void resize(int count) {
    for (auto* v : {&c, &s, &n, &fx, &fy}) v->resize(count);
  }
};

template <class S>
void rnea_planar_kernel(const PlanarChain& chain, const Eigen::Vector3d& gravity,
                        PlanarScratch<S>& ws, const S* q, const S* qd, const S* qdd, S* tau) {
  const int count = static_cast<int>(chain.joints.size());
  const Eigen::Vector3d g = chain.base_basis.transpose() * gravity;
  // Every joint's rotation first: independent work, SIMD across joints for one knot.
  sincos_affine(chain.angle0.data(), chain.sign.data(), q, ws.s.data(), ws.c.data(), count);
  S w(0.0), vx(0.0), vy(0.0), dw(0.0), ax(-g.x()), ay(-g.y());
  for (int i = 0; i < count; ++i) {
    const PlanarJoint& j = chain.joints[i];
    const S qdi = j.sign * qd[i];
    const S sn = ws.s[i], cs = ws.c[i];
    // Carry the parent's motion to this origin, rotate it into this frame, add the joint's.
    const S ux = vx - w * j.py, uy = vy + w * j.px;
    const S bx = ax - dw * j.py, by = ay + dw * j.px;
    vx = cs * ux + sn * uy;
    vy = cs * uy - sn * ux;
    w = w + qdi;
    ax = cs * bx + sn * by + vy * qdi;
    ay = cs * by - sn * bx - vx * qdi;
    dw = dw + j.sign * qdd[i];
    // Momentum and body force about the joint origin.
    const S Px = j.mass * vx - j.hy * w, Py = j.mass * vy + j.hx * w;
    const S La = j.Izz * dw + (j.hx * ay - j.hy * ax);
    ws.n[i] = La + (vx * Py - vy * Px);  // w x L vanishes: both along the axis
    ws.fx[i] = j.mass * ax - j.hy * dw - w * Py;
    ws.fy[i] = j.mass * ay + j.hx * dw + w * Px;
  }
  for (int i = count - 1; i >= 0; --i) {
    const PlanarJoint& j = chain.joints[i];
    tau[i] = j.sign * ws.n[i];
    if (i == 0) break;
    const S Fx = ws.c[i] * ws.fx[i] - ws.s[i] * ws.fy[i];
    const S Fy = ws.s[i] * ws.fx[i] + ws.c[i] * ws.fy[i];
    ws.n[i - 1] = ws.n[i - 1] + ws.n[i] + (j.px * Fy - j.py * Fx);
    ws.fx[i - 1] = ws.fx[i - 1] + Fx;
    ws.fy[i - 1] = ws.fy[i - 1] + Fy;
  }
}

}  // namespace exo::rnea
