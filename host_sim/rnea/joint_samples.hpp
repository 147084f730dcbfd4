// A joint-space trajectory from samples: CSV `t,q1_deg,q2_deg,q3_deg` (strictly increasing t),
// rates and accelerations by second-order finite differences on the (possibly uneven) grid:
// exact for quadratics, one-sided at the ends. The stand-in for host_sim/traj in refgen.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace exo::rnea {

struct JointSamples {
  Eigen::VectorXd t_s;          // count
  Eigen::MatrixXd q, qd, qdd;   // 3 x count, rad, rad/s, rad/s^2
};

// Throws CsvError (file:line:col) for a wrong header, bad numbers, fewer than 3 rows or a
// time that does not increase.
JointSamples read_joint_samples(const std::string& path);
// Finite-difference rates and accelerations of rows q (3 x count) over t.
void differentiate(const Eigen::VectorXd& t, const Eigen::MatrixXd& q, Eigen::MatrixXd& qd, Eigen::MatrixXd& qdd);

}  // namespace exo::rnea
