/* Float helpers of the control law; see ctl_math.h. */
#include "control/ctl_math.h"

#include <string.h>

#include "control/ctl_rom.h"
#include "control/ctl_tables.h"
#include "core/float_bits.h"
#include "exo_params.h"

/* 257 samples of sin over [0, pi/2] and of atan over [0, 1], folded by the compiler: linear
 * interpolation between them is within h^2/8 |f''| = 4.7e-6 (sin) and 1.2e-6 rad (atan).
 * Each sample with its step to the next in 1/256 of its unit (Q30 samples, Q22 steps). The
 * forward kinematics' tables hold L sin in units of 2^-32 m (steps 2^-24 m) for the three
 * link lengths L, so a position term costs no product. */
#define SIN_RAD(k) __builtin_sin((k) * (1.5707963267948966 / CTL_TAB_N))
#define SCALED_AT(F, k, scale) {(int32_t)((scale) * F(k) + 0.5), \
                                (int16_t)((scale) / 256.0 * (F((k) + 1) - F(k)) + 0.5)}
/* sin in Q31 (1 saturates at 2^31 - 1), its steps (positive on [0, pi/2]) unsigned Q23: the top
 * half of a sample is the Q15 sine, no shift */
#define SIN_Q31(k) ((k) == CTL_TAB_N ? 2147483647.0 : 2147483648.0 * SIN_RAD(k))
#define SIN_AT(k) {(uint32_t)(SIN_Q31(k) + 0.5), (uint16_t)(SIN_Q31((k) + 1) / 256.0 - SIN_Q31(k) / 256.0 + 0.5)}
#define ATAN_RAD(k) __builtin_atan((k) * (1.0 / CTL_TAB_N))
#define ATAN_AT(k) SCALED_AT(ATAN_RAD, k, 1073741824.0)
#define POS_SCALE 4294967296.0 /* 2^CTL_POS_SHIFT */
/* the link tables hold the samples only: a step is the difference to the next sample (flash) */
#define LINK_AT(k, l) ((int32_t)((l) * POS_SCALE * SIN_RAD(k) + 0.5))
#define LINK0_AT(k) LINK_AT(k, 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0)
#define LINK1_AT(k) LINK_AT(k, 2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_1)
#define LINK2_AT(k) LINK_AT(k, EXO_FINGER_LINK_HALF_LENGTH_M_2)
_Static_assert((long)(2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0 * 1024.0) < 128 &&
                   (long)(2.0 * EXO_FINGER_LINK_HALF_LENGTH_M_1 * 1024.0) < 128,
               "a finger link of 0.125 m or more: its scaled sine steps no longer fit 16 bits");
typedef struct {
  int32_t v; /* sample, in the table's unit */
  int16_t d; /* to the next sample, in 1/256 of that unit */
} tab_row_t;
#define TAB4(F, k) F(k), F(k + 1), F(k + 2), F(k + 3)
#define TAB16(F, k) TAB4(F, k), TAB4(F, k + 4), TAB4(F, k + 8), TAB4(F, k + 12)
#define TAB64(F, k) TAB16(F, k), TAB16(F, k + 16), TAB16(F, k + 32), TAB16(F, k + 48)
#define TAB257(F) TAB64(F, 0), TAB64(F, 64), TAB64(F, 128), TAB64(F, 192), F(256)

#if CTL_TABLES_FOLDED
const CTL_ROM ctl_sin_row_t ctl_sin_tab[CTL_TAB_N + 1] = {TAB257(SIN_AT)};
static const CTL_ROM tab_row_t atan_tab[CTL_TAB_N + 1] = {TAB257(ATAN_AT)};
const CTL_ROM int32_t ctl_link_tab[3][CTL_TAB_N + 1] = {{TAB257(LINK0_AT)}, {TAB257(LINK1_AT)},
                                                          {TAB257(LINK2_AT)}};
