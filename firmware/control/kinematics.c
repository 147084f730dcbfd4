/* The fixed-point kinematics of the control step; see kinematics.h. */
#include "control/kinematics.h"

#include <stddef.h>

#include "control/law.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define POS_PER_M 4294967296.0 /* 2^CTL_POS_SHIFT */

/* ctl_fk_terms is a kernel (control/ctl_kernels.c, its assembly in hal/avr/ctl_kernels.S) */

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

/* v 2^n for n in [-31, 31], arithmetic right shifts toward -inf (a kernel: a variable shift
 * is a loop of single-bit shifts on the AVR), left shifts saturated */
static int32_t shift32(int32_t v, int8_t n) {
  if (n >= 0) {
    const int32_t lim = INT32_MAX >> n;
    if (v > lim) return INT32_MAX;
    if (v < -lim) return -INT32_MAX;
    return (int32_t)((uint32_t)v << n);
  }
  return ctl_asr32(v, (uint8_t)-n);
}

static uint32_t abs32(int32_t v) { return v < 0 ? (uint32_t)0 - (uint32_t)v : (uint32_t)v; }

/* The position rows of J about (a = dq1, b = dq1 + dq2): columns (-A1 s1, A1 c1) and
 * (-A2 s12, A2 c12), A1 = 2 l1, A2 = 2 l2, as Q16 m (the top halves of the FK terms: 12 bits,
 * which the step's 1e-4 relative accuracy needs, no more), and 1/det in the form rec 2^-e
 * (det = A1 A2 sin q2 = dn 2^e in Q32 m^2, dn in [2^14, 2^15)). */
typedef struct {
  int16_t tt[8]; /* link_terms16: c1, s1, c12, s12, c123, s123, s12, -c12 */
  uint16_t rec; /* C_ANG 2^6 / dn: the angle units per rad are folded in */
  int8_t e;
  uint8_t neg;  /* det < 0 */
} wrist_inv_t;

#define C_ANG (33554432.0 / 3.14159265358979323846) /* ctl_angle_t units per rad: 2^25 / pi */
#define REC_NUM ((uint32_t)(C_ANG * 64.0 + 0.5))
/* |sin q2| below CTL_PAPER_DAMPING_SIN, as det in Q32 m^2 */
#define DET_EPS ((int32_t)(CTL_PAPER_DAMPING_SIN * 4.0 * L1 * L2 * POS_PER_M))

static int16_t top16(int32_t v) { return (int16_t)(v >> 16); }

/* The FK terms (c, s) of the three links as Q16 m (their top halves: 12 bits, which the steps'
 * 1e-4 relative accuracy needs, no more), then (s12, -c12); returns det = T_1 x T_2 =
 * A1 A2 sin q2 in Q32 m^2 */
static __attribute__((noinline)) int32_t link_terms16(const ctl_fk_terms_t *t, int16_t tt[8]) {
  _Static_assert(offsetof(ctl_fk_terms_t, s123) == 5 * sizeof(int32_t), "the FK terms are six int32 first");
  const int32_t *tv = (const int32_t *)(const void *)t;
  for (uint8_t i = 0; i < 6; ++i) tt[i] = top16(tv[i]);
  tt[6] = tt[3];
  tt[7] = (int16_t)-tt[2];
  return ctl_dot_s16(tt, tt + 6, 2);
}

/* the reciprocal of a positive det (Q32) as mantissa and exponent */
static void set_reciprocal(uint32_t d, wrist_inv_t *j) {
  const uint8_t e = ctl_shifts_below_2_15(d);
  uint16_t dn = (uint16_t)ctl_shr32(d, e);
  if (dn < 0x4000) dn = 0x4000; /* d < 2^14: only a det that is nearly 0, the step saturates */
  j->e = (int8_t)e;
  j->rec = ctl_div_q16(REC_NUM, dn);
}

