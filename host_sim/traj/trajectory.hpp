// The reference trajectory: desired joint angles with smooth rates and accelerations.
//
//   auto tr = exo::traj::Trajectory::load("paper", params);   // or a CSV path
//   exo::traj::Knot k = tr.at(t_s);                           // t clamped to [0, duration]
//
// Sources:
//   "paper"  Alam et al. 2023 Section 5.3 (mm, deg, s), mirrored to flexion-positive angles:
//            x = 0.002002t^3 - 0.1278t^2 - 1.848t + 99.72, y = -(0.0002511x^3 - 0.0407x^2
//            + 2.728x - 150.5), theta = 4t + 36; derivatives are analytic.
//   CSV      header `t,x_mm,y_mm,theta_deg` (fingertip pose) or `t,q1_deg,q2_deg,q3_deg`
//            (joints); strictly increasing t; interpolated by natural cubic splines, so the
//            rates and accelerations are continuous.
// Poses go through the inverse kinematics of Eq. 1-3 (flexion-positive branch); rates through
// the pose Jacobian: qd = J^-1 yd, qdd = J^-1 (ydd - Jd qd). SI units throughout.
// Errors (file:line, unreachable pose, singular Jacobian) throw TrajectoryError.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "finger_pose.hpp"
#include "params.hpp"

namespace exo::traj {

class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Knot {
  double t_s = 0.0;
  Vec3 q = Vec3::Zero();    // rad
  Vec3 qd = Vec3::Zero();   // rad/s
  Vec3 qdd = Vec3::Zero();  // rad/s^2
  Vec3 pose = Vec3::Zero(); // fingertip x m, y m, theta rad
};

// A curve in pose or joint space with its first two time derivatives.
class Curve {
 public:
  virtual ~Curve() = default;
  virtual double duration() const = 0;
  // value, first and second derivative at t in [0, duration]
  virtual void eval(double t, Vec3* v, Vec3* vd, Vec3* vdd) const = 0;
};

class Trajectory {
 public:
  static constexpr double kPaperDurationS = 20.0;
  // "paper" or a CSV path.
  static Trajectory load(const std::string& source, const Params& params);
  static Trajectory paper(const Params& params, double duration_s = kPaperDurationS);
  static Trajectory from_csv(const std::string& path, const Params& params);

  Knot at(double t_s) const;
  double duration() const { return curve_->duration(); }
  const std::string& name() const { return name_; }
  const FingerGeometry& geometry() const { return geometry_; }

 private:
  Trajectory(std::string name, FingerGeometry g, std::shared_ptr<const Curve> c, bool joint_space);
  std::string name_;
  FingerGeometry geometry_;
  std::shared_ptr<const Curve> curve_;
  bool joint_space_ = false;
};

FingerGeometry finger_geometry(const Params& params);

}  // namespace exo::traj
