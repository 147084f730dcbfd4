/* Float helpers of the control law; see ctl_math.h. */
#include "control/ctl_math.h"

#include <string.h>

#define CTL_2_OVER_PI 0.63661977f
/* pi/2 in three parts with short mantissas, so n * part is exact for |n| < 2^11 (Cody-Waite). */
#define CTL_PIO2_A 1.5703125f
#define CTL_PIO2_B 4.837512969970703e-4f
#define CTL_PIO2_C 7.549790126404332e-8f

/* sin r, cos r on |r| <= pi/4 by Taylor polynomials (truncation < 3e-7). */
static float sin_kernel(float r, float r2) {
  return r + r * r2 * (-1.6666667e-1f + r2 * (8.3333333e-3f - r2 * 1.9841270e-4f));
}
static float cos_kernel(float r2) {
  return 1.0f + r2 * (-0.5f + r2 * (4.1666667e-2f + r2 * (-1.3888889e-3f + r2 * 2.4801587e-5f)));
}

void ctl_sincos(float x, float *s, float *c) {
  if (!(x > -1000.0f && x < 1000.0f)) { /* also NaN: callers validate, this keeps it finite */
    *s = 0.0f;
    *c = 1.0f;
    return;
  }
  const float k = x * CTL_2_OVER_PI;
  const int16_t n = (int16_t)(k >= 0.0f ? k + 0.5f : k - 0.5f);
  const float fn = (float)n;
  const float r = ((x - fn * CTL_PIO2_A) - fn * CTL_PIO2_B) - fn * CTL_PIO2_C;
  const float r2 = r * r;
  const float sr = sin_kernel(r, r2), cr = cos_kernel(r2);
  switch (n & 3) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
  }
}

bool ctl_all_finite(const float *v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i) {
    uint32_t bits;
    memcpy(&bits, &v[i], sizeof bits);
    if ((bits & 0x7f800000UL) == 0x7f800000UL) return false; /* exponent all ones: Inf/NaN */
  }
  return true;
}
