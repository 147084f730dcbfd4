// The control kernels' C twins (firmware/control/ctl_kernels.c) on the host, where the
// assembly does not run (make control-kernels-check compares the two on simavr): ctl_angle
// is the float multiply and truncation it replaces, bit for bit, over the float bit
// patterns below 100 rad (every 61st, both signs) and the ends of its range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

extern "C" {
#include "control/ctl_math.h"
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

}  // namespace
