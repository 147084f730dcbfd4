// hal/sim: the MCU-side state and the lock-step boundary to the backend.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_fixture.hpp"

using HalSim = BenchTest;

TEST_F(HalSim, InitLeavesEveryValveChannelOff) {
  hal_pwm_init(25);
  hal_pwm_set(0, 5000);
  hal_init();
  for (uint8_t ch = 0; ch < HAL_PWM_CHANNELS; ++ch) EXPECT_EQ(hal_sim_pwm_duty(ch), 0u);
}

TEST_F(HalSim, PwmClampsDutyAndFrequency) {
  hal_pwm_init(5);
  EXPECT_EQ(hal_sim_pwm_freq_hz(), 10u);
  hal_pwm_init(250);
  EXPECT_EQ(hal_sim_pwm_freq_hz(), 100u);
  hal_pwm_set(2, 12000);
  EXPECT_EQ(hal_sim_pwm_duty(2), HAL_PWM_DUTY_FULL);
  hal_pwm_set(HAL_PWM_CHANNELS, 100);  // out of range: ignored
  EXPECT_EQ(hal_sim_pwm_duty(HAL_PWM_CHANNELS), 0u);
}

TEST_F(HalSim, TickAdvancesVirtualTimeByOnePeriod) {
  hal_tick_start(200);
  uint32_t t0 = hal_micros();
  EXPECT_EQ(hal_tick_wait(), 1u);
  EXPECT_EQ(hal_micros() - t0, 5000u);
  EXPECT_EQ(hal_tick_wait(), 1u);
  EXPECT_EQ(hal_micros() - t0, 10000u);
}

TEST_F(HalSim, WorkLongerThanAPeriodReportsTheSkippedTicks) {
  hal_tick_start(200);
  hal_tick_wait();
  bb.now_us += 12000;  // the firmware spent 12 ms in this tick
  EXPECT_EQ(hal_tick_wait(), 3u);
  bb.extra_ticks = 4;
  EXPECT_EQ(hal_tick_wait(), 5u);
}

TEST_F(HalSim, UartBytesCrossAtTheTick) {
  const uint8_t msg[] = {'o', 'k'};
  EXPECT_EQ(hal_uart_write(msg, 2), 2u);
  bench_backend_send(&bb, "ab", 2);
  uint8_t c = 0;
  EXPECT_EQ(hal_uart_getc(&c), 0u);  // nothing before the tick
  hal_tick_wait();
  ASSERT_EQ(bb.uart_from_fw_len, 2u);
  EXPECT_EQ(bb.uart_from_fw[1], 'k');
  ASSERT_EQ(hal_uart_getc(&c), 1u);
  EXPECT_EQ(c, 'a');
  ASSERT_EQ(hal_uart_getc(&c), 1u);
  EXPECT_EQ(c, 'b');
  EXPECT_EQ(hal_uart_getc(&c), 0u);
}

TEST_F(HalSim, UartPeekShowsTheWaitingBytesUntilConsumed) {
  bench_backend_send(&bb, "xyz", 3);
  const uint8_t *data = nullptr;
  EXPECT_EQ(hal_uart_rx_peek(&data), 0u);
  hal_tick_wait();
  ASSERT_EQ(hal_uart_rx_peek(&data), 3u);
  EXPECT_EQ(data[0], 'x');
  hal_uart_rx_consume(2);
  ASSERT_EQ(hal_uart_rx_peek(&data), 1u);
  EXPECT_EQ(data[0], 'z');
  uint8_t c = 0;
  ASSERT_EQ(hal_uart_getc(&c), 1u);  // the same buffer as getc
  EXPECT_EQ(c, 'z');
  hal_uart_rx_consume(5);  // more than there is: empties it, no more
  EXPECT_EQ(hal_uart_rx_peek(&data), 0u);
}

TEST_F(HalSim, UartWriteNeverQueuesMoreThanFits) {
  uint8_t block[300] = {};
  uint16_t total = 0;
  for (int i = 0; i < 10; ++i) total = (uint16_t)(total + hal_uart_write(block, sizeof block));
  EXPECT_EQ(hal_uart_tx_free(), 0u);
  EXPECT_LT(total, 3000u);
  hal_tick_wait();
  EXPECT_EQ(hal_uart_tx_free(), total);
}

TEST_F(HalSim, ResetCauseIsReportedOnce) {
  hal_sim_set_reset_cause(HAL_RESET_WATCHDOG);
  hal_init();
  EXPECT_EQ(hal_reset_cause(), HAL_RESET_WATCHDOG);
  hal_init();
  EXPECT_EQ(hal_reset_cause(), HAL_RESET_POWER_ON);
}

TEST_F(HalSim, CriticalSectionsNest) {
  hal_irq_state_t a = hal_critical_enter();
  hal_irq_state_t b = hal_critical_enter();
  EXPECT_EQ(hal_sim_critical_depth(), 2);
  hal_critical_exit(b);
  hal_critical_exit(a);
  EXPECT_EQ(hal_sim_critical_depth(), 0);
}

TEST_F(HalSim, I2cRejectsAnEmptyTransaction) {
  EXPECT_EQ(hal_i2c_transfer(0x70, nullptr, 0, nullptr, 0), HAL_I2C_BUS_ERROR);
  EXPECT_EQ(hal_i2c_transfer(0x80, nullptr, 0, nullptr, 1), HAL_I2C_BUS_ERROR);
}

TEST_F(HalSim, I2cTimeoutCostsTheTimeoutAndNoMore) {
  rig().imu[0].faults.held_low = true;
  uint8_t sel = 0x01;
  ASSERT_EQ(hal_i2c_transfer(0x70, &sel, 1, nullptr, 0), HAL_I2C_OK);
  uint32_t t0 = hal_micros();
  EXPECT_EQ(hal_i2c_transfer(0x68, &sel, 1, nullptr, 0), HAL_I2C_TIMEOUT);
  EXPECT_EQ(hal_micros() - t0, HAL_I2C_TIMEOUT_US);
  hal_i2c_recover();
  EXPECT_EQ(rig().bus.recoveries, 1u);
}

