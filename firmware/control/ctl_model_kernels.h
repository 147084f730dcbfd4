/*
 * The control kernels that combine the model tables' terms (control/ctl_kernels.h has the
 * others and says how the assembly and the C twins are selected). Declarations only.
 */
#ifndef EXO_CTL_MODEL_KERNELS_H
#define EXO_CTL_MODEL_KERNELS_H

#include <stddef.h>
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

#ifndef EXO_CTL_MODEL_FX_TERMS_T /* its own guard: tests/control/kernels_avr.c reads this header twice */
#define EXO_CTL_MODEL_FX_TERMS_T
/* The model's terms at one configuration as ctl_forces_pressures reads them: the joints' table
 * terms (the diagonal e_ii of (J_R*)^T and tau_s among them) and the off-diagonal entries
 * e12, e13, e23 in jr[1], jr[2], jr[4] (ctl_jr_offdiag's output; the other three unused). */
typedef struct {
  ctl_joint_fx_t j[3];
  int16_t jr[6];
} ctl_model_fx_terms_t;
#endif

/* The rest of ctl_pressures_fx (control/model.c) after the model: the contact forces from
 * (J_H*)^T f = K_H x by back substitution, M x = (J_R*)^T f and the pressures
 * p = B_R^-1 (M x - tau_s + tau_ff), sums modulo 2^32, divisions rounding down (m32 is
 * ctl_mul_s32_u16, m16 ctl_mul_s16_s16, top16(v) = (v + 2^15) / 2^16, x16(a) = a clamped to
 * +-2^25 times 16, K[] the ctl_force_const entries, e_ii = m->j[i].e, e12 = m->jr[1],
 * e13 = m->jr[2], e23 = m->jr[4]):
 *   f3 = m32(x16(x[2]), K[0]),  f3s = top16(4 f3)
 *   f2 = m32(x16(x[1]), K[1]) - m16(K[3] + c3 / 2, f3s),  f2s = top16(2 f2)
 *   f1 = m32(x16(x[0]), K[2]) - 2 m16(K[4] + c2 / 2, f2s) - m16(K[5] + m16(c3, K[6]) / 2^16 + c23 / 2, f3s) / 2
 *   t1 = m32(f1, e11) + m16(e12, f2s) + m16(e13, f3s) / 4
 *   t2 = m32(f2, e22) / 2 + m16(e23, f3s) / 4,  t3 = m32(f3, e33) / 4
 *   p[i] = m32(t_i - m->j[i].tau + tau_ff[i], K[7 + i])
 * (the row sums in 16 bits modulo 2^16). trig is the configuration's {s2, c2, s3, c3, s23,
 * c23} (Q15), x the target angles; tau_ff may be 0 (none); p in 2^-9 Pa. */
void ctl_forces_pressures(const int16_t trig[6], const ctl_model_fx_terms_t *m, const ctl_angle_t x[3],
                          const int32_t *tau_ff, int32_t p[3]);
/* ctl_jr_offdiag(trig, m->j, m->jr), then ctl_forces_pressures(trig, m, x, tau_ff, p): the two
 * kernels of ctl_pressures_fx under one register save (m->jr[1], [2], [4] written, the rest of
 * m read only). */
void ctl_jr_forces_pressures(const int16_t trig[6], ctl_model_fx_terms_t *m, const ctl_angle_t x[3],
                             const int32_t *tau_ff, int32_t p[3]);
/* ctl_pressures_fx (declared in control/model.h) is a kernel too: ctl_all_joint_terms_fx into a
 * ctl_model_fx_terms_t, then ctl_jr_forces_pressures; the assembly holds the terms in its own
 * frame and calls the look-ups itself. */
/* K_3/l_3, K_2/l_2, K_1/l_1 (the force scales, control/model.c), l3/l2, l2/l1, l3/l1 (Q13),
 * 2 l2/l1 (Q14), 1/(r_p A_p) for the three chambers */
extern const CTL_ROM uint16_t ctl_force_const[10];
#if defined(__AVR__)
_Static_assert(sizeof(ctl_joint_fx_t) == 14, "hal/avr/ctl_kernels.S reads 14-byte joint terms");
_Static_assert(offsetof(ctl_joint_fx_t, tau) == 10 && offsetof(ctl_model_fx_terms_t, jr) == 42,
               "hal/avr/ctl_kernels.S reads tau 10 bytes into a joint's terms, jr 42 bytes into the model's");
#endif

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MODEL_KERNELS_H */
