/* The fixed-point kinematics of the control step; see kinematics.h. */
#include "control/kinematics.h"

#include "control/law.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define POS_PER_M 4294967296.0 /* 2^CTL_POS_SHIFT */

void ctl_fk_terms(const ctl_angle_t q[3], ctl_fk_terms_t *t) {
  t->a12 = ctl_angle_add(q[0], q[1]);
  t->a123 = ctl_angle_add(t->a12, q[2]);
  ctl_link_sincos(0, q[0], &t->s1, &t->c1);
  ctl_link_sincos(1, t->a12, &t->s12, &t->c12);
  ctl_link_sincos(2, t->a123, &t->s123, &t->c123);
}

void ctl_fk_pose(const ctl_fk_terms_t *t, ctl_pose_fx_t *y) {
  y->x = t->c1 + t->c12 + t->c123;
  y->y = t->s1 + t->s12 + t->s123;
  y->th = t->a123;
}

void ctl_fk_fx(const ctl_angle_t q[3], ctl_pose_fx_t *y) {
  ctl_fk_terms_t t;
  ctl_fk_terms(q, &t);
  ctl_fk_pose(&t, y);
}

/* v 2^n for n in [-31, 31], arithmetic right shifts toward -inf, left shifts saturated;
 * whole bytes first (a variable shift is a loop of single-bit shifts on the AVR) */
static int32_t shift32(int32_t v, int8_t n) {
  if (n >= 0) {
    const int32_t lim = INT32_MAX >> n;
    if (v > lim) return INT32_MAX;
    if (v < -lim) return -INT32_MAX;
    return (int32_t)((uint32_t)v << n);
  }
  uint8_t d = (uint8_t)-n;
  if (d >= 16) { v >>= 16; d -= 16; }
  if (d >= 8) { v >>= 8; d -= 8; }
  return v >> d;
}

static uint32_t abs32(int32_t v) { return v < 0 ? (uint32_t)0 - (uint32_t)v : (uint32_t)v; }

/* Number of right shifts that bring m below 2^15 (compares with constants: a 32-bit shift
 * by a constant is a loop on the AVR) */
static uint8_t shifts_below_2_15(uint32_t m) {
  uint8_t n = 0;
  while (m >= (1UL << 23)) { m >>= 8; n += 8; }
  while (m >= (1UL << 15)) { m >>= 1; ++n; }
  return n;
}

/* The position rows of J about (a = dq1, b = dq1 + dq2): columns (-A1 s1, A1 c1) and
 * (-A2 s12, A2 c12), A1 = 2 l1, A2 = 2 l2, as Q16 m (the top halves of the FK terms: 12 bits,
 * which the step's 1e-4 relative accuracy needs, no more), and 1/det in the form rec 2^-e
 * (det = A1 A2 sin q2 = dn 2^e in Q32 m^2, dn in [2^14, 2^15)). */
typedef struct {
  int16_t c1, s1, c12, s12;
  uint16_t rec; /* C_ANG 2^6 / dn: the angle units per rad are folded in */
  int8_t e;
  uint8_t neg;  /* det < 0 */
} wrist_inv_t;

#define C_ANG (33554432.0 / 3.14159265358979323846) /* ctl_angle_t units per rad: 2^25 / pi */
#define REC_NUM ((uint32_t)(C_ANG * 64.0 + 0.5))
/* |sin q2| below CTL_PAPER_DAMPING_SIN, as det in Q32 m^2 */
#define DET_EPS ((int32_t)(CTL_PAPER_DAMPING_SIN * 4.0 * L1 * L2 * POS_PER_M))

static int16_t top16(int32_t v) { return (int16_t)(v >> 16); }

/* the reciprocal of a positive det (Q32) as mantissa and exponent */
static void set_reciprocal(uint32_t d, wrist_inv_t *j) {
  const uint8_t e = shifts_below_2_15(d);
  uint16_t dn = (uint16_t)(d >> e);
  if (dn < 0x4000) dn = 0x4000; /* d < 2^14: only a det that is nearly 0, the step saturates */
  j->e = (int8_t)e;
  j->rec = ctl_div_q16(REC_NUM, dn);
}

/* Returns 1 in the singular band |sin q2| < CTL_PAPER_DAMPING_SIN; damped selects the
 * paper law's 1/D -> D/(D^2 + eps^2) there (else the band is only reported). */
static uint8_t wrist_inverse(const ctl_fk_terms_t *t, uint8_t damped, wrist_inv_t *j) {
  j->c1 = top16(t->c1);
  j->s1 = top16(t->s1);
  j->c12 = top16(t->c12);
  j->s12 = top16(t->s12);
  const int32_t det = ctl_mul_s16_s16(j->c1, j->s12) - ctl_mul_s16_s16(j->s1, j->c12);
  j->neg = det < 0;
  const uint32_t ad = abs32(det);
  const uint8_t singular = ad < (uint32_t)DET_EPS;
  if (singular && damped) {
    /* D + eps^2 / D: the band is rare (a straight finger), float is fine there */
    const float df = (float)ad, eps = (float)DET_EPS;
    const float d = df + eps * eps / (df > 1.0f ? df : 1.0f);
    set_reciprocal(d < 2.0e9f ? (uint32_t)d : 2000000000UL, j);
  } else {
    set_reciprocal(ad, j);
  }
  return singular;
}

