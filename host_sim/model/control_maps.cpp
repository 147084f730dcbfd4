// Writes the CSV behind `make control-maps`: det L_G h over the configuration space (paper
// Fig. A1), the pressures that hold each configuration (Figs. 5-7) and the pressures both laws
// ask for along the Section 5.3 trajectory (Fig. 9). Degrees and kPa only in these files.
//
// usage: control_maps OUT_DIR
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "exo_model.hpp"

using namespace exo::model;

namespace {

constexpr double kDeg = M_PI / 180.0;

void write_config_maps(const ExoModel& m, const std::string& dir) {
  std::ofstream out(dir + "/config_maps.csv");
  out << "q1_deg,q2_deg,q3_deg,det_lgh,p1_kpa,p2_kpa,p3_kpa\n";
  for (double q1 = 0.0; q1 <= 90.0 + 1e-9; q1 += 15.0)
    for (double q2 = 0.0; q2 <= 100.0 + 1e-9; q2 += 2.5)
      for (double q3 = 0.0; q3 <= 70.0 + 1e-9; q3 += 2.5) {
        const Eigen::Vector3d q(q1 * kDeg, q2 * kDeg, q3 * kDeg);
        const Eigen::Vector3d p = equilibrium_pressure(m, q, Eigen::Vector3d::Zero()) * 1e-3;
        out << q1 << ',' << q2 << ',' << q3 << ',' << det_lg_h(m, q) << ',' << p[0] << ',' << p[1]
            << ',' << p[2] << '\n';
      }
}

void write_trajectory(const ExoModel& m, const std::string& dir, double dt, double t_end) {
  std::ofstream out(dir + "/trajectory_pressures.csv");
  out << "t_s,q1_deg,q2_deg,q3_deg,exact_p1_kpa,exact_p2_kpa,exact_p3_kpa,paper_p1_kpa,paper_p2_kpa,"
         "paper_p3_kpa\n";
  for (double t = 0.0; t <= t_end + 1e-9; t += dt) {
    Eigen::Vector3d q;
    if (!ik(m, paper_trajectory_pose(t), q)) continue;
    LawInput in;
    in.q = q;
    in.y_d_now = paper_trajectory_pose(t);
    in.y_d_next = paper_trajectory_pose(t + dt);
    const Eigen::Vector3d pe = law_exact(m, in).p * 1e-3, pp = law_paper(m, in).p * 1e-3;
    out << t << ',' << q[0] / kDeg << ',' << q[1] / kDeg << ',' << q[2] / kDeg << ',' << pe[0] << ','
        << pe[1] << ',' << pe[2] << ',' << pp[0] << ',' << pp[1] << ',' << pp[2] << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: control_maps OUT_DIR\n";
    return 2;
  }
  try {
    const ExoModel m = ExoModel::from_params(exo::Params::load_default());
    write_config_maps(m, argv[1]);
    write_trajectory(m, argv[1], 0.004, 20.0);
  } catch (const std::exception& e) {
    std::cerr << "control_maps: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