#define ENSURE_TABLES() ((void)0)
#else
ctl_sin_row_t ctl_sin_tab[CTL_TAB_N + 1];
static tab_row_t atan_tab[CTL_TAB_N + 1];
int32_t ctl_link_tab[3][CTL_TAB_N + 1];
static uint8_t tables_ready;
static void fill_tables(void) {
  for (int k = 0; k <= CTL_TAB_N; ++k) {
    ctl_sin_tab[k] = (ctl_sin_row_t)SIN_AT(k);
    atan_tab[k] = (tab_row_t)ATAN_AT(k);
    ctl_link_tab[0][k] = LINK0_AT(k);
    ctl_link_tab[1][k] = LINK1_AT(k);
    ctl_link_tab[2][k] = LINK2_AT(k);
  }
  tables_ready = 1;
}
#define ENSURE_TABLES() (tables_ready ? (void)0 : fill_tables())
void ctl_tables_ensure(void) { ENSURE_TABLES(); }
#endif

#define PI_2_Q29 843314857L  /* pi/2 * 2^29 */
#define PI_Q29 1686629713L    /* pi * 2^29 */

/* IEEE single bit patterns: a non-negative float orders like its bits, the sign is the top
 * bit, so compares and clamps need no soft-float call */
#define ABS_BITS FLOAT_ABS_BITS
#define INF_BITS FLOAT_INF_BITS
#define BITS_100 0x42c80000UL /* 100.0f */

/* sample k of a table plus frac / 2^16 of its step, Q30: (Q22 step * Q16 frac) / 2^8 */
static int32_t tab_between(const CTL_ROM tab_row_t *row, uint16_t frac) {
  return row->v + (ctl_mul_s16_u16(row->d, frac) >> 8);
}

/* A Q30 integer as a float without a multiply: (float)v has an exact power-of-two scale
 * to remove, so the exponent field drops by 30 (v = 0 stays 0; |v| >= 1 cannot underflow). */
float ctl_q30_to_float(int32_t v) { return ctl_float(v, 30); }

void ctl_sincos_angle(ctl_angle_t a, float *s, float *c) {
  ENSURE_TABLES();
  const ctl_tab_index_t i = ctl_tab_index(a);
  uint32_t b, p;
  ctl_sin_quarter(i, &b, &p);
  const float sb = ctl_float((int32_t)(b >> 1), 30), cb = ctl_float((int32_t)(p >> 1), 30);
  CTL_QUADRANT(i.quadrant, sb, cb, s, c);
}

void ctl_sincos(float x, float *s, float *c) { ctl_sincos_angle(ctl_angle(x), s, c); }

/* atan(r), Q30 rad, for r 2^24 < 2^24: table row = the top 8 bits, fraction = the low 16
 * (one copy for the float and the integer atan: flash) */
static __attribute__((noinline)) int32_t atan_q24(uint32_t r) {
  return tab_between(&atan_tab[(uint8_t)(r >> 16)], (uint16_t)r);
}

/* atan(r) for r = ratio in [0, 1], Q29 rad: the ratio's mantissa shifted by its exponent is
 * r * 2^24 (a fixed-point index: row = top 8 bits, fraction = low 16), then the table. */
static int32_t atan_unit_q29(float ratio) {
  const uint32_t b = float_bits(ratio);
  if (b >= float_bits(1.0f)) return PI_2_Q29 / 2; /* 1 (and NaN: both infinite) */
  const uint8_t e = (uint8_t)(b >> 23);
  if (e < 127 - 24) return 0; /* r < 2^-24: atan r < 6e-8 rad */
  uint32_t fixed = (b & 0x7fffffUL) | 0x800000UL; /* r * 2^(150 - e) */
  for (uint8_t sh = 126 - e; sh; --sh) fixed >>= 1; /* to r * 2^24 (at most 23 steps) */
  return atan_q24(fixed) >> 1;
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
  return bits_float(float_bits(ctl_float(a, 29)) | (by & ~ABS_BITS)); /* the sign of y */
}

ctl_angle_t ctl_atan_q16(uint16_t r) {
  ENSURE_TABLES();
  /* Q30 rad times 2^25 / pi per rad = 2^-5 / pi = 41722 / 2^22 (relative error 1.2e-5) */
  const int32_t t = ctl_mul_s32_u16(atan_q24((uint32_t)r << 8), 41722u);
  return t >> 6; /* truncated: below 1e-7 rad */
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

bool ctl_within_unit(float x) { return (float_bits(x) & ABS_BITS) <= float_bits(1.0f); }

