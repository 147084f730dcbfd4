// Leak / supply-loss supervision (firmware/core/pneumatic_watch.c): a fast pressure drop with
// the exhaust closed faults that chamber; the same drop with the exhaust open, or a slow one,
// or one that only the chamber's growth with bending explains, does not.
#include <gtest/gtest.h>

#include <cmath>

extern "C" {
#include "core/pneumatic_watch.h"
#include "exo_params.h"
}

namespace {

constexpr uint16_t kHz = 200;  // the loop rate of these ticks
constexpr float kStraight[3] = {0.0f, 0.0f, 0.0f};
constexpr double kAtm = EXO_PNEUMATICS_ATMOSPHERE_PA;
constexpr double kV0 = EXO_PNEUMATICS_CHAMBER_VOLUME_M3_1, kVq = EXO_PNEUMATICS_CHAMBER_VOLUME_PER_RAD_M3_1;

// PIP (chamber 1) flexing from 0.3 rad at `rate_rad_per_tick` with its valves closed, its air
// falling by `leak` of itself per tick: the pressure the sensor reads each tick.
float bent_pressure(int k, double rate_rad_per_tick, double leak, float* q1) {
  const double q = 0.3 + rate_rad_per_tick * k;
  const double air = (30000.0 + kAtm) * (kV0 + kVq * 0.3) * std::pow(1.0 - leak, k);
  *q1 = float(q);
  return float(air / (kV0 + kVq * q) - kAtm);
}

uint8_t run_bending(double rate_rad_per_tick, double leak, int ticks) {
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w, kHz);
  for (int k = 0; k < ticks; ++k) {
    float q[3] = {0.0f, 0.0f, 0.0f};
    const float p[3] = {20000.0f, bent_pressure(k, rate_rad_per_tick, leak, &q[1]), 5000.0f};
    const uint16_t ex[3] = {0, 0, 0};
    const uint8_t f = pneumatic_watch_step(&w, p, q, ex);
    if (f) return f;
  }
  return FAULT_NONE;
}

// Runs `ticks` ticks with chamber 1's pressure falling by `drop_pa_per_tick` from 30 kPa and
// its exhaust duty `exhaust`; returns the first fault and the tick it came on (or -1).
std::pair<uint8_t, int> run(float drop_pa_per_tick, uint16_t exhaust, int ticks, uint16_t hz = kHz) {
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w, hz);
  for (int k = 0; k < ticks; ++k) {
    const float p[3] = {20000.0f, 30000.0f - drop_pa_per_tick * k, 5000.0f};
    const uint16_t ex[3] = {0, exhaust, 0};
    const uint8_t f = pneumatic_watch_step(&w, p, kStraight, ex);
    if (f) return {f, k};
  }
  return {FAULT_NONE, -1};
}

}  // namespace

TEST(PneumaticWatch, FastDropWithTheExhaustClosedFaultsThatChamber) {
  const auto [fault, tick] = run(1000.0f, 0, 50);  // 200 kPa/s, a leak's rate at 30 kPa
  EXPECT_EQ(fault, FAULT_PNEUMATIC(1));
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w, kHz);
  EXPECT_LE(tick, int(w.settle_ticks + w.window_ticks));
}

// The watch's times and limit are the parameter file's seconds and pascals per second, so a
// faster or slower loop faults the same leak after the same time, and a drift below the limit
// at none of them.
TEST(PneumaticWatch, TheLimitsAreTimesNotTicks) {
  for (uint16_t hz : {100, 200, 250}) {
    pneumatic_watch_t w;
    pneumatic_watch_reset(&w, hz);
    EXPECT_NEAR(w.window_ticks / double(hz), EXO_LOOP_LEAK_WINDOW_S, 0.5 / hz) << hz;
    const float leak = 200000.0f / hz, drift = 0.5f * EXO_LOOP_LEAK_DROP_LIMIT_PA_PER_S / hz;  // Pa a tick
    const auto [fault, tick] = run(leak, 0, 5 * hz / 10, hz);
    EXPECT_EQ(fault, FAULT_PNEUMATIC(1)) << hz;
    EXPECT_LE(tick / double(hz), EXO_LOOP_LEAK_SETTLE_S + EXO_LOOP_LEAK_WINDOW_S + 1.0 / hz) << hz;
    EXPECT_EQ(run(drift, 0, hz, hz).first, FAULT_NONE) << hz;
  }
}

TEST(PneumaticWatch, ExhaustingOrSlowDriftIsNotAFault) {
  EXPECT_EQ(run(1000.0f, 5000, 200).first, FAULT_NONE);  // the exhaust valve is open
  EXPECT_EQ(run(100.0f, 0, 200).first, FAULT_NONE);      // 20 kPa/s: a chamber growing as it bends
}

TEST(PneumaticWatch, AnExhaustPulseRestartsTheSettling) {
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w, kHz);
  for (int k = 0; k < 40; ++k) {
    const float p[3] = {0.0f, 30000.0f - 1000.0f * k, 0.0f};
    const uint16_t ex[3] = {0, uint16_t(k % 5 == 0 ? 3000 : 0), 0};  // exhaust every 5th tick
    EXPECT_EQ(pneumatic_watch_step(&w, p, kStraight, ex), FAULT_NONE) << k;
  }
}

TEST(PneumaticWatch, APressureFallThatTheJointsBendingExplainsIsNotALeak) {
  // 0.035 rad a tick (400 deg/s, a pulse's jerk): the pressure falls ~6 kPa in a window, three
  // times what the watch allows, and all of it is the chamber growing
  float q1;
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w, kHz);
  EXPECT_GT(bent_pressure(0, 0.035, 0.0, &q1) - bent_pressure(w.window_ticks, 0.035, 0.0, &q1),
            3.0f * w.drop_limit_pa);
  EXPECT_EQ(run_bending(0.035, 0.0, 20), FAULT_NONE);
  EXPECT_EQ(run_bending(0.035, 0.02, 20), FAULT_PNEUMATIC(1));  // the same bend with a leak
  EXPECT_EQ(run_bending(0.0, 0.02, 20), FAULT_PNEUMATIC(1));    // and the leak alone
}
