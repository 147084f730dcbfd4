// Knot CSV errors, and the soft digit's segment coordinates and virtual-work torques.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "knots_csv.hpp"
#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"

namespace exo::rnea {
namespace {

std::string error_of(const std::string& text, int columns) {
  try {
    read_csv(text, "k.csv", columns);
  } catch (const CsvError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RneaCsv, ReadsNumbersAfterAHeader) {
  const CsvTable t = read_csv("a, b\n1, 2.5\n\n-3,4e-3\n", "k.csv", 2);
  ASSERT_EQ(t.values.rows(), 2);
  EXPECT_EQ(t.header[1], "b");
  EXPECT_DOUBLE_EQ(t.values(0, 1), 2.5);
  EXPECT_DOUBLE_EQ(t.values(1, 1), 4e-3);
}

TEST(RneaCsv, ErrorsNameLineAndColumn) {
  EXPECT_EQ(error_of("", 2), "k.csv:1:1: empty file: expected a header row");
  EXPECT_EQ(error_of("a,b,c\n", 2), "k.csv:1:1: header has 3 columns, expected 2");
  EXPECT_EQ(error_of("a,b\n1,2\n1,x2\n", 2), "k.csv:3:3: column 2 ('b'): expected a finite number, got 'x2'");
  EXPECT_EQ(error_of("a,b\n1,nan\n", 2), "k.csv:2:3: column 2 ('b'): expected a finite number, got 'nan'");
  EXPECT_EQ(error_of("a,b\n1,\n", 2), "k.csv:2:3: column 2 ('b'): expected a finite number, got ''");
  EXPECT_EQ(error_of("a,b\n1,2,3\n", 2), "k.csv:2:5: too many columns: expected 2");
  EXPECT_EQ(error_of("a,b\n1\n", 2), "k.csv:2:2: too few columns: 1 of 2");
}

TEST(RneaCsv, FailedWriteLeavesTheOldFile) {
  const std::string path = ::testing::TempDir() + "/rnea_csv_keep.csv";
  write_csv_file(path, {"x"}, Eigen::MatrixXd::Constant(1, 1, 7.0));
  EXPECT_THROW(write_csv_file("/nonexistent-dir/out.csv", {"x"}, Eigen::MatrixXd::Zero(1, 1)), CsvError);
  const CsvTable t = read_csv_file(path, 1);
  EXPECT_DOUBLE_EQ(t.values(0, 0), 7.0);
  std::remove(path.c_str());
}

SoftDigitParams params() { return SoftDigitParams::from(exo::Params::load_default()); }

TEST(RneaSoftDigit, ChainHasMicroJointsPerSegment) {
  const Model m = soft_digit_model(params(), {4, 5, 6});
  EXPECT_EQ(m.nv(), 15);
  EXPECT_TRUE(m.is_planar());
  EXPECT_EQ(m.joint_names()[4], "seg2_j0");
  EXPECT_EQ(split_evenly(32), (SegmentSplit{11, 11, 10}));
  EXPECT_THROW(split_evenly(2), ModelError);
}

TEST(RneaSoftDigit, BendingIsSharedAndTorquesAreVirtualWork) {
  const SegmentSplit split{3, 4, 5};
  const Eigen::VectorXd micro = micro_from_segments(Eigen::Vector3d(0.6, 0.8, 1.0), split);
  EXPECT_DOUBLE_EQ(micro[0], 0.2);
  EXPECT_DOUBLE_EQ(micro[3], 0.2);
  EXPECT_DOUBLE_EQ(micro[11], 0.2);
  Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(12, 1.0, 12.0);
  const Eigen::Vector3d Q = segment_torques(tau, split);
  EXPECT_DOUBLE_EQ(Q[0], (1 + 2 + 3) / 3.0);
  EXPECT_DOUBLE_EQ(Q[2], (8 + 9 + 10 + 11 + 12) / 5.0);
  // Power is the same in either coordinate set: Q . qd_s = tau . qd_micro.
  const Eigen::Vector3d qd_s(0.3, -0.2, 0.5);
  EXPECT_NEAR(Q.dot(qd_s), tau.dot(micro_from_segments(qd_s, split)), 1e-14);
}

TEST(RneaSoftDigit, SegmentTorquesConvergeAsTheChainIsRefined) {
  // Static hold against gravity at a bent pose: refining m changes Q only at O(1/m).
  const Eigen::Vector3d q_s(0.5, 0.7, 0.3);
  Eigen::Vector3d last;
  double last_change = 1e9;
  for (int m : {4, 16, 64}) {
    Model model = soft_digit_model(params(), {m, m, m});
    Data data(model);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
    const Eigen::Vector3d Q =
        segment_torques(rnea(model, data, micro_from_segments(q_s, {m, m, m}), zero, zero), {m, m, m});
    EXPECT_LT(Q[0], 0.0);  // palm down, gravity (-y) pulls into flexion: holding takes extension
    if (m > 4) {
      const double change = (Q - last).norm();
      EXPECT_LT(change, 0.5 * last_change + 1e-12);
      EXPECT_LT(change, 0.05 * Q.norm());
      last_change = change;
    }
    last = Q;
  }
}

}  // namespace
}  // namespace exo::rnea
