/* The portable C twins of the control kernels (ctl_kernels.h); the AVR image links
 * firmware/hal/avr/ctl_kernels.S instead. */
#include "control/ctl_kernels.h"
#include "control/ctl_model_kernels.h"
#include "control/integral.h"
#include "control/kinematics.h"
#include "control/model.h"
#include "control/pressure_loop.h"

#include <stddef.h>

#include "control/ctl_tables.h"
#include "core/float_bits.h"

int32_t ctl_mul_s16_u16(int16_t a, uint16_t b) { return (int32_t)a * (int32_t)b; }
uint32_t ctl_mul_u16_u16(uint16_t a, uint16_t b) { return (uint32_t)a * b; }
int32_t ctl_mul_s16_s16(int16_t a, int16_t b) { return (int32_t)a * b; }

int32_t ctl_mul_s32_u16(int32_t a, uint16_t b) {
  /* a = hi 2^16 + lo: (a b) / 2^16 = hi b + (lo b) / 2^16, floor (the low product is >= 0) */
  return ctl_mul_s16_u16((int16_t)(a >> 16), b) + (int32_t)(ctl_mul_u16_u16((uint16_t)a, b) >> 16);
}

/* CTL_ANGLE_PER_RAD (2^25 / pi) as a float is this integer (24 bits, exponent 0) */
#define ANGLE_K 10680707UL
_Static_assert(CTL_ANGLE_PER_RAD == (float)ANGLE_K, "ctl_angle's constant is not CTL_ANGLE_PER_RAD");
#define BITS_100 0x42c80000UL /* 100.0f */

int32_t ctl_angle(float x) {
  /* |x| < 100 rad keeps x in table units inside an int32; beyond (and NaN) the angle is 0:
   * callers validate their inputs, this only keeps the trigonometry finite */
  const uint32_t b = float_bits(x);
  if ((b & FLOAT_ABS_BITS) >= BITS_100) return 0;
  const uint8_t e = (uint8_t)(b >> 23); /* biased exponent */
  if (e < 127 - 30) return 0;           /* |x| < 2^-30: |x K| < 0.01 */
  /* the mantissas' product, in [2^46, 2^48): x K = p 2^(e - 150) */
  const uint64_t p = (uint64_t)((b & 0x7fffffUL) | 0x800000UL) * ANGLE_K;
  uint64_t m = p;
  int8_t sh = (int8_t)(e - 126); /* x K = (m / 2^24) 2^sh */
  if (!(p >> 47)) {
    m = p << 1;
    --sh;
  }
  /* to 24 bits, nearest even, as the float multiply rounds */
  uint32_t r = (uint32_t)(m >> 24);
  const uint32_t rest = (uint32_t)m & 0xffffffUL;
  if (rest > 0x800000UL || (rest == 0x800000UL && (r & 1))) ++r;
  /* then toward zero, as the conversion to int truncates (sh in [-30, 7]: |x K| < 2^31) */
  const uint32_t mag = sh >= 0 ? r << sh : r >> -sh;
  return (b >> 31) ? -(int32_t)mag : (int32_t)mag;
}

int32_t ctl_asr32(int32_t v, uint8_t d) { return d >= 32 ? (v < 0 ? -1 : 0) : v >> d; }
uint32_t ctl_shr32(uint32_t v, uint8_t d) { return d >= 32 ? 0 : v >> d; }

uint8_t ctl_shifts_below_2_15(uint32_t m) {
  uint8_t n = 0;
  while (m >= (1UL << 23)) { m >>= 8; n += 8; }
  /* m < 2^23: m >> n < 2^15 exactly when (m / 2^8) >> n < 2^7, a 16-bit loop */
  for (uint16_t h = (uint16_t)(m >> 8); h >= 0x80u; h >>= 1) ++n;
  return n;
}

bool ctl_angles3(const float x[3], int32_t a[3]) {
  bool finite = true;
  for (uint8_t i = 0; i < 3; ++i) {
    a[i] = ctl_angle(x[i]);
    if ((float_bits(x[i]) & FLOAT_INF_BITS) == FLOAT_INF_BITS) finite = false;
  }
  return finite;
}

/* the top half, rounded; 1 saturates at 32767 */
static int16_t q31_to_q15(uint32_t v) { return v >= 0x7fff8000UL ? 32767 : (int16_t)((v + 0x8000u) >> 16); }

void ctl_sincos_q15(int32_t a, int16_t *s, int16_t *c) {
  CTL_ENSURE_TABLES();
  const ctl_tab_index_t i = ctl_tab_index(a);
  uint32_t b, p;
  ctl_sin_quarter(i, &b, &p);
  const int16_t sb = q31_to_q15(b), cb = q31_to_q15(p);
  CTL_QUADRANT(i.quadrant, sb, cb, s, c);
}

