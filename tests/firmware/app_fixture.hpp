// The whole firmware (app_init / hal_tick_wait / app_step, as main.c runs it) against the bench
// rig, with a world that holds the finger in a pose with datasheet-level sensor noise.
#pragma once

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>

#include "bench_fixture.hpp"

extern "C" {
#include "core/app.h"
#include "core/refbuf.h"
#include "core/supervisor.h"
}

struct StaticWorld {
  double phi[4] = {0.05, 0.05, 0.05, 0.05};   // link angles (rad), extended pose on a tilted hand
  double gyro_bias[4] = {0.35, -0.26, 0.2, -0.35};  // up to +-20 deg/s zero-rate offsets
  double pressure_pa[3] = {2000.0, 2000.0, 2000.0};
  double gyro_wobble = 0.0;                    // rad/s amplitude of motion (0: still)
  double accel_offset[4][2] = {};              // zero-g offsets, sensor x and y (m/s^2)
  std::mt19937 rng{12345};
  std::normal_distribution<double> unit{0.0, 1.0};

  static constexpr double kG = 9.80665;
  static constexpr double kGyroSigma = 0.05 * M_PI / 180.0;  // 0.005 deg/s/sqrt(Hz), 100 Hz
  static constexpr double kAccelSigma = 0.004 * kG;           // 400 ug/sqrt(Hz), 100 Hz

  // A smooth move (smoothstep) of every link angle to `to` over `seconds`, the gyros seeing
  // the rate; starts at the next tick.
  double from[4] = {}, to[4] = {}, rate[4] = {};
  uint64_t move_t0 = 0, move_t1 = 0;
  bool moving = false, move_pending = false;
  double move_s = 0.0;
  void move(const double (&target)[4], double seconds) {
    for (int i = 0; i < 4; ++i) to[i] = target[i];
    move_s = seconds;
    move_pending = true;
  }
  void advance_move(uint64_t now_us) {
    if (move_pending) {
      for (int i = 0; i < 4; ++i) from[i] = phi[i];
      move_t0 = now_us;
      move_t1 = now_us + (uint64_t)(move_s * 1e6);
      moving = true;
      move_pending = false;
    }
    for (int i = 0; i < 4; ++i) rate[i] = 0.0;
    if (!moving) return;
    double T = (double)(move_t1 - move_t0) * 1e-6;
    double tau = std::min(1.0, (double)(now_us - move_t0) * 1e-6 / T);
    for (int i = 0; i < 4; ++i) {
      phi[i] = from[i] + (to[i] - from[i]) * tau * tau * (3.0 - 2.0 * tau);
      rate[i] = (to[i] - from[i]) * 6.0 * tau * (1.0 - tau) / T;
    }
    if (tau >= 1.0) moving = false;
  }

  void apply(bench_rig_t* rig, uint64_t now_us) {
    advance_move(now_us);
    for (int i = 0; i < 4; ++i) {
      mpu6050_model_t& m = rig->imu[i];
      double wobble = gyro_wobble * std::sin(2.0 * M_PI * 2.0 * (double)now_us * 1e-6);
      m.gyro_rad_s[0] = kGyroSigma * unit(rng);
      m.gyro_rad_s[1] = kGyroSigma * unit(rng);
      m.gyro_rad_s[2] = gyro_bias[i] + rate[i] + wobble + kGyroSigma * unit(rng);
      m.accel_m_s2[0] = -kG * std::sin(phi[i]) + accel_offset[i][0] + kAccelSigma * unit(rng);
      m.accel_m_s2[1] = -kG * std::cos(phi[i]) + accel_offset[i][1] + kAccelSigma * unit(rng);
      m.accel_m_s2[2] = kAccelSigma * unit(rng);
    }
    for (int c = 0; c < 3; ++c) rig->prs[c].pressure_pa = pressure_pa[c] + 20.0 * unit(rng);
  }
  static void step(void* user, bench_backend_t* bb, uint64_t now_us, const sim_tick_io_t*) {
    static_cast<StaticWorld*>(user)->apply(&bb->rig, now_us);
  }
};

class AppTest : public ::testing::Test {
 protected:
  void SetUp() override { boot(HAL_RESET_POWER_ON); }
  void TearDown() override { hal_sim_attach(nullptr); }

  void boot(hal_reset_cause_t cause) {
    bench_backend_init(&bb, &StaticWorld::step, &world);
    world.apply(&bb.rig, 0);
    hal_sim_attach(&bb.backend);
    hal_sim_set_reset_cause(cause);
    app_init();
  }
  app_status_t status() {
    app_status_t s;
    app_get_status(&s);
    return s;
  }
  // One turn of main.c's loop; checks the valve invariants after it.
  void tick() {
    app_note_ticks(hal_tick_wait());
    app_step();
    check_valves();
  }
  void check_valves() {
    app_status_t s = status();
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(hal_sim_pwm_duty(c) == 0 || hal_sim_pwm_duty(3 + c) == 0)
          << "chamber " << c << " has both valves open";
      if (s.state != APP_RUN) {
        ASSERT_EQ(hal_sim_pwm_duty(c), 0u) << "inflate open outside RUN, state " << int(s.state);
        ASSERT_EQ(hal_sim_pwm_duty(3 + c), HAL_PWM_DUTY_FULL) << "exhaust not open outside RUN";
      }
    }
  }
  // Runs until the state is reached (true) or max_ticks pass (false).
  bool run_until(app_state_t state, int max_ticks) {
    for (int i = 0; i < max_ticks; ++i) {
      if (status().state == state) return true;
      tick();
      if (::testing::Test::HasFatalFailure()) return false;
    }
    return status().state == state;
  }
  void run(int ticks) {
    for (int i = 0; i < ticks && !::testing::Test::HasFatalFailure(); ++i) tick();
  }
  void boot_to_idle() {
    ASSERT_TRUE(run_until(APP_IDLE, 600)) << "state " << int(status().state) << " fault 0x"
                                          << std::hex << int(status().fault);
  }
  void send(const char* s) { bench_backend_send(&bb, s, (uint16_t)strlen(s)); }

  StaticWorld world;
  bench_backend_t bb;
};
