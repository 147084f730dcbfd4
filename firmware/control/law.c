/* The paper and exact IOFL laws in fixed point; see law.h and docs/control.md. */
#include "control/law.h"

#include <math.h>

#include "control/ctl_math.h"
#include "control/model.h"
#include "exo_params.h"

#define A1 (2.0f * EXO_FINGER_LINK_HALF_LENGTH_M_0) /* full link lengths of the IK's two-link part */
#define A2 (2.0f * EXO_FINGER_LINK_HALF_LENGTH_M_1)
#define A1_FIXED ((int32_t)(A1 * 4294967296.0 + 0.5)) /* in 2^-32 m, as ctl_link_sincos */
/* mirrored_knot: (A1 + A2) 2^18 < 2^15 for ctl_div_q16, and its ratio (A2 sin q2) /
 * (A1 + A2 cos q2), at most A2 / sqrt(A1^2 - A2^2), below 1 */
_Static_assert((long)((A1 + A2) * 8.0f) < 1L, "mirrored_knot needs 2 (l1 + l2) < 0.125 m");
_Static_assert((long)(2.0f * A2 * A2 / (A1 * A1)) < 1L, "mirrored_knot needs l2 < l1 / sqrt 2");

uint16_t ctl_keep_q16(float kv) {
  const int32_t keep = 65536 - ctl_fixed(ctl_clamp_0_max(kv, 1.0f), 16);
  return keep > 65535 ? 65535 : (uint16_t)keep;
}

void ctl_law_paper(const ctl_law_in_t *in, ctl_law_out_t *out) {
  ctl_fk_terms_t t;
  ctl_pose_fx_t y, w;
  /* the knot's pose, then q's terms in the same buffer (the step's J): no frame of ctl_fk_fx */
  ctl_fk_terms(in->knot, &t);
  ctl_fk_pose(&t, &out->y_next);
  out->y_next_valid = 1;
  ctl_fk_terms(in->q, &t);
  ctl_fk_pose(&t, &y);
  const ctl_pose_fx_t *pw = &out->y_next; /* kv = 1: w = y_next (keep 0 takes nothing of z) */
  if (!in->dead_beat) {
    ctl_wanted_pose(&y, in->y_now, &out->y_next, in->keep, &w);
    pw = &w;
  }
  out->singular = ctl_paper_target(in->q, &t, &y, pw, out->q_target);
  out->ik_fallback = 0;
  ctl_config_fx_t k;
  ctl_config_fx(in->q, &k); /* f and G at x_k */
  ctl_pressures_fx(&k, out->q_target, in->tau_ff, out->p_q9);
}

/* A knot the law may take as its own IK: on the finger's branch, q2 in [0, pi), q1 in
 * (-pi, pi] (what the analytic IK returns for the knot's pose) */
#define HALF_TURN (1L << 25)
static uint8_t on_branch(const ctl_angle_t q[3]) {
  return q[1] >= 0 && q[1] < HALF_TURN && q[0] > -HALF_TURN && q[0] <= HALF_TURN;
}

/* 2 atan2(A2 sin q2, A1 + A2 cos q2) for q2 in (-MIRROR_SERIES_LIMIT, 0]: its odd series
 * (Im log(1 + u e^(i q2)), u = A2 / A1) to q2^5, 2 rho q2 + C3 q2^3 + C5 q2^5 with rho = u / (1 + u),
 * C3 = -u (1 - u) / (3 (1 + u)^3), C5 = u (1 - 11 u + 11 u^2 - u^3) / (60 (1 + u)^5): the rest is
 * 2.3e-7 rad at the limit, 1.4e-11 at 0.1 rad. In integers q2 - q2 m, m = 1 - 2 rho - C3 q2^2 -
 * C5 q2^4 in 2^-18 (below 0.2; C5 from -0.15 rad down), the powers from q2 / 2^8, each term
 * rounded: within 5e-6 |q2|
 * (the table atan: 1.1e-5 rad near 0, 9.6e-5 in all); every shift a whole number of bytes. */
