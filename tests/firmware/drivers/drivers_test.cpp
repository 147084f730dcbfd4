// The sensor and valve drivers against the bench device models, fault by fault.
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "bench_fixture.hpp"

extern "C" {
#include "drivers/mprls.h"
#include "drivers/mpu6050.h"
#include "drivers/tca9548a.h"
#include "drivers/valves.h"
#include "exo_params.h"
}

namespace {

const mpu6050_config_t kImuConfig = {3, 500, 500, 2, 5};

class Drivers : public BenchTest {
 protected:
  void SetUp() override {
    BenchTest::SetUp();
    tca9548a_init(&mux, 0x70);
  }
  sensor_status_t bring_up_imu(uint8_t ch, mpu6050_t* dev) {
    sensor_status_t st = tca9548a_select(&mux, ch, true);
    if (st == SENSOR_OK) st = mpu6050_probe(dev, 0x68);
    if (st == SENSOR_OK) st = mpu6050_reset(dev);
    if (st == SENSOR_OK) {
      wait_us(100000);
      st = mpu6050_configure(dev, &kImuConfig);
    }
    return st;
  }
  // IMU 1 brought up and moving (the values the burst tests read back), its DLPF settled.
  sensor_status_t bring_up_moving_imu1(mpu6050_t* dev) {
    const sensor_status_t st = bring_up_imu(1, dev);
    mpu6050_model_t& m = rig().imu[1];
    m.accel_m_s2[0] = 3.0;
    m.accel_m_s2[1] = -9.0;
    m.accel_m_s2[2] = 1.5;
    m.gyro_rad_s[0] = 0.5;
    m.gyro_rad_s[1] = -1.0;
    m.gyro_rad_s[2] = 2.0;
    m.temp_c = 30.0;
    wait_us(200000);  // the 44 Hz DLPF settles
    return st;
  }
  tca9548a_t mux;
};

}  // namespace

TEST_F(Drivers, MuxSelectWritesOnceAndVerifies) {
  ASSERT_EQ(tca9548a_select(&mux, 3, true), SENSOR_OK);
  EXPECT_EQ(rig().bus.mux_control, 0x08);
  uint32_t n = rig().bus.transactions;
  ASSERT_EQ(tca9548a_select(&mux, 3, true), SENSOR_OK);
  EXPECT_EQ(rig().bus.transactions, n);  // unchanged: no bus traffic
  ASSERT_EQ(tca9548a_deselect(&mux), SENSOR_OK);
  EXPECT_EQ(rig().bus.mux_control, 0x00);
  EXPECT_EQ(tca9548a_select(&mux, 8, true), SENSOR_BUS_ERROR);
}

TEST_F(Drivers, MuxSelectWithoutVerifyIsOneWrite) {
  ASSERT_EQ(tca9548a_select(&mux, 0, true), SENSOR_OK);
  uint32_t n = rig().bus.transactions;
  ASSERT_EQ(tca9548a_select(&mux, 6, false), SENSOR_OK);
  EXPECT_EQ(rig().bus.transactions, n + 1);
  EXPECT_EQ(rig().bus.mux_control, 0x40);
  tca9548a_init(&mux, 0x70);  // state unknown (as after an error): verified anyway
  n = rig().bus.transactions;
  ASSERT_EQ(tca9548a_select(&mux, 6, false), SENSOR_OK);
  EXPECT_EQ(rig().bus.transactions, n + 2);
}

TEST_F(Drivers, MuxFaultsAreReported) {
  rig().bus.mux_faults.absent = true;
  EXPECT_EQ(tca9548a_select(&mux, 1, true), SENSOR_ADDR_NACK);
  rig().bus.mux_faults = {};
  rig().bus.mux_faults.data_nack = true;
  EXPECT_EQ(tca9548a_select(&mux, 1, true), SENSOR_DATA_NACK);
}

