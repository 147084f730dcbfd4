#include "trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include <unistd.h>

using exo::Params;
using exo::traj::Knot;
using exo::traj::Trajectory;
using exo::traj::TrajectoryError;
using exo::traj::Vec3;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Unique per process: ctest runs every test in its own process, in parallel with other suites.
std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "exo_traj_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

void expect_error_mentions(const std::string& path, const std::string& needle) {
  try {
    Trajectory::from_csv(path, Params::load_default());
    FAIL() << "expected TrajectoryError for " << path;
  } catch (const TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(PaperTrajectory, StartsWhereTheReferenceSheetSays) {
  const Trajectory tr = Trajectory::paper(Params::load_default());
  const Knot k = tr.at(0.0);
  // REFERENCE.md: q ~ (2.6, 33.2, 0.2) deg at t = 0 with l = (28, 19, 16) mm.
  EXPECT_NEAR(k.q[0] / kDeg, 2.6, 0.3);
  EXPECT_NEAR(k.q[1] / kDeg, 33.2, 0.3);
  EXPECT_NEAR(k.q[2] / kDeg, 0.2, 0.3);
  EXPECT_NEAR(k.pose[0], 0.09972, 1e-9);
  EXPECT_NEAR(k.pose[2], 36.0 * kDeg, 1e-12);
}

TEST(PaperTrajectory, StaysInsideTheJointRanges) {
  const Trajectory tr = Trajectory::paper(Params::load_default());
  for (double t = 0.0; t <= tr.duration(); t += 0.05) {
    const Knot k = tr.at(t);
    EXPECT_GE(k.q.minCoeff(), -0.5 * kDeg) << t;
    EXPECT_LE(k.q[0], 90.0 * kDeg) << t;
    EXPECT_LE(k.q[1], 100.0 * kDeg) << t;
    EXPECT_LE(k.q[2], 70.0 * kDeg) << t;
  }
}

TEST(PaperTrajectory, RatesAndAccelerationsMatchFiniteDifferences) {
  const Trajectory tr = Trajectory::paper(Params::load_default());
  const double h = 1e-5;
  for (double t : {0.5, 5.0, 10.0, 15.0, 19.0}) {
    const Knot a = tr.at(t - h), b = tr.at(t), c = tr.at(t + h);
    const Vec3 qd_fd = (c.q - a.q) / (2 * h);
    const Vec3 qdd_fd = (c.qd - a.qd) / (2 * h);
    EXPECT_LT((qd_fd - b.qd).norm(), 1e-6) << t;
    EXPECT_LT((qdd_fd - b.qdd).norm(), 1e-5) << t;
  }
}

TEST(PaperTrajectory, RejectsDurationsOutsideTheReachablePart) {
  EXPECT_THROW(Trajectory::paper(Params::load_default(), 0.0), TrajectoryError);
  EXPECT_THROW(Trajectory::paper(Params::load_default(), 40.0), TrajectoryError);
}

TEST(CsvTrajectory, JointTableIsInterpolatedSmoothly) {
  const std::string path = write_temp("q.csv",
      "t,q1_deg,q2_deg,q3_deg\n0,10,20,5\n1,20,30,10\n2,30,35,20\n3,35,40,25\n");
  const Trajectory tr = Trajectory::from_csv(path, Params::load_default());
  EXPECT_DOUBLE_EQ(tr.duration(), 3.0);
  EXPECT_NEAR(tr.at(1.0).q[0], 20 * kDeg, 1e-12);  // passes through the knots
  EXPECT_NEAR(tr.at(2.0).q[2], 20 * kDeg, 1e-12);
  // continuous first derivative across a knot
  EXPECT_NEAR(tr.at(1.0 - 1e-7).qd[0], tr.at(1.0 + 1e-7).qd[0], 1e-5);
  EXPECT_NEAR(tr.at(0.0).qdd[0], 0.0, 1e-9);  // natural end
}

TEST(CsvTrajectory, PoseTableGoesThroughInverseKinematics) {
  // sample the paper path and check the spline of the samples reproduces its joints
  const Params params = Params::load_default();
  const Trajectory paper = Trajectory::paper(params, 10.0);
  std::string text = "t,x_mm,y_mm,theta_deg\n";
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const Knot k = paper.at(t);
    char row[128];
    std::snprintf(row, sizeof row, "%.3f,%.9f,%.9f,%.9f\n", t, k.pose[0] * 1e3, k.pose[1] * 1e3,
                  k.pose[2] / kDeg);
    text += row;
  }
  const Trajectory tr = Trajectory::from_csv(write_temp("pose.csv", text), params);
  for (double t : {1.05, 4.95, 8.33}) {
    EXPECT_LT((tr.at(t).q - paper.at(t).q).norm(), 1e-4) << t;
    EXPECT_LT((tr.at(t).qd - paper.at(t).qd).norm(), 1e-3) << t;
  }
}

TEST(CsvTrajectory, BadInputNamesFileAndLine) {
  expect_error_mentions(write_temp("h.csv", "time,a,b,c\n0,1,2,3\n"), "h.csv:1");
  expect_error_mentions(write_temp("n.csv", "t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n1,2,x,4\n"),
                        "n.csv:3");
  expect_error_mentions(write_temp("c.csv", "t,q1_deg,q2_deg,q3_deg\n0,1,2\n"), "c.csv:2");
  expect_error_mentions(write_temp("m.csv", "t,q1_deg,q2_deg,q3_deg\n0,1,2,3\n0,1,2,3\n"),
                        "m.csv:3");
  expect_error_mentions(write_temp("r.csv", "t,x_mm,y_mm,theta_deg\n0,500,0,0\n1,500,0,0\n"),
                        "out of the finger's reach");
  expect_error_mentions(::testing::TempDir() + "missing.csv", "cannot open");
}
