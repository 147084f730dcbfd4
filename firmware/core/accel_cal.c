#include "core/accel_cal.h"

#include <math.h>
#include <string.h>

#include "control/ctl_math.h" /* ctl_float */
#include "core/fixed_math.h"

void accel_cal_begin(accel_cal_t *c, const fusion_t *f) {
  memset(c, 0, sizeof *c);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) c->gyro_bias[i] = f->link[i].bias;
  c->active = true;
}

/* 2^-20 m/s^2 to 2^-8, rounded (a floor would bias every sum by half a step, 0.2 mg), within
 * +-128 m/s^2 */
__attribute__((noinline)) static int16_t accel_q8(int32_t a) {
  const int32_t v = (a + (1L << 11)) >> 12;
  return v > INT16_MAX ? INT16_MAX : v < -INT16_MAX ? -INT16_MAX : (int16_t)v;
}

/* p / 2^15 rounded: a sum of Q15 x 2^-8 products to 2^-8 */
static int32_t q15_round(int32_t p) { return (p + (1L << 14)) >> 15; }

static void add_sample(accel_cal_link_t *l, const int32_t accel[2]) {
  if (l->n >= ACCEL_CAL_MAX_SAMPLES) return;
  l->n++;
  int16_t s, c;
  fusion_sincos_q15(l->psi, &s, &c);
  const int16_t fx = accel_q8(accel[0]), fy = accel_q8(accel[1]);
  /* R(-psi) = [c s; -s c], so R(-psi)^T f = (c fx - s fy, s fx + c fy) */
  const int32_t x[ACAL_SUMS] = {c, s, fx, fy,
                                q15_round((int32_t)c * fx - (int32_t)s * fy),
                                q15_round((int32_t)s * fx + (int32_t)c * fy)};
  for (uint8_t k = 0; k < ACAL_SUMS; ++k) l->sum[k] += x[k];
}

uint8_t accel_cal_due(const accel_cal_t *c) {
  return c->active ? (uint8_t)(((1u << FUSION_LINKS) - 1u) & ~1u) : 0u; /* links 1..3 */
}

void accel_cal_add_fx(accel_cal_t *c, const fusion_fx_imu_t in[FUSION_LINKS], uint16_t dt_q20,
                      uint8_t accel_mask) {
  if (!c->active) return;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i) { /* the base IMU does not turn in the sweep */
    accel_cal_link_t *l = &c->link[i];
    l->psi = fusion_turn(l->psi, in[i].gyro_z - c->gyro_bias[i], dt_q20); /* the rate that led up to these samples */
    if (accel_mask & (1u << i)) add_sample(l, in[i].accel);
  }
}

void accel_cal_add(accel_cal_t *c, const fusion_imu_t in[FUSION_LINKS], float dt_s, uint8_t accel_mask) {
  fusion_fx_imu_t fx[FUSION_LINKS];
  fusion_to_fixed(in, accel_mask, fx);
  const int32_t dt_q20 = fixed_of(dt_s, 20);
  accel_cal_add_fx(c, fx, (uint16_t)(dt_q20 < 0 ? 0 : dt_q20 > 65535 ? 65535 : dt_q20), accel_mask);
}

bool accel_cal_offset(const accel_cal_t *c, uint8_t link, float d[2]) {
  if (link >= FUSION_LINKS) return false;
  const accel_cal_link_t *l = &c->link[link];
  if (l->n < ACCEL_CAL_MIN_SAMPLES) return false;
  /* the means, once: sums of Q15 (cos, sin) and 2^-8 m/s^2 over n samples */
  float m[ACAL_SUMS];
  const float per_sample = 1.0f / (float)l->n;
  for (uint8_t k = 0; k < ACAL_SUMS; ++k) m[k] = ctl_float(l->sum[k], k <= ACAL_S ? 15 : 8) * per_sample;
  const float mc = m[ACAL_C], ms = m[ACAL_S];
  const float spread = 1.0f - mc * mc - ms * ms;
  if (!(spread >= ACCEL_CAL_MIN_SPREAD)) return false;
  /* With m_G = [mc ms; -ms mc], m_G m_G^T = (1 - spread) I, so d = mean(f) - m_G w with
   * w = (mean(R^T f) - m_G^T mean(f)) / spread is d = (mean(f) - m_G mean(R^T f)) / spread. */
  const float rx = m[ACAL_RX], ry = m[ACAL_RY];
  const float dx = (m[ACAL_FX] - (mc * rx + ms * ry)) / spread;
  const float dy = (m[ACAL_FY] - (mc * ry - ms * rx)) / spread;
  if (!isfinite(dx) || !isfinite(dy)) return false;
  d[0] = dx;
  d[1] = dy;
  return true;
}

bool accel_cal_finish(accel_cal_t *c, settings_t *s) {
  if (!c->active) return false;
  c->active = false;
  settings_t trial = *s;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i) {
    float d[2];
    if (!accel_cal_offset(c, i, d)) return false;
    trial.imu_accel_offset[i][0] += d[0];
    trial.imu_accel_offset[i][1] += d[1];
  }
  if (settings_validate(&trial) != SETTINGS_FIELD_NONE) return false;
  *s = trial;
  return true;
}
