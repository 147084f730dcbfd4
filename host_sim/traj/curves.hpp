// The curves behind Trajectory: the paper's polynomials and natural cubic splines of a table.
#pragma once

#include <vector>

#include "trajectory.hpp"

namespace exo::traj {

// Alam et al. 2023 Section 5.3, mirrored to flexion-positive y and theta; SI units out.
class PaperCurve : public Curve {
 public:
  explicit PaperCurve(double duration_s) : duration_(duration_s) {}
  double duration() const override { return duration_; }
  void eval(double t, Vec3* v, Vec3* vd, Vec3* vdd) const override;

 private:
  double duration_;
};

// Natural cubic spline through (t_i, v_i) per component; at least two knots.
class SplineCurve : public Curve {
 public:
  SplineCurve(std::vector<double> t, std::vector<Vec3> v);
  double duration() const override { return t_.back() - t_.front(); }
  void eval(double t, Vec3* v, Vec3* vd, Vec3* vdd) const override;

 private:
  std::vector<double> t_;
  std::vector<Vec3> v_;
  std::vector<Vec3> m_;  // second derivatives at the knots
};

}  // namespace exo::traj
