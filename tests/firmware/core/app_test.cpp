// The supervisor and the loop, end to end on the bench: boot, states, commands, safe state.
#include <cstdio>
#include <string>

#include "app_fixture.hpp"
#include "link/settings_store.h"

extern "C" {
#include "exo_params.h"
}

TEST_F(AppTest, BootsToIdleWithTheValvesSafeThroughout) {
  EXPECT_EQ(status().state, APP_BOOT);
  check_valves();
  boot_to_idle();
  EXPECT_EQ(status().fault, FAULT_NONE);
  EXPECT_GT(hal_sim_watchdog_kicks(), 100u);
  EXPECT_EQ(hal_sim_pwm_freq_hz(), EXO_VALVES_PWM_FREQ_HZ);
}

TEST_F(AppTest, CalibrationRemovesTheGyroOffsetsAndFusesThePose) {
  boot_to_idle();
  world.move({0.05, 0.35, 0.85, 1.05}, 1.0);  // MCP 0.3, PIP 0.5, DIP 0.2 rad
  run(400);
  app_status_t s = status();
  EXPECT_NEAR(s.q[0], 0.3, 0.005);
  EXPECT_NEAR(s.q[1], 0.5, 0.005);
  EXPECT_NEAR(s.q[2], 0.2, 0.005);
}

TEST_F(AppTest, MotionDuringCalibrationDelaysIdle) {
  world.gyro_wobble = 0.5;
  run(400);
  EXPECT_EQ(status().state, APP_BOOT);
  world.gyro_wobble = 0.0;
  boot_to_idle();
}

TEST_F(AppTest, RunDrivesTheValvesAndIdleVents) {
  boot_to_idle();
  world.move({0.05, 0.35, 0.35, 0.35}, 0.5);  // MCP 0.3 rad, PIP and DIP extended
  run(200);
  reference_knot_t k = {};
  k.q_d[0] = 0.6;  // ask for more MCP flexion: inflate MCP
  k.q_d[1] = 0.0;
  k.q_d[2] = 0.0;
  ASSERT_TRUE(refbuf_push(&k));
  ASSERT_TRUE(app_command(APP_CMD_RUN));
  run(2);
  EXPECT_EQ(status().state, APP_RUN);
  EXPECT_GT(hal_sim_pwm_duty(0), 0u);
  EXPECT_EQ(hal_sim_pwm_duty(3), 0u);
  ASSERT_TRUE(app_command(APP_CMD_IDLE));
  EXPECT_EQ(status().state, APP_IDLE);
  check_valves();  // vented at once, not one tick later
  EXPECT_FALSE(app_command(APP_CMD_CLEAR));  // nothing to clear
}

// RUN without a stream holds the pose it finds, within the anatomical ranges: a PIP a little
// hyperextended is held at 0 (the law would steer to the mirrored elbow of that pose).
TEST_F(AppTest, RunWithoutAStreamHoldsThePoseWithinTheRanges) {
  boot_to_idle();
  world.move({0.05, 0.35, 0.32, 0.52}, 0.5);  // MCP 0.3, PIP -0.03, DIP 0.2 rad
  run(200);
  ASSERT_LT(status().q[1], -0.02);
  ASSERT_TRUE(app_command(APP_CMD_RUN));
  run(1);
  const app_status_t s = status();
  EXPECT_EQ(s.state, APP_RUN);
  EXPECT_NEAR(s.q_d[0], s.q[0], 0.01);
  EXPECT_EQ(s.q_d[1], EXO_FINGER_JOINT_MIN_RAD_1);
  EXPECT_NEAR(s.q_d[2], 0.2, 0.01);
}

TEST_F(AppTest, RunConsumesOneKnotATickAndHoldsTheLastOne) {
  boot_to_idle();
  refbuf_stats_t st0;
  refbuf_stats(&st0);
  for (int i = 0; i < 5; ++i) {
    reference_knot_t k = {};
    k.t_s = 0.005f * (float)i;
    k.q_d[0] = 0.01f * (float)i;
    ASSERT_TRUE(refbuf_push(&k));
  }
  ASSERT_TRUE(app_command(APP_CMD_RUN));  // takes the first knot
  run(4);
  EXPECT_EQ(refbuf_count(), 0u);
  refbuf_stats_t st;
  refbuf_stats(&st);
  EXPECT_EQ(st.underruns, st0.underruns);
  run(3);
  refbuf_stats(&st);
  EXPECT_EQ(st.underruns - st0.underruns, 3u);
  EXPECT_NEAR(status().q_d[0], 0.04, 1e-6);  // the last knot, held
}

TEST_F(AppTest, StopVentsAtOnceAndResumeReturnsToRun) {
  boot_to_idle();
  ASSERT_TRUE(app_command(APP_CMD_RUN));
  run(2);
  send("!");
  run(1);
  EXPECT_EQ(status().state, APP_IDLE);
  EXPECT_FALSE(app_command(APP_CMD_RUN));  // held until '~'
  send("~");
  run(1);
  EXPECT_EQ(status().state, APP_RUN);
}

