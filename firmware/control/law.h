/*
 * The two IOFL pressure laws (docs/control.md), float32:
 *   paper  Eq. 19-21: the output linearised about x_k, f and G at x_k;
 *   exact  x*_{k+1} = IK(y_d_{k+1} + (I - K_v) z_k), then Eq. 10 solved for p at x*_{k+1}.
 * Error convention: z_{k+1} = (I - K_v) z_k, kv in [0, 1] (the paper's v = -K_v' z with
 * K_v' = K_v - I). tau_ff is the torque the segments must add to the quasi-static balance
 * (the RNEA feed-forward); zero gives the quasi-static law exactly.
 */
#ifndef EXO_CTL_LAW_H
#define EXO_CTL_LAW_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  const float *q;      /* measured joint angles, rad */
  const float *y_now;  /* desired pose at k (x, y, theta), m, rad */
  const float *y_next; /* desired pose at k + 1 */
  const float *kv;     /* per output, clamped into [0, 1] */
  const float *tau_ff; /* N·m, or NULL */
} ctl_law_in_t;

typedef struct {
  float p[3];        /* pressures before the pressure loop's clamp, Pa */
  float q_target[3]; /* x*_{k+1} */
  uint8_t singular;  /* paper: damped near q2 = 0; exact: target projected into reach */
} ctl_law_out_t;

/* Damping of the paper law's inverse near q2 = 0 (|sin q2| below this): 1/D -> D/(D^2+eps^2). */
#define CTL_PAPER_DAMPING_SIN 0.02f

void ctl_law_paper(const ctl_law_in_t *in, ctl_law_out_t *out);
void ctl_law_exact(const ctl_law_in_t *in, ctl_law_out_t *out);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_LAW_H */
