/* The float32 exo-digit model; see model.h. Constants fold at compile time from exo_params.h. */
#include "control/model.h"

#include "control/ctl_math.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define L3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define LS1 EXO_EXO_SOFT_LENGTH_M_0
#define LS2 EXO_EXO_SOFT_LENGTH_M_1
#define LS3 EXO_EXO_SOFT_LENGTH_M_2
#define D1 EXO_EXO_CONTACT_OFFSET_M_0
#define D2 EXO_EXO_CONTACT_OFFSET_M_1
#define D3 EXO_EXO_CONTACT_OFFSET_M_2
#define K1 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_0
#define K2 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_1
#define K3 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_2

/* Below this |q| the 0/0 forms use their series: in float the direct forms lose digits
 * (1 - cos q has 1e-7 absolute error) as q^2 shrinks; the 4-term series is exact to 1e-11 here. */
#define CTL_SERIES_RAD 0.25f

/* The 0/0 forms of one angle, from its sine and cosine. */
typedef struct {
  float c1m;  /* (1 - cos q) / q^2 */
  float a;    /* (sin q - q cos q) / q^2 */
  float b;    /* (cos q + q sin q - 1) / q^2 */
  float sinc; /* sin q / q */
} forms_t;

static void forms(float q, float s, float c, forms_t *f) {
  if (q > -CTL_SERIES_RAD && q < CTL_SERIES_RAD) {
    const float q2 = q * q;
    f->c1m = 0.5f + q2 * (-4.1666667e-2f + q2 * (1.3888889e-3f - q2 * 2.4801587e-5f));
    f->a = q * (3.3333333e-1f + q2 * (-3.3333333e-2f + q2 * (1.1904762e-3f - q2 * 2.2045855e-5f)));
    f->b = 0.5f + q2 * (-0.125f + q2 * (6.9444444e-3f - q2 * 1.7361111e-4f));
    f->sinc = 1.0f + q2 * (-1.6666667e-1f + q2 * (8.3333333e-3f - q2 * 1.9841270e-4f));
    return;
  }
  const float iq = 1.0f / q, iq2 = iq * iq;
  f->c1m = (1.0f - c) * iq2;
  f->sinc = s * iq;
  f->a = (f->sinc - c) * iq;
  f->b = f->sinc - f->c1m;
}

void ctl_kin_from_q(const float q[3], ctl_kin_t *k) {
  float s3, c3;
  for (int i = 0; i < 3; ++i) k->q[i] = q[i];
  ctl_sincos(q[0], &k->s[0], &k->c[0]);
  ctl_sincos(q[1], &k->s[1], &k->c[1]);
  ctl_sincos(q[2], &s3, &c3);
  k->s[2] = s3;
  k->c[2] = c3;
  k->s12 = k->s[0] * k->c[1] + k->c[0] * k->s[1];
  k->c12 = k->c[0] * k->c[1] - k->s[0] * k->s[1];
  k->s23 = k->s[1] * c3 + k->c[1] * s3;
  k->c23 = k->c[1] * c3 - k->s[1] * s3;
  k->s123 = k->s12 * c3 + k->c12 * s3;
  k->c123 = k->c12 * c3 - k->s12 * s3;
}

void ctl_kin_from_parts(ctl_kin_t *k) {
  const float st = k->s123, ct = k->c123;
  k->s12 = k->s[0] * k->c[1] + k->c[0] * k->s[1];
  k->c12 = k->c[0] * k->c[1] - k->s[0] * k->s[1];
  k->s[2] = st * k->c12 - ct * k->s12; /* q3 = theta - (q1 + q2) */
  k->c[2] = ct * k->c12 + st * k->s12;
  k->s23 = st * k->c[0] - ct * k->s[0]; /* q2 + q3 = theta - q1 */
  k->c23 = ct * k->c[0] + st * k->s[0];
}

void ctl_fk(const ctl_kin_t *k, float y[3]) {
  y[0] = 2.0f * L1 * k->c[0] + 2.0f * L2 * k->c12 + L3 * k->c123;
  y[1] = 2.0f * L1 * k->s[0] + 2.0f * L2 * k->s12 + L3 * k->s123;
  y[2] = k->q[0] + k->q[1] + k->q[2];
}

void ctl_fk_q(const float q[3], float y[3]) {
  float s1, c1, s12, c12, s123, c123;
  const float p12 = q[0] + q[1], p123 = p12 + q[2];
  ctl_sincos(q[0], &s1, &c1);
  ctl_sincos(p12, &s12, &c12);
  ctl_sincos(p123, &s123, &c123);
  y[0] = 2.0f * L1 * c1 + 2.0f * L2 * c12 + L3 * c123;
  y[1] = 2.0f * L1 * s1 + 2.0f * L2 * s12 + L3 * s123;
  y[2] = p123;
}

static float rational(float q, const float *num, int nnum, const float *den, int nden, float lo, float hi) {
  q = ctl_clampf(q, lo, hi);
  float n = num[nnum - 1];
  for (int i = nnum - 2; i >= 0; --i) n = n * q + num[i];
  float d = 0.0f;
  for (int i = nden - 1; i >= 0; --i) d = d * q + den[i];
  return q * n / (1.0f + q * d);
}