TEST_F(AppTest, StatusLineOverTheLink) {
  boot_to_idle();
  bb.uart_from_fw_len = 0;
  send("?");
  run(2);
  std::string out(reinterpret_cast<char*>(bb.uart_from_fw), bb.uart_from_fw_len);
  EXPECT_EQ(out.rfind("<Idle|", 0), 0u) << out;  // grbl-style report, docs/protocol.md
  EXPECT_NE(out.find("|fault:0|"), std::string::npos) << out;
  EXPECT_NE(out.find("|loop_us:"), std::string::npos) << out;
}

TEST_F(AppTest, LoopTimeIsMeasuredAndFitsTheTick) {
  boot_to_idle();
  run(100);
  app_status_t s = status();
  std::printf("loop on the bench (virtual I2C wire time at 400 kHz): last %u us, worst %u us\n",
              (unsigned)s.loop_us, (unsigned)s.loop_us_max);
  EXPECT_GT(s.loop_us, 500u);   // four IMU bursts at 400 kHz take about 2 ms of bus time
  EXPECT_LT(s.loop_us_max, 5000u);
  EXPECT_EQ(s.overruns, 0u);
}

TEST_F(AppTest, ZeroTakesTheCurrentPoseAsExtended) {
  boot_to_idle();
  world.move({0.05, 0.05, 0.15, 0.15}, 0.5);  // PIP bent by 0.1 rad: call it extended
  run(300);
  EXPECT_NEAR(status().q[1], 0.1, 0.01);
  ASSERT_TRUE(app_command(APP_CMD_ZERO));
  run(100);
  EXPECT_NEAR(status().q[1], 0.0, 0.005);
}

TEST_F(AppTest, FusionKeepsTimeThroughOverruns) {
  boot_to_idle();
  world.move({0.05, 0.55, 0.55, 0.55}, 1.0);  // MCP 0 -> 0.5 rad, PIP and DIP still
  double worst = 0.0;
  for (int i = 0; i < 150 && !HasFatalFailure(); ++i) {
    if (i % 3 == 0) bb.extra_ticks = 1;  // every third step spans two periods
    tick();
    double truth = world.phi[1] - world.phi[0];
    worst = std::max(worst, std::fabs((double)status().q[0] - truth));
  }
  EXPECT_LT(worst, 0.02);  // rad; integrating with the nominal 5 ms lags by about 0.1 rad
  EXPECT_GT(status().overruns, 40u);
}

TEST_F(AppTest, SavedSettingsThatActOnPeripheralsApplyAtBoot) {
  settings_t saved;
  settings_defaults(&saved);
  saved.pwm_freq_hz = 40;  // not the default (EXO_VALVES_PWM_FREQ_HZ, 50 Hz)
  static_assert(EXO_VALVES_PWM_FREQ_HZ != 40, "the saved value must differ from the default");
  uint8_t image[SETTINGS_STORE_MAX];
  const uint16_t n = settings_store_image(&saved, image);
  std::memcpy(hal_sim_eeprom_image() + SETTINGS_STORE_ADDR, image, n);
  boot(HAL_RESET_POWER_ON);  // a power cycle with that image in EEPROM
  EXPECT_EQ(app_settings()->pwm_freq_hz, 40u);
  EXPECT_EQ(hal_sim_pwm_freq_hz(), 40u);
  boot_to_idle();
  check_valves();
  std::memset(hal_sim_eeprom_image(), 0xFF, HAL_EEPROM_SIZE);  // erased again for other tests
}

TEST_F(AppTest, AccelerometerSweepStoresTheOffsetsInTheSettings) {
  // $acal ... $acal_end around a slow flexion and back (slow: this world has no link
  // accelerations), the IMUs off by up to 50 mg: the settings then hold the offsets.
  EXPECT_FALSE(app_command(APP_CMD_ACCEL_CAL));  // not while booting
  const double off[4][2] = {{0.2, -0.3}, {0.45, -0.25}, {-0.4, 0.3}, {0.15, 0.49}};
  std::memcpy(world.accel_offset, off, sizeof off);
  boot_to_idle();
  EXPECT_FALSE(app_command(APP_CMD_ACCEL_CAL_END));  // no sweep running
  ASSERT_TRUE(app_command(APP_CMD_ACCEL_CAL));
  world.move({0.05, 1.05, 1.85, 2.35}, 8.0);
  run(1700);
  world.move({0.05, 0.05, 0.05, 0.05}, 8.0);
  run(1700);
  ASSERT_TRUE(app_command(APP_CMD_ACCEL_CAL_END));
  const settings_t* s = app_settings();
  for (int i = 1; i < 4; ++i)
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(s->imu_accel_offset[i][a], off[i][a], 0.03) << i << a;
  EXPECT_EQ(s->imu_accel_offset[0][0], 0.0f);  // the still hand's IMU: not observable, kept
  EXPECT_FALSE(app_command(APP_CMD_ACCEL_CAL_END));  // the sweep is over
}