/* Returns 1 in the singular band |sin q2| < CTL_PAPER_DAMPING_SIN, where the paper law's
 * 1/D -> D/(D^2 + eps^2) takes over. */
static uint8_t wrist_inverse(const ctl_fk_terms_t *t, wrist_inv_t *j) {
  const int32_t det = link_terms16(t, j->tt);
  j->neg = det < 0;
  const uint32_t ad = abs32(det);
  const uint8_t singular = ad < (uint32_t)DET_EPS;
  if (singular) {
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
  const uint8_t sh = ctl_shifts_below_2_15(abs32(r1) | abs32(r2));
  const int16_t x = (int16_t)ctl_asr32(r1, sh), y = (int16_t)ctl_asr32(r2, sh);
  /* value (num) = num 2^(sh - 48) m^2, a = num 2^(sh - 16) / det rad: with det = dn 2^e,
   * a C_ANG = (num rec / 2^16) 2^(sh - 6 - e) */
  const int16_t xy[2] = {x, y};
  const int32_t na = ctl_dot_s16(j->tt + 2, xy, 2), nb = ctl_dot_s16(j->tt, xy, 2);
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
 * the paper law's linearised last link. rs: r3 in 2^-8 angle units (+-0.78 rad, saturated: the
 * linearisation means nothing beyond) */
static int32_t link3_times(int16_t l3trig, int16_t rs) {
  /* Q16 m * angle / 256 in 2^-32 m: prod 2^24 / C_ANG = prod pi/2 */
  return ctl_mul_s32_u16(ctl_mul_s16_s16(l3trig, rs), (uint16_t)(3.14159265358979323846 / 4.0 * 65536.0 + 0.5)) * 2;
}

uint8_t ctl_paper_target(const ctl_angle_t q[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *y,
                         const ctl_pose_fx_t *w, ctl_angle_t x[3]) {
  /* J dq = w - y; with a = dq1, b = dq1 + dq2 and dq1 + dq2 + dq3 = r3 the position rows
   * are the wrist's 2 x 2 system */
  wrist_inv_t j;
  const uint8_t singular = wrist_inverse(t, &j);
  const int32_t r3 = ctl_angle_sub(w->th, y->th), r = r3 >> 8;
  const int16_t rs = (int16_t)(r > 32767 ? 32767 : (r < -32767 ? -32767 : r));
  const int32_t r1 = (w->x - y->x) + link3_times(j.tt[5], rs);
  const int32_t r2 = (w->y - y->y) - link3_times(j.tt[4], rs);
  int32_t a, b;
  wrist_step(&j, r1, r2, &a, &b);
  x[0] = ctl_angle_add(q[0], a);
  x[1] = ctl_angle_add(q[1], ctl_angle_sub(b, a));
  x[2] = ctl_angle_add(q[2], ctl_angle_sub(r3, b));
  return singular;
}

/* ---- the exact law's IK for equal keeps: the first-order start and its second-order correction ----
 * With k = 1 - kv for every output, d = q - knot_now, l = knot - knot_now and D, L, K their
 * running sums (the links' absolute angles; K that of k d), the start s = knot + k d leaves the
 * wrist residual
 *   h(s) - w = sum_i rho_i T_i(knot) + O(3),   rho_i = K_i ((D_i - K_i) / 2 - L_i)
 * (T_i the FK's link terms: to second order each link's residual lies along the link), which one
 * step with J at the knot (whose terms the law has for y_next) removes: no FK of q or of s, no
 * Newton iteration. With the dot products P_ij = T_i . T_j and det = T_1 x T_2 = A1 A2 sin q2,
 *   E1 = -(rho_1 P_12 + rho_2 A2^2 + rho_3 P_23) / det,  E2 = (rho_1 A1^2 + rho_2 P_12 + rho_3 P_13) / det
 * are the step's absolute angles. What it leaves out (docs/control.md, "Second-order start") is
 * bounded by
 *   sum_{i=1,2} |K_i| m_i^2 + (|K_3| m_3^2 A3 (A1 + A2) + max|K_i| |E| (A1 + A2)^2) / det
 * (m_i = |D_i| + |L_i|, taken as max m_i; the constant checked against the exact IK in
 * FirmwareFixedPoint.SecondOrderStartIsTheIkWithinItsBound), each part against half of
 * SO_TOL_RAD; |sin q2| >= SO_MIN_SIN at the knot. */
#define SO_TOL_RAD (1.0 / 4096.0) /* 2.4e-4 rad: about 25 Pa at the steepest 1e5 Pa/rad */
#define SO_MIN_SIN 0.25
#define U_RAD (3.14159265358979323846 / 131072.0) /* the 16-bit angle unit u, 2^-18 turn */
#define A3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define DET_SO ((int32_t)(SO_MIN_SIN * 4.0 * L1 * L2 * POS_PER_M))
/* P in 2^9 2^-32 m^2 (the Q16 m terms' products over 2^9: |P| <= A1 A2 < 2^14.2) */
#define SO_A1SQ ((int16_t)(4.0 * L1 * L1 * POS_PER_M / 512.0 + 0.5))
#define SO_A2SQ ((int16_t)(4.0 * L2 * L2 * POS_PER_M / 512.0 + 0.5))
_Static_assert(4.0 * L1 * L1 * POS_PER_M / 512.0 < 32767.0, "the second-order step's constants need 2 l1 < 0.0625 m");
/* E in angle units = rho (2^10 u^2) P (2^9 2^-32 m^2) / det (Q32 m^2) C_ANG = 2^19 u^2 C_ANG num / det:
 * num rec / 2^24 with rec = SO_NUM / (det / 2^9), det / 2^9 in [2^12, 2^15) */
#define SO_NUM ((uint32_t)(524288.0 * U_RAD * U_RAD * C_ANG * 32768.0 + 0.5))
_Static_assert(SO_NUM < (uint32_t)(DET_SO >> 9) * 65536UL && 4.0 * L1 * L2 * POS_PER_M / 512.0 < 32768.0,
               "ctl_div_q16 needs n < d 2^16, d < 2^15");
/* the bound's weights against det (Q32 m^2) TOL: |K| + 3 in u times m2 in 2^16 u^2 (W12: det
 * <= A1 A2), and (max|K| + 3) |E| in u^2 (WE, 2^8 too large for the product's scale) */
#define SO_W12_D (65536.0 * U_RAD * U_RAD * U_RAD * 4.0 * L1 * L2 * POS_PER_M / SO_TOL_RAD)
#define SO_W3_D (65536.0 * U_RAD * U_RAD * U_RAD * A3 * 2.0 * (L1 + L2) * POS_PER_M / SO_TOL_RAD)
#define SO_WE_D (U_RAD * U_RAD * 4.0 * (L1 + L2) * (L1 + L2) * POS_PER_M / SO_TOL_RAD * 256.0)
_Static_assert(SO_W12_D < 255.0 && SO_W3_D < 255.0 && SO_WE_D < 65535.0, "the second-order bound's weights");
#define SO_W12 ((uint16_t)(SO_W12_D + 1.0))
#define SO_W3 ((uint16_t)(SO_W3_D + 1.0))
#define SO_WE ((uint16_t)(SO_WE_D + 1.0))

/* the kernel's constants (ctl_ik_second_order: control/ctl_kernels.c, hal/avr/ctl_second_order.S) */
const CTL_ROM ctl_so_const_t ctl_so_const = {DET_SO,          SO_W12, SO_W3, -SO_A2SQ, SO_A1SQ,
                                             {(uint16_t)SO_NUM, (uint16_t)(SO_NUM >> 16)}, SO_WE};
_Static_assert(SO_W12 <= 255 && SO_W3 <= 255, "the bound's first weights are bytes (ctl_so_const_t)");
