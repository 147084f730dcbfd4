#include "core/fusion.h"

#include <string.h>

#include "control/ctl_kernels.h" /* ctl_sincos_q15, ctl_mul_s32_u16 */
#include "control/ctl_math.h"    /* ctl_float */
#include "control/ctl_rom.h"
#include "core/fixed_math.h"
#include "exo_params.h"

/* angles in 2^-28 rad */
#define PI_Q28 843314857L
#define HALF_PI_Q28 421657428L
#define TWO_PI_Q28 1686629713L

/* into [-pi, pi]: a is a sum or difference of two angles in that range (out of line: flash) */
__attribute__((noinline)) static int32_t wrap_pi(int32_t a) {
  if (a > PI_Q28) return a - TWO_PI_Q28;
  if (a < -PI_Q28) return a + TWO_PI_Q28;
  return a;
}

/* ---- Table trigonometry: no libm (atan2f ~3k cycles on the AVR), no float --------------------
 * sin/cos: control's quarter-wave table and kernel (control/ctl_kernels.h, |error| < 2e-5, about
 * a quarter of the cycles of a parabola through this file's old 1/32 table). atan: a small table
 * in flash, folded by the compiler (control/ctl_rom.h says where it lives), of the odd function
 * atan(x) - (pi/4) x over [0, 33/32] sampled every 1/32 (2^-18 rad; at most 0.071, so 16 bits
 * hold it finely), read by quadratic interpolation (quad_step). The step is a power of two: the
 * index is the argument's top bits. */
#define ATAN_N 33
#define ATAN_DEV_AT(k) \
  ((int16_t)__builtin_floor(262144.0 * (__builtin_atan((k) / 32.0) - 0.7853981633974483 * (k) / 32.0) + 0.5))
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)

#if CTL_TABLES_FOLDED
static const CTL_ROM int16_t atan_dev[ATAN_N + 1] = {TAB16(ATAN_DEV_AT, 0), TAB16(ATAN_DEV_AT, 16),
                                                     ATAN_DEV_AT(32), ATAN_DEV_AT(33)};
#define ENSURE_TABLES() ((void)0)
#else /* a compiler that cannot fold __builtin_atan (host builds only): filled on first use */
static int16_t atan_dev[ATAN_N + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= ATAN_N; ++k) atan_dev[k] = ATAN_DEV_AT(k);
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
#endif

/* 2^17 (f(k + t) - tab[k]) for a table of an odd function f (tab[-1] = -tab[1]), t the fraction
 * of a step in 2^-16: the parabola through samples k - 1, k, k + 1, t (s1 - sm) + t^2 (s1 - 2 s0
 * + sm), within 2e-6 of a unit on this table. */
static int32_t quad_step(const CTL_ROM int16_t *tab, uint8_t k, uint16_t t) {
  const int16_t s0 = tab[k], s1 = tab[k + 1], sm = k ? tab[k - 1] : (int16_t)-tab[1];
  /* products of 16-bit locals: avr-gcc's 16 x 16 helpers, which leave this function a leaf */
  /* in unsigned 16-bit arithmetic: 2 s0 exceeds a 16-bit int (the AVR's), the sum does not */
  const int16_t d1 = (int16_t)(s1 - sm), d2 = (int16_t)((uint16_t)s1 - 2u * (uint16_t)s0 + (uint16_t)sm);
  const uint16_t tt = (uint16_t)(((uint32_t)t * t) >> 16);
  return (int32_t)d1 * (int32_t)t + (int32_t)d2 * (int32_t)tt;
}

/* (num / den) 2^18 rounded down, num <= den < 2^31: 18 steps of a restoring division (the
 * 32-bit library division takes all 32 and ~600 cycles) */
__attribute__((noinline)) static uint32_t ratio_q18(uint32_t num, uint32_t den) {
  if (num >= den) return 1ul << 18;
  uint32_t q = 0;
  for (uint8_t i = 0; i < 18; ++i) {
    num <<= 1;
    q <<= 1;
    if (num >= den) {
      num -= den;
      q |= 1u;
    }
  }
  return q;
}

