// Scalar types the kernels are written over: double (one knot) or Lanes<W> (W knots at once).
//
// The kernels in serial_kernel.hpp and planar_kernel.hpp are templates on the scalar S. With
// S = Lanes<W> every arithmetic operation acts on W knots in one SIMD instruction (GCC/Clang
// vector extensions); the joint loop and its branches stay shared by all lanes because every
// knot runs through the same chain.
#pragma once

#include <cmath>
#include <cstdint>

namespace exo::rnea {

template <int W>
struct Lanes {
  typedef double Vec __attribute__((vector_size(8 * W)));
  typedef int64_t IVec __attribute__((vector_size(8 * W)));
  Vec v;
  Lanes() = default;
  Lanes(double x) : v(Vec{} + x) {}  // NOLINT: broadcast, so kernels mix constants and lanes
  static Lanes of(Vec x) {
    Lanes r;
    r.v = x;
    return r;
  }
  double& operator[](int k) { return reinterpret_cast<double*>(&v)[k]; }
  double operator[](int k) const { return reinterpret_cast<const double*>(&v)[k]; }
};

#define EXO_LANES_BINARY(OP)                                                                  \
  template <int W>                                                                            \
  inline Lanes<W> operator OP(const Lanes<W>& a, const Lanes<W>& b) {                         \
    return Lanes<W>::of(a.v OP b.v);                                                          \
  }                                                                                           \
  template <int W>                                                                            \
  inline Lanes<W> operator OP(const Lanes<W>& a, double b) { return Lanes<W>::of(a.v OP b); } \
  template <int W>                                                                            \
  inline Lanes<W> operator OP(double a, const Lanes<W>& b) { return Lanes<W>::of(a OP b.v); } \
  template <int W>                                                                            \
  inline Lanes<W>& operator OP##=(Lanes<W>& a, const Lanes<W>& b) {                           \
    a.v = a.v OP b.v;                                                                         \
    return a;                                                                                 \
  }
EXO_LANES_BINARY(+)
EXO_LANES_BINARY(-)
EXO_LANES_BINARY(*)
#undef EXO_LANES_BINARY

template <int W>
inline Lanes<W> operator-(const Lanes<W>& a) {
  return Lanes<W>::of(-a.v);
}

// sin and cos of x together, within a few ulp for |x| < 1e5 rad (std::sin/cos beyond).
// Cody-Waite reduction x = j*pi/2 + r, |r| <= pi/4, with pi/2 split in three parts whose first
// two have 24-bit mantissas (so j*part is exact), then Taylor series to r^15 / r^16, whose
// truncation error at pi/4 is below 1e-16. Only +, -, * on the value: the same code runs on
// double and on Lanes<W>, where it vectorises.
namespace detail {
constexpr long double kPiOver2L = 1.570796326794896619231321691639751442L;
constexpr double kPiOver2A = static_cast<double>(static_cast<float>(kPiOver2L));
constexpr double kPiOver2B = static_cast<double>(static_cast<float>(kPiOver2L - kPiOver2A));
constexpr double kPiOver2C = static_cast<double>(kPiOver2L - kPiOver2A - kPiOver2B);
constexpr double kTwoOverPi = static_cast<double>(1.0L / kPiOver2L);
constexpr double kRoundMagic = 6755399441055744.0;  // 1.5 * 2^52: x + it - it rounds x
constexpr double kSafeArg = 1e5;

// T is double or Lanes<W>::Vec; Quadrant(jr) gives (jr mod 4) as 0/1 doubles: odd, upper.
template <class T, class Quadrant>
inline void sincos_poly(T x, T& s, T& c, Quadrant quadrant) {
  const T jr = (x * kTwoOverPi + kRoundMagic) - kRoundMagic;
  const T r = ((x - jr * kPiOver2A) - jr * kPiOver2B) - jr * kPiOver2C;
  const T r2 = r * r;
  T ps = r2 * (-1.0 / 1307674368000.0) + 1.0 / 6227020800.0;
  ps = ps * r2 - 1.0 / 39916800.0;
  ps = ps * r2 + 1.0 / 362880.0;
  ps = ps * r2 - 1.0 / 5040.0;
  ps = ps * r2 + 1.0 / 120.0;
  ps = ps * r2 - 1.0 / 6.0;
  const T sr = r + r * r2 * ps;
  T pc = r2 * (1.0 / 20922789888000.0) - 1.0 / 87178291200.0;
  pc = pc * r2 + 1.0 / 479001600.0;
  pc = pc * r2 - 1.0 / 3628800.0;
  pc = pc * r2 + 1.0 / 40320.0;
  pc = pc * r2 - 1.0 / 720.0;
  pc = pc * r2 + 1.0 / 24.0;
  pc = pc * r2 - 0.5;
  const T cr = 1.0 + r2 * pc;
  // Quadrant selection as exact arithmetic (products with 0/1 and +-1), not branches.
  T odd, sin_neg, cos_neg;
  quadrant(jr, odd, sin_neg, cos_neg);
  const T s0 = odd * cr + (1.0 - odd) * sr;
  const T c0 = odd * sr + (1.0 - odd) * cr;
  s = (1.0 - 2.0 * sin_neg) * s0;
  c = (1.0 - 2.0 * cos_neg) * c0;
}
}  // namespace detail

