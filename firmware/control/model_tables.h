/*
 * Per-joint tables of the exo model, built by the compiler from exo_params.h (double
 * precision, constant-folded, in flash on the AVR): every term of (J_R*)^T and tau_s that
 * depends on one joint angle only. docs/control.md shows why (J_R*)^T separates this way:
 *   e12 = c2 alpha1 + s2 beta1 + gamma2
 *   e13 = c23 alpha1 + s23 beta1 + c3 (gamma2 + d2) + s3 nu2 + gamma3
 *   e23 = c3 alpha2 + s3 beta2 + gamma3
 * Linear interpolation on a pi/256 rad grid over [-0.368, 2.332] rad (q is clamped into
 * it: the widest joint range, its FAULT margin, the integral's clamp and the exact law's
 * step beyond it, asserted in model_tables.c). One grid step is 2^17 units of ctl_angle_t, so a row and its fraction are a shift and
 * a mask of the angle the sine table already uses.
 */
#ifndef EXO_CTL_MODEL_TABLES_H
#define EXO_CTL_MODEL_TABLES_H

/* the grid (also read by hal/avr/ctl_kernels.S: numbers only above __ASSEMBLER__) */
#define CTL_TABLE_STEP_SHIFT 17 /* one row = 2^17 angle units = pi/256 rad */
#define CTL_TABLE_STEP_RAD (3.14159265358979323846 / 256.0)
#define CTL_TABLE_Q0_STEPS (-30) /* the first row: -30 pi/256 = -0.368 rad */
#define CTL_TABLE_ROWS 220       /* intervals: q up to (220 - 30) pi/256 = 2.332 rad */

#ifndef __ASSEMBLER__
#include "control/ctl_math.h"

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

/* The same terms as integers, what the fixed-point control step reads: e, gamma, nu in Q20 m,
 * alpha minus its constant 2 d_i and beta in Q21 m, tau in Q30 N·m. */
typedef struct {
  int16_t e, alpha, beta, gamma, nu;
  int32_t tau;
} ctl_joint_fx_t;

/* The terms of joint i (0..2) at q (clamped into the table); absent terms are 0. */
void ctl_joint_terms(int i, float q, ctl_joint_terms_t *t);
/* The terms of the three joints at the angles a (ctl_angle); only the fields a joint has
 * are written. */
void ctl_all_joint_terms(const ctl_angle_t a[3], ctl_joint_terms_t t[3]);
void ctl_all_joint_terms_fx(const ctl_angle_t a[3], ctl_joint_fx_t t[3]);

#ifdef __cplusplus
}
#endif

#endif /* __ASSEMBLER__ */

#endif /* EXO_CTL_MODEL_TABLES_H */
