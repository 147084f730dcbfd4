// The controller's integral action (firmware/control/integral.c): it removes a steady joint
// error that a proportional law leaves, stays within its clamp, stops winding into a
// saturated chamber, and starts from zero again after a reset.
#include <gtest/gtest.h>

extern "C" {
#include "control/integral.h"
}

namespace {

// A static "plant" whose joint sits `bias` away from the angle the law aims at.
float settle(ctl_integral_t *it, float gain, float q_d, float bias, int ticks) {
  float q = 0.0f;
  for (int k = 0; k < ticks; ++k) {
    const float d[3] = {q_d, q_d, q_d};
    const float m[3] = {q, q, q};
    float aim[3];
    ctl_integral_step(it, gain, m, d, d, aim);
    q = aim[0] + bias;
  }
  return q;
}

}  // namespace

TEST(Integral, RemovesASteadyModelError) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  const float q = settle(&it, 0.05f, 0.5f, -0.1f, 400);
  EXPECT_NEAR(q, 0.5f, 1e-4f);
  EXPECT_NEAR(it.shift_rad[0], 0.1f, 1e-4f);
}

TEST(Integral, ZeroGainLeavesTheReferenceAlone) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  EXPECT_NEAR(settle(&it, 0.0f, 0.5f, -0.1f, 100), 0.4f, 1e-6f);
  EXPECT_EQ(it.shift_rad[0], 0.0f);
}

TEST(Integral, ShiftIsClampedAndResetClearsIt) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  settle(&it, 0.1f, 0.5f, -2.0f, 500);  // an error no shift can remove
  EXPECT_FLOAT_EQ(it.shift_rad[0], CTL_INTEGRAL_LIMIT_RAD);
  ctl_integral_reset(&it);
  EXPECT_EQ(it.shift_rad[0], 0.0f);
  EXPECT_EQ(it.sat[0], 0);
}

TEST(Integral, DoesNotWindIntoASaturatedChamber) {
  ctl_integral_t it;
  ctl_integral_reset(&it);
  const float p_cmd[3] = {100000.0f, 0.0f, 5000.0f};  // MCP at p_max, PIP at 0, DIP free
  ctl_integral_note_output(&it, p_cmd, 100000.0f);
  const float q_d[3] = {0.5f, 0.5f, 0.5f};
  const float below[3] = {0.4f, 0.6f, 0.4f};  // MCP wants more pressure, PIP less, DIP more
  float aim[3];
  ctl_integral_step(&it, 0.1f, below, q_d, q_d, aim);
  EXPECT_EQ(it.shift_rad[0], 0.0f);
  EXPECT_EQ(it.shift_rad[1], 0.0f);
  EXPECT_NEAR(it.shift_rad[2], 0.01f, 1e-6f);
  const float above[3] = {0.6f, 0.4f, 0.5f};  // away from the limits: integrates
  ctl_integral_step(&it, 0.1f, above, q_d, q_d, aim);
  EXPECT_NEAR(it.shift_rad[0], -0.01f, 1e-6f);
  EXPECT_NEAR(it.shift_rad[1], 0.01f, 1e-6f);
}
