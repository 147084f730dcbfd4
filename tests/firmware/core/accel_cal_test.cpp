// The accelerometer offset calibration of a slow flexion sweep (core/accel_cal.h) on synthetic
// IMUs: gravity seen from links that turn through the sweep, zero-g offsets at the datasheet's
// raw tolerance, datasheet noise, a residual gyro bias; the fit must find the offsets without
// being told any pose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

extern "C" {
#include "core/accel_cal.h"
#include "core/settings.h"
}

namespace {

constexpr double kG = 9.80665, kDeg = M_PI / 180.0, kDt = 0.005;
// A fusion whose gyro biases are all 0: the residual is in the synthetic gyro.
fusion_t no_bias() {
  fusion_t f;
  fusion_init(&f, float(0.005), 0.5f, 20.0f, 4);
  return f;
}
const fusion_t kNoBias = no_bias();

struct Sweep {
  double start[4] = {0.0, 0.0, 0.0, 0.0};      // link angles at the start, rad
  double turn[4] = {0.0, 0.7, 1.4, 1.9};       // how far each link flexes and comes back, rad
  double offset[4][2] = {{0.3, -0.2}, {0.49, -0.31}, {-0.42, 0.27}, {0.18, 0.78}};  // m/s^2
  double gyro_bias_residual = 2e-4;            // rad/s left by the boot calibration
  double seconds = 5.0;
  std::mt19937 rng{11};
  std::normal_distribution<double> noise{0.0, 400e-6 * kG * 10.0};  // 100 Hz bandwidth

  double angle(int i, double t) const {
    return start[i] + turn[i] * 0.5 * (1.0 - std::cos(2.0 * M_PI * t / seconds));
  }
  // Feeds the whole sweep; every link's accelerometer every tick unless `mask_every` > 1, or
  // the calibration's own choice (accel_cal_due) with 0, as the running loop reads them.
  void feed(accel_cal_t* c, int mask_every = 1) {
    const int n = int(seconds / kDt);
    for (int k = 1; k <= n; ++k) {
      const double t = k * kDt;
      fusion_imu_t in[4];
      float rate[4];
      for (int i = 0; i < 4; ++i) {
        const double phi = angle(i, t);
        rate[i] = float((phi - angle(i, t - kDt)) / kDt + gyro_bias_residual);
        // specific force of gravity in the link frame: the fusion's atan2(-f_x, -f_y) = phi
        in[i].accel_x = float(-kG * std::sin(phi) + offset[i][0] + noise(rng));
        in[i].accel_y = float(-kG * std::cos(phi) + offset[i][1] + noise(rng));
        in[i].gyro_z = rate[i];
      }
      const uint8_t mask = mask_every == 0   ? accel_cal_due(c)
                           : mask_every == 1 ? 0x0F
                                             : uint8_t(1u << (k % mask_every));
      accel_cal_add(c, in, float(kDt), mask);
    }
  }
};

// The angle error a residual offset d leaves at link angle phi, relative to the zero pose.
double angle_error_deg(const double d[2], double phi) {
  auto ang = [&](double p) {
    return std::atan2(kG * std::sin(p) - d[0], kG * std::cos(p) - d[1]) - p;
  };
  return (ang(phi) - ang(0.0)) / kDeg;
}

}  // namespace

TEST(AccelCal, SweepFindsTheOffsetsOfTheLinksThatTurned) {
  Sweep sweep;
  accel_cal_t c;
  accel_cal_begin(&c, &kNoBias);
  sweep.feed(&c, 4);  // one accelerometer a tick, as the running loop reads them
  for (int i = 1; i < 4; ++i) {
    float d[2];
    ASSERT_TRUE(accel_cal_offset(&c, uint8_t(i), d)) << i;
    const double left[2] = {sweep.offset[i][0] - d[0], sweep.offset[i][1] - d[1]};
    const double before = angle_error_deg(sweep.offset[i], sweep.turn[i]);
    const double after = angle_error_deg(left, sweep.turn[i]);
    EXPECT_GT(std::fabs(before), 0.5) << i;  // ~50 mg offsets: 0.6-5 deg uncalibrated
    EXPECT_LT(std::fabs(after), 0.1) << i;
  }
  float d[2] = {7.0f, 7.0f};
  EXPECT_FALSE(accel_cal_offset(&c, 0, d));  // the base IMU did not turn: not observable
  EXPECT_EQ(d[0], 7.0f);
}

