// Spatial algebra in the form the kernels use: 3-vectors and 3x3 rotations over a scalar S
// (double or Lanes<W>). A spatial motion vector is the pair (angular w, linear v at the frame
// origin); a spatial force is (moment n about the origin, force f). A frame's pose in its
// parent is (R, p): x_parent = R x_child + p. Featherstone's 6x6 operators are never formed:
//   motion parent -> child:  w' = R^T w,         v' = R^T (v + w x p)
//   force  child  -> parent: f' = R f,           n' = R n + p x (R f)
#pragma once

namespace exo::rnea {

template <class S>
struct V3 {
  S x, y, z;
};

template <class S>
inline V3<S> operator+(const V3<S>& a, const V3<S>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class S>
inline V3<S> operator-(const V3<S>& a, const V3<S>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class S, class T>
inline V3<S> operator*(const T& s, const V3<S>& a) { return {s * a.x, s * a.y, s * a.z}; }
template <class S>
inline V3<S> cross(const V3<S>& a, const V3<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class S>
inline S dot(const V3<S>& a, const V3<S>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
// A constant (double) vector spread over the scalar type S.
template <class S>
inline V3<S> lift(const V3<double>& a) { return {S(a.x), S(a.y), S(a.z)}; }

// Row-major 3x3.
template <class S>
struct M3 {
  S m[9];
};

template <class S, class T>
inline V3<S> mul(const M3<T>& r, const V3<S>& a) {
  return {r.m[0] * a.x + r.m[1] * a.y + r.m[2] * a.z, r.m[3] * a.x + r.m[4] * a.y + r.m[5] * a.z,
          r.m[6] * a.x + r.m[7] * a.y + r.m[8] * a.z};
}
template <class S, class T>
inline V3<S> mul_t(const M3<T>& r, const V3<S>& a) {  // R^T a
  return {r.m[0] * a.x + r.m[3] * a.y + r.m[6] * a.z, r.m[1] * a.x + r.m[4] * a.y + r.m[7] * a.z,
          r.m[2] * a.x + r.m[5] * a.y + r.m[8] * a.z};
}
template <class S>
inline M3<S> mul(const M3<S>& a, const M3<S>& b) {
  M3<S> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] + a.m[3 * i + 2] * b.m[6 + j];
  return r;
}

// Motion (w, v) and force (n, f) pairs.
template <class S>
struct Motion {
  V3<S> w, v;
};
template <class S>
struct Force {
  V3<S> n, f;
};
template <class S>
inline Motion<S> operator+(const Motion<S>& a, const Motion<S>& b) { return {a.w + b.w, a.v + b.v}; }
template <class S>
inline Force<S> operator+(const Force<S>& a, const Force<S>& b) { return {a.n + b.n, a.f + b.f}; }

// A pose (R, p) of a child frame in its parent, and the transforms it defines.
template <class S>
struct Pose {
  M3<S> R;
  V3<S> p;
};
template <class S>
inline Motion<S> motion_to_child(const Pose<S>& x, const Motion<S>& m) {
  return {mul_t(x.R, m.w), mul_t(x.R, m.v + cross(m.w, x.p))};
}
template <class S>
inline Motion<S> motion_to_parent(const Pose<S>& x, const Motion<S>& m) {
  const V3<S> w = mul(x.R, m.w);
  return {w, mul(x.R, m.v) + cross(x.p, w)};
}
template <class S>
inline Force<S> force_to_parent(const Pose<S>& x, const Force<S>& f) {
  const V3<S> fp = mul(x.R, f.f);
  return {mul(x.R, f.n) + cross(x.p, fp), fp};
}
template <class S>
inline Force<S> force_to_child(const Pose<S>& x, const Force<S>& f) {
  return {mul_t(x.R, f.n - cross(x.p, f.f)), mul_t(x.R, f.f)};
}
// Pose of c in a from the pose of b in a and of c in b.
template <class S>
inline Pose<S> compose(const Pose<S>& ab, const Pose<S>& bc) {
  return {mul(ab.R, bc.R), ab.p + mul(ab.R, bc.p)};
}

}  // namespace exo::rnea
