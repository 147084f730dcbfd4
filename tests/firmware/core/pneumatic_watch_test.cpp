// Leak / supply-loss supervision (firmware/core/pneumatic_watch.c): a fast pressure drop with
// the exhaust closed faults that chamber; the same drop with the exhaust open, or a slow one,
// does not.
#include <gtest/gtest.h>

extern "C" {
#include "core/pneumatic_watch.h"
}

namespace {

// Runs `ticks` ticks with chamber 1's pressure falling by `drop_pa_per_tick` from 30 kPa and
// its exhaust duty `exhaust`; returns the first fault and the tick it came on (or -1).
std::pair<uint8_t, int> run(float drop_pa_per_tick, uint16_t exhaust, int ticks) {
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w);
  for (int k = 0; k < ticks; ++k) {
    const float p[3] = {20000.0f, 30000.0f - drop_pa_per_tick * k, 5000.0f};
    const uint16_t ex[3] = {0, exhaust, 0};
    const uint8_t f = pneumatic_watch_step(&w, p, ex);
    if (f) return {f, k};
  }
  return {FAULT_NONE, -1};
}

}  // namespace

TEST(PneumaticWatch, FastDropWithTheExhaustClosedFaultsThatChamber) {
  const auto [fault, tick] = run(1000.0f, 0, 50);  // 200 kPa/s, a leak's rate at 30 kPa
  EXPECT_EQ(fault, FAULT_PNEUMATIC(1));
  EXPECT_LE(tick, int(PNEU_SETTLE_TICKS + PNEU_WINDOW_TICKS));
}

TEST(PneumaticWatch, ExhaustingOrSlowDriftIsNotAFault) {
  EXPECT_EQ(run(1000.0f, 5000, 200).first, FAULT_NONE);  // the exhaust valve is open
  EXPECT_EQ(run(100.0f, 0, 200).first, FAULT_NONE);      // 20 kPa/s: a chamber growing as it bends
}

TEST(PneumaticWatch, AnExhaustPulseRestartsTheSettling) {
  pneumatic_watch_t w;
  pneumatic_watch_reset(&w);
  for (int k = 0; k < 40; ++k) {
    const float p[3] = {0.0f, 30000.0f - 1000.0f * k, 0.0f};
    const uint16_t ex[3] = {0, uint16_t(k % 5 == 0 ? 3000 : 0), 0};  // exhaust every 5th tick
    EXPECT_EQ(pneumatic_watch_step(&w, p, ex), FAULT_NONE) << k;
  }
}
