#include "core/fusion.h"

#include "control/ctl_math.h" /* ctl_float */
#include "control/ctl_rom.h"
#include "core/float_bits.h"
#include "exo_params.h"

#define PI_F 3.14159265f

/* ---- Table trigonometry: no libm atan2f (~3k cycles on the AVR) nor a long polynomial -------
 * Two small tables in flash, folded by the compiler (control/ctl_rom.h says where they live):
 * sin over [0, pi/2] in 64 steps (Q15; linear interpolation within h^2/8 = 7.5e-5) for the
 * joint rotations of the link acceleration, atan over [0, 1] in 128 steps (Q16; within
 * 1.2e-5 rad with the rounding) for the accelerometer angle. */
#define SIN_N 64
#define ATAN_N 128
#define SIN_Q15_AT(k) ((int16_t)((k) == SIN_N ? 32767 : 32768.0 * __builtin_sin((k) * (1.5707963267948966 / SIN_N)) + 0.5))
#define ATAN_Q16_AT(k) ((uint16_t)(65536.0 * __builtin_atan((k) * (1.0 / ATAN_N)) + 0.5))
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)
#define TAB64(F, k) TAB16(F, k), TAB16(F, k + 16), TAB16(F, k + 32), TAB16(F, k + 48)

#if CTL_TABLES_FOLDED
static const CTL_ROM int16_t sin_q15[SIN_N + 1] = {TAB64(SIN_Q15_AT, 0), SIN_Q15_AT(SIN_N)};
static const CTL_ROM uint16_t atan_q16[ATAN_N + 1] = {TAB64(ATAN_Q16_AT, 0), TAB64(ATAN_Q16_AT, 64),
                                                      ATAN_Q16_AT(ATAN_N)};
#define ENSURE_TABLES() ((void)0)
#else /* a compiler that cannot fold __builtin_sin (host builds only): filled on first use */
static int16_t sin_q15[SIN_N + 1];
static uint16_t atan_q16[ATAN_N + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= SIN_N; ++k) sin_q15[k] = SIN_Q15_AT(k);
  for (int k = 0; k <= ATAN_N; ++k) atan_q16[k] = ATAN_Q16_AT(k);
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
#endif

/* range tests on the bits (core/float_bits.h) */
#define PI_BITS 0x40490fdbUL  /* PI_F */
#define BITS_100 0x42c80000UL /* 100.0f */

/* r in [0, 1] as Q23 (0 .. 2^23), from the mantissa and exponent: no multiply. */
static uint32_t unit_q23(float r) {
  const uint32_t b = float_bits(r);
  const uint8_t e = (uint8_t)(b >> 23); /* r >= 0 */
  if (e < 104u) return 0u;              /* below 2^-23 */
  if (e >= 127u) return 0x800000UL;     /* 1 (and NaN: no shift out of range) */
  return ((b & 0x7fffffUL) | 0x800000UL) >> (127u - e);
}

/* atan2(y, x) in (-pi, pi], |error| < 1.5e-5 rad: octant reduction, one division, the table;
 * the octant's offsets in Q26 integers. 0 for (0, 0). */
static float table_atan2(float y, float x) {
  ENSURE_TABLES();
  const uint32_t by = float_bits(y), bx = float_bits(x);
  const float ay = bits_float(by & FLOAT_ABS_BITS), ax = bits_float(bx & FLOAT_ABS_BITS);
  const bool steep = (by & FLOAT_ABS_BITS) > (bx & FLOAT_ABS_BITS);
  if (!steep && (bx & FLOAT_ABS_BITS) == 0u) return 0.0f;
  const uint32_t r = unit_q23(steep ? ax / ay : ay / ax);
  int32_t a; /* atan of the ratio, Q26 */
  if (r >= 0x800000UL) {
    a = (int32_t)atan_q16[ATAN_N] << 10;
  } else {
    const uint8_t k = (uint8_t)(r >> 16); /* 2^23 / ATAN_N */
    const uint16_t frac = (uint16_t)r;
    const int16_t step = (int16_t)(atan_q16[k + 1] - atan_q16[k]);
    a = ((int32_t)atan_q16[k] << 10) + (((int32_t)step * frac) >> 6); /* Q16 << 10, Q32 >> 6 */
  }
  const int32_t half_pi = 105414357L, pi = 210828714L; /* Q26 */
  if (steep) a = half_pi - a;
  if (bx & FLOAT_SIGN_BIT) a = pi - a;
  if (by & FLOAT_SIGN_BIT) a = -a;
  return ctl_float(a, 26);
}

/* sin and cos of x from the table, |error| < 1.3e-4; x wraps by whole turns (0 for |x| >= 100
 * rad and NaN). The angle in 2^-24 turns: the quadrant, the sample and a 16-bit fraction. */
static int16_t sin_between(uint8_t k, int8_t dir, uint16_t frac) {
  const int16_t step = (int16_t)(sin_q15[k + dir] - sin_q15[k]);
  return (int16_t)(sin_q15[k] + (int16_t)(((int32_t)step * frac) >> 16));
}