/* (a, b) = J^-1 (r1, r2) in angle units; r in 2^-32 m */
static void wrist_step(const wrist_inv_t *j, int32_t r1, int32_t r2, int32_t *a, int32_t *b) {
  const uint8_t sh = shifts_below_2_15(abs32(r1) | abs32(r2));
  const int16_t x = (int16_t)shift32(r1, -(int8_t)sh), y = (int16_t)shift32(r2, -(int8_t)sh);
  /* value (num) = num 2^(sh - 48) m^2, a = num 2^(sh - 16) / det rad: with det = dn 2^e,
   * a C_ANG = (num rec / 2^16) 2^(sh - 6 - e) */
  const int32_t na = ctl_mul_s16_s16(j->c12, x) + ctl_mul_s16_s16(j->s12, y);
  const int32_t nb = ctl_mul_s16_s16(j->c1, x) + ctl_mul_s16_s16(j->s1, y);
  const int8_t n = (int8_t)((int8_t)sh - 6 - j->e);
  int32_t sa = shift32(ctl_mul_s32_u16(na, j->rec), n);
  int32_t sb = -shift32(ctl_mul_s32_u16(nb, j->rec), n);
  if (j->neg) {
    sa = -sa;
    sb = -sb;
  }
  *a = sa;
  *b = sb;
}

/* l3 (sin, cos) theta (Q16 m, the top half of the FK term) times the angle r3, in 2^-32 m:
 * the paper law's linearised last link. r3 in 2^-8 angle units (+-0.78 rad, saturated: the
 * linearisation means nothing beyond) */
static int32_t link3_times(int32_t l3trig, int32_t r3) {
  const int32_t r = r3 >> 8;
  const int16_t rs = (int16_t)(r > 32767 ? 32767 : (r < -32767 ? -32767 : r));
  /* Q16 m * angle / 256 in 2^-32 m: prod 2^24 / C_ANG = prod pi/2 */
  return ctl_mul_s32_u16(ctl_mul_s16_s16(top16(l3trig), rs), (uint16_t)(3.14159265358979323846 / 4.0 * 65536.0 + 0.5)) * 2;
}

uint8_t ctl_paper_target(const ctl_angle_t q[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *y,
                         const ctl_pose_fx_t *w, ctl_angle_t x[3]) {
  /* J dq = w - y; with a = dq1, b = dq1 + dq2 and dq1 + dq2 + dq3 = r3 the position rows
   * are the wrist's 2 x 2 system */
  const int32_t r3 = ctl_angle_sub(w->th, y->th);
  const int32_t r1 = (w->x - y->x) + link3_times(t->s123, r3);
  const int32_t r2 = (w->y - y->y) - link3_times(t->c123, r3);
  wrist_inv_t j;
  const uint8_t singular = wrist_inverse(t, 1, &j);
  int32_t a, b;
  wrist_step(&j, r1, r2, &a, &b);
  x[0] = ctl_angle_add(q[0], a);
  x[1] = ctl_angle_add(q[1], ctl_angle_sub(b, a));
  x[2] = ctl_angle_add(q[2], ctl_angle_sub(r3, b));
  return singular;
}

/* the FK terms of the two-link wrist (c1, s1, c12, s12) */
static void wrist_terms(ctl_angle_t q1, ctl_angle_t q2, ctl_fk_terms_t *k) {
  ctl_link_sincos(0, q1, &k->s1, &k->c1);
  ctl_link_sincos(1, ctl_angle_add(q1, q2), &k->s12, &k->c12);
}

uint8_t ctl_ik_newton(const ctl_angle_t start[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *w,
                      ctl_angle_t x[3]) {
  /* the wrist target: theta is reached exactly by q3 = theta - q1 - q2 */
  int32_t l3s, l3c;
  ctl_link_sincos(2, w->th, &l3s, &l3c);
  const int32_t xw = w->x - l3c, yw = w->y - l3s;
  ctl_angle_t q1 = start[0], q2 = start[1];
  ctl_fk_terms_t k;
  if (t)
    k = *t;
  else
    wrist_terms(q1, q2, &k);
  for (uint8_t it = 0; it < CTL_IK_NEWTON_MAX; ++it) {
    const int32_t r1 = xw - (k.c1 + k.c12), r2 = yw - (k.s1 + k.s12);
    if (abs32(r1) < CTL_IK_TOL_POS && abs32(r2) < CTL_IK_TOL_POS) {
      x[0] = q1;
      x[1] = q2;
      x[2] = ctl_angle_sub(w->th, ctl_angle_add(q1, q2));
      return 0;
    }
    wrist_inv_t j;
    if (wrist_inverse(&k, 0, &j) || j.neg) return 1; /* near or across q2 = 0 */
    int32_t a, b;
    wrist_step(&j, r1, r2, &a, &b);
    q1 = ctl_angle_add(q1, a);
    q2 = ctl_angle_add(q2, ctl_angle_sub(b, a));
    wrist_terms(q1, q2, &k);
  }
  return 1;
}
