// The controller's integral action (firmware/control/integral.c): it removes a steady joint
// error that a proportional law leaves, stays within its clamp, stops winding into a
// saturated chamber, and starts from zero again after a reset.
#include <gtest/gtest.h>

extern "C" {
#include "control/integral.h"
}

namespace {

// A static "plant" whose joint sits `bias` away from the angle the law aims at.
double rad(ctl_angle_t a) { return a / static_cast<double>(CTL_ANGLE_PER_RAD); }

float settle(ctl_integral_t *it, float gain, float q_d, float bias, int ticks) {
  ctl_angle_t q = 0;
  const ctl_angle_t d[3] = {ctl_angle(q_d), ctl_angle(q_d), ctl_angle(q_d)};
  for (int k = 0; k < ticks; ++k) {
    const ctl_angle_t m[3] = {q, q, q};
    ctl_angle_t aim[3];
    ctl_integral_step(it, ctl_integral_gain_q16(gain), m, d, d, aim);
    q = aim[0] + ctl_angle(bias);
  }
  return static_cast<float>(rad(q));
}

void step(ctl_integral_t *it, float gain, const float q[3], const float q_d[3]) {
  ctl_angle_t a[3], d[3], aim[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = ctl_angle(q[i]);
    d[i] = ctl_angle(q_d[i]);
  }
  ctl_integral_step(it, ctl_integral_gain_q16(gain), a, d, d, aim);
}

}  // namespace

TEST(Integral, RemovesASteadyModelError) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  const float q = settle(&it, 0.05f, 0.5f, -0.1f, 400);
  EXPECT_NEAR(q, 0.5f, 1e-4f);
  EXPECT_NEAR(rad(it.shift[0]), 0.1, 1e-4);
}

TEST(Integral, ZeroGainLeavesTheReferenceAlone) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  EXPECT_NEAR(settle(&it, 0.0f, 0.5f, -0.1f, 100), 0.4f, 1e-6f);
  EXPECT_EQ(it.shift[0], 0);
}

TEST(Integral, ShiftIsClampedAndResetClearsIt) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  settle(&it, 0.1f, 0.5f, -2.0f, 500);  // an error no shift can remove
  EXPECT_NEAR(rad(it.shift[0]), CTL_INTEGRAL_LIMIT_RAD, 1e-6);
  ctl_integral_reset(&it);
  EXPECT_EQ(it.shift[0], 0);
  EXPECT_EQ(it.sat[0], 0);
}

TEST(Integral, DoesNotWindIntoASaturatedChamber) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  const int32_t p_max_q9 = 100000 << 9;
  const int32_t p_cmd_q9[3] = {p_max_q9, 0, 5000 << 9};  // MCP at p_max, PIP at 0, DIP free
  ctl_integral_note_output(&it, p_cmd_q9, p_max_q9);
  const float q_d[3] = {0.5f, 0.5f, 0.5f};
  const float below[3] = {0.4f, 0.6f, 0.4f};  // MCP wants more pressure, PIP less, DIP more
  step(&it, 0.1f, below, q_d);
  EXPECT_EQ(it.shift[0], 0);
  EXPECT_EQ(it.shift[1], 0);
  EXPECT_NEAR(rad(it.shift[2]), 0.01, 1e-6);
  const float above[3] = {0.6f, 0.4f, 0.5f};  // away from the limits: integrates
  step(&it, 0.1f, above, q_d);
  EXPECT_NEAR(rad(it.shift[0]), -0.01, 1e-6);
  EXPECT_NEAR(rad(it.shift[1]), 0.01, 1e-6);
}

// The shift never takes the knot below q2 = 0 (the exact law's mirrored elbow would turn the
// push around); a stream knot already below 0 is not pushed further down, only back up.
TEST(Integral, ShiftedKnotStaysOnTheFingersBranch) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  const ctl_angle_t straight[3] = {0, 0, 0}, bent[3] = {ctl_angle(0.2f), ctl_angle(0.35f), ctl_angle(0.1f)};
  ctl_angle_t aim[3];
  for (int k = 0; k < 200; ++k) {  // a finger held bent at a straight knot
    ctl_integral_step(&it, ctl_integral_gain_q16(0.03f), bent, straight, straight, aim);
    ctl_integral_keep_on_branch(&it, straight, aim);
    ASSERT_GE(aim[1], 0) << k;
    ASSERT_EQ(aim[1], ctl_angle_add(straight[1], it.shift[1])) << k;  // the shift is what was cut back
  }
  EXPECT_EQ(it.shift[1], 0);
  EXPECT_LT(rad(it.shift[0]), -0.1);  // MCP and DIP integrate as before
  EXPECT_LT(rad(it.shift[2]), -0.05);
  const ctl_angle_t below[3] = {0, ctl_angle(-0.05f), 0};
  aim[1] = ctl_angle(-0.08f);
  it.shift[1] = ctl_angle(-0.03f);
  ctl_integral_keep_on_branch(&it, below, aim);
  EXPECT_EQ(aim[1], below[1]);
  EXPECT_EQ(it.shift[1], 0);
  aim[1] = ctl_angle(-0.01f);  // above the stream's knot: left alone
  it.shift[1] = ctl_angle(0.04f);
  ctl_integral_keep_on_branch(&it, below, aim);
  EXPECT_EQ(aim[1], ctl_angle(-0.01f));
  EXPECT_EQ(it.shift[1], ctl_angle(0.04f));
}
