#include "core/fusion.h"

#include <math.h>

#include "exo_params.h"

#define PI_F 3.14159265f

static float wrap_pi(float a) {
  if (a > PI_F) a -= 2.0f * PI_F;
  if (a < -PI_F) a += 2.0f * PI_F;
  return a;
}

static float accel_angle(const fusion_imu_t *in) { return atan2f(-in->accel_x, -in->accel_y); }

void fusion_init(fusion_t *f, float dt_s, float tau_s, float bias_tau_s, uint8_t accel_every) {
  if (accel_every == 0) accel_every = 1;
  float dt_corr = dt_s * (float)accel_every;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    f->phi[i] = f->bias[i] = f->offset[i] = f->rate[i] = 0.0f;
  }
  f->dt_s = f->dt_nominal_s = dt_s;
  f->accel_every = accel_every;
  f->k_phi = dt_corr / tau_s;
  if (f->k_phi > 1.0f) f->k_phi = 1.0f;
  /* Second-order loop: bias integrator at 1/bias_tau of the angle loop's bandwidth. */
  f->k_bias = dt_corr / (tau_s * bias_tau_s);
  f->phase = 0;
  f->started = false;
  f->calib_n = f->calib_target = 0;
}

void fusion_calibrate_begin(fusion_t *f, uint16_t samples, float still_rad_s) {
  f->calib_target = samples ? samples : 1;
  f->calib_n = 0;
  f->still_rad_s = still_rad_s;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    f->calib_sum[i] = f->calib_ax[i] = f->calib_ay[i] = 0.0f;
  }
}

static void start_from_accel(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) f->phi[i] = accel_angle(&in[i]) - f->offset[i];
  f->started = true;
}

/* The still window's mean specific force: one sample's noise (~0.2 deg at the datasheet's
 * 400 ug/sqrt(Hz)) would otherwise be the starting angle, and a zero taken right after the
 * calibration would keep it as a mounting offset. */
static void start_from_window_mean(fusion_t *f) {
  fusion_imu_t mean[FUSION_LINKS];
  const float n = (float)f->calib_n;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    mean[i].gyro_z = 0.0f;
    mean[i].accel_x = f->calib_ax[i] / n;
    mean[i].accel_y = f->calib_ay[i] / n;
  }
  start_from_accel(f, mean);
}

fusion_calib_t fusion_calibrate_add(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    float w = in[i].gyro_z;
    if (f->calib_n == 0 || w < f->calib_min[i]) f->calib_min[i] = w;
    if (f->calib_n == 0 || w > f->calib_max[i]) f->calib_max[i] = w;
    f->calib_sum[i] += w;
    f->calib_ax[i] += in[i].accel_x;
    f->calib_ay[i] += in[i].accel_y;
  }
  f->calib_n++;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    if (f->calib_max[i] - f->calib_min[i] > 2.0f * f->still_rad_s) return FUSION_CALIB_NOT_STILL;
  }
  if (f->calib_n < f->calib_target) return FUSION_CALIB_BUSY;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) f->bias[i] = f->calib_sum[i] / (float)f->calib_n;
  start_from_window_mean(f);
  return FUSION_CALIB_DONE;
}

void fusion_update(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]) {
  if (!f->started) start_from_accel(f, in);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    f->rate[i] = in[i].gyro_z - f->bias[i];
    f->phi[i] += f->rate[i] * f->dt_s;
  }
  /* Link i takes its accelerometer correction when phase == i (mod N): at most one atan2f a
   * tick when N >= FUSION_LINKS, every link corrected once every N ticks. */
  for (uint8_t i = f->phase; i < FUSION_LINKS; i = (uint8_t)(i + f->accel_every)) {
    float e = wrap_pi(accel_angle(&in[i]) - f->offset[i] - f->phi[i]);
    f->phi[i] += f->k_phi * e;
    f->bias[i] -= f->k_bias * e;
  }
  f->phase = (uint8_t)(f->phase + 1u);
  if (f->phase >= f->accel_every) f->phase = 0;
}

