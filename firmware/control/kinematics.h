/*
 * The finger's kinematics in fixed point, for the control step (docs/control.md, "Fixed-point
 * step"): forward kinematics Eq. 1-3 from the link-scaled sine tables, the paper law's
 * linearised step (a 2 x 2 solve with the position rows of J = dh/dq, Eq. 7) and the exact
 * law's inverse kinematics for kv < 1 as a second-order step from the streamed knot.
 *
 * Units: positions in 2^-32 m (CTL_POS_SHIFT), angles as ctl_angle_t (2^26 per turn).
 */
#ifndef EXO_CTL_KINEMATICS_H
#define EXO_CTL_KINEMATICS_H

/* ctl_paper_solve's constants (asserted in kinematics.c; also read by hal/avr/ctl_paper.S:
 * numbers only above __ASSEMBLER__): 2^31 / pi (the 2^25 / pi angle units per rad times 2^6,
 * the reciprocal's numerator) and pi/4 in Q16 (the linearised last link's scale), rounded as
 * the C formula evaluates them: avr-gcc's double is 32-bit, so the image's numerator is
 * 683565248 (4e-8 below 2^31 / pi, as the image has always had it), the host's 683565276 */
#if defined(__AVR__)
#define CTL_PAPER_REC_NUM 683565248
#else
#define CTL_PAPER_REC_NUM 683565276
#endif
#define CTL_PAPER_QUARTER_PI_Q16 51472

#ifndef __ASSEMBLER__
#include <stdint.h>

#include "control/ctl_math.h"
#include "control/ctl_rom.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A pose y = h(q) = (x, y, theta). */
typedef struct {
  int32_t x, y;   /* 2^-32 m: |x|, |y| < 0.125 m for the finger, far inside int32 */
  ctl_angle_t th; /* q1 + q2 + q3 as an integer sum */
} ctl_pose_fx_t;

/* The FK's terms at one configuration (also J's entries): 2 l1 (cos, sin) q1,
 * 2 l2 (cos, sin)(q1 + q2), l3 (cos, sin)(q1 + q2 + q3), 2^-32 m. */
typedef struct {
  int32_t c1, s1, c12, s12, c123, s123;
  ctl_angle_t a12, a123;
} ctl_fk_terms_t;

/* kernels: their C twins in control/ctl_kernels.c, the assembly in hal/avr/ctl_kernels.S
 * (ctl_fk_terms) and ctl_paper.S (ctl_fk_pose: the sums modulo 2^32) */
void ctl_fk_terms(const ctl_angle_t q[3], ctl_fk_terms_t *t);
void ctl_fk_pose(const ctl_fk_terms_t *t, ctl_pose_fx_t *y);
void ctl_fk_fx(const ctl_angle_t q[3], ctl_pose_fx_t *y);

/* The pose wanted at k + 1, w = next + (I - K_v) (y - now): w_i = next_i + (y_i - now_i) keep_i
 * / 2^16 (x, y and the angle theta alike, sums modulo 2^32, the product rounded down as
 * ctl_mul_s32_u16). A kernel (its C twin in control/ctl_kernels.c, the assembly in
 * hal/avr/ctl_paper.S); w may be y or now, not next. */
void ctl_wanted_pose(const ctl_pose_fx_t *y, const ctl_pose_fx_t *now, const ctl_pose_fx_t *next,
                     const uint16_t keep[3], ctl_pose_fx_t *w);

/* Paper law (Eq. 15, 19): x* = q + J(q)^-1 (w - h(q)), J inverted with the damping of
 * CTL_PAPER_DAMPING_SIN below |sin q2| = that value; returns 1 in that band (singular). A kernel
 * (its C twin in control/ctl_kernels.c, the assembly in hal/avr/ctl_paper.S); x may be q. */
uint8_t ctl_paper_target(const ctl_angle_t q[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *y,
                         const ctl_pose_fx_t *w, ctl_angle_t x[3]);

/* 1/det of the paper law's wrist solve as rec 2^-e: det = A1 A2 sin q2 = dn 2^e in Q32 m^2 with
 * dn in [2^14, 2^15) and e in [0, 17], rec = CTL_PAPER_REC_NUM / dn (the angle units folded in). */
typedef struct {
  uint16_t rec;
  int8_t e;
  uint8_t damped; /* 1: in the singular band (ctl_paper_band) */
} ctl_paper_rec_t;

/* The singular band, for ctl_paper_target (C on every target): damped = 0 when ad = |det| is
 * outside it (|sin q2| >= CTL_PAPER_DAMPING_SIN; the kernel then takes 1/ad itself), else the
 * reciprocal of the damped det ad + eps^2 / ad, i.e. 1/D -> D / (D^2 + eps^2). */
ctl_paper_rec_t ctl_paper_band(uint32_t ad);

/* Exact law, kv < 1 and the same for every output (keep = 1 - kv, Q16): IK(w) for
 * w = h(knot) + keep (h(q) - h(now)) as the first-order start knot + keep (q - now) and one
 * second-order correction with J at the knot (t: the knot's FK terms), no FK of q, no Newton
 * iteration. Returns 0 and x when the bound of what it leaves out is below 2.4e-4 rad, 1 when it
 * is not (or the offsets are beyond 0.025 / 0.1 rad, or |sin q2| < 0.25 at the knot): the
 * caller takes the analytic IK, and x holds scratch. A kernel: its C twin in
 * control/ctl_kernels.c, the assembly in hal/avr/ctl_second_order.S (the same return value for
 * every input, the same x when it accepts). */
uint8_t ctl_ik_second_order(const ctl_angle_t knot[3], const ctl_fk_terms_t *t, const ctl_angle_t now[3],
                            const ctl_angle_t q[3], uint16_t keep, ctl_angle_t x[3]);

/* Its constants, from the finger's link lengths (control/kinematics.c): the assembly reads them
 * at these offsets, in this order (asserted in control/ctl_kernels.c). */
typedef struct {
  int32_t det_min;    /* det below: |sin q2| < 0.25 at the knot (Q32 m^2) */
  uint8_t w12, w3;    /* the bound's weights of |K_i| */
  int16_t minus_a2sq; /* -A2^2 and A1^2 in 2^9 2^-32 m^2 */
  int16_t a1sq;
  uint16_t num[2];    /* 1/det's numerator for ctl_div_q16 on det / 2^9: low, high half */
  uint16_t we;        /* the bound's weight of |E| */
} ctl_so_const_t;
extern const CTL_ROM ctl_so_const_t ctl_so_const;

#ifdef __cplusplus
}
#endif

#endif /* __ASSEMBLER__ */

#endif /* EXO_CTL_KINEMATICS_H */
