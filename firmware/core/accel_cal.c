#include "core/accel_cal.h"

#include <math.h>
#include <string.h>

#include "control/ctl_math.h" /* ctl_float */
#include "core/fixed_math.h"

void accel_cal_begin(accel_cal_t *c, const fusion_t *f) {
  memset(c, 0, sizeof *c);
  for (uint8_t i = 0; i < ACCEL_CAL_LINKS; ++i) c->gyro_bias[i] = f->link[i + 1].bias;
  c->due = 1u << 1;
}

/* 2^-20 m/s^2 to 2^-8, rounded (a floor would bias every sum by half a step, 0.2 mg), within
 * +-128 m/s^2. The shift by 12 as four steps up and a two-byte move: avr-gcc 5.4 makes a
 * constant shift of a 32-bit value that is no whole number of bytes a loop (12 steps here). */
#define ACCEL_Q8_LIMIT ((int32_t)INT16_MAX << 12)
__attribute__((noinline)) static int16_t accel_q8(int32_t a) {
  int32_t v = a + (1L << 11);
  v = v > ACCEL_Q8_LIMIT ? ACCEL_Q8_LIMIT : v < -ACCEL_Q8_LIMIT ? -ACCEL_Q8_LIMIT : v;
  return (int16_t)((int32_t)((uint32_t)v << 4) >> 16);
}

/* p / 2^15 rounded: a sum of Q15 x 2^-8 products to 2^-8 (the floor of q / 2^15 as the two
 * top bytes doubled and bit 15: no 15-step shift) */
__attribute__((noinline)) static int32_t q15_round(int32_t p) {
  const int32_t q = p + (1L << 14);
  return (q >> 16) * 2 + ((uint16_t)q >> 15);
}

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

uint8_t accel_cal_due(const accel_cal_t *c) { return c->due; }

void accel_cal_add_fx(accel_cal_t *c, const fusion_fx_imu_t in[FUSION_LINKS], uint16_t dt_q20,
                      uint8_t accel_mask) {
  if (!c->due) return;
  for (uint8_t i = 0; i < ACCEL_CAL_LINKS; ++i) {
    accel_cal_link_t *l = &c->link[i];
    const fusion_fx_imu_t *r = &in[i + 1];
    l->psi = fusion_turn(l->psi, r->gyro_z - c->gyro_bias[i], dt_q20); /* the rate that led up to these samples */
    if ((accel_mask & (2u << i)) && !r->accel_clipped) add_sample(l, r->accel);
  }
  c->due = (uint8_t)(c->due << 1); /* the next link; after the last, link 1 (the base IMU is never due) */
  if (c->due >= 1u << FUSION_LINKS) c->due = 1u << 1;
}

void accel_cal_add(accel_cal_t *c, const fusion_imu_t in[FUSION_LINKS], float dt_s, uint8_t accel_mask) {
  fusion_fx_imu_t fx[FUSION_LINKS];
  fusion_to_fixed(in, accel_mask, fx);
  const int32_t dt_q20 = fixed_of(dt_s, 20);
  accel_cal_add_fx(c, fx, (uint16_t)(dt_q20 < 0 ? 0 : dt_q20 > 65535 ? 65535 : dt_q20), accel_mask);
}

bool accel_cal_offset(const accel_cal_t *c, uint8_t link, float d[2]) {
  if (link == 0 || link >= FUSION_LINKS) return false; /* the base IMU: not observable */
  const accel_cal_link_t *l = &c->link[link - 1];
  if (l->n < ACCEL_CAL_MIN_SAMPLES) return false;
  /* On the sums, not the means (one division a link; the fit runs in the tick that takes
   * $acal_end): with n samples, C and S the sums of cos and sin psi, F and R those of f and
   * R(-psi)^T f, n^2 spread = n^2 - C^2 - S^2 and, as m_G m_G^T = |m_G|^2 I,
   * d = (mean f - m_G mean(R^T f)) / spread = (n F - [C S; -S C] R) / (n^2 spread). */
  float m[ACAL_SUMS];
  for (uint8_t k = 0; k < ACAL_SUMS; ++k) m[k] = ctl_float(l->sum[k], k <= ACAL_S ? 15 : 8);
  const float n = (float)l->n, n2 = n * n, cs = m[ACAL_C], sn = m[ACAL_S];
  const float spread_n2 = n2 - cs * cs - sn * sn;
  if (!(spread_n2 >= ACCEL_CAL_MIN_SPREAD * n2)) return false;
  /* finite: integer sums of at most 32767 samples over a spread of at least 0.02 n^2 */
  const float per = 1.0f / spread_n2, rx = m[ACAL_RX], ry = m[ACAL_RY];
  d[0] = (n * m[ACAL_FX] - (cs * rx + sn * ry)) * per;
  d[1] = (n * m[ACAL_FY] - (cs * ry - sn * rx)) * per;
  return true;
}

_Static_assert(SETTINGS_IMUS == FUSION_LINKS, "one settings offset per fusion link");

bool accel_cal_finish(accel_cal_t *c, settings_t *s) {
  if (!c->due) return false;
  c->due = 0;
  /* the new offsets of IMUs 1..3, each within the settings' range (the rest of s is valid
   * already: settings_validate() would check every field, ~5 k cycles on the AVR in the tick
   * that takes $acal_end) */
  float d[ACCEL_CAL_LINKS][2];
  for (uint8_t i = 0; i < ACCEL_CAL_LINKS; ++i) {
    if (!accel_cal_offset(c, (uint8_t)(i + 1u), d[i])) return false;
    for (uint8_t a = 0; a < 2; ++a) {
      d[i][a] += s->imu_accel_offset[i + 1][a];
      if (!(fabsf(d[i][a]) <= SETTINGS_ACCEL_OFFSET_MAX_M_S2)) return false; /* NaN too */
    }
  }
  memcpy(s->imu_accel_offset[1], d, sizeof d); /* read live every tick: the revision stays (settings.h) */
  return true;
}