#define MIRROR_SERIES_LIMIT ((ctl_angle_t)(0.4 * CTL_ANGLE_PER_RAD)) /* above the integral's 0.35 rad */
#define MIRROR_U ((double)A2 / A1)
#define MIRROR_M0 ((uint16_t)((1.0 - 2.0 * MIRROR_U / (1.0 + MIRROR_U)) * 262144.0 + 0.5))
#define MIRROR_ANGLE2 ((double)CTL_ANGLE_PER_RAD * CTL_ANGLE_PER_RAD)
/* -C3 q2^2 2^18 from s = (q2 / 2^8)^2: s (-C3) 2^34 / angle^2, as s K / 2^32 */
#define MIRROR_C3_K                                                                                        \
  ((uint16_t)(MIRROR_U * (1.0 - MIRROR_U) / (3.0 * (1.0 + MIRROR_U) * (1.0 + MIRROR_U) * (1.0 + MIRROR_U)) * \
                  17179869184.0 / MIRROR_ANGLE2 * 4294967296.0 + 0.5))
/* -C5 q2^4 2^18 from t = (s / 2^16)^2: t (-C5) 2^82 / angle^4, as t K / 2^32 */
#define MIRROR_C5_K                                                                                          \
  ((uint16_t)(-MIRROR_U * (1.0 - 11.0 * MIRROR_U + 11.0 * MIRROR_U * MIRROR_U - MIRROR_U * MIRROR_U * MIRROR_U) / \
                  (60.0 * (1.0 + MIRROR_U) * (1.0 + MIRROR_U) * (1.0 + MIRROR_U) * (1.0 + MIRROR_U) * (1.0 + MIRROR_U)) * \
                  4835703278458516698824704.0 / (MIRROR_ANGLE2 * MIRROR_ANGLE2) * 4294967296.0 + 0.5))
_Static_assert(MIRROR_M0 > 32768u && MIRROR_C3_K > 4096u && MIRROR_C5_K > 1024u && MIRROR_SERIES_LIMIT < (1L << 23),
               "mirrored_knot's series constants out of their ranges");

/* above it the C5 term is below 1.1e-7 rad and left out (two products less) */
#define MIRROR_QUINTIC_FROM ((ctl_angle_t)(0.15 * CTL_ANGLE_PER_RAD))

static ctl_angle_t twice_delta_series(ctl_angle_t q2) {
  const int16_t qs = (int16_t)(q2 >> 8);              /* > -2^14.1 below the limit */
  const int32_t sq = ctl_mul_s16_s16(qs, qs);         /* q2^2 2^-16 */
  uint16_t m = MIRROR_M0 + (uint16_t)((ctl_mul_s32_u16(sq, MIRROR_C3_K) + 0x8000) >> 16);
  if (q2 < -MIRROR_QUINTIC_FROM) {
    const int16_t s1 = (int16_t)(sq >> 16);           /* q2^2 2^-32 */
    m += (uint16_t)((ctl_mul_s32_u16(ctl_mul_s16_s16(s1, s1), MIRROR_C5_K) + 0x8000) >> 16);
  }
  return q2 - ((ctl_mul_s32_u16(q2, m) + 2) >> 2);
}

/* the same for any q2 in (-pi, 0): atan2(-A2 sin q2, A1 + A2 cos q2) in integers: A2 (sin, cos)
 * q2 from the link table in 2^-32 m, the Q16 ratio of -A2 sin q2 (times 4) to A1 + A2 cos q2
 * (over 2^14, rounded: below 2^15 for ctl_div_q16), below 1 for any q2 */
