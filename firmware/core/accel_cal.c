#include "core/accel_cal.h"

#include <math.h>
#include <string.h>

void accel_cal_begin(accel_cal_t *c, const float gyro_bias[FUSION_LINKS]) {
  memset(c, 0, sizeof *c);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    c->link[i].cos_psi = 1.0f;
    c->gyro_bias[i] = gyro_bias[i];
  }
  c->active = true;
}

/* psi += a, by the small-angle rotation of (cos, sin) and a renormalisation: no sinf/cosf a
 * tick (a is a few mrad at most). */
static void turn(accel_cal_link_t *l, float a) {
  const float c = l->cos_psi - a * l->sin_psi - 0.5f * a * a * l->cos_psi;
  const float s = l->sin_psi + a * l->cos_psi - 0.5f * a * a * l->sin_psi;
  const float k = 1.5f - 0.5f * (c * c + s * s); /* one Newton step towards unit length */
  l->cos_psi = k * c;
  l->sin_psi = k * s;
}

static void add_sample(accel_cal_link_t *l, float fx, float fy) {
  if (l->n == 0xFFFFu) return;
  l->n++;
  const float w = 1.0f / (float)l->n;
  const float c = l->cos_psi, s = l->sin_psi;
  /* R(-psi) = [c s; -s c], so R(-psi)^T f = (c fx - s fy, s fx + c fy) */
  const float x[ACAL_MEANS] = {c, s, fx, fy, c * fx - s * fy, s * fx + c * fy};
  for (uint8_t k = 0; k < ACAL_MEANS; ++k) l->m[k] += (x[k] - l->m[k]) * w;
}

uint8_t accel_cal_due(const accel_cal_t *c) {
  return c->active ? (uint8_t)(((1u << FUSION_LINKS) - 1u) & ~1u) : 0u; /* links 1..3 */
}

void accel_cal_add(accel_cal_t *c, const fusion_imu_t in[FUSION_LINKS], float dt_s, uint8_t accel_mask) {
  if (!c->active) return;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i) { /* the base IMU does not turn in the sweep */
    accel_cal_link_t *l = &c->link[i];
    turn(l, (in[i].gyro_z - c->gyro_bias[i]) * dt_s); /* the rate that led up to these samples */
    if (accel_mask & (1u << i)) add_sample(l, in[i].accel_x, in[i].accel_y);
  }
}

bool accel_cal_offset(const accel_cal_t *c, uint8_t link, float d[2]) {
  if (link >= FUSION_LINKS) return false;
  const accel_cal_link_t *l = &c->link[link];
  const float mc = l->m[ACAL_C], ms = l->m[ACAL_S], fx = l->m[ACAL_FX], fy = l->m[ACAL_FY];
  const float spread = 1.0f - mc * mc - ms * ms;
  if (l->n < ACCEL_CAL_MIN_SAMPLES || !(spread >= ACCEL_CAL_MIN_SPREAD)) return false;
  /* m_G^T mean(f) with m_G = [mc ms; -ms mc] */
  const float gx = mc * fx - ms * fy, gy = ms * fx + mc * fy;
  const float wx = (l->m[ACAL_RX] - gx) / spread, wy = (l->m[ACAL_RY] - gy) / spread;
  const float dx = fx - (mc * wx + ms * wy);
  const float dy = fy - (-ms * wx + mc * wy);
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
