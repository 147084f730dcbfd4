/*
 * Float helpers for the control law, written for a soft-float MCU: one shared sin/cos
 * table look-up per angle, a table atan2, Horner polynomials; libm only for sqrtf.
 */
#ifndef EXO_CTL_MATH_H
#define EXO_CTL_MATH_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* sin and cos of x together from one table look-up (integer interpolation),
 * |error| < 5e-6 for |x| < 100 rad (0 and 1 beyond, and for NaN). */
void ctl_sincos(float x, float *s, float *c);
/* atan2(y, x) in (-pi, pi], |error| < 1.5e-6 rad; 0 for (0, 0) and NaN. */
float ctl_atan2(float y, float x);

/* True when every one of n floats is finite (bit test: no libm, no FPU flags). */
bool ctl_all_finite(const float *v, uint8_t n);

static inline float ctl_clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MATH_H */