TEST_F(Drivers, Mpu6050ConfiguresTheModel) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_imu(2, &dev), SENSOR_OK);
  const mpu6050_model_t& m = rig().imu[2];
  EXPECT_EQ(m.resets, 1u);
  EXPECT_EQ(m.regs[0x6B], 0x01);  // awake, PLL on gyro X
  EXPECT_EQ(m.regs[0x1A], 3);
  EXPECT_EQ(m.regs[0x19], 1);     // 1 kHz / 2 = 500 Hz
  EXPECT_EQ(m.regs[0x1B], 1 << 3);  // +-500 deg/s
  EXPECT_EQ(m.regs[0x1C], 0);       // +-2 g
  EXPECT_DOUBLE_EQ(mpu6050_model_rate_hz(&m), 500.0);
}

TEST_F(Drivers, Mpu6050BurstScalesToSi) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_moving_imu1(&dev), SENSOR_OK);
  mpu6050_sample_t s;
  ASSERT_EQ(mpu6050_read(&dev, &s), SENSOR_OK);
  EXPECT_NEAR(s.accel_m_s2[0], 3.0, 0.002);
  EXPECT_NEAR(s.accel_m_s2[1], -9.0, 0.002);
  EXPECT_NEAR(s.accel_m_s2[2], 1.5, 0.002);
  EXPECT_NEAR(s.gyro_rad_s[0], 0.5, 0.0005);
  EXPECT_NEAR(s.gyro_rad_s[1], -1.0, 0.0005);
  EXPECT_NEAR(s.gyro_rad_s[2], 2.0, 0.0005);
  EXPECT_NEAR(s.temp_c, 30.0, 0.01);
}

// The queued halves of a burst read give the one-shot read's planar values (accel x, y, gyro
// z) and leave the fields the fusion does not use as they were.
TEST_F(Drivers, Mpu6050QueuedBurstGivesThePlanarValues) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_moving_imu1(&dev), SENSOR_OK);
  uint8_t raw[MPU6050_BURST_BYTES];
  hal_i2c_txn_t x;
  mpu6050_read_txn(&dev, true, raw, &x);
  ASSERT_TRUE(hal_i2c_submit(&x, 1));
  EXPECT_EQ(hal_i2c_wait(), 1u);
  mpu6050_sample_t s = {};
  s.temp_c = -99.0f;
  ASSERT_EQ(mpu6050_read_done(&dev, true, raw, &s), SENSOR_OK);
  EXPECT_NEAR(s.accel_m_s2[0], 3.0, 0.002);
  EXPECT_NEAR(s.accel_m_s2[1], -9.0, 0.002);
  EXPECT_NEAR(s.gyro_rad_s[2], 2.0, 0.0005);
  EXPECT_EQ(s.temp_c, -99.0f);
  mpu6050_read_txn(&dev, false, raw, &x);
  EXPECT_EQ(x.rlen, 2u);
}

// An accelerometer axis the fusion uses (x, y) at either end of its +-2 g range marks the
// sample clipped, in both conversions; one count inside it does not.
TEST_F(Drivers, Mpu6050AccelAtFullScaleIsClipped) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_moving_imu1(&dev), SENSOR_OK);
  mpu6050_sample_t s = {};
  ASSERT_EQ(mpu6050_read(&dev, &s), SENSOR_OK);
  EXPECT_FALSE(s.accel_clipped);
  uint8_t raw[MPU6050_BURST_BYTES] = {};
  raw[1] = 1;  // the frozen-data check sees a fresh burst each time
  auto planar = [&](int16_t x, int16_t y) {
    raw[0] = uint8_t((uint16_t)x >> 8), raw[1] = uint8_t(x), raw[2] = uint8_t((uint16_t)y >> 8), raw[3] = uint8_t(y);
    raw[13]++;
    mpu6050_sample_t out = {};
    mpu6050_read_done(&dev, true, raw, &out);
    return out;
  };
  EXPECT_TRUE(planar(INT16_MAX, 100).accel_clipped);
  EXPECT_TRUE(planar(100, INT16_MIN).accel_clipped);
  EXPECT_FALSE(planar(INT16_MAX - 1, INT16_MIN + 1).accel_clipped);
  const mpu6050_sample_t at_end = planar(INT16_MIN, 0);
  EXPECT_TRUE(at_end.accel_clipped);
  EXPECT_NEAR(at_end.accel_m_s2[0], -2.0 * 9.80665, 1e-3);  // the reading is the range's end
  rig().imu[1].accel_m_s2[1] = -30.0;  // beyond 2 g: the model saturates the register
  wait_us(200000);
  ASSERT_EQ(mpu6050_read(&dev, &s), SENSOR_OK);
  EXPECT_TRUE(s.accel_clipped);
}

