#include "trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "curves.hpp"

namespace exo::traj {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;

std::string where(const std::string& path, int line) {
  return path + ":" + std::to_string(line) + ": ";
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

double parse_number(const std::string& cell, const std::string& at) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(cell, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (cell.empty() || used != cell.size() || !std::isfinite(v))
    throw TrajectoryError(at + "not a finite number: '" + cell + "'");
  return v;
}

}  // namespace

FingerGeometry finger_geometry(const Params& params) {
  const auto l = params.vec("finger.link_half_length_m");
  if (l.size() != 3) throw TrajectoryError("finger.link_half_length_m needs 3 values");
  return FingerGeometry{Vec3(l[0], l[1], l[2])};
}

Trajectory::Trajectory(std::string name, FingerGeometry g, std::shared_ptr<const Curve> c,
                       bool joint_space)
    : name_(std::move(name)), geometry_(g), curve_(std::move(c)), joint_space_(joint_space) {
  // Fail at load time, not in the middle of a run: every knot must be reachable.
  const int n = std::max(2, static_cast<int>(duration() / 0.01));
  for (int i = 0; i <= n; ++i) at(duration() * i / n);
}

Trajectory Trajectory::load(const std::string& source, const Params& params) {
  if (source == "paper") return paper(params);
  return from_csv(source, params);
}

Trajectory Trajectory::paper(const Params& params, double duration_s) {
  if (!(duration_s > 0.0 && duration_s <= 22.0))
    throw TrajectoryError("paper trajectory: duration must be in (0, 22] s (the path leaves the "
                          "joint ranges after ~20 s)");
  return Trajectory("paper", finger_geometry(params), std::make_shared<PaperCurve>(duration_s),
                    false);
}

Trajectory Trajectory::from_csv(const std::string& path, const Params& params) {
  std::ifstream in(path);
  if (!in) throw TrajectoryError(path + ": cannot open");
  std::string line;
  int lineno = 0;
  bool joints = false, have_header = false;
  std::vector<double> t;
  std::vector<Vec3> v;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const auto cells = split_csv(line);
    const std::string at = where(path, lineno);
    if (!have_header) {
      const std::string h = cells.size() == 4 ? cells[0] + "," + cells[1] + "," + cells[2] + "," +
                                                    cells[3]
                                              : line;
      if (h == "t,x_mm,y_mm,theta_deg") joints = false;
      else if (h == "t,q1_deg,q2_deg,q3_deg") joints = true;
      else
        throw TrajectoryError(at + "header must be 't,x_mm,y_mm,theta_deg' or "
                              "'t,q1_deg,q2_deg,q3_deg', got '" + line + "'");
      have_header = true;
      continue;
    }
    if (cells.size() != 4)
      throw TrajectoryError(at + "expected 4 columns, got " + std::to_string(cells.size()));
    double n[4];
    for (int i = 0; i < 4; ++i) n[i] = parse_number(cells[i], at);
    if (!t.empty() && !(n[0] > t.back()))
      throw TrajectoryError(at + "t must increase strictly");
    t.push_back(n[0]);
    v.push_back(joints ? Vec3(n[1] * kDeg, n[2] * kDeg, n[3] * kDeg)
                       : Vec3(n[1] * kMm, n[2] * kMm, n[3] * kDeg));
  }
  if (!have_header) throw TrajectoryError(path + ": empty file (no header)");
  if (t.size() < 2) throw TrajectoryError(path + ": needs at least two rows");
  return Trajectory(path, finger_geometry(params),
                    std::make_shared<SplineCurve>(std::move(t), std::move(v)), joints);
}

Knot Trajectory::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration());
  Vec3 v, vd, vdd;
  curve_->eval(t, &v, &vd, &vdd);
  Knot k;
  k.t_s = t;
  if (joint_space_) {
    k.q = v;
    k.qd = vd;
    k.qdd = vdd;
    k.pose = pose_of(geometry_, v);
    return k;
  }
  k.pose = v;
  if (!joints_of(geometry_, v, &k.q)) {
    std::ostringstream m;
    m << name_ << ": pose at t = " << t << " s is out of the finger's reach";
    throw TrajectoryError(m.str());
  }
  const Mat3 j = pose_jacobian(geometry_, k.q);
  const Eigen::PartialPivLU<Mat3> lu(j);
  if (!(std::abs(j.determinant()) > 1e-12)) {
    std::ostringstream m;
    m << name_ << ": singular pose Jacobian at t = " << t << " s (straight finger)";
    throw TrajectoryError(m.str());
  }
  k.qd = lu.solve(vd);
  k.qdd = lu.solve(vdd - pose_jacobian_rate_times(geometry_, k.q, k.qd));
  return k;
}

}  // namespace exo::traj
