// The bench device models at register level (what the drivers and the simulator rely on).
#include "bench_fixture.hpp"

#include <vector>

using BenchModels = BenchTest;

static hal_i2c_status_t select_channel(bench_bus_t* bus, uint8_t ch) {
  uint8_t c = (uint8_t)(1u << ch);
  return bench_bus_transfer(bus, 0x70, &c, 1, nullptr, 0, 0);
}

TEST_F(BenchModels, MuxRoutesOnlyTheSelectedChannel) {
  uint8_t reg = 0x75, who = 0;
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x68, &reg, 1, &who, 1, 0), HAL_I2C_ADDR_NACK);
  ASSERT_EQ(select_channel(&rig().bus, 4), HAL_I2C_OK);
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x68, &reg, 1, &who, 1, 0), HAL_I2C_ADDR_NACK);
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x18, nullptr, 0, &who, 1, 0), HAL_I2C_OK);
  ASSERT_EQ(select_channel(&rig().bus, 2), HAL_I2C_OK);
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x68, &reg, 1, &who, 1, 0), HAL_I2C_OK);
  EXPECT_EQ(who, 0x68);
}

TEST_F(BenchModels, Mpu6050LatchesAtItsSampleRateThroughTheDlpf) {
  mpu6050_model_t& m = rig().imu[0];
  uint8_t wake[2] = {0x6B, 0x01}, div[2] = {0x19, 9}, dlpf[2] = {0x1A, 6};
  m.gyro_rad_s[2] = 1.0;  // before the first sample: it primes the filter
  select_channel(&rig().bus, 0);
  bench_bus_transfer(&rig().bus, 0x68, wake, 2, nullptr, 0, 0);
  bench_bus_transfer(&rig().bus, 0x68, div, 2, nullptr, 0, 0);
  bench_bus_transfer(&rig().bus, 0x68, dlpf, 2, nullptr, 0, 0);
  EXPECT_DOUBLE_EQ(mpu6050_model_rate_hz(&m), 100.0);
  mpu6050_model_advance(&m, 1000);
  uint32_t n0 = m.samples;
  mpu6050_model_advance(&m, 1000 + 100000);  // 100 ms: 10 samples
  EXPECT_EQ(m.samples - n0, 10u);
  uint8_t reg = 0x47, raw[2];
  bench_bus_transfer(&rig().bus, 0x68, &reg, 1, raw, 2, 101000);
  int16_t gz = (int16_t)((raw[0] << 8) | raw[1]);
  // GYRO_CONFIG is 0 (+-250 deg/s): 131 LSB per deg/s.
  EXPECT_NEAR(gz / 131.0 * 3.14159265 / 180.0, 1.0, 0.01);
  m.gyro_rad_s[2] = 0.0;
  mpu6050_model_advance(&m, 101000 + 10000);  // one sample at 5 Hz bandwidth
  bench_bus_transfer(&rig().bus, 0x68, &reg, 1, raw, 2, 111000);
  gz = (int16_t)((raw[0] << 8) | raw[1]);
  double rad = gz / 131.0 * 3.14159265 / 180.0;
  EXPECT_GT(rad, 0.6);  // lagging the step, as a 5 Hz low-pass must
  EXPECT_LT(rad, 0.85);
}

TEST_F(BenchModels, Mpu6050SamplesOnItsOwnGridWhateverTheWakeTime) {
  // Woken (and configured to 100 Hz) at different instants, two models with the same clock
  // phase latch at the same instants: the phase is the device's, not the firmware's timing.
  auto sample_times = [](uint64_t wake_us) {
    mpu6050_model_t m;
    mpu6050_model_init(&m);
    m.clock_phase_q16 = 16384;  // a quarter period: 2.5 ms past each 10 ms
    bench_device_t d = mpu6050_model_device(&m, 0x68, 0);
    const uint8_t wake[2] = {0x6B, 0x01}, div[2] = {0x19, 9}, dlpf[2] = {0x1A, 6};
    d.write(d.model, wake, 2, wake_us);
    d.write(d.model, div, 2, wake_us + 40);
    d.write(d.model, dlpf, 2, wake_us + 80);
    std::vector<uint64_t> at;
    for (uint64_t t = wake_us + 100; t < 60000; t += 100) {
      const uint32_t n = m.samples;
      mpu6050_model_advance(&m, t);
      if (m.samples != n) at.push_back(t);
    }
    return at;
  };
  const std::vector<uint64_t> early = sample_times(300), late = sample_times(7100);
  ASSERT_GE(late.size(), 4u);
  EXPECT_EQ(late.front() % 10000, 2500u);
  for (size_t i = 0; i < late.size(); ++i) EXPECT_EQ(late[i], early[early.size() - late.size() + i]);
}

TEST_F(BenchModels, Mpu6050ResetRestoresSleepAndDefaults) {
  mpu6050_model_t& m = rig().imu[1];
  select_channel(&rig().bus, 1);
  uint8_t cfg[2] = {0x1B, 0x08}, rst[2] = {0x6B, 0x80};
  bench_bus_transfer(&rig().bus, 0x68, cfg, 2, nullptr, 0, 0);
  EXPECT_EQ(m.regs[0x1B], 0x08);
  bench_bus_transfer(&rig().bus, 0x68, rst, 2, nullptr, 0, 0);
  EXPECT_EQ(m.regs[0x1B], 0x00);
  EXPECT_EQ(m.regs[0x6B], 0x40);
  EXPECT_EQ(m.resets, 1u);
}

TEST_F(BenchModels, MprlsConvertsAfterItsConversionTime) {
  mprls_model_t& p = rig().prs[0];
  p.pressure_pa = 50000.0;
  select_channel(&rig().bus, 4);
  const uint8_t cmd[3] = {0xAA, 0, 0};
  bench_bus_transfer(&rig().bus, 0x18, cmd, 3, nullptr, 0, 0);
  uint8_t st[4];
  bench_bus_transfer(&rig().bus, 0x18, nullptr, 0, st, 4, 4000);
  EXPECT_EQ(st[0], MPRLS_STATUS_POWERED | MPRLS_STATUS_BUSY);
  bench_bus_transfer(&rig().bus, 0x18, nullptr, 0, st, 4, 5000);
  EXPECT_EQ(st[0], MPRLS_STATUS_POWERED);
  uint32_t count = ((uint32_t)st[1] << 16) | ((uint32_t)st[2] << 8) | st[3];
  EXPECT_EQ(count, mprls_model_counts(&p, 50000.0));
  EXPECT_NEAR(count, 1677722 + 50000.0 / 172368.93 * 13421772, 1.0);
}

TEST_F(BenchModels, HeldLowStallsEveryTransactionWhileItsChannelIsRouted) {
  rig().prs[1].faults.held_low = true;
  ASSERT_EQ(select_channel(&rig().bus, 0), HAL_I2C_OK);  // not routed yet: bus fine
  ASSERT_EQ(select_channel(&rig().bus, 5), HAL_I2C_OK);
  uint8_t b;
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x70, nullptr, 0, &b, 1, 0), HAL_I2C_TIMEOUT);
  rig().prs[1].faults.held_low = false;
  EXPECT_EQ(bench_bus_transfer(&rig().bus, 0x70, nullptr, 0, &b, 1, 0), HAL_I2C_OK);
}
