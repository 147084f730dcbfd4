#include "curves.hpp"

#include <algorithm>
#include <cmath>

namespace exo::traj {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;

// c0 + c1 s + c2 s^2 + c3 s^3 and its first two derivatives in s.
struct Cubic {
  double c0, c1, c2, c3;
  double f(double s) const { return ((c3 * s + c2) * s + c1) * s + c0; }
  double d1(double s) const { return (3.0 * c3 * s + 2.0 * c2) * s + c1; }
  double d2(double s) const { return 6.0 * c3 * s + 2.0 * c2; }
};

constexpr Cubic kX_of_t{99.72, -1.848, -0.1278, 0.002002};     // mm(s)
constexpr Cubic kY_of_x{-150.5, 2.728, -0.0407, 0.0002511};    // mm(mm), paper sign

}  // namespace

void PaperCurve::eval(double t, Vec3* v, Vec3* vd, Vec3* vdd) const {
  const double x = kX_of_t.f(t), xd = kX_of_t.d1(t), xdd = kX_of_t.d2(t);
  // chain rule through y(x); mirrored: y -> -y, theta -> -theta
  const double y = -kY_of_x.f(x);
  const double yd = -kY_of_x.d1(x) * xd;
  const double ydd = -(kY_of_x.d2(x) * xd * xd + kY_of_x.d1(x) * xdd);
  *v = Vec3(x * kMm, y * kMm, (4.0 * t + 36.0) * kDeg);
  *vd = Vec3(xd * kMm, yd * kMm, 4.0 * kDeg);
  *vdd = Vec3(xdd * kMm, ydd * kMm, 0.0);
}

SplineCurve::SplineCurve(std::vector<double> t, std::vector<Vec3> v)
    : t_(std::move(t)), v_(std::move(v)), m_(t_.size(), Vec3::Zero()) {
  const size_t n = t_.size();
  if (n < 3) return;  // two knots: the straight line, m = 0
  // Tridiagonal system for the interior second derivatives (Thomas algorithm, natural ends).
  std::vector<double> diag(n, 0.0), upper(n, 0.0);
  std::vector<Vec3> rhs(n, Vec3::Zero());
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    diag[i] = 2.0 * (h0 + h1);
    upper[i] = h1;
    rhs[i] = 6.0 * ((v_[i + 1] - v_[i]) / h1 - (v_[i] - v_[i - 1]) / h0);
    if (i > 1) {
      const double w = h0 / diag[i - 1];
      diag[i] -= w * upper[i - 1];
      rhs[i] -= w * rhs[i - 1];
    }
  }
  for (size_t i = n - 2; i >= 1; --i) {
    m_[i] = (rhs[i] - upper[i] * m_[i + 1]) / diag[i];
    if (i == 1) break;
  }
}

void SplineCurve::eval(double t, Vec3* v, Vec3* vd, Vec3* vdd) const {
  const double tt = t + t_.front();
  const size_t hi = std::clamp<size_t>(
      std::upper_bound(t_.begin(), t_.end(), tt) - t_.begin(), 1, t_.size() - 1);
  const size_t lo = hi - 1;
  const double h = t_[hi] - t_[lo];
  const double a = (t_[hi] - tt) / h, b = (tt - t_[lo]) / h;
  const Vec3 &m0 = m_[lo], &m1 = m_[hi], &y0 = v_[lo], &y1 = v_[hi];
  *v = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6.0);
  *vd = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * (h / 6.0);
  *vdd = a * m0 + b * m1;
}

}  // namespace exo::traj