/* atan2(y, x) in [-pi, pi], |error| < 1e-5 rad (8.6e-6 all round on readings of 3-7 m/s^2):
 * octant reduction, the ratio, (pi/4) r plus the table's deviation. 0 for (0, 0). */
static int32_t atan2_q28(int32_t y, int32_t x) {
  ENSURE_TABLES();
  const uint32_t ax = x < 0 ? -(uint32_t)x : (uint32_t)x, ay = y < 0 ? -(uint32_t)y : (uint32_t)y;
  const bool steep = ay > ax;
  if (!steep && ax == 0u) return 0;
  const uint32_t r = ratio_q18(steep ? ax : ay, steep ? ay : ax);
  /* (pi/4) r: r 2^10 (51472 / 2^16 = 0.785400 pi/4 in 2^-28 rad per 2^-18) */
  int32_t a = fixed_scale_u16((int32_t)(r << 10), 51472u);
  const uint8_t k = (uint8_t)((uint16_t)(r >> 8) >> 5); /* 2^18 / 32 */
  const int32_t dev = ((int32_t)atan_dev[k] << 16) + (quad_step(atan_dev, k, (uint16_t)((uint16_t)r << 3)) >> 1);
  a += dev >> 6; /* 2^-34 rad to 2^-28 */
  if (steep) a = HALF_PI_Q28 - a;
  if (x < 0) a = PI_Q28 - a;
  return y < 0 ? -a : a;
}

void fusion_sincos_q15(int32_t x, int16_t *s, int16_t *c) {
  /* 2^-28 rad to control's table angle (2^24 a quarter turn): x (2/pi) 2^-4, 2/pi as 41721 / 2^16
   * plus the 0.5 / 2^16 that rounding down left (x / 2^17): 3.3e-7 relative, 1e-6 rad at pi */
  const int32_t t = ctl_mul_s32_u16(x, 41721u) + ((int16_t)(x >> 16) >> 1);
  ctl_sincos_q15(t >> 4, s, c);
}

int32_t fusion_turn(int32_t angle, int32_t rate, uint16_t dt_q20) {
  /* rate dt in 2^-28 rad = rate 2^-24 dt_q20 2^-20 2^28 = (rate dt_q20) / 2^16; the MPU6050's
   * +-35 rad/s over at most 62.5 ms is 2.2 rad: the sum stays within wrap_pi's +-3 pi */
  return wrap_pi(angle + fixed_scale_u16(rate, dt_q20));
}

/* ---- The filter --------------------------------------------------------------------------- */

/* microseconds in 2^-20 s: us 1.048576 (3184 / 2^16 = 0.048584), within 62.5 ms */
__attribute__((noinline)) static uint16_t q20_of_us(uint32_t us) {
  const uint16_t u = us > 62499u ? 62499u : (uint16_t)us;
  return (uint16_t)(u + (uint16_t)(((uint32_t)u * 3184u) >> 16));
}

__attribute__((noinline)) static uint16_t q_u16(float x, float scale) {
  const float v = x * scale + 0.5f;
  if (!(v >= 0.0f)) return 0;
  return v >= 65535.0f ? 65535u : (uint16_t)v;
}

void fusion_init(fusion_t *f, float dt_s, float tau_s, float bias_tau_s, uint8_t accel_every) {
  memset(f, 0, sizeof *f);
  if (accel_every == 0) accel_every = 1;
  f->accel_every = accel_every;
  const uint16_t dt_us = q_u16(dt_s, 1e6f);
  f->dt_q20 = f->dt_nominal_q20 = q20_of_us(dt_us);
  f->inv_dt_q4 = f->inv_dt_nominal_q4 = (uint16_t)(16000000ul / (dt_us ? dt_us : 1u)); /* 16 / dt */
  const float k_phi = dt_s * (float)accel_every / tau_s;
  f->k_phi_q16 = q_u16(k_phi, 65536.0f); /* at most 1 (65535/65536) */
  /* Second-order loop: bias integrator at 1/bias_tau of the angle loop's bandwidth. */
  f->k_bias_q20 = q_u16(k_phi / bias_tau_s, 1048576.0f);
}

