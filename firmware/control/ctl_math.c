/* Float helpers of the control law; see ctl_math.h. */
#include "control/ctl_math.h"

#include <string.h>

#include "control/ctl_rom.h"

/* 257 samples of sin over [0, pi/2] and of atan over [0, 1], folded by the compiler: linear
 * interpolation between them is within h^2/8 |f''| = 4.7e-6 (sin) and 1.2e-6 rad (atan).
 * Both as Q30 samples with their Q22 steps. */
#define CTL_TAB_N 256
#define SIN_RAD(k) __builtin_sin((k) * (1.5707963267948966 / CTL_TAB_N))
#define SIN_AT(k) {(int32_t)(SIN_RAD(k) * 1073741824.0 + 0.5), \
                   (int16_t)((SIN_RAD((k) + 1) - SIN_RAD(k)) * 4194304.0 + 0.5)}
#define ATAN_RAD(k) __builtin_atan((k) * (1.0 / CTL_TAB_N))
#define ATAN_AT(k) {(int32_t)(ATAN_RAD(k) * 1073741824.0 + 0.5), \
                    (int16_t)((ATAN_RAD((k) + 1) - ATAN_RAD(k)) * 4194304.0 + 0.5)}
typedef struct {
  int32_t v; /* sin(k pi/512) or atan(k / 256), Q30 */
  int16_t d; /* to the next sample, Q22 (below 2^15: pi/512 and 1/256 steps) */
} tab_row_t;
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)
#define TAB64(F, k) TAB16(F, k), TAB16(F, k + 16), TAB16(F, k + 32), TAB16(F, k + 48)
#define TAB257(F) TAB64(F, 0), TAB64(F, 64), TAB64(F, 128), TAB64(F, 192), F(256)

#if CTL_TABLES_FOLDED
static const CTL_ROM tab_row_t sin_tab[CTL_TAB_N + 1] = {TAB257(SIN_AT)};
static const CTL_ROM tab_row_t atan_tab[CTL_TAB_N + 1] = {TAB257(ATAN_AT)};
#define ENSURE_TABLES() ((void)0)
#else
static tab_row_t sin_tab[CTL_TAB_N + 1];
static tab_row_t atan_tab[CTL_TAB_N + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= CTL_TAB_N; ++k) {
    sin_tab[k] = (tab_row_t)SIN_AT(k);
    atan_tab[k] = (tab_row_t)ATAN_AT(k);
  }
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
#endif

#define PI_2_Q29 843314857L  /* pi/2 * 2^29 */
#define PI_Q29 1686629713L    /* pi * 2^29 */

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

/* v / 2^shift as a float, exactly: the power of two comes off the exponent field (v = 0
 * stays 0; |v| >= 1 and shift <= 30 cannot underflow) */
static float scaled_to_float(int32_t v, uint8_t shift) {
  const float f = (float)v;
  return v == 0 ? f : bits_float(float_bits(f) - ((uint32_t)shift << 23));
}

/* sample k of a table plus frac / 2^16 of its step, Q30: (Q22 step * Q16 frac) / 2^8 */
static int32_t tab_between(const CTL_ROM tab_row_t *row, uint16_t frac) {
  return row->v + (ctl_mul_s16_u16(row->d, frac) >> 8);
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
float ctl_q30_to_float(int32_t v) { return scaled_to_float(v, 30); }

void ctl_sincos_angle(ctl_angle_t a, float *s, float *c) {
  ENSURE_TABLES();
  const int16_t n = (int16_t)(a >> 16); /* table steps, floor: arithmetic shift */
  const uint16_t frac = (uint16_t)(a & 0xffff);
  const uint16_t k = (uint16_t)n & (CTL_TAB_N - 1);
  const int32_t base = tab_between(&sin_tab[k], frac); /* sin of the angle within its quadrant */
  /* its cosine: sin(pi/2 - angle), the same interpolation read backwards */
  const int32_t comp = sin_tab[CTL_TAB_N - k].v - (ctl_mul_s16_u16(sin_tab[CTL_TAB_N - 1 - k].d, frac) >> 8);
  const float sb = ctl_q30_to_float(base), cb = ctl_q30_to_float(comp);
  switch ((n >> 8) & 3) {
    case 0: *s = sb; *c = cb; break;
    case 1: *s = cb; *c = -sb; break;
    case 2: *s = -sb; *c = -cb; break;
    default: *s = -cb; *c = sb; break;
  }
}

void ctl_sincos(float x, float *s, float *c) { ctl_sincos_angle(ctl_angle(x), s, c); }

/* atan(r) for r = ratio in [0, 1], Q29 rad: the ratio's mantissa shifted by its exponent is
 * r * 2^24 (a fixed-point index: row = top 8 bits, fraction = low 16), then the table. */
static int32_t atan_unit_q29(float ratio) {
  const uint32_t b = float_bits(ratio);
  if (b >= float_bits(1.0f)) return PI_2_Q29 / 2; /* 1 (and NaN: both infinite) */
  const uint8_t e = (uint8_t)(b >> 23);
  if (e < 127 - 24) return 0; /* r < 2^-24: atan r < 6e-8 rad */
  uint32_t fixed = (b & 0x7fffffUL) | 0x800000UL; /* r * 2^(150 - e) */
  for (uint8_t sh = 126 - e; sh; --sh) fixed >>= 1; /* to r * 2^24 (at most 23 steps) */
  const uint8_t k = (uint8_t)(fixed >> 16);
  const uint16_t frac = (uint16_t)fixed;
  return tab_between(&atan_tab[k], frac) >> 1;
}

float ctl_atan2(float y, float x) {
  ENSURE_TABLES();
  /* octant logic on the bits: non-negative floats order like their bit patterns, and the
   * sign is one bit (soft-float compares cost ~80 cycles each); the angle in Q29 integers */
  const uint32_t by = float_bits(y), bx = float_bits(x);
  const uint32_t ay = by & ABS_BITS, ax = bx & ABS_BITS;
  if (ay > INF_BITS || ax > INF_BITS || (ay | ax) == 0) return 0.0f; /* NaN, (0, 0) */
  const bool steep = ay > ax;
  int32_t a = atan_unit_q29(steep ? bits_float(ax) / bits_float(ay) : bits_float(ay) / bits_float(ax));
  if (steep) a = PI_2_Q29 - a;
  if (bx >> 31) a = PI_Q29 - a;
  return bits_float(float_bits(scaled_to_float(a, 29)) | (by & ~ABS_BITS)); /* the sign of y */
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
