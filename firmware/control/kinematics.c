/* The fixed-point kinematics of the control step; see kinematics.h. */
#include "control/kinematics.h"

#include <stddef.h>

#include "exo_params.h"

#define L1 EXO_FINGER_LINK_HALF_LENGTH_M_0
#define L2 EXO_FINGER_LINK_HALF_LENGTH_M_1
#define POS_PER_M 4294967296.0 /* 2^CTL_POS_SHIFT */

/* ctl_fk_terms and ctl_fk_pose are kernels (control/ctl_kernels.c, their assembly in
 * hal/avr/ctl_kernels.S and ctl_paper.S) */

void ctl_fk_fx(const ctl_angle_t q[3], ctl_pose_fx_t *y) {
  ctl_fk_terms_t t;
  ctl_fk_terms(q, &t);
  ctl_fk_pose(&t, y);
}

#define C_ANG (33554432.0 / 3.14159265358979323846) /* ctl_angle_t units per rad: 2^25 / pi */

/* ctl_paper_target (J dq = w - y as the wrist's 2 x 2 system) is a kernel: control/ctl_kernels.c
 * spells it out, hal/avr/ctl_paper.S is the image's; its singular band's hook is paper_band.c */

/* ---- the exact law's IK for equal keeps: the first-order start and its second-order correction ----
 * With k = 1 - kv for every output, d = q - knot_now, l = knot - knot_now and D, L, K their
 * running sums (the links' absolute angles; K that of k d), the start s = knot + k d leaves the
 * wrist residual
 *   h(s) - w = sum_i rho_i T_i(knot) + O(3),   rho_i = K_i ((D_i - K_i) / 2 - L_i)
 * (T_i the FK's link terms: to second order each link's residual lies along the link), which one
 * step with J at the knot (whose terms the law has for y_next) removes: no FK of q or of s, no
 * Newton iteration. With the dot products P_ij = T_i . T_j and det = T_1 x T_2 = A1 A2 sin q2,
 *   E1 = -(rho_1 P_12 + rho_2 A2^2 + rho_3 P_23) / det,  E2 = (rho_1 A1^2 + rho_2 P_12 + rho_3 P_13) / det
 * are the step's absolute angles. What it leaves out (docs/control.md, "Second-order start") is
 * bounded by
 *   sum_{i=1,2} |K_i| m_i^2 + (|K_3| m_3^2 A3 (A1 + A2) + max|K_i| |E| (A1 + A2)^2) / det
 * (m_i = |D_i| + |L_i|, taken as max m_i; the constant checked against the exact IK in
 * FirmwareFixedPoint.SecondOrderStartIsTheIkWithinItsBound), each part against half of
 * SO_TOL_RAD; |sin q2| >= SO_MIN_SIN at the knot. */
#define SO_TOL_RAD (1.0 / 4096.0) /* 2.4e-4 rad: about 25 Pa at the steepest 1e5 Pa/rad */
#define SO_MIN_SIN 0.25
#define U_RAD (3.14159265358979323846 / 131072.0) /* the 16-bit angle unit u, 2^-18 turn */
#define A3 EXO_FINGER_LINK_HALF_LENGTH_M_2
#define DET_SO ((int32_t)(SO_MIN_SIN * 4.0 * L1 * L2 * POS_PER_M))
/* P in 2^9 2^-32 m^2 (the Q16 m terms' products over 2^9: |P| <= A1 A2 < 2^14.2) */
#define SO_A1SQ ((int16_t)(4.0 * L1 * L1 * POS_PER_M / 512.0 + 0.5))
#define SO_A2SQ ((int16_t)(4.0 * L2 * L2 * POS_PER_M / 512.0 + 0.5))
_Static_assert(4.0 * L1 * L1 * POS_PER_M / 512.0 < 32767.0, "the second-order step's constants need 2 l1 < 0.0625 m");
/* E in angle units = rho (2^10 u^2) P (2^9 2^-32 m^2) / det (Q32 m^2) C_ANG = 2^19 u^2 C_ANG num / det:
 * num rec / 2^24 with rec = SO_NUM / (det / 2^9), det / 2^9 in [2^12, 2^15) */
#define SO_NUM ((uint32_t)(524288.0 * U_RAD * U_RAD * C_ANG * 32768.0 + 0.5))
_Static_assert(SO_NUM < (uint32_t)(DET_SO >> 9) * 65536UL && 4.0 * L1 * L2 * POS_PER_M / 512.0 < 32768.0,
               "ctl_div_q16 needs n < d 2^16, d < 2^15");
/* the bound's weights against det (Q32 m^2) TOL: |K| + 3 in u times m2 in 2^16 u^2 (W12: det
 * <= A1 A2), and (max|K| + 3) |E| in u^2 (WE, 2^8 too large for the product's scale) */
#define SO_W12_D (65536.0 * U_RAD * U_RAD * U_RAD * 4.0 * L1 * L2 * POS_PER_M / SO_TOL_RAD)
#define SO_W3_D (65536.0 * U_RAD * U_RAD * U_RAD * A3 * 2.0 * (L1 + L2) * POS_PER_M / SO_TOL_RAD)
#define SO_WE_D (U_RAD * U_RAD * 4.0 * (L1 + L2) * (L1 + L2) * POS_PER_M / SO_TOL_RAD * 256.0)
_Static_assert(SO_W12_D < 255.0 && SO_W3_D < 255.0 && SO_WE_D < 65535.0, "the second-order bound's weights");
#define SO_W12 ((uint16_t)(SO_W12_D + 1.0))
#define SO_W3 ((uint16_t)(SO_W3_D + 1.0))
#define SO_WE ((uint16_t)(SO_WE_D + 1.0))

/* the kernel's constants (ctl_ik_second_order: control/ctl_kernels.c, hal/avr/ctl_second_order.S) */
const CTL_ROM ctl_so_const_t ctl_so_const = {DET_SO,          SO_W12, SO_W3, -SO_A2SQ, SO_A1SQ,
                                             {(uint16_t)SO_NUM, (uint16_t)(SO_NUM >> 16)}, SO_WE};
_Static_assert(SO_W12 <= 255 && SO_W3 <= 255, "the bound's first weights are bytes (ctl_so_const_t)");