void fusion_calibrate_begin(fusion_t *f, uint16_t samples, float still_rad_s) {
  f->calib_target = samples ? samples : 1;
  f->calib_n = 0;
  f->still_q16 = q_u16(still_rad_s, 65536.0f);
}

/* phi := the accelerometer's angle, atan2(-f_x, -f_y) less the mounting offset */
static void start_link(fusion_link_t *l, const int32_t accel[2]) {
  l->phi = wrap_pi(atan2_q28(-accel[0], -accel[1]) - l->offset);
}

static void start_from_accel(fusion_t *f, const fusion_fx_imu_t in[FUSION_LINKS]) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) start_link(&f->link[i], in[i].accel);
  f->started = true;
}

fusion_calib_t fusion_calibrate_add_fx(fusion_t *f, const fusion_fx_imu_t in[FUSION_LINKS]) {
  bool moved = false;
  const fusion_fx_imu_t *r = in;
  for (fusion_link_t *l = f->link; l < f->link + FUSION_LINKS; ++l, ++r) {
    const int32_t w = r->gyro_z >> 8; /* 2^-16 rad/s */
    if (f->calib_n == 0) { /* a new window */
      l->calib_first = w;
      l->calib_sum = l->calib_f[0] = l->calib_f[1] = 0;
    }
    const int32_t d = w - l->calib_first;
    if (d > f->still_q16 || d < -(int32_t)f->still_q16) moved = true;
    l->calib_sum += w;
    l->calib_f[0] += r->accel[0] >> 8;
    l->calib_f[1] += r->accel[1] >> 8;
  }
  f->calib_n++;
  if (moved) return FUSION_CALIB_NOT_STILL;
  if (f->calib_n < f->calib_target) return FUSION_CALIB_BUSY;
  const int32_t n = (int32_t)f->calib_n;
  for (fusion_link_t *l = f->link; l < f->link + FUSION_LINKS; ++l) {
    l->bias = (l->calib_sum / n) * 256; /* 2^-16 rad/s -> 2^-24 (|w| < 128 rad/s: no overflow) */
    /* The still window's mean specific force: one sample's noise (~0.2 deg at the datasheet's
     * 400 ug/sqrt(Hz)) would otherwise be the starting angle, and a zero taken right after the
     * calibration would keep it as a mounting offset. (The angle needs only the ratio: the
     * mean stays in 2^-12 m/s^2.) */
    const int32_t mean[2] = {l->calib_f[0] / n, l->calib_f[1] / n};
    start_link(l, mean);
  }
  f->started = true;
  return FUSION_CALIB_DONE;
}

fusion_calib_t fusion_calibrate_add(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]) {
  fusion_fx_imu_t fx[FUSION_LINKS];
  fusion_to_fixed(in, (uint8_t)((1u << FUSION_LINKS) - 1u), fx);
  return fusion_calibrate_add_fx(f, fx);
}

void fusion_update_fx(fusion_t *f, const fusion_fx_imu_t in[FUSION_LINKS]) {
  if (!f->started) start_from_accel(f, in);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    fusion_link_t *l = &f->link[i];
    l->rate = in[i].gyro_z - l->bias;
    l->phi = wrap_pi(l->phi + fixed_scale_u16(l->rate, f->dt_q20)); /* fusion_turn, inline */
  }
  /* Link i takes its accelerometer correction when phase == i (mod N): at most one atan2 a
   * tick when N >= FUSION_LINKS, every link corrected once every N ticks but at a turn of the
   * pattern, below (or the links of fusion_correct_links()). */
  const uint8_t due = fusion_accel_due(f);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    if (!(due & (1u << i)) || in[i].accel_clipped) continue;
    fusion_link_t *l = &f->link[i];
    const int32_t phi = l->phi;
    start_link(l, in[i].accel);
    const int32_t e = wrap_pi(l->phi - phi);
    l->phi = wrap_pi(phi + fixed_scale_u16(e, f->k_phi_q16));
    /* 2^-28 rad times a 2^-20 gain is 2^-32 after the product: 2^-24 rad/s a byte down, rounded */
    l->bias -= (fixed_scale_u16(e, f->k_bias_q20) + 128) >> 8;
  }
  /* the next round; every FUSION_TURN_ROUNDS-th skips phase 0 (link 0's, the hand's): every
   * other link's correction comes one tick early from then on (N = 1: link 0 waits a tick) */
  uint8_t phase = (uint8_t)(f->phase + 1u);
  if (phase >= f->accel_every) phase = (++f->rounds & (FUSION_TURN_ROUNDS - 1u)) == 0u;
  f->phase = phase;
}

