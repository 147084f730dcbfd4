// The exact law's mirrored-knot path in integers (firmware/control/law.c, mirrored_knot):
// the table atan of a Q16 ratio (ctl_atan_q16) against atan, and the mirrored elbow of a
// knot with q2 in (-pi, 0) against the double formula q1' = q1 + 2 atan2(A2 sin q2,
// A1 + A2 cos q2), q2' = -q2, theta kept; above q2 = -0.4 rad (a straight finger's noise and
// the integral's shift) the elbow is the formula's odd series in integers, below it the table atan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

extern "C" {
#include "control/ctl_math.h"
#include "control/kinematics.h"
#include "control/law.h"
#include "exo_params.h"
}

namespace {

constexpr double kPi = 3.14159265358979323846;

double rad(ctl_angle_t a) { return a / (256.0 / (kPi / 2) * 65536.0); }
ctl_angle_t angle(double x) { return static_cast<ctl_angle_t>(std::lround(x * (256.0 / (kPi / 2) * 65536.0))); }
double wrapped(double a) { return std::remainder(a, 2 * kPi); }

TEST(AtanQ16, EveryRatioWithinItsBound) {
  double worst = 0;
  for (uint32_t r = 0; r < 65536; ++r) {
    const double err = std::fabs(rad(ctl_atan_q16(static_cast<uint16_t>(r))) - std::atan(r / 65536.0));
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst, 1.2e-5);  // the table's 1.2e-6 and the Q30 -> table angle constant's 1.2e-5 relative
  EXPECT_EQ(ctl_atan_q16(0), 0);
}

// ctl_law_exact with kv 1 on a knot (q1, q2, q3), q2 < 0: the mirrored target
void mirrored_target(double q1, double q2, double q3, ctl_law_out_t *out) {
  ctl_law_in_t in{};
  const double qk[3] = {q1, q2, q3};
  for (int i = 0; i < 3; ++i) in.knot[i] = in.q[i] = angle(qk[i]);
  const uint16_t keep[3] = {0, 0, 0};
  ctl_pose_fx_t y_now;
  ctl_fk_fx(in.knot, &y_now);
  in.keep = keep;
  in.knot_now = in.knot;
  in.y_now = &y_now;
  in.dead_beat = 1;
  ctl_law_exact(&in, out);
}

TEST(MirroredKnot, ElbowAgainstTheDoubleFormulaOverNegativeQ2) {
  const double a1 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0, a2 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_1;
  const double q1 = 0.3, q3 = 0.2;
  double worst = 0, worst_near = 0;  // all of (-pi, 0); q2 in (-2.5, 0)
  int checked = 0;
  for (int k = 1; k < 4000; ++k) {
    const double q2 = -kPi * k / 4000.0;
    ctl_law_out_t out;
    mirrored_target(q1, q2, q3, &out);
    const double q1m = q1 + 2.0 * std::atan2(a2 * std::sin(q2), a1 + a2 * std::cos(q2));
    ASSERT_EQ(out.y_next_valid, 0) << q2;  // the shortcut, no FK and no IK
    ASSERT_EQ(out.ik_fallback, 0) << q2;
    EXPECT_EQ(out.q_target[1], -angle(q2)) << q2;
    const double e1 = std::fabs(wrapped(rad(out.q_target[0]) - q1m));
    const double theta = rad(out.q_target[0]) + rad(out.q_target[1]) + rad(out.q_target[2]);
    EXPECT_NEAR(wrapped(theta - (q1 + q2 + q3)), 0.0, 1e-6) << q2;  // theta kept (integer sums)
    worst = std::max(worst, e1);
    if (q2 > -2.5) worst_near = std::max(worst_near, e1);
    ++checked;
  }
  // measured 9.6e-5 rad (8.1e-5 for q2 > -2.5): the Q16 ratio's rounding and its 15-bit
  // divisor A1 + A2 cos q2, small as q2 nears -pi (the float path it replaces, on Q15 sin and
  // cos: up to 1.4e-4)
  std::printf("mirrored q1: worst %.3g rad, %.3g rad for q2 > -2.5\n", worst, worst_near);
  EXPECT_LT(worst, 1.5e-4);
  EXPECT_LT(worst_near, 1.2e-4);
  EXPECT_EQ(checked, 3999);
}

TEST(MirroredKnot, NearAStraightFingerTheErrorIsSmall) {
  const double a1 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0, a2 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_1;
  for (double q2 : {-1e-4, -0.004, -0.05, -0.2, -0.5}) {
    ctl_law_out_t out;
    mirrored_target(0.3, q2, 0.2, &out);
    const double q1m = 0.3 + 2.0 * std::atan2(a2 * std::sin(q2), a1 + a2 * std::cos(q2));
    EXPECT_NEAR(rad(out.q_target[0]), q1m, 2e-5) << q2;  // the table atan at -0.5: 1.1e-5; the series above -0.4 rad
    EXPECT_GT(out.q_target[1], 0) << q2;
  }
}

// q2 in (-0.4, 0): the series, within 5e-6 |q2| plus a table step (9.4e-8 rad) of the formula
// (the table atan: 1.1e-5 rad near q2 = 0), and continuous with the table atan at its limit
TEST(MirroredKnot, SeriesAboveMinusFourTenthsWithin5e6OfQ2) {
  const double a1 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0, a2 = 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_1;
  const double step = kPi / 2 / (256.0 * 65536.0);
  double worst = 0, worst_small = 0;  // relative to |q2|; all of q2 > -0.02 in table steps
  int checked = 0;
  for (int k = 1; k < 40000; ++k) {
    const double q2 = rad(angle(-0.4 * k / 40000.0));
    ctl_law_out_t out;
    mirrored_target(0.3, q2, 0.2, &out);
    ASSERT_EQ(out.ik_fallback, 0) << q2;
    const double q1m = 0.3 + 2.0 * std::atan2(a2 * std::sin(q2), a1 + a2 * std::cos(q2));
    const double err = std::fabs(wrapped(rad(out.q_target[0]) - q1m));
    EXPECT_LT(err, 5e-6 * std::fabs(q2) + step) << q2;
    worst = std::max(worst, (err - step) / std::fabs(q2));
    if (q2 > -0.02) worst_small = std::max(worst_small, err);
    ++checked;
  }
  std::printf("mirrored q1, q2 in (-0.4, 0): worst %.3g |q2| + a step; above -0.02 rad %.3g rad (%.2f steps)\n",
              worst, worst_small, worst_small / step);
  EXPECT_EQ(checked, 39999);
  ctl_law_out_t inside, outside;  // the two forms at the limit agree within the table atan's error
  mirrored_target(0.3, -0.4 + 1e-7, 0.2, &inside);
  mirrored_target(0.3, -0.4 - 1e-7, 0.2, &outside);
  EXPECT_NEAR(rad(inside.q_target[0]), rad(outside.q_target[0]), 2e-5);
}

}  // namespace