/* the assembly writes t at these offsets */
_Static_assert(offsetof(ctl_fk_terms_t, s1) == 4 && offsetof(ctl_fk_terms_t, c12) == 8 &&
                   offsetof(ctl_fk_terms_t, c123) == 16 && offsetof(ctl_fk_terms_t, a12) == 24 &&
                   offsetof(ctl_fk_terms_t, a123) == 28,
               "ctl_fk_terms' layout (hal/avr/ctl_kernels.S)");

void ctl_fk_terms(const ctl_angle_t q[3], ctl_fk_terms_t *t) {
  t->a12 = ctl_angle_add(q[0], q[1]);
  t->a123 = ctl_angle_add(t->a12, q[2]);
  ctl_link_sincos(0, q[0], &t->s1, &t->c1);
  ctl_link_sincos(1, t->a12, &t->s12, &t->c12);
  ctl_link_sincos(2, t->a123, &t->s123, &t->c123);
}

/* v + ((int16)((next - v) / 2^8) f) / 2^8: the steps of the link tables (below 2^15 of 1/256
 * units for L < 0.125 m, asserted in ctl_math.c) are the difference to the next sample */
static int32_t lerp_s32(int32_t v, int32_t next, uint16_t f) {
  /* modulo 2^32 (unsigned): defined for any table contents, as the assembly */
  const int16_t d = (int16_t)(((uint32_t)next - (uint32_t)v) >> 8);
  return (int32_t)((uint32_t)v + (uint32_t)(ctl_mul_s16_u16(d, f) >> 8));
}

void ctl_link_sincos(uint8_t link, int32_t a, int32_t *s, int32_t *c) {
  CTL_ENSURE_TABLES();
  const ctl_tab_index_t i = ctl_tab_index(a);
  const CTL_ROM int32_t *tab = ctl_link_tab[link];
  /* cos is sin(pi/2 - angle): the same interpolation read backwards */
  const int32_t up = tab[CTL_TAB_N - i.k];
  const int32_t sb = lerp_s32(tab[i.k], tab[i.k + 1], i.frac);
  const int16_t d = (int16_t)(((uint32_t)up - (uint32_t)tab[CTL_TAB_N - 1 - i.k]) >> 8);
  const int32_t cb = (int32_t)((uint32_t)up - (uint32_t)(ctl_mul_s16_u16(d, i.frac) >> 8));
  CTL_QUADRANT(i.quadrant, sb, cb, s, c);
}

int32_t ctl_lerp_row(const CTL_ROM int16_t *row, uint16_t f, int16_t *out, uint8_t pairs) {
  for (uint8_t i = 0; i < pairs; ++i, row += 2)
    out[i] = (int16_t)(row[0] + (int16_t)((ctl_mul_s16_u16(row[1], f) + 0x800000L) >> 24));
  const CTL_ROM int32_t *t = (const CTL_ROM int32_t *)row;
  return lerp_s32(t[0], t[pairs + 1], f); /* the next row: pairs int32 words and t further on */
}

int32_t ctl_fixed(float x, uint8_t frac_bits) {
  const uint32_t b = float_bits(x);
  /* biased exponent from the top two bytes (a 32-bit shift by 23 is a 23-step loop on the AVR) */
  const uint8_t e = (uint8_t)((uint8_t)(b >> 24) << 1) | (uint8_t)((uint8_t)(b >> 16) >> 7);
  const int16_t up = (int16_t)e - 150 + frac_bits;      /* |x| 2^frac = m 2^up, m < 2^24 */
  if ((b & FLOAT_ABS_BITS) > FLOAT_INF_BITS) return 0; /* NaN */
  uint32_t m = (b & 0x7fffffUL) | 0x800000UL;
  if (up >= 8) {
    m = 0x7fffffffUL;                                   /* saturated (Inf too) */
  } else if (up >= 0) {
    m <<= up;
  } else {
    uint8_t down = (uint8_t)-up;
    if (down >= 24) return 0;
    if (down >= 16) { m >>= 16; down -= 16; }           /* whole bytes first: no long loops */
    if (down >= 8) { m >>= 8; down -= 8; }
    m >>= down;
  }
  return (b >> 31) ? -(int32_t)m : (int32_t)m;
}

bool ctl_all_finite(const float *v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i)
    if ((float_bits(v[i]) & FLOAT_INF_BITS) == FLOAT_INF_BITS) return false; /* exponent all ones: Inf/NaN */
  return true;
}