void fusion_to_fixed(const fusion_imu_t in[FUSION_LINKS], uint8_t accel_mask,
                     fusion_fx_imu_t out[FUSION_LINKS]) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    out[i].gyro_z = fixed_of(in[i].gyro_z, FUSION_RATE_Q);
    out[i].accel_clipped = 0;
    if (!(accel_mask & (1u << i))) continue;
    out[i].accel[0] = fixed_of(in[i].accel_x, FUSION_ACCEL_Q);
    out[i].accel[1] = fixed_of(in[i].accel_y, FUSION_ACCEL_Q);
  }
}

void fusion_update(fusion_t *f, const fusion_imu_t in[FUSION_LINKS]) {
  fusion_fx_imu_t fx[FUSION_LINKS];
  fusion_to_fixed(in, fusion_accel_due(f), fx);
  fusion_update_fx(f, fx);
}

void fusion_set_dt_ticks(fusion_t *f, uint16_t ticks) {
  if (ticks <= 1) { /* the usual tick, and a first update (no previous samples counted) */
    f->dt_q20 = f->dt_nominal_q20;
    f->inv_dt_q4 = f->inv_dt_nominal_q4;
    return;
  }
  const uint32_t dt = (uint32_t)f->dt_nominal_q20 * (ticks > 4u ? 4u : ticks);
  f->dt_q20 = dt > 65535u ? 65535u : (uint16_t)dt;
  f->inv_dt_q4 = (uint16_t)((1ul << 24) / f->dt_q20); /* 2^24 / dt_q20 = 16 / dt */
}

void fusion_correct_links(fusion_t *f, uint8_t mask) {
  f->correct_mask = (uint8_t)(mask & ((1u << FUSION_LINKS) - 1u));
}

/* the one-link-in-N pattern's links at this phase */
static uint8_t phase_links(const fusion_t *f) {
  uint8_t mask = 0;
  for (uint16_t i = f->phase; i < FUSION_LINKS; i += f->accel_every) { /* 16 bits: N up to 255 */
    mask |= (uint8_t)(1u << i);
  }
  return mask;
}

uint8_t fusion_accel_due(const fusion_t *f) {
  if (!f->started) return (uint8_t)((1u << FUSION_LINKS) - 1u);
  return f->correct_mask ? f->correct_mask : phase_links(f);
}

/* v := R(-q) v, a vector of the frame of link j seen from link j + 1 (turned q further); the
 * Q15 products a byte and a bit down */
static void to_next_link(int32_t v[2], int32_t q) {
  int16_t s, c;
  fusion_sincos_q15(q, &s, &c);
  const int32_t x = fixed_scale_s16(v[0], c) + fixed_scale_s16(v[1], s);
  v[1] = (fixed_scale_s16(v[1], c) - fixed_scale_s16(v[0], s)) * 2;
  v[0] = x * 2;
}

_Static_assert(EXO_FINGER_LINK_HALF_LENGTH_M_LEN == FUSION_LINKS - 1, "one half length per moving link");
_Static_assert(EXO_FINGER_LINK_HALF_LENGTH_M_0 < 0.0625 && EXO_FINGER_LINK_HALF_LENGTH_M_1 < 0.0625 &&
                   EXO_FINGER_LINK_HALF_LENGTH_M_2 < 0.0625,
               "half lengths in 2^-20 m must fit 16 bits");
#define Q20_M(x) ((uint16_t)((x) * 1048576.0 + 0.5))

