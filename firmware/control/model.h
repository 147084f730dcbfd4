/*
 * The coupled exo-digit / finger model in float32 (Alam et al. 2023, Eq. 1-18): forward
 * kinematics, (J_H*)^T and (J_R*)^T, K_H, B_R, tau_s (Eq. 11, fitted form) and the coupling
 * matrix M(q) = (J_R*)^T (J_H*)^-T K_H of Eq. 10. The constants are the generated
 * exo_params.h (params/exo_digit.toml); the per-call data is ctl_kin_t. The double twin is
 * host_sim/model/exo_model.hpp; docs/control.md derives the formulas.
 */
#ifndef EXO_CTL_MODEL_H
#define EXO_CTL_MODEL_H

#include <stdbool.h>

#include "control/ctl_math.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sines and cosines of one configuration, computed once and shared by every term. */
typedef struct {
  float q[3];
  ctl_angle_t a[3];       /* q as the sine and model tables take it */
  float s[3], c[3];       /* sin q_i, cos q_i */
  float s12, c12;         /* q1 + q2 */
  float s23, c23;         /* q2 + q3 */
  float s123, c123;       /* q1 + q2 + q3 */
} ctl_kin_t;

/* (J*)^T is upper triangular: e[0..5] = e11, e12, e13, e22, e23, e33. */
typedef float ctl_upper_t[6];

void ctl_kin_from_q(const float q[3], ctl_kin_t *k);
/* Eq. 1-3: (x, y, theta), m, rad. */
void ctl_fk(const ctl_kin_t *k, float y[3]);
/* tau_s(q) of Eq. 10-11, N·m; q clamped into the fit interval (and the table's). */
void ctl_soft_torque(const float q[3], float tau[3]);
void ctl_jh_star_t(const ctl_kin_t *k, ctl_upper_t e);
void ctl_jr_star_t(const ctl_kin_t *k, ctl_upper_t e);
/* (J_R*)^T and tau_s of one configuration, from one table look-up per joint. */
typedef struct {
  ctl_upper_t jr;
  float tau[3];
} ctl_model_terms_t;
void ctl_model_terms(const ctl_kin_t *k, ctl_model_terms_t *m);
/* out = M(q) x = (J_R*)^T (J_H*)^-T K_H x, N·m; jr = (J_R*)^T at k. */
void ctl_coupling_apply(const ctl_kin_t *k, const ctl_upper_t jr, const float x[3], float out[3]);
/* det L_G h (closed form, docs/control.md); 0 at q2 = 0. */
float ctl_det_lgh(const ctl_kin_t *k);
/* B_R^-1 (the reciprocal r_p A_p of each segment), 1/m^3. */
float ctl_rp_ap_inv(int i);

/* ---- the same model in fixed point, for the control step (docs/control.md) ---- */

/* One configuration: its table angles and the Q15 sines and cosines J_H* and J_R* read. */
typedef struct {
  ctl_angle_t a[3];
  int16_t s2, c2, s3, c3, s23, c23;
} ctl_config_fx_t;

/* k->a = a and the Q15 sin/cos of a[1], a[2], a[1] + a[2]: a kernel (its C twin in
 * control/ctl_kernels.c, the assembly in hal/avr/ctl_paper.S) */
void ctl_config_fx(const ctl_angle_t a[3], ctl_config_fx_t *k);
/* (J_R*)^T at k (e11, e12, e13, e22, e23, e33): the diagonal in Q20 m, the rest Q18 m;
 * tau_s(k) in Q30 N·m. */
void ctl_model_fx(const ctl_config_fx_t *k, int16_t jr[6], int32_t tau[3]);
/* p = B_R^-1 (M(k) x - tau_s(k) + tau_ff) in 2^-9 Pa (CTL_P_SHIFT), before the pressure loop's
 * clamp: x the target angles (clamped to +-pi for M x), tau_ff in Q30 N·m
 * (|tau_ff| <= CTL_TAU_FF_MAX_Q30). */
#define CTL_TAU_FF_MAX_Q30 (1L << 28) /* 0.25 N·m: B_R^-1 of it is 210-510 kPa, beyond any p_max */
#define CTL_P_SHIFT 9
/* tau (N·m) as the law takes tau_ff: Q30 clamped to +-CTL_TAU_FF_MAX_Q30, and true when all
 * three are finite (an Inf or NaN gives 0 there, and false: the step vents). A kernel
 * (control/ctl_kernels.h): the assembly in the image, the C twin in ctl_kernels.c. */
bool ctl_torques_q30(const float tau[3], int32_t out[3]);
/* (a kernel: control/ctl_model_kernels.h) */
void ctl_pressures_fx(const ctl_config_fx_t *k, const ctl_angle_t x[3], const int32_t tau_ff[3], int32_t p[3]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MODEL_H */