bool ctl_torques_q30(const float tau[3], int32_t out[3]) {
  bool finite = true;
  for (uint8_t i = 0; i < 3; ++i) {
    if ((float_bits(tau[i]) & FLOAT_INF_BITS) == FLOAT_INF_BITS) { /* Inf, NaN */
      out[i] = 0;
      finite = false;
      continue;
    }
    const int32_t t = ctl_fixed(tau[i], 30);
    out[i] = t > CTL_TAU_FF_MAX_Q30 ? CTL_TAU_FF_MAX_Q30 : (t < -CTL_TAU_FF_MAX_Q30 ? -CTL_TAU_FF_MAX_Q30 : t);
  }
  return finite;
}
_Static_assert(CTL_TAU_FF_MAX_Q30 == 1L << 28, "hal/avr/ctl_kernels.S's ctl_torques_q30 clamps at 2^28 (0.25 N·m)");

/* the top half of a 32-bit value, rounded (modulo 2^32, as the assembly) */
static int16_t top16(uint32_t v) { return (int16_t)((v + 0x8000u) >> 16); }
/* (a b + c d) / 4, rounding down: Q15 x Q21 products (Q36) to Q34 */
static uint32_t q36_pair_to_q34(int16_t a, int16_t b, int16_t c, int16_t d) {
  return (uint32_t)((int32_t)((uint32_t)ctl_mul_s16_s16(a, b) + (uint32_t)ctl_mul_s16_s16(c, d)) >> 2);
}
/* a Q20 length in Q34 */
static uint32_t q20_to_q34(int16_t v) { return (uint32_t)(int32_t)v << 14; }

void ctl_jr_offdiag(const int16_t trig[6], const ctl_joint_fx_t j[3], int16_t jr[6]) {
  const int16_t s2 = trig[0], c2 = trig[1], s3 = trig[2], c3 = trig[3], s23 = trig[4], c23 = trig[5];
  const int16_t two_d1 = ctl_jr_const[0], two_d2 = ctl_jr_const[1];
  const int16_t ga2d = (int16_t)((j[1].gamma >> 1) + ctl_jr_const[2]); /* gamma2 + d2, Q19 */
  /* the off-diagonal entries (up to 0.11 m) summed in Q34 (modulo 2^32: the partial sums may
   * pass 2^31, the entry does not) and rounded once to Q18 */
  jr[1] = top16(q36_pair_to_q34(c2, j[0].alpha, s2, j[0].beta) + (uint32_t)ctl_mul_s16_s16(c2, two_d1) +
                q20_to_q34(j[1].gamma));
  jr[2] = top16(q36_pair_to_q34(c23, j[0].alpha, s23, j[0].beta) + (uint32_t)ctl_mul_s16_s16(c23, two_d1) +
                (uint32_t)ctl_mul_s16_s16(c3, ga2d) + (uint32_t)(ctl_mul_s16_s16(s3, j[1].nu) >> 1) +
                q20_to_q34(j[2].gamma));
  jr[4] = top16(q36_pair_to_q34(c3, j[1].alpha, s3, j[1].beta) + (uint32_t)ctl_mul_s16_s16(c3, two_d2) +
                q20_to_q34(j[2].gamma));
}

/* x clamped to +-pi (2^25 table angle units), times 16: the force scales' unit */
static int32_t x16(int32_t x) {
  const int32_t lim = 1L << 25;
  return (x > lim ? lim : (x < -lim ? -lim : x)) * 16;
}
/* a + b / 2 in 16 bits, modulo 2^16 (a (J_H*)^T row factor: constant + trig / 2) */
static int16_t row_sum(uint16_t a, int16_t b) { return (int16_t)(uint16_t)(a + (uint16_t)(b >> 1)); }
/* t - tau + tau_ff (modulo 2^32) times 1 / (r_p A_p) */
static int32_t pressure(uint32_t t, int32_t tau, const int32_t *ff, uint16_t kp) {
  return ctl_mul_s32_u16((int32_t)(t - (uint32_t)tau + (ff ? (uint32_t)*ff : 0u)), kp);
}

