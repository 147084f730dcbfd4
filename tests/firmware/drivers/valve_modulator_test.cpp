// The valve modulator (drivers/valve_modulator.h): dead-time compensation, sub-quantum carry-over,
// one decision per PWM period at its last tick, and, through drivers/valves.h, mutual exclusion
// and the safe state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "bench_fixture.hpp"

extern "C" {
#include "drivers/valve_modulator.h"
#include "drivers/valves.h"
#include "exo_params.h"
#include "hal/sim/sim_backend.h"
}

namespace {

constexpr uint16_t units(uint32_t us) { return uint16_t(us / VALVE_MOD_UNIT_US); }

// 25 Hz PWM, 200 Hz ticks, the defaults' valve: 6 ms pull-in, 4 ms drop-out.
valve_mod_config_t config() {
  valve_mod_config_t c{};
  c.period = units(40000);
  c.tick = units(5000);
  c.pull_in = units(6000);
  c.drop_out = units(4000);
  c.min_open = units(4000);
  c.fire_at = units(2000);
  return c;
}

struct Write {
  int tick;
  int chamber;
  int duty;
};

// Runs `ticks` ticks of a constant demand (Q15) on chamber 0; phase from tick 0 at phase 0.
std::vector<Write> run(valve_mod_t* m, int16_t demand, int ticks, int first_tick = 0) {
  std::vector<Write> w;
  for (int k = first_tick; k < first_tick + ticks; ++k) {
    const int16_t d[3] = {demand, 0, 0};
    int16_t duty[3];
    valve_mod_step(m, d, uint32_t(k % 8) * 5000u, HAL_PWM_DUTY_FULL, duty);
    if (duty[0] != VALVE_MOD_KEEP) w.push_back({k, 0, duty[0]});
  }
  return w;
}

int16_t q15(double fraction) { return int16_t(fraction * 32768.0); }

}  // namespace

TEST(ValveModulator, CoilTimeCompensatesPullInAndDropOut) {
  valve_mod_config_t c = config();
  EXPECT_EQ(valve_mod_coil(&c, 0), 0u);
  EXPECT_EQ(valve_mod_coil(&c, units(4000)), units(6000));   // the shortest opening: coil to pull-in
  EXPECT_EQ(valve_mod_coil(&c, units(10000)), units(12000));  // open = coil - 6 ms + 4 ms
  c.pull_in = c.drop_out = units(5000);
  EXPECT_EQ(valve_mod_coil(&c, units(10000)), units(10000));
}

// Half the period owed -> one pulse whose coil time opens the valve for 20 ms: 22 ms = 55 %.
TEST(ValveModulator, DemandBecomesTheCoilTimeOfItsOpening) {
  valve_mod_t m;
  const valve_mod_config_t c = config();
  valve_mod_init(&m, &c);
  const std::vector<Write> w = run(&m, q15(0.5), 8);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].tick, 7);  // the last tick before the next period
  EXPECT_NEAR(w[0].duty, 5500, 10);  // 0.1 %: Q15 and 8 us rounding (5000 uncompensated)
}

// 2 % of the time asked for (0.8 ms a period, a fifth of the smallest opening): with the
// deadband or a proportional duty nothing would open; with carry-over a 4 ms opening (6 ms coil)
// fires about every fifth period and 100 periods deliver what was asked within one pulse.
TEST(ValveModulator, SubQuantumDemandIsCarriedOver) {
  valve_mod_t m;
  const valve_mod_config_t c = config();
  valve_mod_init(&m, &c);
  const std::vector<Write> w = run(&m, q15(0.02), 800);
  int pulses = 0;
  for (const Write& x : w) {
    if (x.duty == 0) continue;
    EXPECT_EQ(x.duty, 1500) << "tick " << x.tick;  // 6 ms of 40 ms
    EXPECT_EQ(x.tick % 8, 7);
    ++pulses;
  }
  const double asked_us = 0.02 * 800 * 5000;  // 80 ms
  EXPECT_NEAR(pulses * 4000.0, asked_us, 4000.0);
}

// Exhaust demands give negative duties, inflate positive; the running pulse is written off
// (0) once it is over, and nothing else is written between decisions.
TEST(ValveModulator, OneDecisionPerPeriodAndThePulseEndsWrittenOff) {
  valve_mod_t m;
  const valve_mod_config_t c = config();
  valve_mod_init(&m, &c);
  const std::vector<Write> w = run(&m, q15(-0.25), 24);
  // decisions at ticks 7, 15, 23 (10 ms open -> 12 ms coil); the pulse of period 1 ends at
  // 12 ms: written off at the tick at 15 ms (tick 11), the same in period 2 (tick 19)
  std::vector<int> ticks;
  for (const Write& x : w) ticks.push_back(x.tick);
  EXPECT_EQ(ticks, (std::vector<int>{7, 11, 15, 19, 23}));
  EXPECT_NEAR(w[0].duty, -3000, 10);
  EXPECT_EQ(w[1].duty, 0);
}

// A decision missed (a late tick) leaves that period without a pulse rather than repeating one.
TEST(ValveModulator, AMissedDecisionDoesNotRepeatThePulse) {
  valve_mod_t m;
  const valve_mod_config_t c = config();
  valve_mod_init(&m, &c);
  run(&m, q15(0.25), 8);                   // pulse planned for period 1
  const int16_t d[3] = {q15(0.25), 0, 0};
  int16_t duty[3];
  const uint32_t phases[] = {0, 5000, 10000, 15000, 20000, 25000, 30000};
  for (uint32_t p : phases) valve_mod_step(&m, d, p, HAL_PWM_DUTY_FULL, duty);
  // phase 0 of period 2 without a decision at 35 ms: the live pulse was written off at 15 ms
  valve_mod_step(&m, d, 1000, HAL_PWM_DUTY_FULL, duty);
  EXPECT_EQ(m.ch[0].live, 0);
  for (int16_t x : duty) EXPECT_EQ(x, VALVE_MOD_KEEP);  // nothing running, nothing to write
}

