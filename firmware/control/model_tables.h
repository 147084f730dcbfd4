/*
 * Per-joint tables of the exo model, built by the compiler from exo_params.h (double
 * precision, constant-folded, in flash on the AVR): every term of (J_R*)^T and tau_s that
 * depends on one joint angle only. docs/control.md shows why (J_R*)^T separates this way:
 *   e12 = c2 alpha1 + s2 beta1 + gamma2
 *   e13 = c23 alpha1 + s23 beta1 + c3 (gamma2 + d2) + s3 nu2 + gamma3
 *   e23 = c3 alpha2 + s3 beta2 + gamma3
 * Linear interpolation on a 1/64 rad grid over [-0.375, 2.594] rad (q is clamped into it).
 */
#ifndef EXO_CTL_MODEL_TABLES_H
#define EXO_CTL_MODEL_TABLES_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  float e;     /* e_ii = l^ (1 - cos q)/q^2 + d, m */
  float alpha; /* l^ (A(q) sin q + B(q) cos q) + 2 d, m (joints 1, 2) */
  float beta;  /* l^ (A(q) cos q - B(q) sin q), m (joints 1, 2) */
  float gamma; /* joint 2: l^ sin q / q + d; joint 3: l^ sin q / q + d, m */
  float nu;    /* joint 2: -l^ q (1 - cos q)/q^2, m */
  float tau;   /* tau_s(q), N·m */
} ctl_joint_terms_t;

/* The terms of joint i (0..2) at q (clamped into the table); absent terms are 0. */
void ctl_joint_terms(int i, float q, ctl_joint_terms_t *t);
/* The terms of the three joints; only the fields a joint has are written. */
void ctl_all_joint_terms(const float q[3], ctl_joint_terms_t t[3]);

#define CTL_TABLE_Q0_RAD (-0.375f)
#define CTL_TABLE_STEPS_PER_RAD 64
#define CTL_TABLE_ROWS 190 /* intervals: q up to Q0 + 190/64 = 2.594 rad */

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MODEL_TABLES_H */