TEST_F(Drivers, Mpu6050GyroZAloneReadsTwoBytes) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_imu(3, &dev), SENSOR_OK);
  rig().imu[3].gyro_rad_s[2] = -1.25;
  wait_us(200000);
  mpu6050_sample_t s = {};
  uint32_t t0 = hal_micros();
  ASSERT_EQ(mpu6050_read_gyro_z(&dev, &s), SENSOR_OK);
  uint32_t gz_us = hal_micros() - t0;
  EXPECT_NEAR(s.gyro_rad_s[2], -1.25, 0.0005);
  EXPECT_EQ(s.accel_m_s2[0], 0.0f);  // untouched
  t0 = hal_micros();
  ASSERT_EQ(mpu6050_read(&dev, &s), SENSOR_OK);
  EXPECT_LT(gz_us * 2, hal_micros() - t0);  // a fraction of the burst's bus time
}

TEST_F(Drivers, Mpu6050FrozenGyroZIsDetected) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_imu(0, &dev), SENSOR_OK);
  rig().imu[0].faults.frozen = true;
  mpu6050_sample_t s;
  sensor_status_t st = SENSOR_OK;
  int reads = 0;
  for (; reads < 40 && st == SENSOR_OK; ++reads) {
    rig().imu[0].gyro_rad_s[2] = 0.001 * (reads % 7);
    wait_us(5000);
    st = (reads % 4 == 0) ? mpu6050_read(&dev, &s) : mpu6050_read_gyro_z(&dev, &s);
  }
  EXPECT_EQ(st, SENSOR_FROZEN);
  EXPECT_LE(reads, kImuConfig.frozen_reads + 2);
}

TEST_F(Drivers, Mpu6050AbsentIsAnAddressNack) {
  rig().imu[0].faults.absent = true;
  mpu6050_t dev;
  EXPECT_EQ(bring_up_imu(0, &dev), SENSOR_ADDR_NACK);
}

TEST_F(Drivers, Mpu6050WhoAmIMismatch) {
  rig().imu[3].who_am_i = 0x72;
  mpu6050_t dev;
  EXPECT_EQ(bring_up_imu(3, &dev), SENSOR_ID_MISMATCH);
}

TEST_F(Drivers, Mpu6050DataNackDuringConfiguration) {
  rig().imu[0].faults.data_nack = true;
  mpu6050_t dev;
  EXPECT_EQ(bring_up_imu(0, &dev), SENSOR_DATA_NACK);
}

TEST_F(Drivers, Mpu6050HeldBusTimesOutWithinTheBound) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_imu(0, &dev), SENSOR_OK);
  rig().imu[0].faults.held_low = true;
  mpu6050_sample_t s;
  uint32_t t0 = hal_micros();
  EXPECT_EQ(mpu6050_read(&dev, &s), SENSOR_TIMEOUT);
  EXPECT_LE(hal_micros() - t0, HAL_I2C_TIMEOUT_US);
}

TEST_F(Drivers, Mpu6050FrozenDataIsDetected) {
  mpu6050_t dev;
  ASSERT_EQ(bring_up_imu(0, &dev), SENSOR_OK);
  mpu6050_model_t& m = rig().imu[0];
  mpu6050_sample_t s;
  for (int i = 0; i < 20; ++i) {  // live data: the world's noise changes the low bits
    m.gyro_rad_s[2] = 0.001 * (i % 7);
    m.accel_m_s2[0] = 0.01 * (i % 5);
    wait_us(5000);
    ASSERT_EQ(mpu6050_read(&dev, &s), SENSOR_OK) << i;
  }
  m.faults.frozen = true;
  sensor_status_t st = SENSOR_OK;
  int reads = 0;
  for (; reads < 20 && st == SENSOR_OK; ++reads) {
    m.gyro_rad_s[2] = 0.001 * (reads % 7);
    wait_us(5000);
    st = mpu6050_read(&dev, &s);
  }
  EXPECT_EQ(st, SENSOR_FROZEN);
  EXPECT_LE(reads, kImuConfig.frozen_reads + 2);
}