/* Accelerations in the readings' 2^-20 m/s^2; per metre of link, 2^-16 s^-2. */
void fusion_remove_link_accel_fx(const fusion_t *f, fusion_fx_imu_t in[FUSION_LINKS], uint8_t mask) {
  static const CTL_ROM uint16_t half[FUSION_LINKS - 1] = {Q20_M(EXO_FINGER_LINK_HALF_LENGTH_M_0),
                                                          Q20_M(EXO_FINGER_LINK_HALF_LENGTH_M_1),
                                                          Q20_M(EXO_FINGER_LINK_HALF_LENGTH_M_2)};
  if (!f->started || (mask & 0x0Eu) == 0u) return;
  uint8_t last = 0;
  for (uint8_t i = 1; i < FUSION_LINKS; ++i)
    if (mask & (1u << i)) last = i;
  int32_t joint[2] = {0, 0}; /* acceleration of the joint at the link's proximal end */
  for (uint8_t i = 1; i <= last; ++i) {
    const fusion_link_t *l = &f->link[i];
    if (i > 1) to_next_link(joint, wrap_pi(l->phi - l[-1].phi));
    const int32_t w = in[i].gyro_z - l->bias;
    const int16_t w_q8 = (int16_t)(w >> 16); /* 2^-8 rad/s, +-128 */
    /* per metre along the link: centripetal along -x, tangential along y (the change of the
     * rate, 2^-24 rad/s, times 2^-4 Hz is 2^-12 rad/s^2 after the product) */
    const int32_t per_m[2] = {-fixed_scale_parts_s16(w_q8, 0, w_q8), /* w^2 */ fixed_scale_u16(w - l->rate, f->inv_dt_q4) * 16};
    for (uint8_t k = 0; k < 2; ++k) {
      const int32_t centre = fixed_scale_u16(per_m[k], half[i - 1]); /* half a link out */
      if (mask & (1u << i)) in[i].accel[k] -= joint[k] + centre;
      joint[k] += centre * 2; /* on to the distal joint, a whole link out */
    }
  }
}

void fusion_remove_link_accel(const fusion_t *f, fusion_imu_t in[FUSION_LINKS], uint8_t mask) {
  fusion_fx_imu_t fx[FUSION_LINKS];
  fusion_to_fixed(in, mask, fx);
  fusion_fx_imu_t removed[FUSION_LINKS];
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) removed[i] = fx[i];
  fusion_remove_link_accel_fx(f, removed, mask);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    if (!(mask & (1u << i))) continue;
    in[i].accel_x -= ctl_float(fx[i].accel[0] - removed[i].accel[0], FUSION_ACCEL_Q);
    in[i].accel_y -= ctl_float(fx[i].accel[1] - removed[i].accel[1], FUSION_ACCEL_Q);
  }
}

void fusion_zero(fusion_t *f) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    fusion_link_t *l = &f->link[i];
    l->offset = wrap_pi(l->offset + l->phi);
    l->phi = 0;
  }
}


/* as floats (constant shifts: ctl_float's exponent step then folds, a variable one is a loop) */
static float angle_float(int32_t a) { return ctl_float(a, FUSION_ANGLE_Q); }
static float rate_float(int32_t w) { return ctl_float(w, FUSION_RATE_Q); }

void fusion_joints(const fusion_t *f, float q[FUSION_JOINTS], float qd[FUSION_JOINTS]) {
  for (uint8_t j = 0; j < FUSION_JOINTS; ++j) {
    const fusion_link_t *l = &f->link[j];
    q[j] = angle_float(wrap_pi(l[1].phi - l->phi));
    qd[j] = rate_float(l[1].rate - l->rate);
  }
}

void fusion_joint_angles(const fusion_t *f, float q[FUSION_JOINTS]) {
  float qd[FUSION_JOINTS];
  fusion_joints(f, q, qd);
}

float fusion_link_angle(const fusion_t *f, uint8_t link) { return angle_float(f->link[link].phi); }
float fusion_link_bias(const fusion_t *f, uint8_t link) { return rate_float(f->link[link].bias); }
