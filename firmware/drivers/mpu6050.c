#include "drivers/mpu6050.h"

#include <string.h>

#include "drivers/mpu6050_regs.h"

#define G0_M_S2 9.80665f
#define DEG_TO_RAD 0.017453293f

/* Datasheet sensitivities, LSB per deg/s, of the four gyro ranges. */
static const float gyro_lsb_per_dps[4] = {131.0f, 65.5f, 32.8f, 16.4f};

static sensor_status_t write_reg(const mpu6050_t *dev, uint8_t reg, uint8_t value) {
  uint8_t frame[2] = {reg, value};
  return (sensor_status_t)hal_i2c_transfer(dev->addr, frame, 2, 0, 0);
}

static sensor_status_t read_regs(const mpu6050_t *dev, uint8_t reg, uint8_t *out, uint8_t n) {
  return (sensor_status_t)hal_i2c_transfer(dev->addr, &reg, 1, out, n);
}

/* Writes a register and reads it back: a device that ignores writes is not configured. */
static sensor_status_t write_verified(const mpu6050_t *dev, uint8_t reg, uint8_t value) {
  uint8_t back = 0;
  sensor_status_t st = write_reg(dev, reg, value);
  if (st == SENSOR_OK) st = read_regs(dev, reg, &back, 1);
  if (st == SENSOR_OK && back != value) st = SENSOR_ID_MISMATCH;
  return st;
}

sensor_status_t mpu6050_probe(mpu6050_t *dev, uint8_t addr) {
  memset(dev, 0, sizeof *dev);
  dev->addr = addr;
  uint8_t who = 0;
  sensor_status_t st = read_regs(dev, REG_WHO_AM_I, &who, 1);
  if (st != SENSOR_OK) return st;
  return who == MPU6050_WHO_AM_I_VALUE ? SENSOR_OK : SENSOR_ID_MISMATCH;
}

sensor_status_t mpu6050_reset(mpu6050_t *dev) { return write_reg(dev, REG_PWR_MGMT_1, PWR_RESET); }

/* Full-scale selector (bits 4:3) for a range; the smallest range that holds `wanted`. */
static uint8_t range_code(uint16_t wanted, uint16_t smallest) {
  uint8_t code = 0;
  while (code < 3 && (uint16_t)(smallest << code) < wanted) code++;
  return code;
}

sensor_status_t mpu6050_configure(mpu6050_t *dev, const mpu6050_config_t *cfg) {
  uint8_t dlpf = cfg->dlpf_cfg > 6 ? 6 : cfg->dlpf_cfg;
  uint16_t base_hz = dlpf == 0 ? 8000u : 1000u;
  uint16_t rate = cfg->sample_rate_hz ? cfg->sample_rate_hz : 1u;
  uint16_t div = rate >= base_hz ? 0u : (uint16_t)(base_hz / rate - 1u);
  if (div > 255u) div = 255u;
  uint8_t gcode = range_code(cfg->gyro_range_dps, 250);
  uint8_t acode = range_code(cfg->accel_range_g, 2);
  sensor_status_t st = write_verified(dev, REG_PWR_MGMT_1, PWR_CLOCK_PLL_GYRO_X);
  if (st == SENSOR_OK) st = write_verified(dev, REG_SMPLRT_DIV, (uint8_t)div);
  if (st == SENSOR_OK) st = write_verified(dev, REG_CONFIG, dlpf);
  if (st == SENSOR_OK) st = write_verified(dev, REG_GYRO_CONFIG, (uint8_t)(gcode << 3));
  if (st == SENSOR_OK) st = write_verified(dev, REG_ACCEL_CONFIG, (uint8_t)(acode << 3));
  if (st != SENSOR_OK) return st;
  dev->accel_scale = (float)(2u << acode) * G0_M_S2 / 32768.0f;
  dev->gyro_scale = DEG_TO_RAD / gyro_lsb_per_dps[gcode];
  dev->frozen_reads = cfg->frozen_reads;
  dev->same_count = 0;
  return SENSOR_OK;
}

static int16_t be16(const uint8_t *p) { return (int16_t)(((uint16_t)p[0] << 8) | p[1]); }

