#include "serial_soa.hpp"

#include "lanes.hpp"
#include "serial_kernel.hpp"
#include "spatial.hpp"

namespace exo::rnea {

SoaChain::SoaChain(const Model& model) : n(model.nv()) {
  for (const KernelJoint& k : model.kernel()) {
    const bool rev = k.type == JointType::Revolute;
    for (int e = 0; e < 9; ++e) {
      A[e].push_back(rev ? k.A.m[e] : 0.0);
      B[e].push_back(rev ? k.B.m[e] : k.A.m[e]);
      C[e].push_back(rev ? k.C.m[e] : 0.0);
    }
    const double pv[3] = {k.p.x, k.p.y, k.p.z}, av[3] = {k.axis.x, k.axis.y, k.axis.z},
                 apv[3] = {k.axis_p.x, k.axis_p.y, k.axis_p.z}, hv[3] = {k.h.x, k.h.y, k.h.z};
    for (int d = 0; d < 3; ++d) {
      p[d].push_back(pv[d]);
      axis[d].push_back(av[d]);
      axis_p[d].push_back(apv[d]);
      h[d].push_back(hv[d]);
    }
    const int sym[6] = {0, 1, 2, 4, 5, 8};
    for (int e = 0; e < 6; ++e) I[e].push_back(k.Ibar.m[sym[e]]);
    mass.push_back(k.mass);
    slides.push_back(rev ? 0.0 : 1.0);
    revolute.push_back(rev ? 1 : 0);
  }
}

void SoaScratch::resize(int n) {
  s.resize(n);
  c.resize(n);
  for (auto* group : {R, pos, v, a, f}) {
    const int count = group == R ? 9 : group == pos ? 3 : 6;
    for (int e = 0; e < count; ++e) group[e].resize(n);
  }
}

namespace {

// Body forces f = I a + v x* (I v) of every joint: no dependence between joints, so eight
// joints go through each instruction (Lanes<8>), the remainder one by one.
template <class S>
S load(const std::vector<double>& x, int i);
template <>
double load<double>(const std::vector<double>& x, int i) { return x[i]; }
template <>
Lanes<8> load<Lanes<8>>(const std::vector<double>& x, int i) {
  Lanes<8> r;
  for (int k = 0; k < 8; ++k) r[k] = x[i + k];
  return r;
}
inline void store(std::vector<double>& x, int i, double v) { x[i] = v; }
inline void store(std::vector<double>& x, int i, const Lanes<8>& v) {
  for (int k = 0; k < 8; ++k) x[i + k] = v[k];
}

template <class S>
void body_forces_at(const SoaChain& ch, SoaScratch& ws, int i) {
  auto v3 = [&](const std::vector<double>* x) { return V3<S>{load<S>(x[0], i), load<S>(x[1], i), load<S>(x[2], i)}; };
  const Motion<S> v{v3(ws.v), v3(ws.v + 3)}, a{v3(ws.a), v3(ws.a + 3)};
  S I[6];
  for (int e = 0; e < 6; ++e) I[e] = load<S>(ch.I[e], i);
  const M3<S> Ibar{{I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5]}};
  const Force<S> f = body_force_of(load<S>(ch.mass, i), v3(ch.h), Ibar, v, a);
  const S out[6] = {f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z};
  for (int e = 0; e < 6; ++e) store(ws.f[e], i, out[e]);
}

void body_forces(const SoaChain& ch, SoaScratch& ws) {
  int i = 0;
  for (; i + 8 <= ch.n; i += 8) body_forces_at<Lanes<8>>(ch, ws, i);
  for (; i < ch.n; ++i) body_forces_at<double>(ch, ws, i);
}

}  // namespace

void rnea_soa_kernel(const SoaChain& ch, const Eigen::Vector3d& gravity, SoaScratch& ws, const double* q,
                     const double* qd, const double* qdd, double* tau) {
  const int n = ch.n;
  sincos_affine(nullptr, nullptr, q, ws.s.data(), ws.c.data(), n);
  for (int e = 0; e < 9; ++e) {
    const double *A = ch.A[e].data(), *B = ch.B[e].data(), *C = ch.C[e].data(), *s = ws.s.data(), *c = ws.c.data();
    double* R = ws.R[e].data();
    for (int i = 0; i < n; ++i) R[i] = c[i] * A[i] + B[i] + s[i] * C[i];
  }
  for (int d = 0; d < 3; ++d) {
    const double *p = ch.p[d].data(), *ap = ch.axis_p[d].data(), *sl = ch.slides.data();
    double* pos = ws.pos[d].data();
    for (int i = 0; i < n; ++i) pos[i] = p[i] + sl[i] * q[i] * ap[i];
  }
  Motion<double> v{{0, 0, 0}, {0, 0, 0}}, a{{0, 0, 0}, {-gravity.x(), -gravity.y(), -gravity.z()}};
  for (int i = 0; i < n; ++i) {
    Pose<double> x;
    for (int e = 0; e < 9; ++e) x.R.m[e] = ws.R[e][i];
    x.p = {ws.pos[0][i], ws.pos[1][i], ws.pos[2][i]};
    v = motion_to_child(x, v);
    a = motion_to_child(x, a);
    const V3<double> axis{ch.axis[0][i], ch.axis[1][i], ch.axis[2][i]};
    const V3<double> s_qd = qd[i] * axis;
    add_joint_velocity(ch.revolute[i] != 0, s_qd, v);
    a = a + joint_acceleration(ch.revolute[i] != 0, axis, qdd[i], s_qd, v);
    const double vs[6] = {v.w.x, v.w.y, v.w.z, v.v.x, v.v.y, v.v.z}, as[6] = {a.w.x, a.w.y, a.w.z, a.v.x, a.v.y, a.v.z};
    for (int e = 0; e < 6; ++e) {
      ws.v[e][i] = vs[e];
      ws.a[e][i] = as[e];
    }
  }
  body_forces(ch, ws);
  Force<double> carried{{0, 0, 0}, {0, 0, 0}};  // from the child, in this joint's frame
  for (int i = n - 1; i >= 0; --i) {
    const Force<double> f = Force<double>{{ws.f[0][i], ws.f[1][i], ws.f[2][i]}, {ws.f[3][i], ws.f[4][i], ws.f[5][i]}} + carried;
    const V3<double> axis{ch.axis[0][i], ch.axis[1][i], ch.axis[2][i]};
    tau[i] = ch.revolute[i] ? dot(axis, f.n) : dot(axis, f.f);
    Pose<double> x;
    for (int e = 0; e < 9; ++e) x.R.m[e] = ws.R[e][i];
    x.p = {ws.pos[0][i], ws.pos[1][i], ws.pos[2][i]};
    carried = force_to_parent(x, f);
  }
}

}  // namespace exo::rnea
