// build/host/refgen: trajectory -> reference file (the CSV that pc_bridge `exo stream` sends
// and host_sim reads; format in pc_bridge/reffile.py): per knot t_s, q_d, qd_d, qdd_d and
// tau_ff for the three soft segments.
//
// tau_ff is the torque the segments must add for the motion (inertia and gravity of the
// exo-digit and the finger, docs/control.md): the RNEA over the n-DOF soft chain
// (soft_digit.hpp), each segment bent as its finger joint (micro angle q_s / m), reduced to
// the segments by virtual work, Q_s = sum_j tau_j d(theta_j)/d(q_s) = sum over s of tau_j / m.
//
// Input: host_sim/traj's trajectories (the paper's Section 5.3 path through the IK, or a pose
// or joint CSV by cubic splines), sampled at --rate.
#include <iostream>
#include <string>

#include "cli_args.hpp"
#include "knots_csv.hpp"
#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"
#include "trajectory.hpp"

namespace {

using namespace exo::rnea;

const char* kUsage =
    "usage: refgen --out ref.csv [--traj paper|FILE.csv] [--rate HZ] [--duration S] [--micro M]\n"
    "              [--algo planar|batch|serial|scan] [--threads N] [--gravity gx,gy,gz]\n"
    "  --traj: the paper's Section 5.3 trajectory (default) or a CSV t,x_mm,y_mm,theta_deg or\n"
    "  t,q1_deg,q2_deg,q3_deg (host_sim/traj). --rate: knots per second (default 200);\n"
    "  --duration: seconds (default the trajectory's). --micro: micro joints per soft segment\n"
    "  (default rnea.micro_joints_per_segment in params/exo_digit.toml). Output (SI): t_s,\n"
    "  q1..3_rad, qd1..3_rad_s, qdd1..3_rad_s2, tau1..3_nm.\n";

struct Options {
  std::string traj = "paper", out, algo = "planar";
  double rate_hz = 200.0, duration_s = 0.0;
  int micro = 0, threads = 1;
  Eigen::Vector3d gravity{0.0, -9.81, 0.0};
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) throw UsageError("missing value after " + flag);
    const std::string v = argv[++i];
    if (flag == "--traj") o.traj = v;
    else if (flag == "--out") o.out = v;
    else if (flag == "--rate") o.rate_hz = parse_positive(flag, v);
    else if (flag == "--duration") o.duration_s = parse_positive(flag, v);
    else if (flag == "--micro") o.micro = static_cast<int>(parse_int(flag, v, 1, 100000));
    else if (flag == "--algo") o.algo = v;
    else if (flag == "--threads") o.threads = static_cast<int>(parse_int(flag, v, 1, 1024));
    else if (flag == "--gravity") o.gravity = parse_gravity(v);
    else throw UsageError("unknown option " + flag);
  }
  if (o.out.empty()) throw UsageError("--out is required");
  algo_from_name(o.algo);
  return o;
}

void run(const Options& o) {
  const exo::Params params = exo::Params::load_default();
  const exo::traj::Trajectory tr = exo::traj::Trajectory::load(o.traj, params);
  const int m = o.micro > 0 ? o.micro : static_cast<int>(params.scalar("rnea.micro_joints_per_segment"));
  const SegmentSplit split{m, m, m};
  Model model = soft_digit_model(SoftDigitParams::from(params), split);
  model.gravity = o.gravity;
  const double duration = o.duration_s > 0 ? std::min(o.duration_s, tr.duration()) : tr.duration();
  const Eigen::Index count = static_cast<Eigen::Index>(duration * o.rate_hz + 1e-9) + 1;
  Eigen::MatrixXd rows(count, 13), Q(model.nv(), count), V(model.nv(), count), A(model.nv(), count), tau;
  for (Eigen::Index k = 0; k < count; ++k) {
    const exo::traj::Knot knot = tr.at(static_cast<double>(k) / o.rate_hz);
    rows(k, 0) = knot.t_s;
    rows.block<1, 3>(k, 1) = knot.q.transpose();
    rows.block<1, 3>(k, 4) = knot.qd.transpose();
    rows.block<1, 3>(k, 7) = knot.qdd.transpose();
    Q.col(k) = micro_from_segments(knot.q, split);
    V.col(k) = micro_from_segments(knot.qd, split);
    A.col(k) = micro_from_segments(knot.qdd, split);
  }
  rnea_knots(model, algo_from_name(o.algo), Q, V, A, tau, o.threads);
  for (Eigen::Index k = 0; k < count; ++k) rows.block<1, 3>(k, 10) = segment_torques(tau.col(k), split).transpose();
  write_csv_file(o.out,
                 {"t_s", "q1_rad", "q2_rad", "q3_rad", "qd1_rad_s", "qd2_rad_s", "qd3_rad_s", "qdd1_rad_s2",
                  "qdd2_rad_s2", "qdd3_rad_s2", "tau1_nm", "tau2_nm", "tau3_nm"},
                 rows);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "refgen: error: " << e.what() << "\n" << kUsage;
    return 2;
  }
  try {
    run(o);
  } catch (const std::exception& e) {
    std::cerr << "refgen: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