static void table_sincos(float x, float *s, float *c) {
  ENSURE_TABLES();
  const uint32_t turn = (float_bits(x) & FLOAT_ABS_BITS) >= BITS_100
                            ? 0u
                            : (uint32_t)(int32_t)(x * (float)(16777216.0 / 6.283185307179586));
  const uint8_t k = (uint8_t)((turn >> 16) & (SIN_N - 1));
  const uint16_t frac = (uint16_t)turn;
  /* within the quadrant: sin forwards from sample k, cos = sin(pi/2 - angle) backwards */
  const int16_t sq = sin_between(k, 1, frac), cq = sin_between((uint8_t)(SIN_N - k), -1, frac);
  int16_t sv, cv;
  switch ((uint8_t)(turn >> 22) & 3u) {
    case 0: sv = sq, cv = cq; break;
    case 1: sv = cq, cv = (int16_t)-sq; break;
    case 2: sv = (int16_t)-sq, cv = (int16_t)-cq; break;
    default: sv = (int16_t)-cq, cv = sq; break;
  }
  *s = ctl_float(sv, 15);
  *c = ctl_float(cv, 15);
}

/* ---- The filter --------------------------------------------------------------------------- */

/* a in (-3 pi, 3 pi) into [-pi, pi]: the range test on the bits (|a| orders like them). */
static float wrap_pi(float a) {
  const uint32_t b = float_bits(a);
  if ((b & FLOAT_ABS_BITS) <= PI_BITS) return a;
  return (b & FLOAT_SIGN_BIT) ? a + 2.0f * PI_F : a - 2.0f * PI_F;
}

static float accel_angle(const fusion_imu_t *in) { return table_atan2(-in->accel_x, -in->accel_y); }

void fusion_init(fusion_t *f, float dt_s, float tau_s, float bias_tau_s, uint8_t accel_every) {
  if (accel_every == 0) accel_every = 1;
  float dt_corr = dt_s * (float)accel_every;
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    f->phi[i] = f->bias[i] = f->offset[i] = f->rate[i] = 0.0f;
  }
  f->dt_s = f->dt_nominal_s = dt_s;
  f->dt_min_s = 0.25f * dt_s;
  f->dt_max_s = 4.0f * dt_s;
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
  /* Link i takes its accelerometer correction when phase == i (mod N): at most one atan2 a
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
  /* the clamp on the bits: a float >= 0 orders like its bits as an int32, one < 0 is below
   * every positive one; NaN takes the period */
  const uint32_t b = float_bits(dt_s);
  if ((b & FLOAT_ABS_BITS) > FLOAT_INF_BITS) dt_s = f->dt_nominal_s;
  else if ((int32_t)b < (int32_t)float_bits(f->dt_min_s)) dt_s = f->dt_min_s;
  else if ((int32_t)b > (int32_t)float_bits(f->dt_max_s)) dt_s = f->dt_max_s;
  f->dt_s = dt_s;
}

uint8_t fusion_accel_due(const fusion_t *f) {
  if (!f->started) return (uint8_t)((1u << FUSION_LINKS) - 1u);
  uint8_t mask = 0;
  for (uint8_t i = f->phase; i < FUSION_LINKS; i = (uint8_t)(i + f->accel_every)) {
    mask |= (uint8_t)(1u << i);
  }
  return mask;
}

/* v := R(-q) v, a vector of the frame of link j seen from link j + 1 (turned q further). */
static void to_next_link(float v[2], float q) {
  float s, c;
  table_sincos(q, &s, &c);
  const float x = c * v[0] + s * v[1];
  v[1] = -s * v[0] + c * v[1];
  v[0] = x;
}

_Static_assert(EXO_FINGER_LINK_HALF_LENGTH_M_LEN == FUSION_LINKS - 1, "one half length per moving link");

void fusion_remove_link_accel(const fusion_t *f, fusion_imu_t in[FUSION_LINKS], uint8_t mask) {
  static const CTL_ROM float half[FUSION_LINKS - 1] = EXO_FINGER_LINK_HALF_LENGTH_M_INIT;
  static const CTL_ROM float length[FUSION_LINKS - 1] = {2.0f * EXO_FINGER_LINK_HALF_LENGTH_M_0,
                                                 2.0f * EXO_FINGER_LINK_HALF_LENGTH_M_1,
                                                 2.0f * EXO_FINGER_LINK_HALF_LENGTH_M_2};
  if (!f->started || (mask & 0x0Eu) == 0u) return;
  uint8_t last = 0;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i)
    if (mask & (1u << i)) last = i;
  const float inv_dt = 1.0f / f->dt_s; /* one division for the chain, not one a link */
  float joint[2] = {0.0f, 0.0f};       /* acceleration of the joint at the link's proximal end */
  for (uint8_t i = 1; i <= last; ++i) {
    if (i > 1) to_next_link(joint, f->phi[i] - f->phi[i - 1]);
    const float w = in[i].gyro_z - f->bias[i];
    /* per metre along the link: centripetal along -x, tangential along y */
    const float per_m[2] = {-(w * w), (w - f->rate[i]) * inv_dt};
    if (mask & (1u << i)) { /* the centre's acceleration, half a link out */
      in[i].accel_x -= joint[0] + half[i - 1] * per_m[0];
      in[i].accel_y -= joint[1] + half[i - 1] * per_m[1];
    }
    if (i == last) break;
    joint[0] += length[i - 1] * per_m[0]; /* on to the distal joint */
    joint[1] += length[i - 1] * per_m[1];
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
