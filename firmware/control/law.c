/* The paper and exact IOFL laws in float32; see law.h and docs/control.md. */
#include "control/law.h"

#include <math.h>

#include "control/ctl_math.h"
#include "control/model.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define L3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define A1 (2.0f * L1) /* full link lengths of the IK's two-link part */
#define A2 (2.0f * L2)

/* y_next + (I - K_v) z, z = y - y_now: the pose wanted at k + 1. */
static void wanted_pose(const ctl_law_in_t *in, const float y[3], float w[3]) {
  for (int i = 0; i < 3; ++i) {
    const float keep = 1.0f - ctl_clamp_0_max(in->kv[i], 1.0f);
    w[i] = in->y_next[i] + keep * (y[i] - in->y_now[i]);
  }
}

/* p = B_R^-1 (M(q_model) x* - tau_s(q_model) + tau_ff). */
static void pressures(const ctl_kin_t *k, const float x[3], const float *tau_ff, float p[3]) {
  ctl_model_terms_t m;
  float mx[3];
  ctl_model_terms(k, &m);
  ctl_coupling_apply(k, m.jr, x, mx);
  for (int i = 0; i < 3; ++i) {
    float t = mx[i] - m.tau[i];
    if (tau_ff) t += tau_ff[i];
    p[i] = t * ctl_rp_ap_inv(i);
  }
}

void ctl_law_paper(const ctl_law_in_t *in, ctl_law_out_t *out) {
  ctl_kin_t k;
  float y[3], w[3];
  ctl_kin_from_q(in->q, &k);
  ctl_fk(&k, y);
  wanted_pose(in, y, w);
  /* J dq = w - y, J = dh/dq (Eq. 7). With a = dq1, b = dq1 + dq2 and dq1 + dq2 + dq3 = r3
   * the position rows are a 2x2 system of determinant D = 4 l1 l2 sin q2. */
  const float r3 = w[2] - y[2];
  const float r1 = (w[0] - y[0]) + L3 * k.s123 * r3;
  const float r2 = (w[1] - y[1]) - L3 * k.c123 * r3;
  const float det = (4.0f * L1 * L2) * k.s[1];
  out->singular = (k.s[1] > -CTL_PAPER_DAMPING_SIN && k.s[1] < CTL_PAPER_DAMPING_SIN);
  const float eps = 4.0f * L1 * L2 * CTL_PAPER_DAMPING_SIN;
  const float inv = out->singular ? det / (det * det + eps * eps) : 1.0f / det;
  const float a = (A2 * k.c12 * r1 + A2 * k.s12 * r2) * inv;
  const float b = -(A1 * k.c[0] * r1 + A1 * k.s[0] * r2) * inv;
  out->q_target[0] = in->q[0] + a;
  out->q_target[1] = in->q[1] + (b - a);
  out->q_target[2] = in->q[2] + (r3 - b);
  pressures(&k, out->q_target, in->tau_ff, out->p);
}

/* Inverse kinematics on the finger's branch (q2 >= 0), filling the trigonometry of the
 * solution as it goes. A pose out of reach is projected onto the workspace boundary. */
static uint8_t ik(const float pose[3], ctl_kin_t *k) {
  float st, ct;
  const ctl_angle_t theta = ctl_angle(pose[2]);
  ctl_sincos_angle(theta, &st, &ct);
  const float xw = pose[0] - L3 * ct, yw = pose[1] - L3 * st;
  const float r2 = xw * xw + yw * yw;
  float c2 = (r2 - (A1 * A1 + A2 * A2)) * (1.0f / (2.0f * A1 * A2));
  uint8_t projected = 0;
  if (!ctl_within_unit(c2)) { /* out of reach (or NaN) */
    c2 = ctl_clamp_unit(c2);
    projected = 1;
  }
  const float s2 = sqrtf(1.0f - c2 * c2);
  const float k1 = A1 + A2 * c2, k2 = A2 * s2;
  /* q1 = atan2(yw, xw) - atan2(k2, k1) as one atan2 of the rotated vector (atan2 needs no
   * normalisation; its sine and cosine come from the table with the other angles) */
  k->q[0] = ctl_atan2(yw * k1 - xw * k2, xw * k1 + yw * k2);
  k->q[1] = ctl_atan2(s2, c2);
  k->s[1] = s2;
  k->c[1] = c2;
  k->s123 = st;
  k->c123 = ct;
  k->q[2] = pose[2] - k->q[0] - k->q[1];
  ctl_kin_from_parts(k, theta);
  return projected;
}

void ctl_law_exact(const ctl_law_in_t *in, ctl_law_out_t *out) {
  ctl_kin_t target;
  float y[3], w[3];
  ctl_fk_q(in->q, y);
  wanted_pose(in, y, w);
  out->singular = ik(w, &target);
  for (int i = 0; i < 3; ++i) out->q_target[i] = target.q[i];
  pressures(&target, target.q, in->tau_ff, out->p);
}