void ctl_forces_pressures(const int16_t trig[6], const ctl_model_fx_terms_t *m, const ctl_angle_t x[3],
                          const int32_t *tau_ff, int32_t p[3]) {
  const CTL_ROM uint16_t *k = ctl_force_const;
  const int16_t *jr = m->jr;
  const int16_t c2 = trig[1], c3 = trig[3], c23 = trig[5];
  const int32_t f3 = ctl_mul_s32_u16(x16(x[2]), k[0]);
  const int16_t f3s = top16((uint32_t)f3 << 2);
  const uint32_t f2 = (uint32_t)ctl_mul_s32_u16(x16(x[1]), k[1]) - (uint32_t)ctl_mul_s16_s16(row_sum(k[3], c3), f3s);
  const int16_t f2s = top16(f2 << 1);
  const int16_t row13 = (int16_t)(uint16_t)((uint16_t)(ctl_mul_s16_s16(c3, (int16_t)k[6]) >> 16) + (uint16_t)row_sum(k[5], c23));
  const uint32_t f1 = (uint32_t)ctl_mul_s32_u16(x16(x[0]), k[2]) - (uint32_t)ctl_mul_s16_s16(row_sum(k[4], c2), f2s) * 2u -
                      (uint32_t)(ctl_mul_s16_s16(row13, f3s) >> 1);
  const uint32_t t1 = (uint32_t)ctl_mul_s32_u16((int32_t)f1, (uint16_t)m->j[0].e) + (uint32_t)ctl_mul_s16_s16(jr[1], f2s) +
                      (uint32_t)(ctl_mul_s16_s16(jr[2], f3s) >> 2);
  const uint32_t t2 = (uint32_t)(ctl_mul_s32_u16((int32_t)f2, (uint16_t)m->j[1].e) >> 1) +
                      (uint32_t)(ctl_mul_s16_s16(jr[4], f3s) >> 2);
  const uint32_t t3 = (uint32_t)(ctl_mul_s32_u16(f3, (uint16_t)m->j[2].e) >> 2);
  p[0] = pressure(t1, m->j[0].tau, tau_ff, k[7]);
  p[1] = pressure(t2, m->j[1].tau, tau_ff ? tau_ff + 1 : 0, k[8]);
  p[2] = pressure(t3, m->j[2].tau, tau_ff ? tau_ff + 2 : 0, k[9]);
}

int32_t ctl_dot_s16(const int16_t *a, const int16_t *b, uint8_t n) {
  uint32_t s = 0;
  for (uint8_t i = 0; i < n; ++i) s += (uint32_t)((int32_t)a[i] * b[i]);
  return (int32_t)s;
}

uint16_t ctl_div_q16(uint32_t n, uint16_t d) {
  uint16_t q = 0;
  for (uint8_t i = 0; i < 16; ++i) {
    n <<= 1;
    q <<= 1;
    if ((uint16_t)(n >> 16) >= d) {
      n -= (uint32_t)d << 16;
      q |= 1;
    }
  }
  return q;
}

/* Row and 16-bit fraction of the angle a in the table (clamped into it): a shift and a mask.
 * The top clamps to the end of the last interval (within 2^-16 of a step of the end point). */
static uint8_t table_row(ctl_angle_t a, uint16_t *frac) {
  const int32_t u = (int32_t)((uint32_t)a + ((uint32_t)-CTL_TABLE_Q0_STEPS << CTL_TABLE_STEP_SHIFT)); /* from row 0 */
  *frac = 0;
  if (u <= 0) return 0;
  const uint32_t hi = (uint32_t)u >> 16; /* whole bytes: no shift loop on the AVR */
  if (hi >= 2 * CTL_TABLE_ROWS) {
    *frac = 0xffff;
    return CTL_TABLE_ROWS - 1;
  }
  *frac = (uint16_t)((uint32_t)u >> 1); /* the 17 low bits' top 16 (CTL_TABLE_STEP_SHIFT 17) */
  return (uint8_t)(hi >> (CTL_TABLE_STEP_SHIFT - 16));
}

int32_t ctl_lerp_row_at(const CTL_ROM int16_t *table, int32_t a, int16_t *out, uint8_t pairs) {
  uint16_t f;
  const uint8_t row = table_row(a, &f);
  return ctl_lerp_row(table + (uint16_t)row * (2u * pairs + 2u), f, out, pairs);
}

void ctl_integral_step(ctl_integral_t *it, uint16_t gain_q16, const ctl_angle_t q[3],
                       const ctl_angle_t q_d_now[3], const ctl_angle_t q_d_next[3],
                       ctl_angle_t q_next[3]) {
  const int32_t lim = CTL_INTEGRAL_LIMIT_ANGLE;
  for (uint8_t i = 0; i < 3; ++i) {
    /* the error in 2^-8 angle units (+-0.78 rad, saturated: the shift's clamp is 0.35 rad),
     * a 16 x 16-bit product, back by a byte shift */
    const int32_t e = ctl_angle_add(ctl_angle_sub(q_d_now[i], q[i]), 128) >> 8; /* rounded */
    const int16_t e16 = (int16_t)(e > 32767 ? 32767 : (e < -32767 ? -32767 : e));
    const int32_t step = ctl_mul_s16_u16(e16, gain_q16) >> 8;
    /* more flexion wanted (step > 0) needs more pressure: not while the chamber sits at
     * p_max (sat +1); less flexion not while it sits at 0 (sat -1) */
    const int8_t dir = step == 0 ? 0 : (step < 0 ? -1 : 1);
    if (dir != 0 && dir != it->sat[i]) {
      const int32_t s = ctl_angle_add(it->shift[i], step); /* modulo 2^32, as the assembly */
      it->shift[i] = s > lim ? lim : (s < -lim ? -lim : s);
    }
    q_next[i] = ctl_angle_add(q_d_next[i], it->shift[i]);
  }
}