TEST(AccelCal, DueTakesTheMovingLinksInTurn) {
  accel_cal_t c{};
  EXPECT_EQ(accel_cal_due(&c), 0);  // no sweep
  accel_cal_begin(&c, &kNoBias);
  fusion_imu_t in[4] = {};
  for (int tick = 0; tick < 7; ++tick) {
    const uint8_t due = accel_cal_due(&c);
    EXPECT_EQ(due, 1 << (1 + tick % 3)) << tick;  // 1, 2, 3, 1, ...: never the still hand
    accel_cal_add(&c, in, float(kDt), due);
  }
  EXPECT_EQ(c.link[0].n, 3);  // link 1
  EXPECT_EQ(c.link[2].n, 2);  // link 3
}

TEST(AccelCal, AClippedReadingIsNotASample) {
  // A reading at the end of the accelerometer's range would enter the fit as an offset of up
  // to 1 g: the due link skips it (its angle still follows the gyro).
  accel_cal_t c{};
  accel_cal_begin(&c, &kNoBias);
  fusion_imu_t in[4] = {};
  in[1].gyro_z = 1.0f;
  fusion_fx_imu_t fx[4];
  fusion_to_fixed(in, 0x0F, fx);
  fx[1].accel_clipped = 1;
  ASSERT_EQ(accel_cal_due(&c), 1 << 1);
  const int32_t psi = c.link[0].psi;
  accel_cal_add_fx(&c, fx, uint16_t(kDt * 1048576.0), 0x0F);
  EXPECT_EQ(c.link[0].n, 0);
  EXPECT_NE(c.link[0].psi, psi);  // the gyro angle moved on
  for (int tick = 0; tick < 2; ++tick) accel_cal_add_fx(&c, fx, uint16_t(kDt * 1048576.0), 0x0F);
  fx[1].accel_clipped = 0;
  ASSERT_EQ(accel_cal_due(&c), 1 << 1);
  accel_cal_add_fx(&c, fx, uint16_t(kDt * 1048576.0), 0x0F);
  EXPECT_EQ(c.link[0].n, 1);
}

TEST(AccelCal, SweepSampledInTurnFindsTheOffsets) {
  // The loop's sampling: one moving link a tick (each every third tick).
  Sweep sweep;
  accel_cal_t c;
  accel_cal_begin(&c, &kNoBias);
  sweep.feed(&c, 0);
  for (int i = 1; i < 4; ++i) {
    float d[2];
    ASSERT_TRUE(accel_cal_offset(&c, uint8_t(i), d)) << i;
    const double left[2] = {sweep.offset[i][0] - d[0], sweep.offset[i][1] - d[1]};
    EXPECT_LT(std::fabs(angle_error_deg(left, sweep.turn[i])), 0.1) << i;
  }
}

TEST(AccelCal, FinishIsAllOrNothing) {
  settings_t s;
  settings_defaults(&s);
  s.imu_accel_offset[1][0] = 0.1f;  // a previous calibration: the new fit adds to it
  const settings_t before = s;
  accel_cal_t c{};
  EXPECT_FALSE(accel_cal_finish(&c, &s));  // no sweep running

  Sweep small;
  small.turn[3] = 0.3;  // the distal link turned only 17 deg
  accel_cal_begin(&c, &kNoBias);
  small.feed(&c);
  EXPECT_FALSE(accel_cal_finish(&c, &s));
  EXPECT_EQ(0, std::memcmp(&s, &before, sizeof s));
  EXPECT_EQ(accel_cal_due(&c), 0);  // no sweep any more

  Sweep good;
  accel_cal_begin(&c, &kNoBias);
  good.feed(&c);
  ASSERT_TRUE(accel_cal_finish(&c, &s));
  EXPECT_EQ(s.revision, before.revision);  // the offsets are read live: no cached conversion to redo
  EXPECT_NEAR(s.imu_accel_offset[1][0], 0.1 + good.offset[1][0], 0.02);
  EXPECT_NEAR(s.imu_accel_offset[3][1], good.offset[3][1], 0.02);
  EXPECT_EQ(s.imu_accel_offset[0][0], 0.0f);  // the base IMU's is left alone
}