void fusion_set_dt(fusion_t *f, float dt_s) {
  float lo = 0.25f * f->dt_nominal_s, hi = 4.0f * f->dt_nominal_s;
  if (!(dt_s == dt_s)) dt_s = f->dt_nominal_s; /* NaN */
  f->dt_s = dt_s < lo ? lo : (dt_s > hi ? hi : dt_s);
}

uint8_t fusion_accel_due(const fusion_t *f) {
  if (!f->started) return (uint8_t)((1u << FUSION_LINKS) - 1u);
  uint8_t mask = 0;
  for (uint8_t i = f->phase; i < FUSION_LINKS; i = (uint8_t)(i + f->accel_every)) {
    mask |= (uint8_t)(1u << i);
  }
  return mask;
}

/* sin and cos by their Taylor series to x^9 / x^10, for the joint angles (|x| <= 2.5 rad, clamped):
 * error below 1e-3, plenty for a correction of a few mg, and no libm sinf/cosf (~3.5 kB of
 * AVR flash). */
static void sin_cos_joint(float x, float *s, float *c) {
  if (x > 2.5f) x = 2.5f;
  if (x < -2.5f) x = -2.5f;
  const float x2 = x * x;
  *s = x * (1.0f - x2 * (1.0f / 6.0f) * (1.0f - x2 * (1.0f / 20.0f) * (1.0f - x2 * (1.0f / 42.0f) *
                                                                        (1.0f - x2 * (1.0f / 72.0f)))));
  *c = 1.0f - x2 * 0.5f * (1.0f - x2 * (1.0f / 12.0f) * (1.0f - x2 * (1.0f / 30.0f) *
                                                        (1.0f - x2 * (1.0f / 56.0f) * (1.0f - x2 * (1.0f / 90.0f)))));
}

/* v := R(-q) v, a vector of the frame of link j seen from link j + 1 (turned q further). */
static void to_next_link(float v[2], float q) {
  float s, c;
  sin_cos_joint(q, &s, &c);
  const float x = c * v[0] + s * v[1];
  v[1] = -s * v[0] + c * v[1];
  v[0] = x;
}

void fusion_remove_link_accel(const fusion_t *f, fusion_imu_t in[FUSION_LINKS], uint8_t mask) {
  static const float half[FUSION_LINKS - 1] = EXO_FINGER_LINK_HALF_LENGTH_M_INIT;
  if (!f->started || (mask & 0x0Eu) == 0u) return;
  uint8_t last = 0;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i)
    if (mask & (1u << i)) last = i;
  float joint[2] = {0.0f, 0.0f}; /* acceleration of the joint at the link's proximal end */
  for (uint8_t i = 1; i <= last; ++i) {
    if (i > 1) to_next_link(joint, f->phi[i] - f->phi[i - 1]);
    const float w = in[i].gyro_z - f->bias[i];
    const float alpha = (w - f->rate[i]) / f->dt_s;
    const float per_m[2] = {-w * w, alpha}; /* centripetal along -x, tangential along y */
    if (mask & (1u << i)) {
      in[i].accel_x -= joint[0] + half[i - 1] * per_m[0];
      in[i].accel_y -= joint[1] + half[i - 1] * per_m[1];
    }
    joint[0] += 2.0f * half[i - 1] * per_m[0];
    joint[1] += 2.0f * half[i - 1] * per_m[1];
  }
}

void fusion_zero(fusion_t *f) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    f->offset[i] += f->phi[i];
    f->phi[i] = 0.0f;
  }
}

void fusion_joint_angles(const fusion_t *f, float q[FUSION_JOINTS]) {
  for (uint8_t j = 0; j < FUSION_JOINTS; ++j) q[j] = f->phi[j + 1] - f->phi[j];
}

void fusion_joint_rates(const fusion_t *f, float qd[FUSION_JOINTS]) {
  for (uint8_t j = 0; j < FUSION_JOINTS; ++j) qd[j] = f->rate[j + 1] - f->rate[j];
}