/* the layouts and numbers the assembly takes from control/ctl_kernels.h */
_Static_assert(offsetof(ctl_loop_gains_t, p_cmd_max_q9) == CTL_GAINS_P_MAX_OFFSET &&
                   offsetof(ctl_loop_gains_t, gain_m) == CTL_GAINS_GAIN_M_OFFSET &&
                   offsetof(ctl_loop_gains_t, demand_frac) == CTL_GAINS_FRAC_OFFSET,
               "ctl_loop_gains_t's layout is not the pressure loop kernel's");
_Static_assert(offsetof(ctrl_output_t, p_cmd_q9) == CTL_OUT_P_CMD_OFFSET &&
                   offsetof(ctrl_output_t, valve_demand_q15) == CTL_OUT_DEMAND_OFFSET &&
                   offsetof(ctrl_output_t, flags) == CTL_OUT_FLAGS_OFFSET,
               "ctrl_output_t's layout is not the pressure loop kernel's");
_Static_assert(CTL_OUT_FLAG_CLAMPED == CTRL_FLAG_CLAMPED && CTRL_DEMAND_FULL == 32767 && CTL_DEMAND_FRAC_MAX <= 30,
               "the pressure loop kernel's flag, full demand or shift range changed");

/* g (p - p_meas) in Q15, its magnitude clamped to CTRL_DEMAND_FULL, in integers: the error in
 * 2^-9 Pa (p >= 0: it wraps only for a measured pressure far below -4 MPa, then saturated)
 * times the 16-bit gain gives the demand in 2^-demand_frac, and a shift of its magnitude
 * takes it to 2^-15 (truncated towards 0, as the valve driver's float input was). */
static int16_t valve_demand_q15(const ctl_loop_gains_t *g, int32_t p_q9, int32_t pm) {
  int32_t dp = (int32_t)((uint32_t)p_q9 - (uint32_t)pm);
  if ((pm & dp) < 0) dp = INT32_MAX; /* a positive difference came out negative */
  const int32_t d = ctl_mul_s32_u16(dp, g->gain_m); /* |d| < 2^31: dp >= -INT32_MAX */
  uint32_t m = d < 0 ? -(uint32_t)d : (uint32_t)d;
  if (g->demand_frac >= 15) {
    m >>= (uint8_t)(g->demand_frac - 15);
  } else { /* gains above 2^-7 /Pa: a shift up, saturated first */
    const uint8_t up = (uint8_t)(15 - g->demand_frac);
    m = m > ((uint32_t)CTRL_DEMAND_FULL >> up) ? (uint32_t)CTRL_DEMAND_FULL : m << up;
  }
  const int16_t q = m > CTRL_DEMAND_FULL ? CTRL_DEMAND_FULL : (int16_t)m;
  return d < 0 ? (int16_t)-q : q;
}

void ctl_pressure_loop_q9(const ctl_loop_gains_t *g, const int32_t p_law_q9[3], const int32_t p_meas_q9[3],
                          ctrl_output_t *out) {
  for (uint8_t i = 0; i < 3; ++i) {
    int32_t q = p_law_q9[i];
    if (q > g->p_cmd_max_q9) { /* exactly the limit (the integral's anti-windup compares it) */
      q = g->p_cmd_max_q9;
      out->flags |= CTRL_FLAG_CLAMPED;
    } else if (q < 0) {
      q = 0;
      out->flags |= CTRL_FLAG_CLAMPED;
    }
    out->p_cmd_q9[i] = q;
    out->valve_demand_q15[i] = valve_demand_q15(g, q, p_meas_q9[i]);
  }
}

void ctl_jr_forces_pressures(const int16_t trig[6], ctl_model_fx_terms_t *m, const ctl_angle_t x[3],
                             const int32_t *tau_ff, int32_t p[3]) {
  ctl_jr_offdiag(trig, m->j, m->jr);
  ctl_forces_pressures(trig, m, x, tau_ff, p);
}

/* ---- the paper law's wrist solve (control/kinematics.h; hal/avr/ctl_paper.S) ---- */
_Static_assert(offsetof(ctl_pose_fx_t, y) == 4 && offsetof(ctl_pose_fx_t, th) == 8 &&
                   offsetof(ctl_fk_terms_t, s123) == 20 && offsetof(ctl_paper_rec_t, e) == 2 &&
                   offsetof(ctl_paper_rec_t, damped) == 3 && sizeof(ctl_paper_rec_t) == 4,
               "the layouts hal/avr/ctl_paper.S reads");

_Static_assert(offsetof(ctl_config_fx_t, s2) == 12 && offsetof(ctl_config_fx_t, c23) == 22,
               "ctl_config_fx's layout (hal/avr/ctl_paper.S)");
