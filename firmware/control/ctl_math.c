/* Float helpers of the control law; see ctl_math.h. */
#include "control/ctl_math.h"

#include <string.h>

#include "control/ctl_rom.h"

/* 257 samples of sin over [0, pi/2] and of atan over [0, 1], folded by the compiler: linear
 * interpolation between them is within h^2/8 |f''| = 4.7e-6 (sin) and 1.2e-6 rad (atan). */
#define CTL_TAB_N 256
#define SIN_AT(k) (int32_t)(__builtin_sin((k) * (1.5707963267948966 / CTL_TAB_N)) * 1073741824.0 + 0.5)
#define ATAN_AT(k) (float)__builtin_atan((k) * (1.0 / CTL_TAB_N))
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)
#define TAB64(F, k) TAB16(F, k), TAB16(F, k + 16), TAB16(F, k + 32), TAB16(F, k + 48)
#define TAB257(F) TAB64(F, 0), TAB64(F, 64), TAB64(F, 128), TAB64(F, 192), F(256)

#if CTL_TABLES_FOLDED
static const CTL_ROM int32_t sin_tab[CTL_TAB_N + 1] = {TAB257(SIN_AT)}; /* Q30 */
static const CTL_ROM float atan_tab[CTL_TAB_N + 1] = {TAB257(ATAN_AT)};
#define ENSURE_TABLES() ((void)0)
#else
static int32_t sin_tab[CTL_TAB_N + 1]; /* Q30 */
static float atan_tab[CTL_TAB_N + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= CTL_TAB_N; ++k) {
    sin_tab[k] = SIN_AT(k);
    atan_tab[k] = ATAN_AT(k);
  }
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
#endif

#define CTL_PI_2 1.5707963f

/* IEEE single bit patterns: a non-negative float orders like its bits, the sign is the top
 * bit, so compares and clamps need no soft-float call */
#define ABS_BITS 0x7fffffffUL
#define INF_BITS 0x7f800000UL
#define BITS_100 0x42c80000UL /* 100.0f */

static uint32_t float_bits(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  return b;
}

static float bits_float(uint32_t b) {
  float f;
  memcpy(&f, &b, sizeof f);
  return f;
}


/* value between samples k and k + 1 of a float table */
static float lerp_tab(const CTL_ROM float *tab, uint16_t k, float frac) {
  const float a = tab[k];
  return a + frac * (tab[k + 1] - a);
}

/* sin_tab[k] + (sin_tab[k+1] - sin_tab[k]) * frac / 2^16 in Q30, integer only: the step (at
 * most 2^30 * pi/512) shifted to 15 bits times the 16-bit fraction fits an int32. */
static int32_t lerp_q30(uint16_t k, uint16_t frac) {
  const int32_t a = sin_tab[k];
  const int16_t step = (int16_t)((sin_tab[k + 1] - a) >> 8);
  return a + (((int32_t)step * frac) >> 8);
}


ctl_angle_t ctl_angle(float x) {
  /* |x| < 100 rad keeps x in table units inside an int32; beyond (and NaN) the angle is 0:
   * callers validate their inputs, this only keeps the trigonometry finite. The range test
   * is on the bits (|x| orders like its bit pattern): no soft-float compare. */
  if ((float_bits(x) & ABS_BITS) >= BITS_100) return 0;
  return (ctl_angle_t)(x * CTL_ANGLE_PER_RAD);
}

/* A Q30 integer as a float without a multiply: (float)v has an exact power-of-two scale
 * to remove, so the exponent field drops by 30 (v = 0 stays 0; |v| >= 1 cannot underflow). */
float ctl_q30_to_float(int32_t v) {
  const float f = (float)v;
  return v == 0 ? f : bits_float(float_bits(f) - ((uint32_t)30 << 23));
}

void ctl_sincos_angle(ctl_angle_t a, float *s, float *c) {
  ENSURE_TABLES();
  const int16_t n = (int16_t)(a >> 16); /* table steps, floor: arithmetic shift */
  const uint16_t frac = (uint16_t)(a & 0xffff);
  const uint16_t k = (uint16_t)n & (CTL_TAB_N - 1);
  const int32_t base = lerp_q30(k, frac); /* sin of the angle within its quadrant */
  const int32_t top = sin_tab[CTL_TAB_N - k];
  const int32_t comp = top - ((((int32_t)(int16_t)((top - sin_tab[CTL_TAB_N - 1 - k]) >> 8)) * frac) >> 8);
  const float sb = ctl_q30_to_float(base), cb = ctl_q30_to_float(comp);
  switch ((n >> 8) & 3) {
    case 0: *s = sb; *c = cb; break;
    case 1: *s = cb; *c = -sb; break;
    case 2: *s = -sb; *c = -cb; break;
    default: *s = -cb; *c = sb; break;
  }
}

void ctl_sincos(float x, float *s, float *c) { ctl_sincos_angle(ctl_angle(x), s, c); }

float ctl_atan2(float y, float x) {
  ENSURE_TABLES();
  /* octant logic on the bits: non-negative floats order like their bit patterns, and the
   * sign is one bit (soft-float compares cost ~80 cycles each) */
  const uint32_t by = float_bits(y), bx = float_bits(x);
  const uint32_t ay = by & ABS_BITS, ax = bx & ABS_BITS;
  if (ay > INF_BITS || ax > INF_BITS || (ay | ax) == 0) return 0.0f; /* NaN, (0, 0) */
  const bool steep = ay > ax;
  float ratio = steep ? bits_float(ax) / bits_float(ay) : bits_float(ay) / bits_float(ax);
  if (float_bits(ratio) > float_bits(1.0f)) ratio = 1.0f; /* both infinite: NaN */
  const float u = ratio * (float)CTL_TAB_N;
  uint16_t k = (uint16_t)u;
  if (k >= CTL_TAB_N) k = CTL_TAB_N - 1;
  float a = lerp_tab(atan_tab, k, u - (float)k);
  if (steep) a = CTL_PI_2 - a;
  if (bx >> 31) a = 2.0f * CTL_PI_2 - a;
  return bits_float(float_bits(a) | (by & ~ABS_BITS)); /* the sign of y */
}

float ctl_clamp_0_max(float x, float max) {
  const uint32_t b = float_bits(x);
  if (b >> 31) return b == 0x80000000UL ? 0.0f : (b > 0xff800000UL ? max : 0.0f); /* -0, -NaN */
  return b > float_bits(max) ? max : x;
}

float ctl_clamp_unit(float x) {
  const uint32_t b = float_bits(x);
  if (ctl_within_unit(x)) return x;
  if ((b & ABS_BITS) > INF_BITS) return 1.0f; /* NaN */
  return bits_float(float_bits(1.0f) | (b & ~ABS_BITS));
}

__attribute__((noinline)) int32_t ctl_mul_s16_u16(int16_t a, uint16_t b) { return (int32_t)a * (int32_t)b; }
__attribute__((noinline)) uint32_t ctl_mul_u16_u16(uint16_t a, uint16_t b) { return (uint32_t)a * b; }

bool ctl_within_unit(float x) { return (float_bits(x) & ABS_BITS) <= float_bits(1.0f); }

bool ctl_all_finite(const float *v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i)
    if ((float_bits(v[i]) & INF_BITS) == INF_BITS) return false; /* exponent all ones: Inf/NaN */
  return true;
}
