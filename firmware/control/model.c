/* The float32 exo-digit model; see model.h. Constants fold at compile time from exo_params.h. */
#include "control/model.h"

#include "control/ctl_math.h"
#include "control/model_tables.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define L3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define D2 EXO_EXO_CONTACT_OFFSET_M_1
#define K1 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_0
#define K2 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_1
#define K3 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_2

/* the table angles of q (one conversion each; every angle sum after that is an integer add) */
static void kin_angles(ctl_kin_t *k) {
  for (int i = 0; i < 3; ++i) k->a[i] = ctl_angle(k->q[i]);
}

void ctl_kin_from_q(const float q[3], ctl_kin_t *k) {
  for (int i = 0; i < 3; ++i) k->q[i] = q[i];
  kin_angles(k);
  const ctl_angle_t a12 = ctl_angle_add(k->a[0], k->a[1]);
  for (int i = 0; i < 3; ++i) ctl_sincos_angle(k->a[i], &k->s[i], &k->c[i]);
  /* a table look-up per angle sum is cheaper than the sum formulas (4 float ops each) */
  ctl_sincos_angle(a12, &k->s12, &k->c12);
  ctl_sincos_angle(ctl_angle_add(k->a[1], k->a[2]), &k->s23, &k->c23);
  ctl_sincos_angle(ctl_angle_add(a12, k->a[2]), &k->s123, &k->c123);
}

void ctl_kin_from_parts(ctl_kin_t *k, ctl_angle_t theta) {
  k->a[0] = ctl_angle(k->q[0]);
  k->a[1] = ctl_angle(k->q[1]);
  k->a[2] = ctl_angle_add(theta, -ctl_angle_add(k->a[0], k->a[1])); /* q3 = theta - (q1 + q2) */
  ctl_sincos_angle(k->a[2], &k->s[2], &k->c[2]);
  ctl_sincos_angle(ctl_angle_add(k->a[1], k->a[2]), &k->s23, &k->c23);
  /* only the FK reads these, and the FK of a target is its pose: not worth 1.1 k cycles */
  k->s[0] = k->c[0] = k->s12 = k->c12 = 0.0f;
}

void ctl_fk(const ctl_kin_t *k, float y[3]) {
  y[0] = 2.0f * L1 * k->c[0] + 2.0f * L2 * k->c12 + L3 * k->c123;
  y[1] = 2.0f * L1 * k->s[0] + 2.0f * L2 * k->s12 + L3 * k->s123;
  y[2] = k->q[0] + k->q[1] + k->q[2];
}

void ctl_fk_q(const float q[3], float y[3]) {
  float s1, c1, s12, c12, s123, c123;
  const ctl_angle_t a1 = ctl_angle(q[0]), a12 = ctl_angle_add(a1, ctl_angle(q[1]));
  ctl_sincos_angle(a1, &s1, &c1);
  ctl_sincos_angle(a12, &s12, &c12);
  ctl_sincos_angle(ctl_angle_add(a12, ctl_angle(q[2])), &s123, &c123);
  y[0] = 2.0f * L1 * c1 + 2.0f * L2 * c12 + L3 * c123;
  y[1] = 2.0f * L1 * s1 + 2.0f * L2 * s12 + L3 * s123;
  y[2] = q[0] + q[1] + q[2];
}

void ctl_soft_torque(const float q[3], float tau[3]) {
  for (int i = 0; i < 3; ++i) {
    ctl_joint_terms_t j;
    ctl_joint_terms(i, q[i], &j);
    tau[i] = j.tau;
  }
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
 * (docs/control.md); the one-joint factors come from the tables of model_tables.h. */
void ctl_model_terms(const ctl_kin_t *k, ctl_model_terms_t *m) {
  ctl_joint_terms_t j[3];
  ctl_all_joint_terms(k->a, j);
  const ctl_joint_terms_t *j1 = &j[0], *j2 = &j[1], *j3 = &j[2];
  m->jr[0] = j1->e;
  m->jr[1] = k->c[1] * j1->alpha + k->s[1] * j1->beta + j2->gamma;
  m->jr[2] = k->c23 * j1->alpha + k->s23 * j1->beta + k->c[2] * (j2->gamma + D2) + k->s[2] * j2->nu + j3->gamma;
  m->jr[3] = j2->e;
  m->jr[4] = k->c[2] * j2->alpha + k->s[2] * j2->beta + j3->gamma;
  m->jr[5] = j3->e;
  m->tau[0] = j1->tau;
  m->tau[1] = j2->tau;
  m->tau[2] = j3->tau;
}

void ctl_jr_star_t(const ctl_kin_t *k, ctl_upper_t e) {
  ctl_model_terms_t m;
  ctl_model_terms(k, &m);
  for (int i = 0; i < 6; ++i) e[i] = m.jr[i];
}

void ctl_coupling_apply(const ctl_kin_t *k, const ctl_upper_t r, const float x[3], float out[3]) {
  /* contact forces: (J_H*)^T f = K_H x by back substitution; the diagonal of (J_H*)^T is the
   * constant l_i, so every division is a folded constant (the rows of ctl_jh_star_t / l_i) */
  const float f3 = (K3 / L3) * x[2];
  const float f2 = (K2 / L2) * x[1] - (L3 / L2 + 2.0f * k->c[2]) * f3;
  const float f1 = (K1 / L1) * x[0] - ((L2 / L1 + 2.0f * k->c[1]) * f2 +
                                       (L3 / L1 + (2.0f * L2 / L1) * k->c[2] + 2.0f * k->c23) * f3);
  out[0] = r[0] * f1 + r[1] * f2 + r[2] * f3;
  out[1] = r[3] * f2 + r[4] * f3;
  out[2] = r[5] * f3;
}

float ctl_det_lgh(const ctl_kin_t *k) {
  ctl_joint_terms_t j[3];
  ctl_all_joint_terms(k->a, j);
  const float num = 4.0f * L1 * L2 * (EXO_ACTUATOR_RP_AP_M3_0 * EXO_ACTUATOR_RP_AP_M3_1) *
                    EXO_ACTUATOR_RP_AP_M3_2 * (L1 * L2 * L3);
  return num * k->s[1] / ((j[0].e * j[1].e * j[2].e) * (K1 * K2 * K3));
}

float ctl_rp_ap_inv(int i) {
  static const float inv[3] = {1.0f / EXO_ACTUATOR_RP_AP_M3_0, 1.0f / EXO_ACTUATOR_RP_AP_M3_1,
                               1.0f / EXO_ACTUATOR_RP_AP_M3_2};
  return inv[i];
}
