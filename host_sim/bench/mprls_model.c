#include "mprls_model.h"

#include <math.h>
#include <string.h>

#define COUNTS_MIN 1677722.0   /* 10 % of 2^24 */
#define COUNTS_SPAN 13421772.0 /* 80 % of 2^24 */

void mprls_model_init(mprls_model_t *m, double p_min_pa, double p_max_pa, double p_ref_pa,
                      uint32_t conversion_us) {
  memset(m, 0, sizeof *m);
  m->p_min_pa = p_min_pa;
  m->p_max_pa = p_max_pa;
  m->p_ref_pa = p_ref_pa;
  m->conversion_us = conversion_us;
  m->output = mprls_model_counts(m, 0.0);
}

uint32_t mprls_model_counts(const mprls_model_t *m, double gauge_pa) {
  double p = gauge_pa + m->p_ref_pa;
  double c = COUNTS_MIN + (p - m->p_min_pa) * COUNTS_SPAN / (m->p_max_pa - m->p_min_pa);
  c = floor(c + 0.5);
  if (c < 0.0) c = 0.0;
  if (c > 16777215.0) c = 16777215.0;
  return (uint32_t)c;
}

void mprls_model_advance(mprls_model_t *m, uint64_t now_us) {
  if (!m->busy || now_us < m->done_at_us) return;
  m->busy = false;
  m->conversions++;
  if (!m->faults.frozen) m->output = mprls_model_counts(m, m->pressure_pa);
}

static hal_i2c_status_t model_write(void *model, const uint8_t *data, uint8_t n, uint64_t now_us) {
  mprls_model_t *m = (mprls_model_t *)model;
  mprls_model_advance(m, now_us);
  if (n == 3 && data[0] == 0xAA && data[1] == 0x00 && data[2] == 0x00 && !m->busy) {
    m->busy = true;
    m->done_at_us = now_us + m->conversion_us;
  }
  return HAL_I2C_OK;
}

static void model_read(void *model, uint8_t *data, uint8_t n, uint64_t now_us) {
  mprls_model_t *m = (mprls_model_t *)model;
  mprls_model_advance(m, now_us);
  uint8_t status = MPRLS_STATUS_POWERED;
  if (m->busy) status |= MPRLS_STATUS_BUSY;
  if (m->integrity_fail) status |= MPRLS_STATUS_INTEGRITY;
  if (m->saturation) status |= MPRLS_STATUS_SATURATION;
  uint8_t frame[4] = {status, (uint8_t)(m->output >> 16), (uint8_t)(m->output >> 8),
                      (uint8_t)m->output};
  for (uint8_t i = 0; i < n; ++i) data[i] = i < 4 ? frame[i] : 0xFFu;
}

bench_device_t mprls_model_device(mprls_model_t *m, uint8_t addr, int8_t channel) {
  bench_device_t d = {addr, channel, &m->faults, m, model_write, model_read};
  return d;
}
