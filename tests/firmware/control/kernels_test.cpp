// The control kernels' C twins (firmware/control/ctl_kernels.c) on the host, where the
// assembly does not run (make control-kernels-check compares the two on simavr): ctl_angle
// is the float multiply and truncation it replaces, bit for bit, over the float bit
// patterns below 100 rad (every 61st, both signs) and the ends of its range; ctl_torques_q30
// is Q30 clamped at CTL_TAU_FF_MAX_Q30, and flags a non-finite torque.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

extern "C" {
#include "control/ctl_math.h"
#include "control/model.h"
}

namespace {

float from_bits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// what ctl_angle computed before it became a kernel
ctl_angle_t float_angle(float x) {
  if (!(std::fabs(x) < 100.0f)) return 0;
  return static_cast<ctl_angle_t>(x * CTL_ANGLE_PER_RAD);
}

TEST(ControlKernels, AngleIsTheFloatProductTruncated) {
  uint64_t checked = 0, bad = 0;
  for (uint32_t b = 0; b < 0x42c80000u; b += 61) {
    for (uint32_t sign : {0u, 0x80000000u}) {
      const float x = from_bits(b | sign);
      ++checked;
      if (ctl_angle(x) != float_angle(x) && bad++ < 5)
        ADD_FAILURE() << "x bits " << std::hex << (b | sign) << ": " << std::dec << ctl_angle(x) << " vs "
                      << float_angle(x);
    }
  }
  EXPECT_EQ(bad, 0u) << "of " << checked;
}

TEST(ControlKernels, AngleIsZeroOutsideItsRangeAndForNaN) {
  for (float x : {100.0f, -100.0f, 1e30f, -1e30f, INFINITY, -INFINITY, NAN, 1e-10f, -1e-10f, 0.0f, -0.0f})
    EXPECT_EQ(ctl_angle(x), 0) << x;
  EXPECT_EQ(ctl_angle(99.99f), float_angle(99.99f));
  EXPECT_GT(ctl_angle(99.99f), 0);
  EXPECT_EQ(ctl_angle(-99.99f), -ctl_angle(99.99f));
  EXPECT_EQ(ctl_angle(1.5707963f), 256 * 65536 - 1);  // just below pi/2: a quarter turn of the table
}

TEST(ControlKernels, TorquesAreQ30ClampedAtTheFeedForwardLimit) {
  const float tau[3] = {1e-4f, -0.1f, 0.3f};
  int32_t q30[3];
  ASSERT_TRUE(ctl_torques_q30(tau, q30));
  EXPECT_EQ(q30[0], static_cast<int32_t>(1e-4f * 1073741824.0f));  // toward zero, as ctl_fixed
  EXPECT_EQ(q30[1], static_cast<int32_t>(-0.1f * 1073741824.0f));
  EXPECT_EQ(q30[2], CTL_TAU_FF_MAX_Q30);
  const float edge[3] = {0.25f, std::nextafter(0.25f, 0.0f), -1e30f};
  ASSERT_TRUE(ctl_torques_q30(edge, q30));
  EXPECT_EQ(q30[0], CTL_TAU_FF_MAX_Q30);
  EXPECT_EQ(q30[1], CTL_TAU_FF_MAX_Q30 - 16);  // the float below 0.25 is 0.25 - 2^-26: not clamped
  EXPECT_EQ(q30[2], -CTL_TAU_FF_MAX_Q30);
}

TEST(ControlKernels, TorquesFlagANonFiniteValue) {
  for (float bad : {NAN, INFINITY, -INFINITY}) {
    const float tau[3] = {0.01f, bad, 0.02f};
    int32_t q30[3];
    EXPECT_FALSE(ctl_torques_q30(tau, q30)) << bad;
    EXPECT_EQ(q30[1], 0) << bad;
    EXPECT_EQ(q30[2], static_cast<int32_t>(0.02f * 1073741824.0f)) << bad;
  }
}

}  // namespace
