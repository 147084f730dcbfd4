#include "mpu6050_model.h"

#include <math.h>
#include <string.h>

#include "drivers/mpu6050_regs.h"

#define G0 9.80665
#define PI 3.14159265358979323846

/* DLPF_CFG 0..6 bandwidth (Hz, gyro) as in the register map; 7 is reserved (taken as 0). */
static const double dlpf_bandwidth_hz[8] = {256, 188, 98, 42, 20, 10, 5, 256};
static const double accel_lsb_per_g[4] = {16384, 8192, 4096, 2048};
static const double gyro_lsb_per_dps[4] = {131, 65.5, 32.8, 16.4};

static void power_on_defaults(mpu6050_model_t *m) {
  memset(m->regs, 0, sizeof m->regs);
  m->regs[REG_PWR_MGMT_1] = PWR_SLEEP;
  m->pointer = 0;
  m->filt_primed = false;
}

void mpu6050_model_init(mpu6050_model_t *m) {
  memset(m, 0, sizeof *m);
  m->who_am_i = 0x68;
  m->temp_c = 25.0;
  m->accel_m_s2[2] = G0;
  power_on_defaults(m);
}

static uint8_t dlpf_cfg(const mpu6050_model_t *m) { return m->regs[REG_CONFIG] & 0x07u; }

double mpu6050_model_rate_hz(const mpu6050_model_t *m) {
  if (m->regs[REG_PWR_MGMT_1] & PWR_SLEEP) return 0.0;
  uint8_t cfg = dlpf_cfg(m);
  double gyro_rate = (cfg == 0 || cfg == 7) ? 8000.0 : 1000.0;
  return gyro_rate / (1.0 + m->regs[REG_SMPLRT_DIV]);
}

static int16_t saturate16(double x) {
  double r = floor(x + 0.5);
  if (r > 32767.0) return 32767;
  if (r < -32768.0) return -32768;
  return (int16_t)r;
}

static void put16(uint8_t *p, int16_t v) {
  p[0] = (uint8_t)((uint16_t)v >> 8);
  p[1] = (uint8_t)((uint16_t)v & 0xFFu);
}

/* One output sample: first-order low-pass at the DLPF bandwidth, then quantise. */
static void latch_sample(mpu6050_model_t *m, double dt_s) {
  double in[7] = {m->accel_m_s2[0], m->accel_m_s2[1], m->accel_m_s2[2], m->temp_c,
                  m->gyro_rad_s[0], m->gyro_rad_s[1], m->gyro_rad_s[2]};
  double alpha = 1.0 - exp(-2.0 * PI * dlpf_bandwidth_hz[dlpf_cfg(m)] * dt_s);
  for (int i = 0; i < 7; ++i) {
    m->filt[i] = m->filt_primed ? m->filt[i] + alpha * (in[i] - m->filt[i]) : in[i];
  }
  m->filt_primed = true;
  m->samples++;
  if (m->faults.frozen) return;
  double a_scale = accel_lsb_per_g[(m->regs[REG_ACCEL_CONFIG] >> 3) & 3u] / G0;
  double g_scale = gyro_lsb_per_dps[(m->regs[REG_GYRO_CONFIG] >> 3) & 3u] * 180.0 / PI;
  uint8_t *out = &m->regs[REG_ACCEL_XOUT_H];
  for (int i = 0; i < 3; ++i) put16(out + 2 * i, saturate16(m->filt[i] * a_scale));
  put16(out + 6, saturate16((m->filt[3] - 36.53) * 340.0));
  for (int i = 0; i < 3; ++i) put16(out + 8 + 2 * i, saturate16(m->filt[4 + i] * g_scale));
}

/* The first instant of the device's sample grid, clock_phase_q16 / 2^16 of a period past each
 * multiple of it from the world's start, after t_us. */
static uint64_t grid_after(const mpu6050_model_t *m, uint64_t t_us, uint64_t period_us) {
  const uint64_t phase_us = (period_us * m->clock_phase_q16) >> 16;
  const uint64_t k = t_us < phase_us ? 0u : (t_us - phase_us) / period_us + 1u;
  return phase_us + k * period_us;
}

void mpu6050_model_advance(mpu6050_model_t *m, uint64_t now_us) {
  const double rate = mpu6050_model_rate_hz(m);
  uint64_t period_us = rate > 0.0 ? (uint64_t)(1e6 / rate + 0.5) : 0u;
  if (rate > 0.0 && period_us == 0) period_us = 1;
  if (period_us != m->period_us) { /* woken, put to sleep or reconfigured since the last call */
    m->period_us = period_us;
    if (period_us) m->next_sample_us = grid_after(m, m->last_us, period_us);
  }
  if (now_us > m->last_us) m->last_us = now_us;
  if (!period_us) return;
  /* Bounded catch-up, on the grid: after a long jump only the last samples matter to a
   * first-order filter. */
  if (m->next_sample_us + 64u * period_us < now_us)
    m->next_sample_us += ((now_us - 64u * period_us - m->next_sample_us) / period_us) * period_us;
  while (m->next_sample_us <= now_us) {
    latch_sample(m, (double)period_us * 1e-6);
    m->next_sample_us += period_us;
  }
}

static void write_register(mpu6050_model_t *m, uint8_t reg, uint8_t value) {
  if (reg == REG_WHO_AM_I || (reg >= REG_ACCEL_XOUT_H && reg < REG_ACCEL_XOUT_H + 14)) return;
  if (reg == REG_PWR_MGMT_1 && (value & PWR_RESET)) {
    power_on_defaults(m);
    m->resets++;
    return;
  }
  m->regs[reg] = value;
}

static hal_i2c_status_t model_write(void *model, const uint8_t *data, uint8_t n, uint64_t now_us) {
  mpu6050_model_t *m = (mpu6050_model_t *)model;
  mpu6050_model_advance(m, now_us);
  if (n == 0) return HAL_I2C_OK;
  m->pointer = data[0] & (MPU6050_MODEL_REGS - 1);
  for (uint8_t i = 1; i < n; ++i) {
    write_register(m, m->pointer, data[i]);
    m->pointer = (uint8_t)((m->pointer + 1u) & (MPU6050_MODEL_REGS - 1));
  }
  return HAL_I2C_OK;
}

static void model_read(void *model, uint8_t *data, uint8_t n, uint64_t now_us) {
  mpu6050_model_t *m = (mpu6050_model_t *)model;
  mpu6050_model_advance(m, now_us);
  for (uint8_t i = 0; i < n; ++i) {
    data[i] = m->pointer == REG_WHO_AM_I ? m->who_am_i : m->regs[m->pointer];
    m->pointer = (uint8_t)((m->pointer + 1u) & (MPU6050_MODEL_REGS - 1));
  }
}

bench_device_t mpu6050_model_device(mpu6050_model_t *m, uint8_t addr, int8_t channel) {
  bench_device_t d = {addr, channel, &m->faults, m, model_write, model_read};
  return d;
}