static ctl_angle_t twice_delta_atan(ctl_angle_t q2) {
  int32_t s2, c2;
  ctl_link_sincos(1, q2, &s2, &c2);
  const uint16_t along = (uint16_t)(((uint32_t)(A1_FIXED + c2) * 4u + 0x8000u) >> 16); /* byte shift */
  const uint32_t across = ((uint32_t)-s2 << 2) + (along >> 1); /* rounds the quotient */
  return -2 * ctl_atan_q16(ctl_div_q16(across, along));
}

/* The same wrist on the finger's branch for a knot with q2 in (-pi, 0) (a straight finger's
 * noise, the hold pose on entering RUN): the elbow mirrored about the line to the wrist,
 * q2' = -q2, q1' = q1 + 2 atan2(A2 sin q2, A1 + A2 cos q2), theta kept; 0 when that is not on
 * the branch either. */
static uint8_t mirrored_knot(const ctl_angle_t q[3], ctl_angle_t x[3]) {
  if (q[1] >= 0 || q[1] <= -HALF_TURN) return 0;
  const ctl_angle_t twice_delta = q[1] > -MIRROR_SERIES_LIMIT ? twice_delta_series(q[1]) : twice_delta_atan(q[1]);
  x[0] = ctl_angle_add(q[0], twice_delta);
  x[1] = -q[1];
  x[2] = ctl_angle_sub(ctl_angle_add(q[2], q[1]), ctl_angle_add(twice_delta, x[1])); /* theta kept */
  return on_branch(x);
}

/* x* = IK(w) by two Newton steps from the knot with the paper law's wrist solve (t: the knot's
 * FK terms, y_next its pose): x1 = knot + J(knot)^-1 (w - h(knot)), x2 = x1 + J(x1)^-1 (w - h(x1)).
 * Accepted (0) when the knot's q2 is in NEWTON_Q2_HI's band (|sin q2| >= 0.25, as the
 * second-order start), neither solve is damped, every joint of the second step is below 2^15
 * angle units (3.1e-3 rad: an int16) and x2 is on the finger's branch: the error left is about
 * C |x2 - x1|^2 with C < 3, below 3e-5 rad (docs/control.md, "The fallback IK by Newton
 * steps"); 1 (x scratch) otherwise. Not inlined: the kv = 1 paths keep their registers and cycles. */
/* q2's top 16 bits (2^16 angle units, 6.1e-3 rad) from ceil(asin 0.25) to below pi - asin 0.25 */
#define NEWTON_Q2_HI_MIN ((uint16_t)(0.25268025514207865 * CTL_ANGLE_PER_RAD / 65536.0 + 1.0))
#define NEWTON_Q2_HI_SPAN ((uint16_t)(HALF_TURN >> 16) - 2u * NEWTON_Q2_HI_MIN)
static __attribute__((noinline)) uint8_t newton_target(const ctl_angle_t knot[3], ctl_fk_terms_t *t,
                                                     const ctl_pose_fx_t *y_next, const ctl_pose_fx_t *w,
                                                     ctl_angle_t x[3]) {
  ctl_angle_t x1[3];
  ctl_pose_fx_t y;
  if ((uint16_t)((uint16_t)((uint32_t)knot[1] >> 16) - NEWTON_Q2_HI_MIN) >= NEWTON_Q2_HI_SPAN ||
      ctl_paper_target(knot, t, y_next, w, x1))
    return 1;
  ctl_fk_terms(x1, t);
  ctl_fk_pose(t, &y);
  if (ctl_paper_target(x1, t, &y, w, x)) return 1;
  for (uint8_t i = 0; i < 3; ++i) {
    const int32_t step = ctl_angle_sub(x[i], x1[i]);
    if ((int16_t)step != step) return 1; /* |step| >= 2^15 */
  }
  return !on_branch(x);
}

/* x* = IK(w) when the second-order start declines (kv differs between the outputs, a large
 * tracking error or knot step, q2 near 0) or a kv = 1 knot is on neither branch; w = y_next +
 * keep (y - y_now) (w = h(knot) for kv = 1): two Newton steps from the knot, else the analytic IK */
