/*
 * The two IOFL pressure laws (docs/control.md), computed in fixed point:
 *   paper  Eq. 19-21: the output linearised about x_k, f and G at x_k;
 *   exact  x*_{k+1} = IK(y_d_{k+1} + (I - K_v) z_k), then Eq. 10 solved for p at x*_{k+1}.
 * Error convention: z_{k+1} = (I - K_v) z_k, kv in [0, 1] (the paper's v = -K_v' z with
 * K_v' = K_v - I). tau_ff is the torque the segments must add to the quasi-static balance
 * (the RNEA feed-forward); zero gives the quasi-static law exactly.
 */
#ifndef EXO_CTL_LAW_H
#define EXO_CTL_LAW_H

#include <stdint.h>

#include "control/kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  ctl_angle_t q[3];           /* measured joint angles */
  ctl_angle_t knot[3];        /* q_d of the knot at k + 1: y_d_{k+1} = h(knot) */
  /* the reference at k, z_k = y_k - h(knot_now): for the exact law the knot the last step
   * aimed at, q_d,k plus the integral's shift s_k (controller.c), its start knot + keep
   * (q - knot_now); the paper law reads y_now only (h(q_d,k), unshifted) */
  const ctl_angle_t *knot_now;
  const ctl_pose_fx_t *y_now; /* h(knot_now); neither law reads it (nor knot_now) when dead_beat */
  const uint16_t *keep;       /* [3]: 1 - kv per output, Q16 (65535 for kv = 0) */
  uint8_t dead_beat;          /* every kv is 1: keep is all 0 */
  const int32_t *tau_ff;      /* Q30 N·m (|.| <= CTL_TAU_FF_MAX_Q30), or NULL */
} ctl_law_in_t;

typedef struct {
  int32_t p_q9[3];            /* pressures before the pressure loop's clamp, 2^-9 Pa */
  ctl_angle_t q_target[3];    /* x*_{k+1} */
  ctl_pose_fx_t y_next;       /* h(knot), when y_next_valid */
  uint8_t y_next_valid;
  uint8_t singular;           /* paper: damped near q2 = 0; exact: target projected into reach */
  uint8_t ik_fallback;        /* exact: the second-order start declined, the analytic IK was used */
} ctl_law_out_t;

/* Damping of the paper law's inverse near q2 = 0 (|sin q2| below this): 1/D -> D/(D^2+eps^2). */
#define CTL_PAPER_DAMPING_SIN 0.02f

/* (1 - kv) as Q16 from kv (clamped into [0, 1]). */
uint16_t ctl_keep_q16(float kv);

void ctl_law_paper(const ctl_law_in_t *in, ctl_law_out_t *out);
void ctl_law_exact(const ctl_law_in_t *in, ctl_law_out_t *out);
/* The analytic IK of the exact law on the finger's branch (q2 >= 0), the fallback of the
 * second-order start; a pose out of reach is projected onto the workspace boundary (returns 1). */
uint8_t ctl_ik_analytic(const ctl_pose_fx_t *w, ctl_angle_t q[3]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_LAW_H */