void ctl_soft_torque(const float q[3], float tau[3]) {
  static const float n1[] = EXO_ACTUATOR_TAU_NUM_MCP_INIT, d1[] = EXO_ACTUATOR_TAU_DEN_MCP_INIT;
  static const float n2[] = EXO_ACTUATOR_TAU_NUM_PIP_INIT, d2[] = EXO_ACTUATOR_TAU_DEN_PIP_INIT;
  static const float n3[] = EXO_ACTUATOR_TAU_NUM_DIP_INIT, d3[] = EXO_ACTUATOR_TAU_DEN_DIP_INIT;
  const float m = EXO_ACTUATOR_TAU_FIT_MARGIN_RAD;
  tau[0] = rational(q[0], n1, EXO_ACTUATOR_TAU_NUM_MCP_LEN, d1, EXO_ACTUATOR_TAU_DEN_MCP_LEN,
                    EXO_FINGER_JOINT_MIN_RAD_0 - m, EXO_FINGER_JOINT_MAX_RAD_0 + m);
  tau[1] = rational(q[1], n2, EXO_ACTUATOR_TAU_NUM_PIP_LEN, d2, EXO_ACTUATOR_TAU_DEN_PIP_LEN,
                    EXO_FINGER_JOINT_MIN_RAD_1 - m, EXO_FINGER_JOINT_MAX_RAD_1 + m);
  tau[2] = rational(q[2], n3, EXO_ACTUATOR_TAU_NUM_DIP_LEN, d3, EXO_ACTUATOR_TAU_DEN_DIP_LEN,
                    EXO_FINGER_JOINT_MIN_RAD_2 - m, EXO_FINGER_JOINT_MAX_RAD_2 + m);
}

void ctl_jh_star_t(const ctl_kin_t *k, ctl_upper_t e) {
  e[0] = L1;
  e[1] = L2 + 2.0f * L1 * k->c[1];
  e[2] = L3 + 2.0f * L2 * k->c[2] + 2.0f * L1 * k->c23;
  e[3] = L2;
  e[4] = L3 + 2.0f * L2 * k->c[2];
  e[5] = L3;
}

/* Entry (i, j) is the virtual work of the normal force on block j per unit q_i
 * (docs/control.md): the bending of segment i, then the arcs and blocks in between. */
void ctl_jr_star_t(const ctl_kin_t *k, ctl_upper_t e) {
  forms_t f1, f2, f3;
  forms(k->q[0], k->s[0], k->c[0], &f1);
  forms(k->q[1], k->s[1], k->c[1], &f2);
  forms(k->q[2], k->s[2], k->c[2], &f3);
  const float arc3 = LS3 * f3.sinc;                            /* segment 3 seen from block 3 */
  const float arc2_at3 = LS2 * (k->c[2] * f2.sinc - k->s[2] * k->q[1] * f2.c1m);
  e[0] = LS1 * f1.c1m + D1;
  e[1] = LS1 * (f1.a * k->s12 + f1.b * k->c12) + 2.0f * D1 * k->c[1] + LS2 * f2.sinc + D2;
  e[2] = LS1 * (f1.a * k->s123 + f1.b * k->c123) + 2.0f * D1 * k->c23 + arc2_at3 +
         2.0f * D2 * k->c[2] + arc3 + D3;
  e[3] = LS2 * f2.c1m + D2;
  e[4] = LS2 * (f2.a * k->s23 + f2.b * k->c23) + 2.0f * D2 * k->c[2] + arc3 + D3;
  e[5] = LS3 * f3.c1m + D3;
}

void ctl_coupling_apply(const ctl_kin_t *k, const float x[3], float out[3]) {
  ctl_upper_t h, r;
  ctl_jh_star_t(k, h);
  ctl_jr_star_t(k, r);
  /* contact forces: (J_H*)^T f = K_H x, back substitution (h diagonal = l_i, constant) */
  const float f3 = (K3 / L3) * x[2];
  const float f2 = ((K2 * x[1]) - h[4] * f3) * (1.0f / L2);
  const float f1 = ((K1 * x[0]) - h[1] * f2 - h[2] * f3) * (1.0f / L1);
  out[0] = r[0] * f1 + r[1] * f2 + r[2] * f3;
  out[1] = r[3] * f2 + r[4] * f3;
  out[2] = r[5] * f3;
}

float ctl_det_lgh(const ctl_kin_t *k) {
  forms_t f1, f2, f3;
  forms(k->q[0], k->s[0], k->c[0], &f1);
  forms(k->q[1], k->s[1], k->c[1], &f2);
  forms(k->q[2], k->s[2], k->c[2], &f3);
  const float e = (LS1 * f1.c1m + D1) * (LS2 * f2.c1m + D2) * (LS3 * f3.c1m + D3);
  const float num = 4.0f * L1 * L2 * (EXO_ACTUATOR_RP_AP_M3_0 * EXO_ACTUATOR_RP_AP_M3_1) *
                    EXO_ACTUATOR_RP_AP_M3_2 * (L1 * L2 * L3);
  return num * k->s[1] / (e * (K1 * K2 * K3));
}

float ctl_rp_ap_inv(int i) {
  static const float inv[3] = {1.0f / EXO_ACTUATOR_RP_AP_M3_0, 1.0f / EXO_ACTUATOR_RP_AP_M3_1,
                               1.0f / EXO_ACTUATOR_RP_AP_M3_2};
  return inv[i];
}