static void analytic_target(const ctl_law_in_t *in, ctl_fk_terms_t *t, ctl_law_out_t *out) {
  ctl_pose_fx_t y, w;
  const ctl_pose_fx_t *pw = &out->y_next;
  if (!in->dead_beat) {
    ctl_fk_fx(in->q, &y);
    ctl_wanted_pose(&y, in->y_now, &out->y_next, in->keep, &w);
    if (!newton_target(in->knot, t, &out->y_next, &w, out->q_target)) return;
    pw = &w;
  }
  out->ik_fallback = 1;
  out->singular = ctl_ik_analytic(pw, out->q_target);
}

void ctl_law_exact(const ctl_law_in_t *in, ctl_law_out_t *out) {
  out->singular = 0;
  out->ik_fallback = 0;
  out->y_next_valid = 0;
  if (in->dead_beat && on_branch(in->knot)) {
    /* w = h(knot): the knot is its own inverse kinematics */
    for (uint8_t i = 0; i < 3; ++i) out->q_target[i] = in->knot[i];
  } else if (in->dead_beat && mirrored_knot(in->knot, out->q_target)) {
    /* the analytic IK's answer for h(knot), without the FK and the IK */
  } else {
    ctl_fk_terms_t t;
    ctl_fk_terms(in->knot, &t);
    ctl_fk_pose(&t, &out->y_next);
    out->y_next_valid = 1;
    /* one kv for every output: the second-order start is the IK (no FK of q, no iteration) */
    const uint8_t one_keep = !in->dead_beat && in->keep[0] == in->keep[2] && in->keep[1] == in->keep[2];
    if (!one_keep || ctl_ik_second_order(in->knot, &t, in->knot_now, in->q, in->keep[2], out->q_target) ||
        !on_branch(out->q_target))
      analytic_target(in, &t, out);
  }
  ctl_config_fx_t k;
  ctl_config_fx(out->q_target, &k);
  ctl_pressures_fx(&k, out->q_target, in->tau_ff, out->p_q9);
}

#define POS2_PER_M2 18446744073709551616.0f /* 2^64: (2^-32 m)^2 per m^2 */
_Static_assert(CTL_POS_SHIFT == 32, "ctl_ik_analytic's POS2_PER_M2");
uint8_t ctl_ik_analytic(const ctl_pose_fx_t *w, ctl_angle_t q[3]) {
  int32_t l3s, l3c; /* the wrist: the pose less l3 (cos th, sin th), in 2^-32 m as the FK's terms */
  ctl_link_sincos(2, w->th, &l3s, &l3c);
  /* xw, yw in 2^-32 m as they are (no exponent shift): a power of two scales every product
   * below exactly, and the atan2s take ratios, so q is bit for bit the one from metres */
  const float xw = (float)(int32_t)((uint32_t)w->x - (uint32_t)l3c), yw = (float)(int32_t)((uint32_t)w->y - (uint32_t)l3s);
  const float r2 = xw * xw + yw * yw; /* 2^64 m^2 */
  float c2 = (r2 - (A1 * A1 + A2 * A2) * POS2_PER_M2) * (1.0f / (2.0f * A1 * A2) / POS2_PER_M2);
  const uint8_t projected = !ctl_within_unit(c2); /* out of reach (or NaN) */
  c2 = ctl_clamp_unit(c2);
  const float s2 = sqrtf(1.0f - c2 * c2);
  const float k1 = A1 + A2 * c2, k2 = A2 * s2;
  /* q1 = atan2(yw, xw) - atan2(k2, k1) as one atan2 of the rotated vector */
  q[0] = ctl_angle(ctl_atan2(yw * k1 - xw * k2, xw * k1 + yw * k2));
  q[1] = ctl_angle(ctl_atan2(s2, c2));
  q[2] = ctl_angle_sub(w->th, ctl_angle_add(q[0], q[1]));
  return projected;
}