class ValveDrive : public BenchTest {
 protected:
  void SetUp() override {
    BenchTest::SetUp();
    hal_tick_start(200);
  }
};

// Through valves_modulate on hal/sim: a demand that swings between inflate and exhaust never
// leaves both valves of a chamber with a non-zero duty, and valves_safe still closes every
// inflate valve and opens every exhaust valve at once, forgetting what was owed.
// A demand in [-1, 1] as valves_modulate takes it, Q15.
static int16_t q15(float d) { return (int16_t)std::lround(d * 32767.0f); }

TEST_F(ValveDrive, NeverInflateAndExhaustTogetherAndSafeStateAtOnce) {
  valves_init(25);
  const valves_shape_t shape = {0.02f, 0.05f, 1.0f};
  for (int k = 0; k < 400; ++k) {
    const float s = (k / 3) % 2 ? -1.0f : 1.0f;
    const int16_t demand[3] = {q15(0.6f * s), q15(-0.3f * s), q15(0.05f * s)};
    valves_modulate(demand, &shape, 200);
    uint16_t duty[6];
    valves_get(duty);
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(duty[c] == 0 || duty[3 + c] == 0) << "tick " << k;
    hal_tick_wait();
  }
  const int16_t inflate[3] = {32767, 32767, 32767};
  for (int k = 0; k < 8; ++k) {
    valves_modulate(inflate, &shape, 200);
    hal_tick_wait();
  }
  EXPECT_GT(hal_sim_pwm_duty(0), 0u);
  valves_safe();
  for (uint8_t c = 0; c < 3; ++c) {
    EXPECT_EQ(hal_sim_pwm_duty(c), 0u);
    EXPECT_EQ(hal_sim_pwm_duty(3 + c), HAL_PWM_DUTY_FULL);
  }
  // what was owed is gone: a demand that owes a tenth of [valves] fire_at_s a tick has not
  // fired by the first decision (tick 7, 0.8 of it) and fires at the second (tick 15, 1.6 of it)
  // unless the safe state at tick 14 forgot the first 14 ticks' share
  const valves_shape_t no_deadband = {0.0f, 0.05f, 1.0f};
  const float share = float(EXO_VALVES_FIRE_AT_S) / 10.0f / 0.005f;
  const int16_t small[3] = {q15(share), q15(share), q15(share)};
  valves_init(25);
  while (hal_pwm_phase_us() != 0) hal_tick_wait();  // tick 0 of a period
  for (int k = 0; k < 16; ++k) {
    if (k == 14) valves_safe();
    valves_modulate(small, &no_deadband, 200);
    hal_tick_wait();
  }
  for (uint8_t c = 0; c < 3; ++c) EXPECT_EQ(hal_sim_pwm_duty(c), 0u);
  // the same without the safe state does fire
  valves_init(25);
  for (int k = 0; k < 16; ++k) {
    valves_modulate(small, &no_deadband, 200);
    hal_tick_wait();
  }
  EXPECT_GT(hal_sim_pwm_duty(0), 0u);
}

// hal/sim's phase is the tick's start within the period (host_sim applies a tick's duties from
// there), not the bus time spent since: it stays put while a transaction runs.
TEST_F(ValveDrive, SimPhaseIsTheTicksStartInThePeriod) {
  valves_init(50);  // 20 ms
  for (int k = 0; k < 12; ++k) {
    hal_tick_wait();
    const uint32_t at_tick = hal_pwm_phase_us();
    EXPECT_EQ(at_tick % 5000u, 0u) << "tick " << k;
    EXPECT_LT(at_tick, 20000u);
    wait_us(1700);  // as a sensor read would
    EXPECT_EQ(hal_pwm_phase_us(), at_tick);
  }
}

// Duties of every channel over ten PWM periods of one constant demand, from valves_init.
static std::vector<std::vector<uint16_t>> drive(const int16_t demand[3], const valves_shape_t& shape) {
  std::vector<std::vector<uint16_t>> seen;
  valves_init(25);
  for (int k = 0; k < 40; ++k) {
    valves_modulate(demand, &shape, 200);
    uint16_t duty[6];
    valves_get(duty);
    seen.emplace_back(duty, duty + 6);
    hal_tick_wait();
  }
  return seen;
}

static std::vector<uint16_t> channel(const std::vector<std::vector<uint16_t>>& seen, int ch) {
  std::vector<uint16_t> out;
  for (const auto& d : seen) out.push_back(d[ch]);
  return out;
}

// The deadband is |demand| < deadband on the Q15 value itself: 0.02 is 655.36 / 2^15, so +-655
// drives a chamber as 0 does and 656 does not; -32768 drives as -32767.
TEST_F(ValveDrive, DeadbandOnTheQ15Demand) {
  const valves_shape_t shape = {0.02f, 0.05f, 1.0f};
  const int16_t inside[3] = {655, -655, 0}, zero[3] = {0, 0, 0}, outside[3] = {656, -656, 0};
  const auto in = drive(inside, shape), none = drive(zero, shape), out = drive(outside, shape);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(channel(in, ch), channel(none, ch)) << "channel " << ch;
  EXPECT_NE(channel(out, 0), channel(none, 0));  // MCP inflates
  EXPECT_NE(channel(out, 4), channel(none, 4));  // PIP exhausts
  const int16_t lowest[3] = {INT16_MIN, INT16_MIN, INT16_MIN}, full[3] = {-32767, -32767, -32767};
  EXPECT_EQ(drive(lowest, shape), drive(full, shape));
}
