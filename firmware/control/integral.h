/*
 * Integral action of the controller (docs/control.md, "Integral action"): the joint error
 * q_d - q summed every tick, scaled by the gain, shifts the knot the IOFL law steers to.
 * IOFL on Eq. 10 is a model inversion: any model error (stiffness, gravity away from the
 * reference pose, valve quantisation) otherwise stays as a steady error of about e / kv.
 *
 * Anti-windup: the shift is clamped to +-CTL_INTEGRAL_LIMIT_RAD per joint, and a joint does
 * not integrate towards a chamber whose pressure command sits at 0 or p_max. The state lives
 * in controller_t, reset by controller_init (every entry into RUN, so after IDLE and FAULT).
 */
#ifndef EXO_CTL_INTEGRAL_H
#define EXO_CTL_INTEGRAL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CTL_INTEGRAL_LIMIT_RAD 0.35f /* 20 deg: far above any model error seen (docs/tuning.md) */

typedef struct {
  float shift_rad[3]; /* added to q_d of the knots the law sees, rad */
  int8_t sat[3];      /* +1 / -1: the chamber's command was at p_max / 0 last tick */
} ctl_integral_t;

void ctl_integral_reset(ctl_integral_t *it);
/* shift += gain * (q_d_now - q), per joint, unless that pushes into a saturated chamber; then
 * q_next = q_d_next + shift, the knot the law steers to. Gain 0 leaves the shift at 0; inputs
 * must be finite (controller_step checks them first). */
void ctl_integral_step(ctl_integral_t *it, float gain, const float q[3], const float q_d_now[3],
                       const float q_d_next[3], float q_next[3]);
/* Records which chambers the pressure loop left at 0 or p_max (anti-windup of the next tick). */
void ctl_integral_note_output(ctl_integral_t *it, const float p_cmd_pa[3], float p_max_pa);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_INTEGRAL_H */