void ctl_config_fx(const ctl_angle_t a[3], ctl_config_fx_t *k) {
  for (uint8_t i = 0; i < 3; ++i) k->a[i] = a[i];
  ctl_sincos_q15(a[1], &k->s2, &k->c2);
  ctl_sincos_q15(a[2], &k->s3, &k->c3);
  ctl_sincos_q15(ctl_angle_add(a[1], a[2]), &k->s23, &k->c23);
}

_Static_assert(sizeof(ctl_pose_fx_t) == 3 * sizeof(int32_t), "ctl_wanted_pose reads a pose as three int32");
void ctl_wanted_pose(const ctl_pose_fx_t *y, const ctl_pose_fx_t *now, const ctl_pose_fx_t *next,
                     const uint16_t keep[3], ctl_pose_fx_t *w) {
  /* from the structs' addresses (not the first fields': those are 4-byte objects) */
  const int32_t *py = (const int32_t *)(const void *)y, *pnow = (const int32_t *)(const void *)now,
                *pn = (const int32_t *)(const void *)next;
  int32_t *pw = (int32_t *)(void *)w;
  for (uint8_t i = 0; i < 3; ++i)
    pw[i] = ctl_angle_add(pn[i], ctl_mul_s32_u16(ctl_angle_sub(py[i], pnow[i]), keep[i]));
}

void ctl_fk_pose(const ctl_fk_terms_t *t, ctl_pose_fx_t *y) {
  y->x = (int32_t)((uint32_t)t->c1 + (uint32_t)t->c12 + (uint32_t)t->c123);
  y->y = (int32_t)((uint32_t)t->s1 + (uint32_t)t->s12 + (uint32_t)t->s123);
  y->th = t->a123;
}

/* the top half of an FK term (Q16 m): 12 bits, which the step's 1e-4 relative accuracy needs */
static int16_t paper_hi16(int32_t v) { return (int16_t)((uint32_t)v >> 16); }
static uint32_t paper_abs32(int32_t v) { return v < 0 ? 0u - (uint32_t)v : (uint32_t)v; }

/* v 2^n: right shifts toward -inf (the sign for 32 and up), left shifts saturated to
 * +-INT32_MAX (INT32_MIN too) */
static int32_t paper_shift(int32_t v, int8_t n) {
  if (n < 0) return ctl_asr32(v, (uint8_t)-n);
  const int32_t lim = n >= 31 ? 0 : INT32_MAX >> n;
  if (v > lim) return INT32_MAX;
  if (v < -lim) return -INT32_MAX;
  return n >= 31 ? 0 : (int32_t)((uint32_t)v << n);
}

/* l3 (sin, cos) theta (Q16 m) times the angle r3 (rs in 2^-8 angle units), in 2^-32 m: the
 * linearised last link; Q16 m * angle / 2^8 in 2^-32 m is prod 2^24 / C_ANG = prod pi/2 */
static int32_t paper_link3(int16_t l3trig, int16_t rs) {
  return (int32_t)((uint32_t)ctl_mul_s32_u16(ctl_mul_s16_s16(l3trig, rs), CTL_PAPER_QUARTER_PI_Q16) << 1);
}