namespace {
class Mprls : public Drivers {
 protected:
  void SetUp() override {
    Drivers::SetUp();
    ASSERT_EQ(tca9548a_select(&mux, 5, true), SENSOR_OK);
    mprls_init(&dev, 0x18, 0.0f, 172368.93f, 0.0f, 10);
  }
  // One conversion, read at least the conversion time later, as the main loop schedules it.
  // in Pa (the driver gives 2^-9 Pa)
  sensor_status_t convert(float* p) {
    sensor_status_t st = mprls_trigger(&dev);
    if (st != SENSOR_OK) return st;
    wait_us(EXO_SENSORS_MPRLS_CONVERSION_US);
    int32_t q9 = 0;
    st = mprls_read(&dev, &q9);
    *p = (float)q9 / 512.0f;
    return st;
  }
  mprls_t dev;
};
}  // namespace

TEST_F(Mprls, TransferFunctionGivesGaugePascal) {
  for (double p_in : {0.0, 12345.0, 80000.0, 150000.0}) {
    rig().prs[1].pressure_pa = p_in;
    float p = -1.0f;
    ASSERT_EQ(convert(&p), SENSOR_OK);
    EXPECT_NEAR(p, p_in, 0.02) << p_in;  // 24 bits over 172 kPa: 0.013 Pa per count
  }
}

TEST_F(Mprls, ReadingBeforeTheConversionEndsIsBusy) {
  int32_t p;
  ASSERT_EQ(mprls_trigger(&dev), SENSOR_OK);
  wait_us(1000);
  EXPECT_EQ(mprls_read(&dev, &p), SENSOR_BUSY);
}

// The loop's halves in one list: the read, then the next conversion's trigger, which the bus
// skips while the read finds the conversion running (the caller reads again next tick).
TEST_F(Mprls, QueuedTriggerFollowsOnlyAFinishedConversion) {
  rig().prs[1].pressure_pa = 23456.0;
  ASSERT_EQ(mprls_trigger(&dev), SENSOR_OK);
  wait_us(1000);
  uint8_t raw[MPRLS_READ_BYTES];
  hal_i2c_txn_t x[2];
  mprls_read_txn(&dev, raw, &x[0]);
  mprls_trigger_txn(&dev, &x[1]);
  const uint32_t conversions = rig().prs[1].conversions;
  ASSERT_TRUE(hal_i2c_submit(x, 2));
  EXPECT_EQ(hal_i2c_wait(), 2u);
  int32_t p = -1;
  EXPECT_EQ(mprls_read_done(&dev, raw, &p), SENSOR_BUSY);
  EXPECT_EQ(x[1].status, HAL_I2C_SKIPPED);
  wait_us(EXO_SENSORS_MPRLS_CONVERSION_US);
  ASSERT_TRUE(hal_i2c_submit(x, 2));
  EXPECT_EQ(hal_i2c_wait(), 2u);
  ASSERT_EQ(mprls_read_done(&dev, raw, &p), SENSOR_OK);
  EXPECT_NEAR(p / 512.0, 23456.0, 0.02);
  EXPECT_EQ(x[1].status, HAL_I2C_OK);
  EXPECT_EQ(rig().prs[1].conversions, conversions + 1u);  // only the first one has finished
  EXPECT_TRUE(rig().prs[1].busy);                          // the next one runs
}