/* accel x or y (the burst's first four bytes) at either end of the range */
static bool accel_xy_clipped(const uint8_t *raw) {
  const int16_t x = be16(raw), y = be16(raw + 2);
  return x == INT16_MAX || x == INT16_MIN || y == INT16_MAX || y == INT16_MIN;
}

/* Compares the bytes read at offset `at` of the burst with those last seen. */
static void note_output(mpu6050_t *dev, const uint8_t *raw, uint8_t at, uint8_t n) {
  if (memcmp(raw, dev->last + at, n) == 0) {
    if (dev->same_count < 0xFFFFu) dev->same_count++;
  } else {
    dev->same_count = 0;
    memcpy(dev->last + at, raw, n);
  }
}

static sensor_status_t frozen_check(const mpu6050_t *dev) {
  return dev->frozen_reads && dev->same_count >= dev->frozen_reads ? SENSOR_FROZEN : SENSOR_OK;
}

static const uint8_t burst_reg = REG_ACCEL_XOUT_H, gyro_z_reg = REG_GYRO_ZOUT_H;

void mpu6050_read_txn(const mpu6050_t *dev, bool full, uint8_t *raw, hal_i2c_txn_t *x) {
  /* every field, skip_mask too: a queue slot may have held an MPRLS trigger (its skip mask) */
  *x = (hal_i2c_txn_t){dev->addr, full ? &burst_reg : &gyro_z_reg, 1, raw,
                       full ? MPU6050_BURST_BYTES : 2u, HAL_I2C_PENDING, 0};
}

static sensor_status_t convert_gyro_z(mpu6050_t *dev, const uint8_t *raw, mpu6050_sample_t *out) {
  note_output(dev, raw, REG_GYRO_ZOUT_H - REG_ACCEL_XOUT_H, 2);
  out->gyro_rad_s[2] = (float)be16(raw) * dev->gyro_scale;
  return frozen_check(dev);
}

static sensor_status_t convert_burst(mpu6050_t *dev, const uint8_t *raw, mpu6050_sample_t *out) {
  note_output(dev, raw, 0, MPU6050_BURST_BYTES);
  for (uint8_t i = 0; i < 3; ++i) {
    out->accel_m_s2[i] = (float)be16(raw + 2 * i) * dev->accel_scale;
    out->gyro_rad_s[i] = (float)be16(raw + 8 + 2 * i) * dev->gyro_scale;
  }
  out->temp_c = (float)be16(raw + 6) / 340.0f + 36.53f;
  out->accel_clipped = accel_xy_clipped(raw);
  return frozen_check(dev);
}

/* The loop's fusion uses accel x, y and gyro z: the other four values of the burst (about
 * 1,600 cycles of soft float) are only checked for frozen data. */
static sensor_status_t convert_planar(mpu6050_t *dev, const uint8_t *raw, mpu6050_sample_t *out) {
  note_output(dev, raw, 0, MPU6050_BURST_BYTES);
  out->accel_m_s2[0] = (float)be16(raw) * dev->accel_scale;
  out->accel_m_s2[1] = (float)be16(raw + 2) * dev->accel_scale;
  out->gyro_rad_s[2] = (float)be16(raw + 12) * dev->gyro_scale;
  out->accel_clipped = accel_xy_clipped(raw);
  return frozen_check(dev);
}

sensor_status_t mpu6050_read_done(mpu6050_t *dev, bool full, const uint8_t *raw,
                                  mpu6050_sample_t *out) {
  return full ? convert_planar(dev, raw, out) : convert_gyro_z(dev, raw, out);
}

sensor_status_t mpu6050_read_gyro_z(mpu6050_t *dev, mpu6050_sample_t *out) {
  uint8_t raw[2];
  sensor_status_t st = read_regs(dev, REG_GYRO_ZOUT_H, raw, sizeof raw);
  if (st != SENSOR_OK) return st;
  return convert_gyro_z(dev, raw, out);
}

sensor_status_t mpu6050_read(mpu6050_t *dev, mpu6050_sample_t *out) {
  uint8_t raw[MPU6050_BURST_BYTES];
  sensor_status_t st = read_regs(dev, REG_ACCEL_XOUT_H, raw, sizeof raw);
  if (st != SENSOR_OK) return st;
  return convert_burst(dev, raw, out);
}
