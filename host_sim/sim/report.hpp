// What a run leaves behind: RMSE over the trajectory, telemetry.csv, summary.json, and the
// table printed beside the paper's experiments 1 and 2 (REFERENCE.md, Alam et al. 2023 Sec. 5.3).
#pragma once

#include <ostream>
#include <string>

#include "session.hpp"

namespace exo::sim {

struct Rmse {
  Eigen::Vector3d joint_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate_deg = Eigen::Vector3d::Zero();  // the firmware's q against the world's
  double tip_x_mm = 0.0, tip_y_mm = 0.0, theta_deg = 0.0;
  int samples = 0;
};

// Over telemetry rows in RUN whose knot lies on the trajectory (the lead-in excluded).
Rmse compute_rmse(const RunResult& r);
void write_telemetry_csv(const RunResult& r, const std::string& path);
void write_summary_json(const RunResult& r, const Rmse& e, const std::string& path);
void print_table(const RunResult& r, const Rmse& e, std::ostream& out);

}  // namespace exo::sim
