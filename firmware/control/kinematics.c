/* The fixed-point kinematics of the control step; see kinematics.h. */
#include "control/kinematics.h"

#include <stddef.h>

#include "control/law.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define POS_PER_M 4294967296.0 /* 2^CTL_POS_SHIFT */

/* ctl_fk_terms and ctl_fk_pose are kernels (control/ctl_kernels.c, their assembly in
 * hal/avr/ctl_kernels.S and ctl_paper.S) */

void ctl_fk_fx(const ctl_angle_t q[3], ctl_pose_fx_t *y) {
  ctl_fk_terms_t t;
  ctl_fk_terms(q, &t);
  ctl_fk_pose(&t, y);
}

static uint32_t abs32(int32_t v) { return v < 0 ? (uint32_t)0 - (uint32_t)v : (uint32_t)v; }

#define C_ANG (33554432.0 / 3.14159265358979323846) /* ctl_angle_t units per rad: 2^25 / pi */
/* |sin q2| below CTL_PAPER_DAMPING_SIN, as det in Q32 m^2 */
#define DET_EPS ((int32_t)(CTL_PAPER_DAMPING_SIN * 4.0 * L1 * L2 * POS_PER_M))
_Static_assert(CTL_PAPER_REC_NUM == (uint32_t)(C_ANG * 64.0 + 0.5) &&
                   CTL_PAPER_QUARTER_PI_Q16 == (uint16_t)(3.14159265358979323846 / 4.0 * 65536.0 + 0.5),
               "ctl_paper_solve's constants (control/kinematics.h)");
_Static_assert(DET_EPS >= 16384L, "ctl_paper_solve's reciprocal needs |det| >= 2^14 outside the band");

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

/* In the singular band the paper law's 1/D becomes D/(D^2 + eps^2), the reciprocal of
 * D + eps^2 / D: the band is rare (a straight finger), float is fine there. The reciprocal as
 * the kernel takes it outside the band (dn clamped to 2^14: only a det that is nearly 0, the
 * step saturates). */
static __attribute__((noinline)) ctl_paper_rec_t damped_reciprocal(uint32_t ad) {
  const float df = (float)ad, eps = (float)DET_EPS;
  const float d = df + eps * eps / (df > 1.0f ? df : 1.0f);
  const uint32_t dq = d < 2.0e9f ? (uint32_t)d : 2000000000UL;
  const uint8_t e = ctl_shifts_below_2_15(dq);
  uint16_t dn = (uint16_t)ctl_shr32(dq, e);
  if (dn < 0x4000) dn = 0x4000;
  const ctl_paper_rec_t r = {ctl_div_q16(CTL_PAPER_REC_NUM, dn), (int8_t)e, 1};
  return r;
}

/* one compare a step: the float path is a call of its own (no register saves here) */
ctl_paper_rec_t ctl_paper_band(uint32_t ad) {
  if (ad >= (uint32_t)DET_EPS) {
    const ctl_paper_rec_t outside = {0, 0, 0};
    return outside;
  }
  return damped_reciprocal(ad);
}

/* ctl_paper_target (J dq = w - y as the wrist's 2 x 2 system) is a kernel: control/ctl_kernels.c
 * spells it out, hal/avr/ctl_paper.S is the image's */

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

static uint16_t abs16(int16_t v) { return v < 0 ? (uint16_t)-v : (uint16_t)v; }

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
  static const CTL_ROM uint16_t wk[3] = {SO_W12, SO_W12, SO_W3};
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
  int16_t tt[8];
  const int32_t det = link_terms16(t, tt);
  if (det < DET_SO) return 1; /* near q2 = 0, or across it */
  const int16_t p12 = (int16_t)(asr8(ctl_dot_s16(tt, tt + 2, 2)) >> 1),
                p23 = (int16_t)(asr8(ctl_dot_s16(tt + 2, tt + 4, 2)) >> 1),
                p13 = (int16_t)(asr8(ctl_dot_s16(tt, tt + 4, 2)) >> 1); /* >> 9 */
  /* the numerators' coefficients in tt's place (the frame stays below 64 bytes) */
  int16_t *ca = tt, *cb = tt + 3;
  ca[0] = (int16_t)-p12;
  ca[1] = -SO_A2SQ;
  ca[2] = (int16_t)-p23;
  cb[0] = SO_A1SQ;
  cb[1] = p12;
  cb[2] = p13;
  const uint16_t rec = ctl_div_q16(SO_NUM, (uint16_t)(asr8(det) >> 1)); /* det >> 9 */
  const int32_t a = ctl_mul_s32_u16(ctl_dot_s16(rho, ca, 3), rec) >> 8, b = ctl_mul_s32_u16(ctl_dot_s16(rho, cb, 3), rec) >> 8;
  /* the bound, with det <= A1 A2 in the first part (m_i^2 <= mmax^2 <= m2 2^16 u^2):
   *   m2 sum |K_i| W_i + max|K| |E| WE <= det,  |E| < 2^16 angle units (6e-3 rad), sum |K_i| W_i < 2^16 */
  const uint32_t e = abs32(a) | abs32(b); /* >= max(|a|, |b|) */
  if (e >= 0x10000UL || kw >= 0x10000UL) return 1;
  const uint16_t m2 = (uint16_t)((uint16_t)(ctl_mul_u16_u16(mmax, mmax) >> 16) + 1u);
  const uint16_t we = (uint16_t)((ctl_mul_u16_u16((uint16_t)(((uint16_t)e >> 8) + 1u), SO_WE) >> 8) + 1u);
  if (ctl_mul_u16_u16((uint16_t)kw, m2) + ctl_mul_u16_u16(kmax, we) > (uint32_t)det) return 1;
  x[0] = ctl_angle_add(ctl_angle_add(knot[0], x[0]), a);
  x[1] = ctl_angle_add(ctl_angle_add(knot[1], x[1]), ctl_angle_sub(b, a));
  x[2] = ctl_angle_sub(ctl_angle_add(knot[2], x[2]), b);
  return 0;
}
