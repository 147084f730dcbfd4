#include "joint_samples.hpp"

#include <cmath>

#include "knots_csv.hpp"

namespace exo::rnea {

JointSamples read_joint_samples(const std::string& path) {
  const CsvTable table = read_csv_file(path, 4);
  const std::vector<std::string> want{"t", "q1_deg", "q2_deg", "q3_deg"};
  for (int c = 0; c < 4; ++c)
    if (table.header[c] != want[c] && !(c == 0 && table.header[c] == "t_s"))
      throw CsvError(path + ":1:1: expected the header t,q1_deg,q2_deg,q3_deg, got column " + std::to_string(c + 1) +
                     " '" + table.header[c] + "'");
  const Eigen::Index count = table.values.rows();
  if (count < 3) throw CsvError(path + ": need at least 3 samples for the finite differences, got " + std::to_string(count));
  JointSamples s;
  s.t_s = table.values.col(0);
  for (Eigen::Index k = 1; k < count; ++k)
    if (!(s.t_s[k] > s.t_s[k - 1]))
      throw CsvError(path + ":" + std::to_string(k + 2) + ":1: time " + std::to_string(s.t_s[k]) + " does not increase");
  s.q = table.values.rightCols(3).transpose() * (M_PI / 180.0);
  differentiate(s.t_s, s.q, s.qd, s.qdd);
  return s;
}

void differentiate(const Eigen::VectorXd& t, const Eigen::MatrixXd& q, Eigen::MatrixXd& qd, Eigen::MatrixXd& qdd) {
  const Eigen::Index count = t.size();
  qd.resize(q.rows(), count);
  qdd.resize(q.rows(), count);
  for (Eigen::Index k = 0; k < count; ++k) {
    // Three samples around k (shifted inwards at the ends), the parabola through them.
    const Eigen::Index m = std::min<Eigen::Index>(std::max<Eigen::Index>(k, 1), count - 2);
    const double h1 = t[m] - t[m - 1], h2 = t[m + 1] - t[m];
    const Eigen::VectorXd f0 = q.col(m - 1), f1 = q.col(m), f2 = q.col(m + 1);
    const Eigen::VectorXd second = 2.0 * (h2 * f0 - (h1 + h2) * f1 + h1 * f2) / (h1 * h2 * (h1 + h2));
    const Eigen::VectorXd first_at_m = (-h2 / (h1 * (h1 + h2))) * f0 + ((h2 - h1) / (h1 * h2)) * f1 +
                                       (h1 / (h2 * (h1 + h2))) * f2;
    qd.col(k) = first_at_m + second * (t[k] - t[m]);  // the parabola's slope at t_k
    qdd.col(k) = second;
  }
}

}  // namespace exo::rnea
