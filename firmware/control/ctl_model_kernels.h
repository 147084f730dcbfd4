/*
 * The control kernel that combines the model tables' terms (control/ctl_kernels.h has the
 * others and says how the assembly and the C twins are selected). Declarations only.
 */
#ifndef EXO_CTL_MODEL_KERNELS_H
#define EXO_CTL_MODEL_KERNELS_H

#include <stdint.h>

#include "control/ctl_rom.h"
#include "control/model_tables.h" /* ctl_joint_fx_t */

#ifdef __cplusplus
extern "C" {
#endif

/* ctl_lerp_row on the row of table (rows of `pairs` pairs and tau) that holds the table angle
 * a: row and fraction from a shift and a mask of a (model_tables.h's grid, clamped into it:
 * row 0 at fraction 0 below, the end of the last interval above). */
int32_t ctl_lerp_row_at(const CTL_ROM int16_t *table, int32_t a, int16_t *out, uint8_t pairs);

/* The off-diagonal entries e12, e13, e23 of (J_R*)^T (control/model.c) from the configuration's
 * Q15 trig {s2, c2, s3, c3, s23, c23} and the joints' table terms, sums modulo 2^32 rounded
 * once to Q18 (written to jr[1], jr[2], jr[4]; the diagonal is the table's e):
 *   e12 = c2 alpha1 + s2 beta1 + gamma2
 *   e13 = c23 alpha1 + s23 beta1 + c3 (gamma2 + d2) + s3 nu2 + gamma3
 *   e23 = c3 alpha2 + s3 beta2 + gamma3
 * with alpha = alpha' + 2 d (the tables hold alpha'); 2 d1, 2 d2, d2 in Q19 from ctl_jr_const. */
void ctl_jr_offdiag(const int16_t trig[6], const ctl_joint_fx_t j[3], int16_t jr[6]);
extern const CTL_ROM int16_t ctl_jr_const[3];
#if defined(__AVR__)
_Static_assert(sizeof(ctl_joint_fx_t) == 14, "hal/avr/ctl_kernels.S reads 14-byte joint terms");
#endif

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MODEL_KERNELS_H */