// The integer transfer function against the datasheet's in double, over the whole 24-bit output
// (below 10 %: negative gauge) and for two ranges (0-25 psi, the default, and -15..60 psi
// against 101 kPa: another scale shift).
TEST(MprlsTransfer, IntegerConversionMatchesTheDatasheetFormula) {
  struct Range {
    float p_min, p_max, p_ref;
  };
  for (const Range r : {Range{0.0f, 172368.93f, 0.0f}, Range{-103421.4f, 413685.6f, 101325.0f}}) {
    mprls_t d;
    mprls_init(&d, 0x18, r.p_min, r.p_max, r.p_ref, 0);
    for (uint32_t count : {0u, 1677722u, 1677723u, 5000000u, 8388608u, 15099494u, 16777215u}) {
      const uint8_t raw[MPRLS_READ_BYTES] = {MPRLS_STATUS_POWERED, uint8_t(count >> 16), uint8_t(count >> 8),
                                             uint8_t(count)};
      int32_t q9 = 0;
      ASSERT_EQ(mprls_read_done(&d, raw, &q9), SENSOR_OK);
      const double want = (double(count) - 1677722.0) * (double(r.p_max) - r.p_min) / 13421772.8 + r.p_min - r.p_ref;
      // as close as the float formula it replaced: a float's resolution at that pressure
      EXPECT_NEAR(q9 / 512.0, want, 0.02 + std::abs(want) * 0x1p-23) << "count " << count << " range " << r.p_max;
    }
  }
}

TEST_F(Mprls, StatusFlagsAreFaults) {
  float p;
  rig().prs[1].integrity_fail = true;
  EXPECT_EQ(convert(&p), SENSOR_INTEGRITY);
  rig().prs[1].integrity_fail = false;
  rig().prs[1].saturation = true;
  EXPECT_EQ(convert(&p), SENSOR_SATURATION);
}

TEST_F(Mprls, BusFaults) {
  float p;
  rig().prs[1].faults.absent = true;
  EXPECT_EQ(convert(&p), SENSOR_ADDR_NACK);
  rig().prs[1].faults = {};
  rig().prs[1].faults.data_nack = true;
  EXPECT_EQ(convert(&p), SENSOR_DATA_NACK);
  rig().prs[1].faults = {};
  rig().prs[1].faults.held_low = true;
  uint32_t t0 = hal_micros();
  EXPECT_EQ(convert(&p), SENSOR_TIMEOUT);
  EXPECT_LE(hal_micros() - t0, HAL_I2C_TIMEOUT_US + EXO_SENSORS_MPRLS_CONVERSION_US);
}

TEST_F(Mprls, FrozenOutputIsDetected) {
  float p;
  sensor_status_t st = SENSOR_OK;
  for (int i = 0; i < 5; ++i) {
    rig().prs[1].pressure_pa = 1000.0 + i;
    ASSERT_EQ(convert(&p), SENSOR_OK);
  }
  rig().prs[1].faults.frozen = true;
  int n = 0;
  for (; n < 30 && st == SENSOR_OK; ++n) {
    rig().prs[1].pressure_pa = 2000.0 + n;
    st = convert(&p);
  }
  EXPECT_EQ(st, SENSOR_FROZEN);
  EXPECT_LE(n, 12);
}

namespace {
const valves_shape_t kShape = {0.02f, 0.05f, 1.0f};
}

TEST_F(Drivers, ValvesStartInTheSafeState) {
  valves_init(25);
  EXPECT_EQ(hal_sim_pwm_freq_hz(), 25u);
  for (uint8_t c = 0; c < 3; ++c) {
    EXPECT_EQ(hal_sim_pwm_duty(c), 0u);
    EXPECT_EQ(hal_sim_pwm_duty(3 + c), HAL_PWM_DUTY_FULL);
  }
}

TEST_F(Drivers, ValveDemandOpensOnlyOneValveOfAChamber) {
  valves_init(25);
  const float demand[3] = {0.5f, -1.0f, 0.01f};
  valves_apply(demand, &kShape);
  EXPECT_GT(hal_sim_pwm_duty(0), 0u);
  EXPECT_EQ(hal_sim_pwm_duty(3), 0u);
  EXPECT_EQ(hal_sim_pwm_duty(1), 0u);
  EXPECT_EQ(hal_sim_pwm_duty(4), HAL_PWM_DUTY_FULL);  // exact 100 %
  EXPECT_EQ(hal_sim_pwm_duty(2), 0u);                  // inside the deadband: both closed
  EXPECT_EQ(hal_sim_pwm_duty(5), 0u);
  uint16_t duty[6];
  valves_get(duty);
  for (uint8_t c = 0; c < 3; ++c) EXPECT_TRUE(duty[c] == 0 || duty[3 + c] == 0);
}