TEST_F(HalSim, I2cListRunsInOrderAndStopsAtTheFirstFailure) {
  const uint8_t sel = 0x01, reg = 0x75;
  uint8_t who = 0, who2 = 0;
  hal_i2c_txn_t list[4] = {{0x70, &sel, 1, nullptr, 0, 0},
                           {0x68, &reg, 1, &who, 1, 0},
                           {0x50, &reg, 1, nullptr, 0, 0},  // nobody there
                           {0x68, &reg, 1, &who2, 1, 0}};
  ASSERT_TRUE(hal_i2c_submit(list, 4));
  EXPECT_FALSE(hal_i2c_busy());
  EXPECT_EQ(hal_i2c_wait(), 2u);
  EXPECT_EQ(list[0].status, HAL_I2C_OK);
  EXPECT_EQ(who, 0x68);  // the mux select of list[0] took effect before list[1]
  EXPECT_EQ(list[2].status, HAL_I2C_ADDR_NACK);
  EXPECT_EQ(list[3].status, HAL_I2C_PENDING);  // not run after the failure
  EXPECT_EQ(who2, 0);
}

// A skip_mask makes a transaction depend on the status byte its predecessor read: skipped
// (and the list goes on) when any masked bit is set. WHO_AM_I reads 0x68 (bits 3, 5, 6).
TEST_F(HalSim, I2cListSkipsATransactionItsMaskRulesOut) {
  const uint8_t sel = 0x01, reg = 0x75, smplrt[2] = {0x19, 0x07};
  uint8_t who = 0, who2 = 0;
  hal_i2c_txn_t list[5] = {{0x70, &sel, 1, nullptr, 0, 0, 0},
                           {0x68, &reg, 1, &who, 1, 0, 0},
                           {0x68, smplrt, 2, nullptr, 0, 0, 0x08},  // bit 3 set: skipped
                           {0x68, &reg, 1, &who2, 1, 0, 0},
                           {0x68, smplrt, 2, nullptr, 0, 0, 0x10}};  // bit 4 clear: runs
  const uint32_t before = rig().bus.transactions;
  ASSERT_TRUE(hal_i2c_submit(list, 5));
  EXPECT_EQ(hal_i2c_wait(), 5u);
  EXPECT_EQ(list[2].status, HAL_I2C_SKIPPED);
  EXPECT_EQ(list[3].status, HAL_I2C_OK);
  EXPECT_EQ(who2, 0x68);
  EXPECT_EQ(list[4].status, HAL_I2C_OK);
  EXPECT_EQ(rig().bus.transactions - before, 4u);
}

TEST_F(HalSim, I2cSkipMaskNeedsAReaderBeforeIt) {
  const uint8_t sel = 0x01, reg = 0x75;
  uint8_t who = 0;
  hal_i2c_txn_t first[1] = {{0x70, &sel, 1, nullptr, 0, 0, 0x01}};
  EXPECT_FALSE(hal_i2c_submit(first, 1));
  hal_i2c_txn_t after_write[2] = {{0x70, &sel, 1, nullptr, 0, 0, 0}, {0x70, &sel, 1, nullptr, 0, 0, 0x01}};
  EXPECT_FALSE(hal_i2c_submit(after_write, 2));
  hal_i2c_txn_t chained[3] = {{0x68, &reg, 1, &who, 1, 0, 0},
                              {0x68, &reg, 1, &who, 1, 0, 0x01},
                              {0x68, &reg, 1, &who, 1, 0, 0x01}};  // after a guarded one
  EXPECT_FALSE(hal_i2c_submit(chained, 3));
  EXPECT_EQ(rig().bus.transactions, 0u);
}

TEST_F(HalSim, I2cListWithAnInvalidEntryStartsNothing) {
  const uint8_t sel = 0x01;
  hal_i2c_txn_t list[2] = {{0x70, &sel, 1, nullptr, 0, 0}, {0x70, nullptr, 0, nullptr, 0, 0}};
  EXPECT_FALSE(hal_i2c_submit(list, 2));
  EXPECT_EQ(list[0].status, 0u);  // untouched
  EXPECT_EQ(rig().bus.transactions, 0u);
  EXPECT_FALSE(hal_i2c_submit(list, 0));
}

TEST_F(HalSim, EepromPersistsToTheFileNamedByTheEnvironment) {
  char path[] = "/tmp/exo_eeprom_XXXXXX";
  int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  std::remove(path);  // first power-up: no file yet
  setenv("EXO_SIM_EEPROM", path, 1);
  hal_init();
  uint8_t blank = 0;
  hal_eeprom_read(100, &blank, 1);
  EXPECT_EQ(blank, 0xFF);
  const uint8_t data[4] = {1, 2, 3, 4};
  hal_eeprom_write(100, data, 4);
  hal_sim_eeprom_image()[100] = 0x55;  // lost at the power cycle: only the file counts
  hal_init();                          // power cycle
  uint8_t back[4] = {};
  hal_eeprom_read(100, back, 4);
  unsetenv("EXO_SIM_EEPROM");
  std::remove(path);
  EXPECT_EQ(back[0], 1);
  EXPECT_EQ(back[3], 4);
}

TEST(HalSimNoBackend, InitExitsWithAClearMessage) {
  hal_sim_attach(nullptr);
  unsetenv("EXO_SIM_SOCKET");
  EXPECT_EXIT(hal_init(), ::testing::ExitedWithCode(2), "no simulator backend");
}
