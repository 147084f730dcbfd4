/* Float helpers of the control law; see ctl_math.h. */
#include "control/ctl_math.h"

#include <string.h>

/* Tables in flash on the AVR (gnu11 named address space, no AVR header), in .rodata elsewhere. */
#if defined(__AVR__) && defined(__FLASH) && !defined(__STRICT_ANSI__)
#define CTL_ROM __flash
#else
#define CTL_ROM
#endif

/* 257 samples of sin over [0, pi/2] and of atan over [0, 1], folded by the compiler: linear
 * interpolation between them is within h^2/8 |f''| = 4.7e-6 (sin) and 1.2e-6 rad (atan). */
#define CTL_TAB_N 256
#define SIN_AT(k) (float)__builtin_sin((k) * (1.5707963267948966 / CTL_TAB_N))
#define ATAN_AT(k) (float)__builtin_atan((k) * (1.0 / CTL_TAB_N))
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)
#define TAB64(F, k) TAB16(F, k), TAB16(F, k + 16), TAB16(F, k + 32), TAB16(F, k + 48)
#define TAB257(F) TAB64(F, 0), TAB64(F, 64), TAB64(F, 128), TAB64(F, 192), F(256)

static const CTL_ROM float sin_tab[CTL_TAB_N + 1] = {TAB257(SIN_AT)};
static const CTL_ROM float atan_tab[CTL_TAB_N + 1] = {TAB257(ATAN_AT)};

#define CTL_TAB_PER_RAD ((float)(CTL_TAB_N / 1.5707963267948966)) /* samples per radian */
#define CTL_PI_2 1.5707963f

/* value at u samples (0 <= u <= N), k = floor(u) */
static float lerp_tab(const CTL_ROM float *tab, uint16_t k, float frac) {
  const float a = tab[k];
  return a + frac * (tab[k + 1] - a);
}

void ctl_sincos(float x, float *s, float *c) {
  if (!(x > -1000.0f && x < 1000.0f)) { /* also NaN: callers validate, this keeps it finite */
    *s = 0.0f;
    *c = 1.0f;
    return;
  }
  const float u = x * CTL_TAB_PER_RAD;
  int32_t n = (int32_t)u;
  if ((float)n > u) --n; /* floor */
  const float frac = u - (float)n;
  const uint16_t k = (uint16_t)(n & (CTL_TAB_N - 1));
  const float base = lerp_tab(sin_tab, k, frac);                   /* sin of the angle in its quadrant */
  const float comp = lerp_tab(sin_tab, (uint16_t)(CTL_TAB_N - 1 - k), 1.0f - frac); /* its cosine */
  switch ((n >> 8) & 3) {
    case 0: *s = base; *c = comp; break;
    case 1: *s = comp; *c = -base; break;
    case 2: *s = -base; *c = -comp; break;
    default: *s = -comp; *c = base; break;
  }
}

float ctl_atan2(float y, float x) {
  const float ay = y < 0.0f ? -y : y, ax = x < 0.0f ? -x : x;
  if (!(ax + ay > 0.0f)) return 0.0f; /* (0, 0) and NaN */
  const bool steep = ay > ax;
  float ratio = steep ? ax / ay : ay / ax; /* in [0, 1] */
  if (!(ratio >= 0.0f && ratio <= 1.0f)) ratio = 1.0f; /* both infinite */
  const float u = ratio * (float)CTL_TAB_N;
  uint16_t k = (uint16_t)u;
  if (k >= CTL_TAB_N) k = CTL_TAB_N - 1;
  float a = lerp_tab(atan_tab, k, u - (float)k);
  if (steep) a = CTL_PI_2 - a;
  if (x < 0.0f) a = 2.0f * CTL_PI_2 - a;
  return y < 0.0f ? -a : a;
}

bool ctl_all_finite(const float *v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i) {
    uint32_t bits;
    memcpy(&bits, &v[i], sizeof bits);
    if ((bits & 0x7f800000UL) == 0x7f800000UL) return false; /* exponent all ones: Inf/NaN */
  }
  return true;
}