TEST_F(Drivers, ValveDutyShape) {
  EXPECT_EQ(valves_duty(0.0f, &kShape), 0u);
  EXPECT_EQ(valves_duty(0.0199f, &kShape), 0u);
  EXPECT_EQ(valves_duty(0.02f, &kShape), 500u);  // duty_min
  EXPECT_EQ(valves_duty(1.0f, &kShape), HAL_PWM_DUTY_FULL);
  EXPECT_EQ(valves_duty(7.0f, &kShape), HAL_PWM_DUTY_FULL);
  EXPECT_EQ(valves_duty(NAN, &kShape), 0u);
  uint16_t prev = 0;
  for (float m = 0.02f; m <= 1.0f; m += 0.01f) {  // monotonic
    uint16_t d = valves_duty(m, &kShape);
    EXPECT_GE(d, prev);
    prev = d;
  }
}

// The integer duty maths follow the linear shape (duty_min past the deadband, duty_max at 1)
// to within a count of 0.01 %, for the settings' shape and after a change of shape.
TEST_F(Drivers, ValveDutyMatchesTheLinearShapeWithinOneCount) {
  const valves_shape_t shapes[] = {kShape, {0.1f, 0.2f, 0.8f}, {0.0f, 0.0f, 1.0f}};
  for (const valves_shape_t& sh : shapes) {
    for (float m = sh.deadband; m < 1.0f; m += 0.0037f) {
      float frac = (m - sh.deadband) / (1.0f - sh.deadband);
      float want = (sh.duty_min + (sh.duty_max - sh.duty_min) * frac) * HAL_PWM_DUTY_FULL;
      EXPECT_NEAR(valves_duty(m, &sh), want, 1.5f) << "m " << m << " deadband " << sh.deadband;
    }
    EXPECT_EQ(valves_duty(sh.deadband * 0.99f, &sh), 0u);
  }
}

// valves_duty reads the float's bits; the same duty from the float expressions it replaces,
// over random magnitudes of every exponent, signs, zeros, denormals, infinities and NaN.
TEST_F(Drivers, ValveDutyFromTheBitsEqualsTheFloatForm) {
  const valves_shape_t sh = {0.05f, 0.1f, 0.9f};
  const uint16_t db_q15 = uint16_t(sh.deadband * 32768.0f + 0.5f);
  const uint16_t dmin = uint16_t(sh.duty_min * 10000 + 0.5f), dmax = uint16_t(sh.duty_max * 10000 + 0.5f);
  const uint32_t slope = (uint32_t(dmax - dmin) << 16) / uint32_t(32768 - db_q15);
  auto want = [&](float m) -> uint16_t {
    if (!(m >= sh.deadband)) return 0;
    if (m >= 1.0f) m = 1.0f;
    uint16_t q = uint16_t(m * 32768.0f);
    uint16_t above = q > db_q15 ? uint16_t(q - db_q15) : 0;
    uint32_t d = dmin + ((uint32_t(above) * slope + 0x8000u) >> 16);
    return d >= HAL_PWM_DUTY_FULL ? HAL_PWM_DUTY_FULL : uint16_t(d);
  };
  std::mt19937 rng(5);
  std::vector<float> ms = {0.0f, -0.0f, 1.0f, 0.05f, std::nextafter(0.05f, 0.0f), 1e-45f,
                           INFINITY, -INFINITY, NAN, 0.99999994f, 2.0f};
  for (int i = 0; i < 20000; ++i) {
    uint32_t bits = rng();
    float f;
    memcpy(&f, &bits, 4);
    ms.push_back(f);
    ms.push_back(std::ldexp(float(rng() % 1000000) / 1e6f, -int(rng() % 8)));
  }
  for (float m : ms) EXPECT_EQ(valves_duty(m, &sh), want(m)) << m;
}

TEST_F(Drivers, NonFiniteDemandVentsThatChamber) {
  valves_init(25);
  const float demand[3] = {NAN, INFINITY, -INFINITY};
  valves_apply(demand, &kShape);
  for (uint8_t c = 0; c < 3; ++c) {
    EXPECT_EQ(hal_sim_pwm_duty(c), 0u);
    EXPECT_EQ(hal_sim_pwm_duty(3 + c), HAL_PWM_DUTY_FULL);
  }
}
