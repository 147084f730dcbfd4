/* The float32 exo-digit model; see model.h. Constants fold at compile time from exo_params.h. */
#include "control/model.h"

#include <stddef.h>

#include "control/ctl_math.h"
#include "control/ctl_model_kernels.h"
#include "control/ctl_rom.h"
#include "control/model_tables.h"
#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define L3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define D1 EXO_EXO_CONTACT_OFFSET_M_0
#define D2 EXO_EXO_CONTACT_OFFSET_M_1
#define K1 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_0
#define K2 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_1
#define K3 EXO_FINGER_JOINT_STIFFNESS_NM_PER_RAD_2
#define RPAP(i) EXO_ACTUATOR_RP_AP_M3_##i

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

void ctl_fk(const ctl_kin_t *k, float y[3]) {
  y[0] = 2.0f * L1 * k->c[0] + 2.0f * L2 * k->c12 + L3 * k->c123;
  y[1] = 2.0f * L1 * k->s[0] + 2.0f * L2 * k->s12 + L3 * k->s123;
  y[2] = k->q[0] + k->q[1] + k->q[2];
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

/* ---- fixed point ----
 * Scales (ranges for the default geometry in brackets; the products are 16 x 16 bits except
 * the six 32 x 16 ones of K_H x and the diagonal of (J_R*)^T; the shifts are whole bytes, or
 * one or two bits: avr-gcc turns any other constant shift of a 32-bit value into a loop):
 *   trig Q15; the table's lengths Q20 / Q21 m (model_tables.h); (J_R*)^T: diagonal Q20 [< 0.028 m],
 *   off-diagonal Q18 [< 0.08 m]; tau_s and torques Q30 N·m [|T| < 1.4 N·m with x within
 *   +-pi]; x in table angle units [+-2^25], times 16 for K_H x; contact forces as int32
 *   f3 Q28 [< 1.2 N], f2 Q27 [< 7 N], f1 Q26 [< 28 N], rounded to 16 bits (f3 Q14, f2 Q12)
 *   where they meet the small off-diagonal terms; the (J_H*)^T row factors Q13 [< 3.93]; pressures 2^-9 Pa.
 * The forces, M x and B_R^-1 are the kernel ctl_forces_pressures (control/ctl_model_kernels.h). */
#define C_ANG (33554432.0 / 3.14159265358979323846) /* angle units per rad */
#define Q(v, bits) ((int16_t)((v) * (double)(1L << (bits)) + ((v) < 0 ? -0.5 : 0.5)))
/* K_i / L_i: N per rad as f's Q per 16 angle units, times 2^16 (a 32 x 16 product's top half) */
#define KF_D(k, l, bits) ((double)(k) / (l) * (double)(1LL << ((bits) + 16)) / (16.0 * C_ANG))
#define KF(k, l, bits) ((uint16_t)(KF_D(k, l, bits) + 0.5))
/* 1 / (r_p A_p): Pa per N·m as 2^-9 Pa per Q30 N·m, times 2^16 */
#define KP(i) ((uint16_t)(1.0 / RPAP(i) / 32.0 + 0.5))
_Static_assert((long)KF_D(K1, L1, 26) < 65536 && (long)KF_D(K2, L2, 27) < 65536 && (long)KF_D(K3, L3, 28) < 65536,
               "K_H / l too stiff for the force scales");
_Static_assert((long)(1.0 / RPAP(0) / 32.0) < 65536 && (long)(1.0 / RPAP(1) / 32.0) < 65536 &&
                   (long)(1.0 / RPAP(2) / 32.0) < 65536,
               "an r_p A_p below 0.48 mm^3: change CTL_P_SHIFT");
_Static_assert((long)(((double)L3 / L1 + 2.0 * L2 / L1 + 2.0) * 8192.0) < 32768,
               "the (J_H*)^T row factor (l3 + 2 l2 + 2 l1) / l1 no longer fits Q13");

_Static_assert((long)((EXO_EXO_SOFT_LENGTH_M_0 / 2.0 + EXO_EXO_CONTACT_OFFSET_M_0) * 32.0) < 1 &&
                   (long)((EXO_EXO_SOFT_LENGTH_M_1 / 2.0 + EXO_EXO_CONTACT_OFFSET_M_1) * 32.0) < 1 &&
                   (long)((EXO_EXO_SOFT_LENGTH_M_2 / 2.0 + EXO_EXO_CONTACT_OFFSET_M_2) * 32.0) < 1,
               "an e_ii of 2^-5 m or more no longer fits Q20");

/* ctl_config_fx is a kernel (control/ctl_kernels.c, its assembly in hal/avr/ctl_paper.S) */

/* ctl_jr_offdiag's constants: 2 d1, 2 d2, d2 in Q19 (alpha = alpha' + 2 d: the table holds
 * alpha', the constant part is one product) */
const CTL_ROM int16_t ctl_jr_const[3] = {Q(2.0 * D1, 19), Q(2.0 * D2, 19), Q(D2, 19)};
_Static_assert(offsetof(ctl_config_fx_t, c23) == offsetof(ctl_config_fx_t, s2) + 5 * sizeof(int16_t),
               "ctl_jr_offdiag reads s2, c2, s3, c3, s23, c23 as one array");

/* the six trig fields as one array, from the struct's address (not the first field's: that
 * would be a 2-byte object to the compiler) */
static const int16_t *config_trig(const ctl_config_fx_t *k) {
  return (const int16_t *)(const void *)((const char *)k + offsetof(ctl_config_fx_t, s2));
}

void ctl_model_fx(const ctl_config_fx_t *k, int16_t jr[6], int32_t tau[3]) {
  ctl_joint_fx_t j[3];
  ctl_all_joint_terms_fx(k->a, j);
  ctl_jr_offdiag(config_trig(k), j, jr); /* e12, e13, e23 */
  jr[0] = j[0].e;
  jr[3] = j[1].e;
  jr[5] = j[2].e;
  for (uint8_t i = 0; i < 3; ++i) tau[i] = j[i].tau;
}

/* ctl_forces_pressures' constants. Contact forces: (J_H*)^T f = K_H x by back substitution,
 * the rows divided by their constant diagonal l_i (folded): row factors l3/l2 + 2 c3,
 * l2/l1 + 2 c2, l3/l1 + 2 l2/l1 c3 + 2 c23 (Q13, the trig Q15 halved); f1 and f2 stay 32-bit
 * where the diagonal of (J_R*)^T multiplies them, the off-diagonal terms nearly cancel between
 * the two Jacobians. */
const CTL_ROM uint16_t ctl_force_const[10] = {
    KF(K3, L3, 28), KF(K2, L2, 27), KF(K1, L1, 26),
    (uint16_t)Q((double)L3 / L2, 13), (uint16_t)Q((double)L2 / L1, 13), (uint16_t)Q((double)L3 / L1, 13),
    (uint16_t)Q(2.0 * L2 / L1, 14), KP(0), KP(1), KP(2)};

/* ctl_pressures_fx is a kernel (control/ctl_model_kernels.h): its frame and k's trig at the
 * offsets the assembly takes */
#if defined(__AVR__)
_Static_assert(sizeof(ctl_model_fx_terms_t) == 54 && offsetof(ctl_config_fx_t, s2) == 12,
               "hal/avr/ctl_kernels.S's ctl_pressures_fx: a 54-byte terms frame, the trig 12 bytes into k");
#endif
