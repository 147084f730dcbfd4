/*
 * Float helpers for the control law, written for a soft-float MCU: one shared sin/cos
 * evaluation per angle, Horner polynomials, no libm call in the hot path but sqrtf/atan2f.
 */
#ifndef EXO_CTL_MATH_H
#define EXO_CTL_MATH_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* sin and cos of x together, |error| < 4e-7 for |x| < 1000 rad (0 and 1 beyond). */
void ctl_sincos(float x, float *s, float *c);

/* True when every one of n floats is finite (bit test: no libm, no FPU flags). */
bool ctl_all_finite(const float *v, uint8_t n);

static inline float ctl_clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_MATH_H */