inline void sincos(double x, double& s, double& c) {
  if (!(std::fabs(x) < detail::kSafeArg)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  detail::sincos_poly(x, s, c, [](double jr, double& odd, double& sn, double& cn) {
    const auto j = static_cast<int64_t>(jr);
    odd = static_cast<double>(j & 1);
    sn = static_cast<double>((j >> 1) & 1);
    cn = static_cast<double>(((j + 1) >> 1) & 1);
  });
}

template <int W>
inline void sincos(const Lanes<W>& x, Lanes<W>& s, Lanes<W>& c) {
  using Vec = typename Lanes<W>::Vec;
  using IVec = typename Lanes<W>::IVec;
  bool all_safe = true;
  for (int k = 0; k < W; ++k) all_safe &= std::fabs(x[k]) < detail::kSafeArg;
  if (!all_safe) {
    for (int k = 0; k < W; ++k) sincos(x[k], s[k], c[k]);
    return;
  }
  detail::sincos_poly(x.v, s.v, c.v, [](Vec jr, Vec& odd, Vec& sn, Vec& cn) {
    const IVec j = __builtin_convertvector(jr, IVec);
    odd = __builtin_convertvector(j & 1, Vec);
    sn = __builtin_convertvector((j >> 1) & 1, Vec);
    cn = __builtin_convertvector(((j + 1) >> 1) & 1, Vec);
  });
}

// s[i], c[i] = sin, cos(offset[i] + scale[i] * x[i]) for i < n (offset, scale: null for 0, 1).
// For double, eight entries per instruction; for Lanes<W> (already SIMD across knots), one
// entry at a time.
inline void sincos_affine(const double* offset, const double* scale, const double* x, double* s, double* c,
                          int n) {
  constexpr int W = 8;
  int i = 0;
  for (; i + W <= n; i += W) {
    Lanes<W> a, sw, cw;
    for (int k = 0; k < W; ++k)
      a[k] = (offset ? offset[i + k] : 0.0) + (scale ? scale[i + k] : 1.0) * x[i + k];
    sincos(a, sw, cw);
    for (int k = 0; k < W; ++k) {
      s[i + k] = sw[k];
      c[i + k] = cw[k];
    }
  }
  for (; i < n; ++i) sincos((offset ? offset[i] : 0.0) + (scale ? scale[i] : 1.0) * x[i], s[i], c[i]);
}
template <int W>
inline void sincos_affine(const double* offset, const double* scale, const Lanes<W>* x, Lanes<W>* s,
                          Lanes<W>* c, int n) {
  for (int i = 0; i < n; ++i) sincos((offset ? offset[i] : 0.0) + (scale ? scale[i] : 1.0) * x[i], s[i], c[i]);
}

}  // namespace exo::rnea
