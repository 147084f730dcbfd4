/*
 * Numeric helpers for the control law, written for a soft-float MCU: one shared sin/cos
 * table look-up per angle (as floats, as Q15 integers, or scaled by a finger link's length
 * for the forward kinematics), a table atan2, 16 x 16-bit products, float <-> fixed-point
 * conversions by the exponent field; libm only for sqrtf.
 */
#ifndef EXO_CTL_MATH_H
#define EXO_CTL_MATH_H

#include <stdbool.h>
#include <stdint.h>
#include "core/float_bits.h"


#ifdef __cplusplus
extern "C" {
#endif

/* An angle as the sine table sees it: rad in units of 2^-16 table steps (pi/512 rad), so
 * sums of angles are integer additions, exact modulo 2 pi (64 turns wrap an int32: use
 * ctl_angle_add). */
typedef int32_t ctl_angle_t;
#define CTL_ANGLE_PER_RAD ((float)(256.0 / 1.5707963267948966 * 65536.0))
/* ctl_angle(x), rad -> ctl_angle_t: a kernel (control/ctl_kernels.h). */
static inline ctl_angle_t ctl_angle_add(ctl_angle_t a, ctl_angle_t b) {
  return (ctl_angle_t)((uint32_t)a + (uint32_t)b); /* wraps by whole turns */
}
static inline ctl_angle_t ctl_angle_sub(ctl_angle_t a, ctl_angle_t b) {
  return (ctl_angle_t)((uint32_t)a - (uint32_t)b);
}
void ctl_sincos_angle(ctl_angle_t a, float *s, float *c);
/* v / 2^30 as a float, exactly (the power of two comes off the exponent: no multiply). */
float ctl_q30_to_float(int32_t v);
/* sin and cos of x together from one table look-up (integer interpolation),
 * |error| < 5e-6 for |x| < 100 rad (0 and 1 beyond, and for NaN). */
void ctl_sincos(float x, float *s, float *c);
/* atan2(y, x) in (-pi, pi], |error| < 1.5e-6 rad; 0 for (0, 0) and NaN. */
float ctl_atan2(float y, float x);
/* atan(r / 2^16) for a Q16 ratio r in [0, 1) as a table angle in [0, pi/4), from the atan
 * table and one 32 x 16-bit product, no float: |error| < 1.2e-5 rad (with a ratio by
 * ctl_div_q16, an integer atan2 in the first octant: law.c's mirrored knot). */
ctl_angle_t ctl_atan_q16(uint16_t r);

/* v / 2^frac_bits as a float (core/float_bits.h) */
static inline float ctl_float(int32_t v, uint8_t frac_bits) { return float_of_fixed(v, frac_bits); }

#define CTL_POS_SHIFT 32 /* ctl_link_sincos: positions in 2^-32 m */

/* Clamps by the bit patterns (a soft-float compare costs ~80 cycles, these a few): a
 * non-negative float orders like its bits, the sign is the top bit. NaN gives the upper
 * bound. */
float ctl_clamp_0_max(float x, float max); /* into [0, max], max >= 0 */
float ctl_clamp_unit(float x);             /* into [-1, 1] */
bool ctl_within_unit(float x);             /* -1 <= x <= 1 (false for NaN) */

#ifdef __cplusplus
}
#endif

/* the kernels: products, ctl_angle, ctl_fixed, ctl_all_finite, table look-ups */
#include "control/ctl_kernels.h"

#endif /* EXO_CTL_MATH_H */
