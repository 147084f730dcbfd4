/*
 * Integral action of the controller (docs/control.md, "Integral action"): the joint error
 * q_d - q summed every tick, scaled by the gain, shifts the knot the IOFL law steers to.
 * IOFL on Eq. 10 is a model inversion: any model error (stiffness, gravity away from the
 * reference pose, valve quantisation) otherwise stays as a steady error of about e / kv.
 *
 * Anti-windup: the shift is clamped to +-CTL_INTEGRAL_LIMIT_RAD per joint, and a joint does
 * not integrate towards a chamber whose pressure command sits at 0 or p_max. The state lives
 * in controller_t, reset by controller_init (every entry into RUN, so after IDLE and FAULT).
 * Angles are table angles (ctl_angle_t), the gain Q16: the step is integer arithmetic.
 */
#ifndef EXO_CTL_INTEGRAL_H
#define EXO_CTL_INTEGRAL_H

/* the shift's clamp CTL_INTEGRAL_LIMIT_RAD in table angle units (asserted in integral.c; also
 * read by hal/avr/ctl_kernels.S: numbers only above __ASSEMBLER__) */
#define CTL_INTEGRAL_LIMIT_ANGLE 3738247

#ifndef __ASSEMBLER__
#include <stdint.h>

#include "control/ctl_math.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CTL_INTEGRAL_LIMIT_RAD 0.35f /* 20 deg: far above any model error seen (docs/tuning.md) */

typedef struct {
  ctl_angle_t shift[3]; /* added to q_d of the knots the law sees */
  int8_t sat[3];        /* +1 / -1: the chamber's command was at p_max / 0 last tick */
} ctl_integral_t;

void ctl_integral_reset(ctl_integral_t *it);
/* The gain (per tick, [0, 0.5] by the settings) as the step takes it, Q16. */
uint16_t ctl_integral_gain_q16(float gain);
/* shift += gain * (q_d_now - q), per joint, unless that pushes into a saturated chamber; then
 * q_next = q_d_next + shift, the knot the law steers to. Gain 0 leaves the shift at 0.
 * A kernel (control/ctl_kernels.h): AVR assembly in the image, the C twin in ctl_kernels.c. */
void ctl_integral_step(ctl_integral_t *it, uint16_t gain_q16, const ctl_angle_t q[3],
                       const ctl_angle_t q_d_now[3], const ctl_angle_t q_d_next[3],
                       ctl_angle_t q_next[3]);
/* Keeps the shifted knot q_next on the finger's branch, q2 >= 0 (or >= q_d_next's own q2 when
 * the stream's knot is below it): the shift on q2 is cut back to land there. Below q2 = 0 the
 * exact law steers to the mirrored elbow (+|q2|), which turns the integral's push on q2 around:
 * a bent finger held at a straight knot would wind the shift to its clamp and be held at
 * +CTL_INTEGRAL_LIMIT_RAD (back-calculation anti-windup; docs/control.md, "Integral action"). */
static inline void ctl_integral_keep_on_branch(ctl_integral_t *it, const ctl_angle_t q_d_next[3],
                                               ctl_angle_t q_next[3]) {
  const ctl_angle_t floor = q_d_next[1] < 0 ? q_d_next[1] : 0;
  if (q_next[1] < floor) {
    it->shift[1] = ctl_angle_sub(floor, q_d_next[1]);
    q_next[1] = floor;
  }
}
/* Records which chambers the pressure loop left at 0 or p_max (anti-windup of the next tick):
 * the commands and the limit in 2^-9 Pa. */
void ctl_integral_note_output(ctl_integral_t *it, const int32_t p_cmd_q9[3], int32_t p_max_q9);

#ifdef __cplusplus
}
#endif

#endif /* __ASSEMBLER__ */

#endif /* EXO_CTL_INTEGRAL_H */