uint8_t ctl_paper_target(const ctl_angle_t q[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *y,
                         const ctl_pose_fx_t *w, ctl_angle_t x[3]) {
  /* J dq = w - y; with a = dq1, b = dq1 + dq2 and dq1 + dq2 + dq3 = r3 the position rows are the
   * wrist's 2 x 2 system, columns (-A1 s1, A1 c1), (-A2 s12, A2 c12) */
  const int16_t tt[4] = {paper_hi16(t->c1), paper_hi16(t->s1), paper_hi16(t->c12), paper_hi16(t->s12)};
  /* det = A1 A2 sin q2 = T_1 x T_2, Q32 m^2 (modulo 2^32) */
  const int32_t det = (int32_t)((uint32_t)ctl_mul_s16_s16(tt[0], tt[3]) + (uint32_t)ctl_mul_s16_s16(tt[1], (int16_t)-tt[2]));
  const uint32_t ad = paper_abs32(det);
  ctl_paper_rec_t r = ctl_paper_band(ad);
  const uint8_t damped = r.damped;
  if (!damped) {
    r.e = (int8_t)ctl_shifts_below_2_15(ad);
    r.rec = ctl_div_q16(CTL_PAPER_REC_NUM, (uint16_t)ctl_shr32(ad, (uint8_t)r.e));
  }
  /* the residual, the last link's angle r3 taken through its linearised position */
  const int32_t r3 = ctl_angle_sub(w->th, y->th), r3s = r3 >> 8;
  const int16_t rs = (int16_t)(r3s > 32767 ? 32767 : (r3s < -32767 ? -32767 : r3s));
  const int32_t r1 = (int32_t)((uint32_t)w->x - (uint32_t)y->x + (uint32_t)paper_link3(paper_hi16(t->s123), rs));
  const int32_t r2 = (int32_t)((uint32_t)w->y - (uint32_t)y->y - (uint32_t)paper_link3(paper_hi16(t->c123), rs));
  /* normalised to 16 bits; value (num) = num 2^(sh - 48) m^2, a = num 2^(sh - 16) / det rad:
   * with det = dn 2^e, a C_ANG = (num rec / 2^16) 2^(sh - 6 - e) */
  const uint8_t sh = ctl_shifts_below_2_15(paper_abs32(r1) | paper_abs32(r2));
  const int16_t xy[2] = {(int16_t)ctl_asr32(r1, sh), (int16_t)ctl_asr32(r2, sh)};
  const int8_t n = (int8_t)((int8_t)sh - 6 - r.e);
  const int32_t s = paper_shift(ctl_mul_s32_u16(ctl_dot_s16(tt + 2, xy, 2), r.rec), n);
  const int32_t u = paper_shift(ctl_mul_s32_u16(ctl_dot_s16(tt, xy, 2), r.rec), n);
  /* a = s, b = -u (both negated for det < 0); every sum modulo 2^32 */
  const uint32_t a = det < 0 ? 0u - (uint32_t)s : (uint32_t)s, b = det < 0 ? (uint32_t)u : 0u - (uint32_t)u;
  x[0] = (ctl_angle_t)((uint32_t)q[0] + a);
  x[1] = (ctl_angle_t)((uint32_t)q[1] + b - a);
  x[2] = (ctl_angle_t)((uint32_t)q[2] + (uint32_t)r3 - b);
  return damped ? 1 : 0;
}

/* ---- the exact law's second-order start (control/kinematics.h; its derivation and constants in
 * control/kinematics.c, the assembly in hal/avr/ctl_second_order.S) ---- */
_Static_assert(offsetof(ctl_so_const_t, det_min) == 0 && offsetof(ctl_so_const_t, w12) == 4 &&
                   offsetof(ctl_so_const_t, w3) == 5 && offsetof(ctl_so_const_t, minus_a2sq) == 6 &&
                   offsetof(ctl_so_const_t, a1sq) == 8 && offsetof(ctl_so_const_t, num) == 10 &&
                   offsetof(ctl_so_const_t, we) == 14 && offsetof(ctl_fk_terms_t, s123) == 20,
               "ctl_so_const_t's or ctl_fk_terms_t's layout (hal/avr/ctl_second_order.S)");

static uint16_t abs16(int16_t v) { return v < 0 ? (uint16_t)-v : (uint16_t)v; }
static uint32_t abs32(int32_t v) { return v < 0 ? (uint32_t)0 - (uint32_t)v : (uint32_t)v; }

/* v >> 8 (arithmetic) as byte moves the compiler does not merge with a shift that follows:
 * avr-gcc turns v >> 9 or v >> 10 into a loop of 9 or 10 single-bit shifts (7 cycles each),
 * asr8(v) >> 1 or >> 2 is the byte moves and one or two (same bits) */
typedef union {
  int32_t v;
  uint8_t b[4];
} bytes32_t;
static inline int32_t asr8(int32_t v) {
  const bytes32_t u = {v};
  bytes32_t r;
  r.b[0] = u.b[1];
  r.b[1] = u.b[2];
  r.b[2] = u.b[3];
  r.b[3] = (u.b[3] & 0x80u) ? 0xffu : 0u;
  return r.v;
}
/* |v| < 2^20: one compare of the offset value */
#define WITHIN_2_20(v) ((uint32_t)((uint32_t)(v) + (UINT32_C(1) << 20)) < (UINT32_C(2) << 20))

uint8_t ctl_ik_second_order(const ctl_angle_t knot[3], const ctl_fk_terms_t *t, const ctl_angle_t now[3],
                            const ctl_angle_t q[3], uint16_t keep, ctl_angle_t x[3]) {
  /* the running sums in u = 2^-18 turn (each joint's value rounded down, 3 u at most in all):
   * |K| <= |D| < 2^12, |L| < 2^12 (0.1 rad; the bound decides within) */
  const uint16_t wk[3] = {ctl_so_const.w12, ctl_so_const.w12, ctl_so_const.w3};
  int16_t D = 0, K = 0, L = 0, rho[3];
  uint16_t kmax = 0, mmax = 0;
  uint32_t kw = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    const int32_t d = ctl_angle_sub(q[i], now[i]), l = ctl_angle_sub(knot[i], now[i]);
    if (!WITHIN_2_20(d) || !WITHIN_2_20(l)) return 1; /* 0.1 rad a joint */
    x[i] = ctl_mul_s32_u16(d, keep); /* k d, full precision: the start's offset */
    D = (int16_t)(D + (int16_t)(d >> 8)); /* byte moves */
    K = (int16_t)(K + (int16_t)(x[i] >> 8));
    L = (int16_t)(L + (int16_t)(l >> 8));
    if ((uint16_t)(D + 4096) >= 8192u || (uint16_t)(L + 4096) >= 8192u) return 1;
    rho[i] = (int16_t)(asr8(ctl_mul_s16_s16(K, (int16_t)(((D - K) >> 1) - L))) >> 2); /* 2^10 u^2 */
    const uint16_t m = (uint16_t)(abs16(D) + abs16(L) + 4u), k = (uint16_t)(abs16(K) + 3u); /* + roundings */
    if (m > mmax) mmax = m;
    if (k > kmax) kmax = k;
    kw += ctl_mul_u16_u16(k, wk[i]);
  }
  /* the link terms' top halves (Q16 m: c1, s1, c12, s12, c123, s123), then (s12, -c12) */
  const int32_t *tv = (const int32_t *)(const void *)t;
  int16_t tt[8];
  for (uint8_t i = 0; i < 6; ++i) tt[i] = (int16_t)(tv[i] >> 16);
  tt[6] = tt[3];
  tt[7] = (int16_t)-tt[2];
  const int32_t det = ctl_dot_s16(tt, tt + 6, 2); /* T_1 x T_2 = A1 A2 sin q2, Q32 m^2 */
  if (det < ctl_so_const.det_min) return 1; /* near q2 = 0, or across it */
  const int16_t p12 = (int16_t)(asr8(ctl_dot_s16(tt, tt + 2, 2)) >> 1),
                p23 = (int16_t)(asr8(ctl_dot_s16(tt + 2, tt + 4, 2)) >> 1),
                p13 = (int16_t)(asr8(ctl_dot_s16(tt, tt + 4, 2)) >> 1); /* >> 9 */
  /* the numerators' coefficients in tt's place */
  int16_t *ca = tt, *cb = tt + 3;
  ca[0] = (int16_t)-p12;
  ca[1] = ctl_so_const.minus_a2sq;
  ca[2] = (int16_t)-p23;
  cb[0] = ctl_so_const.a1sq;
  cb[1] = p12;
  cb[2] = p13;
  const uint32_t num = ((uint32_t)ctl_so_const.num[1] << 16) | ctl_so_const.num[0];
  const uint16_t rec = ctl_div_q16(num, (uint16_t)(asr8(det) >> 1)); /* det >> 9 */
  const int32_t a = ctl_mul_s32_u16(ctl_dot_s16(rho, ca, 3), rec) >> 8, b = ctl_mul_s32_u16(ctl_dot_s16(rho, cb, 3), rec) >> 8;
  /* the bound, with det <= A1 A2 in the first part (m_i^2 <= mmax^2 <= m2 2^16 u^2):
   *   m2 sum |K_i| W_i + max|K| |E| WE <= det,  |E| < 2^16 angle units (6e-3 rad), sum |K_i| W_i < 2^16 */
  const uint32_t e = abs32(a) | abs32(b); /* >= max(|a|, |b|) */
  if (e >= 0x10000UL || kw >= 0x10000UL) return 1;
  const uint16_t m2 = (uint16_t)((uint16_t)(ctl_mul_u16_u16(mmax, mmax) >> 16) + 1u);
  const uint16_t we = (uint16_t)((ctl_mul_u16_u16((uint16_t)(((uint16_t)e >> 8) + 1u), ctl_so_const.we) >> 8) + 1u);
  if (ctl_mul_u16_u16((uint16_t)kw, m2) + ctl_mul_u16_u16(kmax, we) > (uint32_t)det) return 1;
  x[0] = ctl_angle_add(ctl_angle_add(knot[0], x[0]), a);
  x[1] = ctl_angle_add(ctl_angle_add(knot[1], x[1]), ctl_angle_sub(b, a));
  x[2] = ctl_angle_sub(ctl_angle_add(knot[2], x[2]), b);
  return 0;
}

/* ctl_pressures_fx (control/model.h): the joints' table terms, then the two kernels */
void ctl_pressures_fx(const ctl_config_fx_t *k, const ctl_angle_t x[3], const int32_t tau_ff[3], int32_t p[3]) {
  ctl_model_fx_terms_t m;
  ctl_all_joint_terms_fx(k->a, m.j);
  const int16_t *trig = (const int16_t *)(const void *)((const char *)k + offsetof(ctl_config_fx_t, s2));
  ctl_jr_forces_pressures(trig, &m, x, tau_ff, p);
}
