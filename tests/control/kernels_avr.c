/*
 * The control kernels' assembly (firmware/hal/avr/ctl_kernels.S) against their portable C
 * twins (firmware/control/ctl_kernels.c), bit for bit, on the AVR itself (simavr): edge
 * values (0, +-1, the int16 / int32 extremes, the tables' ends) and pseudo-random ones.
 * Prints "kernels <name> <checked> <mismatches>" per kernel, the first mismatches, then
 * "done"; make control-kernels-check fails on any mismatch or a missing line.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "control/ctl_kernels.h"
#include "control/ctl_model_kernels.h"
#include "control/ctl_tables.h"
#include "control/integral.h"
#include "control/kinematics.h"
#include "control/model.h"
#include "control/pressure_loop.h"
#include "avr_bench_io.h"
#include "exo_params.h" /* the paper law's band edge (check_paper_target) */

/* the C twins under their own names, next to the assembly */
#undef EXO_CTL_KERNELS_H
#undef EXO_CTL_MODEL_KERNELS_H
#define ctl_mul_s16_u16 twin_mul_s16_u16
#define ctl_mul_u16_u16 twin_mul_u16_u16
#define ctl_mul_s16_s16 twin_mul_s16_s16
#define ctl_mul_s32_u16 twin_mul_s32_u16
#define ctl_sincos_q15 twin_sincos_q15
#define ctl_link_sincos twin_link_sincos
#define ctl_fk_terms twin_fk_terms
#define ctl_lerp_row twin_lerp_row
#define ctl_angle twin_angle
#define ctl_angles3 twin_angles3
#define ctl_fixed twin_fixed
#define ctl_asr32 twin_asr32
#define ctl_shr32 twin_shr32
#define ctl_shifts_below_2_15 twin_shifts_below_2_15
#define ctl_all_finite twin_all_finite
#define ctl_torques_q30 twin_torques_q30
#define ctl_jr_offdiag twin_jr_offdiag
#define ctl_div_q16 twin_div_q16
#define ctl_dot_s16 twin_dot_s16
#define ctl_lerp_row_at twin_lerp_row_at
#define ctl_forces_pressures twin_forces_pressures
#define ctl_integral_step twin_integral_step
#define ctl_pressure_loop_q9 twin_pressure_loop_q9
#define ctl_jr_forces_pressures twin_jr_forces_pressures
#define ctl_pressures_fx twin_pressures_fx
#define ctl_paper_target twin_paper_target
#define ctl_fk_pose twin_fk_pose
#define ctl_config_fx twin_config_fx
#define ctl_wanted_pose twin_wanted_pose
#define ctl_ik_second_order twin_ik_second_order
/* (integral.h holds a type as well: included once, its kernel's twin declared here) */
void twin_integral_step(ctl_integral_t *it, uint16_t gain_q16, const ctl_angle_t q[3], const ctl_angle_t q_d_now[3],
                        const ctl_angle_t q_d_next[3], ctl_angle_t q_next[3]);
/* (kinematics.h too) */
void twin_fk_terms(const ctl_angle_t q[3], ctl_fk_terms_t *t);
uint8_t twin_ik_second_order(const ctl_angle_t knot[3], const ctl_fk_terms_t *t, const ctl_angle_t now[3],
                             const ctl_angle_t q[3], uint16_t keep, ctl_angle_t x[3]);
/* (pressure_loop.h too) */
void twin_pressure_loop_q9(const ctl_loop_gains_t *g, const int32_t p_law_q9[3], const int32_t p_meas_q9[3],
                           ctrl_output_t *out);
/* (model.h too) */
bool twin_torques_q30(const float tau[3], int32_t out[3]);
/* (kinematics.h) */
void twin_fk_pose(const ctl_fk_terms_t *t, ctl_pose_fx_t *y);
void twin_config_fx(const ctl_angle_t a[3], ctl_config_fx_t *k);
void twin_wanted_pose(const ctl_pose_fx_t *y, const ctl_pose_fx_t *now, const ctl_pose_fx_t *next,
                      const uint16_t keep[3], ctl_pose_fx_t *w);
uint8_t twin_paper_target(const ctl_angle_t q[3], const ctl_fk_terms_t *t, const ctl_pose_fx_t *y,
                          const ctl_pose_fx_t *w, ctl_angle_t x[3]);
#include "control/ctl_kernels.c"
#undef ctl_mul_s16_u16
#undef ctl_mul_u16_u16
#undef ctl_mul_s16_s16
#undef ctl_mul_s32_u16
#undef ctl_sincos_q15
#undef ctl_link_sincos
#undef ctl_fk_terms
#undef ctl_lerp_row
#undef ctl_angle
#undef ctl_angles3
#undef ctl_fixed
#undef ctl_asr32
#undef ctl_shr32
#undef ctl_shifts_below_2_15
#undef ctl_all_finite
#undef ctl_torques_q30
#undef ctl_jr_offdiag
#undef ctl_div_q16
#undef ctl_dot_s16
#undef ctl_lerp_row_at
#undef ctl_forces_pressures
#undef ctl_integral_step
#undef ctl_pressure_loop_q9
#undef ctl_jr_forces_pressures
#undef ctl_pressures_fx
#undef ctl_paper_target
#undef ctl_fk_pose
#undef ctl_config_fx
#undef ctl_wanted_pose
#undef ctl_ik_second_order

static uint32_t rng = 0x12345678UL;
static uint32_t next_random(void) { /* xorshift32 */
  rng ^= rng << 13;
  rng ^= rng >> 17;
  rng ^= rng << 5;
  return rng;
}

static const uint32_t edges[] = {0, 1, 2, 0x7f, 0x80, 0xff, 0x100, 0x7fff, 0x8000, 0x8001, 0xffff,
                                 0x10000UL, 0x7fffffffUL, 0x80000000UL, 0x80000001UL, 0xffffffffUL,
                                 0xfffffffeUL, 0xffff8000UL, 0x00ff00ffUL, 0xff00ff00UL};
#define N_EDGES (sizeof edges / sizeof edges[0])
#define N_RANDOM 3000

/* operand i of a sweep: every edge pair first, then random values */
static uint32_t operand(uint16_t i, uint8_t which) {
  if (i < N_EDGES * N_EDGES) return edges[which ? i % N_EDGES : i / N_EDGES];
  return next_random();
}
#define N_CASES (N_EDGES * N_EDGES + N_RANDOM)

typedef struct {
  const char *name;
  uint16_t checked, bad;
} tally_t;

static void report(tally_t *t) { printf("kernels %s %u %u\n", t->name, t->checked, t->bad); }

static void mismatch(tally_t *t, uint32_t a, uint32_t b, uint32_t got, uint32_t want) {
  if (t->bad++ < 4)
    printf("mismatch %s a=%08lx b=%08lx asm=%08lx c=%08lx\n", t->name, (unsigned long)a, (unsigned long)b,
           (unsigned long)got, (unsigned long)want);
}

#define CHECK_PRODUCT(kernel, twin, ta, tb)                                   \
  do {                                                                        \
    tally_t t = {#kernel, 0, 0};                                              \
    for (uint16_t i = 0; i < N_CASES; ++i) {                                  \
      const uint32_t a = operand(i, 0), b = operand(i, 1);                    \
      const uint32_t got = (uint32_t)kernel((ta)a, (tb)b);                    \
      const uint32_t want = (uint32_t)twin((ta)a, (tb)b);                     \
      ++t.checked;                                                            \
      if (got != want) mismatch(&t, a, b, got, want);                         \
    }                                                                         \
    report(&t);                                                               \
  } while (0)

/* table angles: every sample edge of all four quadrants, then random ones (any int32: the
 * quadrant is the top byte's low two bits) */
static int32_t angle(uint16_t i) {
  if (i < 4 * 257 * 3) {
    const uint16_t k = i / 3;                      /* quadrant * 257 + sample */
    static const uint16_t fr[3] = {0, 1, 0xffff};  /* fractions at the sample, just after, just before the next */
    return (int32_t)(((uint32_t)(k / 257) << 24) + ((uint32_t)(k % 257) << 16) + fr[i % 3]);
  }
  return (int32_t)next_random();
}
#define N_ANGLES (4 * 257 * 3 + 2000)

static void check_sincos_q15(void) {
  tally_t t = {"ctl_sincos_q15", 0, 0};
  for (uint16_t i = 0; i < N_ANGLES; ++i) {
    const int32_t a = angle(i);
    int16_t s1, c1, s2, c2;
    ctl_sincos_q15(a, &s1, &c1);
    twin_sincos_q15(a, &s2, &c2);
    ++t.checked;
    if (s1 != s2 || c1 != c2)
      mismatch(&t, (uint32_t)a, 0, ((uint32_t)(uint16_t)s1 << 16) | (uint16_t)c1,
               ((uint32_t)(uint16_t)s2 << 16) | (uint16_t)c2);
  }
  report(&t);
}

static void check_link_sincos(void) {
  tally_t t = {"ctl_link_sincos", 0, 0};
  for (uint8_t link = 0; link < 3; ++link)
    for (uint16_t i = 0; i < N_ANGLES; i += link + 1) {
      const int32_t a = angle(i);
      int32_t s1, c1, s2, c2;
      ctl_link_sincos(link, a, &s1, &c1);
      twin_link_sincos(link, a, &s2, &c2);
      ++t.checked;
      if (s1 != s2) mismatch(&t, (uint32_t)a, link, (uint32_t)s1, (uint32_t)s2);
      if (c1 != c2) mismatch(&t, (uint32_t)a, link | 0x80, (uint32_t)c1, (uint32_t)c2);
    }
  report(&t);
}

/* Rows for ctl_lerp_row: the int16 extremes and zero next to each other, then a scrambled
 * pattern (any bits: values, steps and the int32 fields read across them) */
#define SCRAMBLE(k) (int16_t)(uint16_t)(((uint32_t)(k) * 2654435761UL) >> 13)
#define S4(k) SCRAMBLE(k), SCRAMBLE(k + 1), SCRAMBLE(k + 2), SCRAMBLE(k + 3)
#define S16(k) S4(k), S4(k + 4), S4(k + 8), S4(k + 12)
/* ctl_fk_terms on three table angles each (the sample edges of every quadrant, random ones):
 * the six terms and the two sums, every byte of t */
static void check_fk_terms(void) {
  tally_t t = {"ctl_fk_terms", 0, 0};
  for (uint16_t i = 0; i < 2000; ++i) {
    const ctl_angle_t q[3] = {angle(i), angle((uint16_t)(i * 7u + 3u)), angle((uint16_t)(i * 13u + 5u))};
    ctl_fk_terms_t got, want;
    memset(&got, 0x5a, sizeof got);
    memset(&want, 0x5a, sizeof want);
    ctl_fk_terms(q, &got);
    twin_fk_terms(q, &want);
    ++t.checked;
    if (memcmp(&got, &want, sizeof got) != 0)
      mismatch(&t, (uint32_t)q[0], (uint32_t)q[1], (uint32_t)got.c1 ^ (uint32_t)got.s123, (uint32_t)want.c1 ^ (uint32_t)want.s123);
  }
  report(&t);
}

static const CTL_ROM int16_t rows[] = {32767, 32767, 32767, -32768, -32768, 32767, -32768, -32768, 0, 32767, 0, -32768,
                                       -1, -1, 1, 1, 32767, 0, -32768, 0, 0, 0, 0, 0,
                                       S16(0), S16(16), S16(32), S16(48), S16(64), S16(80)};
#define N_ROW_WORDS ((int)(sizeof rows / sizeof rows[0]))

static void check_lerp_row(void) {
  tally_t t = {"ctl_lerp_row", 0, 0};
  static const uint16_t fs[] = {0, 1, 0x7fff, 0x8000, 0xffff};
  for (uint8_t pairs = 1; pairs <= 5; ++pairs)
    for (uint8_t start = 0; start + 4 * pairs + 4 <= N_ROW_WORDS; ++start) /* the next row's t too */
      for (uint8_t j = 0; j < 5 + 8; ++j) {
        const uint16_t f = j < 5 ? fs[j] : (uint16_t)next_random();
        int16_t o1[5], o2[5];
        const int32_t t1 = ctl_lerp_row(&rows[start], f, o1, pairs);
        const int32_t t2 = twin_lerp_row(&rows[start], f, o2, pairs);
        ++t.checked;
        if (t1 != t2) mismatch(&t, start, ((uint32_t)pairs << 16) | f, (uint32_t)t1, (uint32_t)t2);
        for (uint8_t k = 0; k < pairs; ++k)
          if (o1[k] != o2[k]) mismatch(&t, start, ((uint32_t)k << 24) | ((uint32_t)pairs << 16) | f, (uint16_t)o1[k], (uint16_t)o2[k]);
      }
  report(&t);
}

/* ctl_angle over float bit patterns: the range ends (2^-30, 100 rad), zero, denormals, NaN,
 * Inf, products that round to even or cross a power of two, the one mantissa whose product
 * ties (3 2^22: 0.375), two whose bits below the half are only in the product's lowest byte
 * (bit 47 clear and set), then random patterns (half of them below 100 rad) */
static const uint32_t float_edges[] = {0x00000000UL, 0x80000000UL, 0x00000001UL, 0x007fffffUL, 0x30800000UL,
                                       0x307fffffUL, 0x30800001UL, 0x3f800000UL, 0xbf800000UL, 0x3f000000UL,
                                       0x3fc90fdbUL, 0xc0490fdbUL, 0x42c7ffffUL, 0xc2c7ffffUL, 0x42c80000UL,
                                       0x7f800000UL, 0xff800000UL, 0x7fc00000UL, 0xffffffffUL, 0x3c000000UL,
                                       0x3b800000UL, 0x34000000UL, 0x00800000UL, 0x42000000UL, 0x41000001UL,
                                       0x3ec00000UL, 0x3eae9580UL, 0x3eee9580UL};
#define N_FLOAT_EDGES (sizeof float_edges / sizeof float_edges[0])

static void check_angle(void) {
  tally_t t = {"ctl_angle", 0, 0};
  for (uint16_t i = 0; i < N_FLOAT_EDGES + 6000; ++i) {
    uint32_t b = i < N_FLOAT_EDGES ? float_edges[i] : next_random();
    if (i >= N_FLOAT_EDGES && (i & 1)) b = (b & 0x80000000UL) | (b % 0x42c80000UL); /* |x| < 100 */
    if (i >= N_FLOAT_EDGES && (i & 3) == 2) /* 2^-30 <= |x| < 128: every shift of the product */
      b = (b & 0x807fffffUL) | ((uint32_t)(97 + (b >> 23) % 37) << 23);
    float x;
    memcpy(&x, &b, sizeof x);
    const int32_t got = ctl_angle(x), want = twin_angle(x);
    ++t.checked;
    if (got != want) mismatch(&t, b, 0, (uint32_t)got, (uint32_t)want);
  }
  report(&t);
}

/* ctl_angles3 on triples drawn from the edge patterns (finite, Inf, NaN, the range ends) and
 * random ones: the three angles and the finite flag */
static void check_angles3(void) {
  tally_t t = {"ctl_angles3", 0, 0};
  for (uint16_t i = 0; i < 3000; ++i) {
    float x[3];
    uint32_t picks = next_random();
    for (uint8_t k = 0; k < 3; ++k, picks >>= 8) {
      const uint32_t b = (picks & 0x80) ? next_random() % 0x42c80000UL : float_edges[(picks & 0x7f) % N_FLOAT_EDGES];
      memcpy(&x[k], &b, sizeof b);
    }
    ctl_angle_t got[3], want[3];
    if (i & 1) __asm__ volatile("set"); /* T as a caller might leave it: not a flag on entry */
    const bool got_finite = ctl_angles3(x, got);
    const bool want_finite = twin_angles3(x, want);
    ++t.checked;
    if (got_finite != want_finite || memcmp(got, want, sizeof got) != 0)
      mismatch(&t, i, got_finite, (uint32_t)got[0] ^ (uint32_t)got[1] ^ (uint32_t)got[2],
               (uint32_t)want[0] ^ (uint32_t)want[1] ^ (uint32_t)want[2]);
  }
  report(&t);
}

/* ctl_fixed over the same float patterns and every frac_bits a caller could pass (0..63) */
static void check_fixed(void) {
  tally_t t = {"ctl_fixed", 0, 0};
  for (uint16_t i = 0; i < N_FLOAT_EDGES + 4000; ++i) {
    uint32_t b = i < N_FLOAT_EDGES ? float_edges[i] : next_random();
    if (i >= N_FLOAT_EDGES && (i & 1)) /* exponents 2^-27 .. 2^36: every shift, both ways */
      b = (b & 0x807fffffUL) | ((uint32_t)(100 + ((b >> 23) & 63)) << 23);
    float x;
    memcpy(&x, &b, sizeof x);
    for (uint8_t frac = 0; frac < 64; frac += (i < N_FLOAT_EDGES ? 1 : 7)) {
      const int32_t got = ctl_fixed(x, frac), want = twin_fixed(x, frac);
      ++t.checked;
      if (got != want) mismatch(&t, b, frac, (uint32_t)got, (uint32_t)want);
    }
  }
  report(&t);
}

/* ctl_asr32 and ctl_shr32: the edge values (signs, byte and word borders) and random ones,
 * each by every count 0..33 and 255 */
static void check_shifts(void) {
  tally_t ta = {"ctl_asr32", 0, 0}, tl = {"ctl_shr32", 0, 0};
  for (uint16_t i = 0; i < N_EDGES + 300; ++i) {
    const uint32_t v = i < N_EDGES ? edges[i] : next_random();
    for (uint8_t d = 0; d < 35; ++d) {
      const uint8_t n = d == 34 ? 255 : d;
      const int32_t ga = ctl_asr32((int32_t)v, n), wa = twin_asr32((int32_t)v, n);
      const uint32_t gl = ctl_shr32(v, n), wl = twin_shr32(v, n);
      ++ta.checked;
      ++tl.checked;
      if (ga != wa) mismatch(&ta, v, n, (uint32_t)ga, (uint32_t)wa);
      if (gl != wl) mismatch(&tl, v, n, gl, wl);
    }
  }
  report(&ta);
  report(&tl);
}

/* ctl_shifts_below_2_15: the edges, every power of two and one less, random values of every
 * bit length */
static void check_shifts_below(void) {
  tally_t t = {"ctl_shifts_below_2_15", 0, 0};
  for (uint16_t i = 0; i < N_EDGES + 64 + 3000; ++i) {
    const uint16_t k = (uint16_t)(i - N_EDGES);
    uint32_t m;
    if (i < N_EDGES) m = edges[i];
    else if (k < 64) m = ((uint32_t)1 << (k & 31)) - (k >= 32 ? 1u : 0u);
    else m = next_random() >> (i % 32);
    const uint8_t got = ctl_shifts_below_2_15(m), want = twin_shifts_below_2_15(m);
    ++t.checked;
    if (got != want) mismatch(&t, m, 0, got, want);
  }
  report(&t);
}

/* ctl_all_finite on runs of 0..4 floats drawn from the edge patterns (finite, Inf, NaN) */
static void check_all_finite(void) {
  tally_t t = {"ctl_all_finite", 0, 0};
  for (uint16_t i = 0; i < 3000; ++i) {
    float v[4];
    uint32_t picks = next_random();
    for (uint8_t k = 0; k < 4; ++k, picks >>= 8) {
      const uint32_t b = float_edges[(picks & 0xff) % N_FLOAT_EDGES];
      memcpy(&v[k], &b, sizeof b);
    }
    const uint8_t n = (uint8_t)(i % 5);
    const bool got = ctl_all_finite(v, n), want = twin_all_finite(v, n);
    ++t.checked;
    if (got != want) mismatch(&t, i, n, got, want);
  }
  report(&t);
}

/* ctl_torques_q30 on triples of the edge patterns, the clamp's edges (0.25 N·m and the
 * floats either side, both signs) and random floats whose exponents span 2^-33 .. 2^2 */
static void check_torques_q30(void) {
  tally_t t = {"ctl_torques_q30", 0, 0};
  static const uint32_t clamp_edges[] = {0x3e800000UL, 0x3e7fffffUL, 0x3e800001UL, 0xbe800000UL, 0xbe7fffffUL,
                                         0xbe800001UL, 0x7f7fffffUL, 0xff7fffffUL, 0x7f800001UL};
  for (uint16_t i = 0; i < 3000; ++i) {
    float x[3];
    uint32_t picks = next_random();
    for (uint8_t k = 0; k < 3; ++k, picks >>= 8) {
      uint32_t b;
      if (picks & 0x80)
        b = (next_random() & 0x807fffffUL) | ((uint32_t)(94 + (picks & 0x7f) % 35) << 23);
      else if (picks & 0x40)
        b = clamp_edges[(picks & 0x3f) % (sizeof clamp_edges / sizeof clamp_edges[0])];
      else
        b = float_edges[(picks & 0x3f) % N_FLOAT_EDGES];
      memcpy(&x[k], &b, sizeof b);
    }
    int32_t got[3], want[3];
    const bool got_finite = ctl_torques_q30(x, got), want_finite = twin_torques_q30(x, want);
    ++t.checked;
    if (got_finite != want_finite || memcmp(got, want, sizeof got) != 0)
      mismatch(&t, i, got_finite, (uint32_t)got[0] ^ (uint32_t)got[1] ^ (uint32_t)got[2],
               (uint32_t)want[0] ^ (uint32_t)want[1] ^ (uint32_t)want[2]);
  }
  report(&t);
}

/* a whole table: CTL_TABLE_ROWS + 1 rows of up to 5 pairs (12 words), scrambled */
#define S256(k) S16(k), S16(k + 16), S16(k + 32), S16(k + 48), S16(k + 64), S16(k + 80), S16(k + 96), \
                S16(k + 112), S16(k + 128), S16(k + 144), S16(k + 160), S16(k + 176), S16(k + 192),   \
                S16(k + 208), S16(k + 224), S16(k + 240)
static const CTL_ROM int16_t big_table[12 * 256] = {S256(7), S256(263), S256(519), S256(775), S256(1031), S256(1287),
                                                    S256(1543), S256(1799), S256(2055), S256(2311), S256(2567), S256(2823)};
_Static_assert(12 * 256 >= 12 * (CTL_TABLE_ROWS + 1), "the test table is too short");

/* every row boundary of the grid (just below, at, just after), both ends, then random angles */
static int32_t grid_angle(uint16_t i) {
  const int32_t q0 = (int32_t)CTL_TABLE_Q0_STEPS << CTL_TABLE_STEP_SHIFT;
  if (i < 3 * (CTL_TABLE_ROWS + 4)) {
    static const int32_t off[3] = {-1, 0, 1};
    return q0 + ((int32_t)(i / 3) - 2) * (1L << CTL_TABLE_STEP_SHIFT) + off[i % 3];
  }
  return (i & 1) ? (int32_t)next_random() : q0 + (int32_t)(next_random() % (260UL << CTL_TABLE_STEP_SHIFT));
}

static void check_lerp_row_at(void) {
  tally_t t = {"ctl_lerp_row_at", 0, 0};
  for (uint16_t i = 0; i < 3 * (CTL_TABLE_ROWS + 4) + 1500; ++i) {
    const int32_t a = grid_angle(i);
    const uint8_t pairs = (uint8_t)(1 + i % 5);
    int16_t o1[5], o2[5];
    const int32_t t1 = ctl_lerp_row_at(big_table, a, o1, pairs);
    const int32_t t2 = twin_lerp_row_at(big_table, a, o2, pairs);
    ++t.checked;
    if (t1 != t2) mismatch(&t, (uint32_t)a, pairs, (uint32_t)t1, (uint32_t)t2);
    for (uint8_t k = 0; k < pairs; ++k)
      if (o1[k] != o2[k]) mismatch(&t, (uint32_t)a, ((uint32_t)k << 8) | pairs, (uint16_t)o1[k], (uint16_t)o2[k]);
  }
  report(&t);
}

const CTL_ROM int16_t ctl_jr_const[3] = {9437, -20000, 32767}; /* any constants (model.c has the real ones) */

static int16_t random_s16(uint16_t i) { /* the extremes now and then */
  const uint32_t r = next_random();
  return (i & 7) == 0 ? (int16_t)((r & 1) ? 32767 : -32768) : (int16_t)r;
}

static void check_jr_offdiag(void) {
  tally_t t = {"ctl_jr_offdiag", 0, 0};
  for (uint16_t i = 0; i < 3000; ++i) {
    int16_t trig[6];
    ctl_joint_fx_t j[3];
    for (uint8_t k = 0; k < 6; ++k) trig[k] = i < 8 ? (int16_t)((i & 1) ? 32767 : -32768) : random_s16(i + k);
    for (uint8_t k = 0; k < 3; ++k) {
      j[k].e = random_s16(i);
      j[k].alpha = i < 8 ? (int16_t)((i & 2) ? 32767 : -32768) : random_s16(i + 1);
      j[k].beta = i < 8 ? (int16_t)((i & 4) ? 32767 : -32768) : random_s16(i + 2);
      j[k].gamma = random_s16(i + 3);
      j[k].nu = random_s16(i + 4);
      j[k].tau = (int32_t)next_random();
    }
    int16_t got[6] = {0, 0, 0, 0, 0, 0}, want[6] = {0, 0, 0, 0, 0, 0};
    ctl_jr_offdiag(trig, j, got);
    twin_jr_offdiag(trig, j, want);
    ++t.checked;
    for (uint8_t k = 0; k < 6; ++k)
      if (got[k] != want[k]) mismatch(&t, i, k, (uint16_t)got[k], (uint16_t)want[k]);
  }
  report(&t);
}

/* any constants, the extremes among them (model.c has the real ones) */
const CTL_ROM uint16_t ctl_force_const[10] = {52133, 65535, 40961, 32767, 0x8000, 9000, 30001, 65535, 1, 47000};

/* target angles: both sides of the +-pi clamp (2^25), zero, the int32 extremes, random */
static int32_t force_angle(uint16_t i, uint8_t k) {
  static const int32_t edge[] = {0, 1, -1, 1L << 25, (1L << 25) + 1, (1L << 25) - 1, -(1L << 25), -(1L << 25) - 1,
                                 -(1L << 25) + 1, INT32_MAX, INT32_MIN, 0x01ffff00L, -0x01ffff00L};
  const uint32_t r = next_random();
  if (i < 64 || (r & 3) == 0) return edge[(uint16_t)(r >> 8) % (sizeof edge / sizeof edge[0])];
  return (k & 1) ? (int32_t)r : (int32_t)(r % (5UL << 24)) - (int32_t)(5UL << 23); /* half within +-1.25 pi */
}

static void check_forces_pressures(void) {
  tally_t t = {"ctl_forces_pressures", 0, 0};
  for (uint16_t i = 0; i < 2500; ++i) {
    int16_t trig[6];
    ctl_model_fx_terms_t m;
    int32_t x[3], ff[3], p1[3], p2[3];
    for (uint8_t k = 0; k < 6; ++k) {
      trig[k] = i < 8 ? (int16_t)((i & 1) ? 32767 : -32768) : random_s16(i + k);
      m.jr[k] = i < 8 ? (int16_t)((i & 2) ? 32767 : -32768) : random_s16(i + k + 1);
    }
    for (uint8_t k = 0; k < 3; ++k) {
      x[k] = force_angle(i, (uint8_t)(i + k));
      ff[k] = (int32_t)next_random();
      m.j[k].e = i < 8 ? (int16_t)((i & 2) ? 32767 : -32768) : random_s16(i + k + 2);
      m.j[k].alpha = m.j[k].beta = m.j[k].gamma = m.j[k].nu = (int16_t)next_random(); /* not read */
      m.j[k].tau = i < 8 ? ((i & 4) ? INT32_MAX : INT32_MIN) : (int32_t)next_random();
      p1[k] = p2[k] = (int32_t)next_random(); /* output only */
    }
    const int32_t *f = (i & 3) == 3 ? 0 : ff; /* none now and then */
    ctl_forces_pressures(trig, &m, x, f, p1);
    twin_forces_pressures(trig, &m, x, f, p2);
    ++t.checked;
    for (uint8_t k = 0; k < 3; ++k)
      if (p1[k] != p2[k]) mismatch(&t, i, k, (uint32_t)p1[k], (uint32_t)p2[k]);
  }
  report(&t);
}

/* the integral: errors around the +-32767 clamp of e / 2^8, shifts around +-the limit (and any
 * int32), gains 0, 1, 65535 and random, sat -1 / 0 / +1 and any byte; state and outputs compared */
static int32_t integral_angle(uint8_t kind) {
  const int32_t lim = CTL_INTEGRAL_LIMIT_ANGLE;
  static const int32_t edge[] = {0, 1, -1, 127, 128, -128, -129, 0x7fff7fL, 0x7fff80L, 0x7fff7fL - 256, -0x7fff80L,
                                 -0x7fff81L, -0x7fff81L + 256, INT32_MAX, INT32_MIN, CTL_INTEGRAL_LIMIT_ANGLE,
                                 -CTL_INTEGRAL_LIMIT_ANGLE, CTL_INTEGRAL_LIMIT_ANGLE + 1, -CTL_INTEGRAL_LIMIT_ANGLE - 1};
  const uint32_t r = next_random();
  if (kind == 0) return edge[(uint16_t)(r >> 8) % (sizeof edge / sizeof edge[0])];
  if (kind == 1) return (int32_t)(r % (uint32_t)(2 * lim + 1)) - lim; /* a shift inside the clamp */
  return (int32_t)r;
}

static void check_integral_step(void) {
  tally_t t = {"ctl_integral_step", 0, 0};
  static const uint16_t gains[] = {0, 1, 655, 0x8000, 65535};
  for (uint16_t i = 0; i < 3000; ++i) {
    ctl_integral_t a, b;
    ctl_angle_t q[3], now[3], next[3], out1[3], out2[3];
    const uint32_t r = next_random();
    const uint16_t gain = (r & 1) ? gains[(r >> 1) % 5] : (uint16_t)(r >> 8);
    for (uint8_t k = 0; k < 3; ++k) {
      const uint8_t kind = (uint8_t)((r >> (4 + 2 * k)) % 3);
      q[k] = integral_angle(2);
      now[k] = (kind == 2) ? integral_angle(2) : (int32_t)((uint32_t)q[k] + (uint32_t)integral_angle(0) * (kind ? 256u : 1u));
      next[k] = integral_angle(2);
      a.shift[k] = integral_angle(kind);
      const uint8_t s = (uint8_t)(next_random() >> 5);
      a.sat[k] = (int8_t)(s < 200 ? (int8_t)(s % 3) - 1 : (int8_t)s);
    }
    b = a;
    ctl_integral_step(&a, gain, q, now, next, out1);
    twin_integral_step(&b, gain, q, now, next, out2);
    ++t.checked;
    for (uint8_t k = 0; k < 3; ++k) {
      if (out1[k] != out2[k]) mismatch(&t, i, k, (uint32_t)out1[k], (uint32_t)out2[k]);
      if (a.shift[k] != b.shift[k]) mismatch(&t, i, k | 0x10, (uint32_t)a.shift[k], (uint32_t)b.shift[k]);
    }
  }
  report(&t);
}

/* a pressure for the loop: the int32 extremes, 0 and the limit with their neighbours, small
 * and random values */
static int32_t loop_pressure(int32_t p_max) {
  static const int32_t edge[] = {0, 1, -1, INT32_MAX, INT32_MIN, INT32_MIN + 1, INT32_MAX - 1, 0x40000000L, -0x40000000L};
  const uint32_t r = next_random();
  switch (r & 7) {
    case 0: return edge[(uint16_t)(r >> 8) % (sizeof edge / sizeof edge[0])];
    case 1: return p_max + (int32_t)((r >> 8) % 5) - 2; /* both sides of the limit (wraps at the extremes) */
    case 2: return (int32_t)(r >> 12) - (int32_t)(1UL << 19); /* within +-2^19: small errors */
    case 3: return (int32_t)(r % (52UL << 19)); /* 0 .. ~52 kPa, the working range */
    default: return (int32_t)next_random();
  }
}

/* the pressure loop: every demand_frac 0..30, gains 0, 1, 65535, powers of two and random,
 * limits 0, 300 kPa, INT32_MAX, negative and random; commands, demands and every flag compared */
#define N_POWERS (31 * 24)
static void check_pressure_loop(void) {
  tally_t t = {"ctl_pressure_loop_q9", 0, 0};
  static const uint16_t gains[] = {0, 1, 65535, 0x8000};
  static const int32_t limits[] = {0, 1, INT32_MAX, -1, 300000L << 9 /* 300 kPa */};
  for (uint16_t i = 0; i < N_POWERS + 4000; ++i) {
    const uint32_t r = next_random();
    ctl_loop_gains_t g;
    g.demand_frac = (uint8_t)(i % (CTL_DEMAND_FRAC_MAX + 1));
    g.gain_m = (r & 1) ? gains[(r >> 1) & 3] : (uint16_t)(r >> 8);
    g.p_cmd_max_q9 = (r & 0x30) ? limits[(r >> 24) % 5] : (int32_t)next_random();
    int32_t law[3], meas[3];
    for (uint8_t k = 0; k < 3; ++k) {
      law[k] = loop_pressure(g.p_cmd_max_q9);
      meas[k] = (next_random() & 3) == 0 ? law[k] + (int32_t)(next_random() % 9) - 4 : loop_pressure(g.p_cmd_max_q9);
    }
    if (i < N_POWERS) { /* products that are powers of two (d = -+2^n: carries through whole bytes) */
      g.gain_m = (uint16_t)(1u << (i % 16));
      g.p_cmd_max_q9 = INT32_MAX;
      for (uint8_t k = 0; k < 3; ++k) {
        const int32_t p = (int32_t)(1UL << (8 + (i / 7 + 5 * k) % 24));
        law[k] = k == 2 ? p : 0;
        meas[k] = k == 0 ? p : (k == 1 ? -p : 0);
      }
    }
    ctrl_output_t a, b;
    memset(&a, 0x5a, sizeof a); /* outputs only, but the flags keep their other bits */
    a.flags = (uint8_t)(r >> 16) & (uint8_t)~CTRL_FLAG_CLAMPED;
    b = a;
    ctl_pressure_loop_q9(&g, law, meas, &a);
    twin_pressure_loop_q9(&g, law, meas, &b);
    ++t.checked;
    for (uint8_t k = 0; k < 3; ++k) {
      if (a.p_cmd_q9[k] != b.p_cmd_q9[k]) mismatch(&t, i, k, (uint32_t)a.p_cmd_q9[k], (uint32_t)b.p_cmd_q9[k]);
      if (a.valve_demand_q15[k] != b.valve_demand_q15[k])
        mismatch(&t, i, k | 0x10, (uint16_t)a.valve_demand_q15[k], (uint16_t)b.valve_demand_q15[k]);
    }
    if (a.flags != b.flags) mismatch(&t, i, 0x20, a.flags, b.flags);
  }
  report(&t);
}

/* dot products of n = 0..4 terms: every edge value in every slot (the int16 extremes, whose
 * products and sums wrap), then random arrays */
static void check_dot(void) {
  tally_t t = {"ctl_dot_s16", 0, 0};
  for (uint16_t i = 0; i < N_CASES; ++i) {
    int16_t a[4], b[4];
    for (uint8_t j = 0; j < 4; ++j) {
      a[j] = (int16_t)operand((uint16_t)(i + j * 7u), 0);
      b[j] = (int16_t)operand((uint16_t)(i + j * 13u), 1);
    }
    const uint8_t n = (uint8_t)(i % 5);
    const uint32_t got = (uint32_t)ctl_dot_s16(a, b, n), want = (uint32_t)twin_dot_s16(a, b, n);
    ++t.checked;
    if (got != want) mismatch(&t, ((uint32_t)(uint16_t)a[0] << 16) | (uint16_t)b[0], n, got, want);
  }
  report(&t);
}

/* the two kernels of ctl_pressures_fx under one save: the joints' terms and the trig with the
 * extremes of check_jr_offdiag, targets as check_forces_pressures; the pressures and the whole
 * terms struct (jr[1], [2], [4] written, the rest untouched) compared */
static void check_jr_forces_pressures(void) {
  tally_t t = {"ctl_jr_forces_pressures", 0, 0};
  for (uint16_t i = 0; i < 2000; ++i) {
    int16_t trig[6];
    ctl_model_fx_terms_t a, b;
    int32_t x[3], ff[3], p1[3], p2[3];
    for (uint8_t k = 0; k < 6; ++k) {
      trig[k] = i < 8 ? (int16_t)((i & 1) ? 32767 : -32768) : random_s16(i + k);
      a.jr[k] = random_s16(i + k + 1); /* outputs (jr[0], [3], [5]: untouched) */
    }
    for (uint8_t k = 0; k < 3; ++k) {
      x[k] = force_angle(i, (uint8_t)(i + k));
      ff[k] = (int32_t)next_random();
      a.j[k].e = i < 8 ? (int16_t)((i & 2) ? 32767 : -32768) : random_s16(i + k + 2);
      a.j[k].alpha = i < 8 ? (int16_t)((i & 2) ? 32767 : -32768) : random_s16(i + 1);
      a.j[k].beta = i < 8 ? (int16_t)((i & 4) ? 32767 : -32768) : random_s16(i + 2);
      a.j[k].gamma = random_s16(i + 3);
      a.j[k].nu = random_s16(i + 4);
      a.j[k].tau = i < 8 ? ((i & 4) ? INT32_MAX : INT32_MIN) : (int32_t)next_random();
      p1[k] = p2[k] = (int32_t)next_random(); /* output only */
    }
    b = a;
    const int32_t *f = (i & 3) == 3 ? 0 : ff; /* none now and then */
    ctl_jr_forces_pressures(trig, &a, x, f, p1);
    twin_jr_forces_pressures(trig, &b, x, f, p2);
    ++t.checked;
    for (uint8_t k = 0; k < 3; ++k)
      if (p1[k] != p2[k]) mismatch(&t, i, k, (uint32_t)p1[k], (uint32_t)p2[k]);
    for (uint8_t k = 0; k < 6; ++k)
      if (a.jr[k] != b.jr[k]) mismatch(&t, i, 0x10 | k, (uint16_t)a.jr[k], (uint16_t)b.jr[k]);
    if (memcmp(a.j, b.j, sizeof a.j) != 0) mismatch(&t, i, 0x20, 0, 0);
  }
  report(&t);
}

/* an FK term whose top half (the part the solve reads) is v, the low half random */
static int32_t paper_term(int16_t v) { return (int32_t)(((uint32_t)(uint16_t)v << 16) | (next_random() & 0xffffu)); }

/* a top half: any int16, the int16 extremes and their neighbours, or the finger's (|v| < 2^13) */
static int16_t paper_top(uint8_t kind) {
  static const int16_t edge[] = {0, 1, -1, 32767, -32768, -32767, 0x1fff, -0x2000};
  const uint32_t r = next_random();
  if (kind == 0) return (int16_t)r;
  if (kind == 1) return edge[(uint16_t)(r >> 8) % (sizeof edge / sizeof edge[0])];
  return (int16_t)((int16_t)r >> 3);
}

/* a residual component w - y: 0, the step's (below 2^12 .. 2^24), any int32, or the int32 extremes */
static int32_t paper_residual(uint8_t kind) {
  const uint32_t r = next_random();
  switch (kind & 3) {
    case 0: return (int32_t)(r & 1) - (int32_t)((r >> 1) & 1);
    case 1: return (int32_t)r >> (8 + (uint8_t)((r >> 3) % 20u)); /* |v| < 2^4 .. 2^23 */
    case 2: return (int32_t)r;
    default: return (r & 1) ? INT32_MAX : INT32_MIN;
  }
}

/* the last link's angle residual r3: around the clamp of r3 / 2^8 at +-32767 (the int16 ends
 * times 2^8 and their neighbours), small, or any */
static int32_t paper_r3(void) {
  static const int32_t edge[] = {32767L * 256, 32768L * 256, -32767L * 256, -32768L * 256, -32769L * 256};
  const uint32_t r = next_random();
  if (r & 1) return edge[(uint16_t)(r >> 8) % 5u] + (int32_t)((r >> 4) & 0x1ff) - 256;
  return (r & 2) ? (int32_t)r : (int32_t)r >> 12;
}

/* ctl_paper_target's band hook (control/kinematics.c in the firmware) as a double: it records the
 * |det| it is given and answers as the case sets it, damped below paper_edge with the case's
 * reciprocal (any rec, e and flag byte) */
static uint32_t paper_edge, paper_seen_ad;
static ctl_paper_rec_t paper_damped;
ctl_paper_rec_t ctl_paper_band(uint32_t ad) {
  paper_seen_ad = ad;
  if (ad >= paper_edge) {
    const ctl_paper_rec_t outside = {0, 0, 0};
    return outside;
  }
  return paper_damped;
}

/* runs both on one case: returns, x (filled with a pattern first) and the |det| each passed */
static void paper_case(tally_t *t, uint16_t i, const ctl_angle_t q[3], const ctl_fk_terms_t *ft,
                       const ctl_pose_fx_t *y, const ctl_pose_fx_t *w) {
  ctl_angle_t x1[3], x2[3];
  memset(x1, 0xa5, sizeof x1);
  memset(x2, 0xa5, sizeof x2);
  paper_seen_ad = 0x5a5a5a5aUL;
  const uint8_t g = ctl_paper_target(q, ft, y, w, x1);
  const uint32_t ad = paper_seen_ad;
  paper_seen_ad = 0x5a5a5a5aUL;
  const uint8_t h = twin_paper_target(q, ft, y, w, x2);
  ++t->checked;
  if (g != h) mismatch(t, i, 0x10, g, h);
  if (ad != paper_seen_ad) mismatch(t, i, 0x11, ad, paper_seen_ad);
  for (uint8_t k = 0; k < 3; ++k)
    if (x1[k] != x2[k]) mismatch(t, i, k, (uint32_t)x1[k], (uint32_t)x2[k]);
}

/* the paper law's wrist solve: random FK terms (any, the extremes, the finger's), det on both
 * sides of the band's edge (both signs: det = A B + rem built to edge + [-2, 2]), the edge the
 * firmware's own, 0, 2^32 - 1 or random, the damped reciprocal with e in [0, 17] or any byte;
 * residuals from 0 to the int32 extremes (the normalising shift, saturated left shifts), r3
 * around its clamp; then left shifts landing on +-2^31 exactly, and x = q in place */
#define PAPER_DET_EPS ((uint32_t)(0.02 * 4.0 * EXO_FINGER_LINK_HALF_LENGTH_M_0 * EXO_FINGER_LINK_HALF_LENGTH_M_1 * 4294967296.0))
static void check_paper_target(void) {
  tally_t t = {"ctl_paper_target", 0, 0};
  for (uint16_t i = 0; i < 4000; ++i) {
    const uint32_t r = next_random();
    const uint8_t kind = (uint8_t)(r & 3);
    paper_edge = PAPER_DET_EPS;
    if ((r >> 2) % 8u == 0) paper_edge = (r & 0x20) ? 0 : 0xffffffffUL;
    else if ((r >> 2) % 8u == 1) paper_edge = next_random() >> (uint8_t)(next_random() % 24u);
    const uint32_t b = next_random();
    paper_damped.rec = (uint16_t)b;
    paper_damped.e = (b & 0x30000UL) ? (int8_t)((b >> 18) % 18u) : (int8_t)(b >> 24);
    paper_damped.damped = (b & 0x40000UL) ? (uint8_t)((b >> 19) | 1u) : 1u;
    int16_t c1 = paper_top(kind), s1 = paper_top(kind), c12 = paper_top(kind), s12 = paper_top(kind);
    if (kind == 3) { /* det = c1 s12 - s1 c12 at the edge + [-2, 2], either sign */
      const int32_t want = (int32_t)(paper_edge >= (1UL << 26) ? PAPER_DET_EPS : paper_edge) + (int32_t)((r >> 8) % 5u) - 2;
      c1 = (int16_t)(4096 + (next_random() % 28672u)); /* want / c1 < 2^14, the rest below c1 */
      s12 = (int16_t)(want / c1);
      s1 = 1;
      c12 = (int16_t)-(want - (int32_t)c1 * s12);
      if (r & 0x40) s12 = (int16_t)-s12, c12 = (int16_t)-c12;
    }
    ctl_fk_terms_t ft;
    ft.c1 = paper_term(c1);
    ft.s1 = paper_term(s1);
    ft.c12 = paper_term(c12);
    ft.s12 = paper_term(s12);
    ft.c123 = paper_term(paper_top(kind == 3 ? 2 : kind));
    ft.s123 = paper_term(paper_top(kind == 3 ? 2 : kind));
    ft.a12 = (int32_t)next_random();
    ft.a123 = (int32_t)next_random();
    ctl_pose_fx_t y, w;
    y.x = (int32_t)next_random();
    y.y = (int32_t)next_random();
    y.th = (int32_t)next_random();
    const uint8_t rk = (uint8_t)(r >> 12);
    w.x = (int32_t)((uint32_t)y.x + (uint32_t)paper_residual(rk));
    w.y = (int32_t)((uint32_t)y.y + (uint32_t)paper_residual((uint8_t)(rk >> 2)));
    w.th = (int32_t)((uint32_t)y.th + (uint32_t)paper_r3());
    ctl_angle_t q[3];
    for (uint8_t k = 0; k < 3; ++k) q[k] = (int32_t)next_random();
    paper_case(&t, i, q, &ft, &y, &w);
  }
  /* left shifts that land on +-2^31 exactly (saturated to +-INT32_MAX) and next to it: x16 =
   * +-2^14 (sh = 0), c12 = 2^j + {-1, 0, 1}, the damped rec = 2^15 give a = +-2^(13 + j) 2^n
   * with n = -6 - e for an e < 0 */
  paper_edge = 0xffffffffUL;
  for (uint16_t i = 0; i < 90; ++i) {
    const uint8_t nl = (uint8_t)(4 + i / 6);
    ctl_fk_terms_t ft = {0, 0, 0, 0, 0, 0, 0, 0};
    ft.c12 = paper_term((int16_t)((1 << (18 - nl)) + (int16_t)(i % 3) - 1));
    ft.c1 = paper_term(paper_top(2));
    ft.s1 = paper_term(paper_top(2));
    ft.c123 = ft.s123 = 0x1234; /* top halves 0: no last-link term */
    ctl_pose_fx_t y = {(int32_t)next_random(), (int32_t)next_random(), (int32_t)next_random()}, w = y;
    w.x += (i & 1) ? 16384 : -16384;
    paper_damped.rec = 0x8000u;
    paper_damped.e = (int8_t)(-6 - (int8_t)nl);
    paper_damped.damped = 1;
    const ctl_angle_t q[3] = {0, 0, 0};
    paper_case(&t, i, q, &ft, &y, &w);
  }
  /* x = q: the same result in place */
  paper_edge = 0;
  for (uint16_t i = 0; i < 200; ++i) {
    ctl_fk_terms_t ft;
    ft.c1 = paper_term(paper_top(2));
    ft.s1 = paper_term(paper_top(2));
    ft.c12 = paper_term(paper_top(2));
    ft.s12 = paper_term(paper_top(2));
    ft.c123 = paper_term(paper_top(2));
    ft.s123 = paper_term(paper_top(2));
    ft.a12 = ft.a123 = 0;
    ctl_pose_fx_t y = {(int32_t)next_random(), (int32_t)next_random(), (int32_t)next_random()}, w = y;
    w.x += paper_residual(1);
    w.y += paper_residual(1);
    w.th += paper_residual(1);
    ctl_angle_t q[3], x2[3];
    for (uint8_t k = 0; k < 3; ++k) q[k] = (int32_t)next_random();
    const uint8_t h = twin_paper_target(q, &ft, &y, &w, x2);
    const uint8_t g = ctl_paper_target(q, &ft, &y, &w, q);
    ++t.checked;
    if (g != h) mismatch(&t, i, 0x30, g, h);
    for (uint8_t k = 0; k < 3; ++k)
      if (q[k] != x2[k]) mismatch(&t, i, 0x20 | k, (uint32_t)q[k], (uint32_t)x2[k]);
  }
  report(&t);
}

/* the FK pose's sums: every edge value in every term (the sums wrap), then random terms */
static void check_fk_pose(void) {
  tally_t t = {"ctl_fk_pose", 0, 0};
  for (uint16_t i = 0; i < N_CASES; ++i) {
    ctl_fk_terms_t ft;
    int32_t *v = (int32_t *)(void *)&ft;
    for (uint8_t j = 0; j < 8; ++j) v[j] = (int32_t)operand((uint16_t)(i + j * 7u), (uint8_t)(j & 1));
    ctl_pose_fx_t a, b;
    memset(&a, 0x5a, sizeof a);
    b = a;
    ctl_fk_pose(&ft, &a);
    twin_fk_pose(&ft, &b);
    ++t.checked;
    if (a.x != b.x) mismatch(&t, i, 0, (uint32_t)a.x, (uint32_t)b.x);
    if (a.y != b.y) mismatch(&t, i, 1, (uint32_t)a.y, (uint32_t)b.y);
    if (a.th != b.th) mismatch(&t, i, 2, (uint32_t)a.th, (uint32_t)b.th);
  }
  report(&t);
}

/* ctl_config_fx: the angles copied and the three sin/cos pairs (q2, q3 and their wrapped sum)
 * over every edge pair (the int32 extremes, quadrant ends) and random angles */
static void check_config_fx(void) {
  tally_t t = {"ctl_config_fx", 0, 0};
  for (uint16_t i = 0; i < N_CASES; ++i) {
    ctl_angle_t a[3];
    a[0] = (int32_t)next_random();
    a[1] = (int32_t)operand(i, 0);
    a[2] = (int32_t)operand(i, 1);
    if (i & 1) a[2] = (int32_t)((uint32_t)a[2] << 16); /* quadrant and sample boundaries */
    ctl_config_fx_t x, y;
    memset(&x, 0x5a, sizeof x);
    y = x;
    ctl_config_fx(a, &x);
    twin_config_fx(a, &y);
    ++t.checked;
    if (memcmp(&x, &y, sizeof x) != 0) mismatch(&t, (uint32_t)a[1], (uint32_t)a[2], (uint16_t)x.s23, (uint16_t)y.s23);
  }
  report(&t);
}

/* ctl_wanted_pose: every edge pair as y and now (the differences wrap), keeps 0, 1, 2^15,
 * 65535 and random, random next; and w = y in place */
static void check_wanted_pose(void) {
  tally_t t = {"ctl_wanted_pose", 0, 0};
  static const uint16_t keeps[] = {0, 1, 0x8000, 65535};
  for (uint16_t i = 0; i < N_CASES; ++i) {
    ctl_pose_fx_t y, now, next, a, b;
    int32_t *py = (int32_t *)(void *)&y, *pnow = (int32_t *)(void *)&now, *pn = (int32_t *)(void *)&next;
    uint16_t keep[3];
    for (uint8_t k = 0; k < 3; ++k) {
      py[k] = (int32_t)operand((uint16_t)(i + 5u * k), 0);
      pnow[k] = (int32_t)operand((uint16_t)(i + 5u * k), 1);
      pn[k] = (int32_t)next_random();
      const uint32_t r = next_random();
      keep[k] = (r & 1) ? keeps[(r >> 1) & 3] : (uint16_t)(r >> 8);
    }
    memset(&a, 0x5a, sizeof a);
    b = a;
    if (i & 1) {
      ctl_wanted_pose(&y, &now, &next, keep, &a);
      twin_wanted_pose(&y, &now, &next, keep, &b);
    } else { /* in place: w = y */
      a = y;
      b = y;
      ctl_wanted_pose(&a, &now, &next, keep, &a);
      twin_wanted_pose(&b, &now, &next, keep, &b);
    }
    ++t.checked;
    if (memcmp(&a, &b, sizeof a) != 0) mismatch(&t, (uint32_t)py[0], (uint32_t)pnow[0], (uint32_t)a.x, (uint32_t)b.x);
  }
  report(&t);
}

/* The second-order start (kinematics.h) with the real constants (kinematics.c's ctl_so_const):
 * knots over the workspace with their FK terms, or link terms made up for a det at det_min - 1,
 * det_min, det_min + 1 or far above it; offsets d = q - now and l = knot - now small, at the
 * 2^20 range limit (+-2^20, one below), with running sums at +-4096 (one inside, one outside),
 * large enough for sum |K_i| W_i near and beyond 2^16, and random; keep 0, 65535 and random.
 * The return value always, x when it accepts; the accepted cases counted per kind. */
#define SO_KINDS 8
static const int32_t so_edge[] = {(1L << 20) - 1, 1L << 20, -(1L << 20), -(1L << 20) - 1, 0, 1, -1, 255, -256};
static int32_t so_angle(double lo, double hi) { /* rad, uniform, as a table angle */
  const double r = lo + (hi - lo) * (double)(next_random() >> 8) / 16777216.0;
  return (int32_t)(r * (33554432.0 / 3.14159265358979323846));
}
/* an offset whose running sum (>> 8) lands at s: s 2^8 plus a low byte, spread over the joints */
static void so_sum_at(int32_t v[3], int16_t s) {
  const int32_t lo = (int32_t)(next_random() & 0xff);
  v[0] = (int32_t)s * 256 + lo;
  v[1] = (int32_t)(next_random() % 512) - 256 - lo; /* (v0 + v1) >> 8 stays s or s - 1 */
  v[2] = 0;
}
static void so_link_terms(ctl_fk_terms_t *t, int32_t det) {
  /* c1 s12 - s1 c12 = det with c1 = 2000, s1 = 1: c12 = 2000 s12 - det, any low halves */
  const int16_t c1 = 2000, s1 = 1, s12 = (int16_t)((det + 1999) / 2000), c12 = (int16_t)(2000L * s12 - det);
  const int16_t top[6] = {c1, s1, c12, s12, (int16_t)next_random(), (int16_t)next_random()};
  int32_t *tv = (int32_t *)(void *)t;
  for (uint8_t k = 0; k < 6; ++k) tv[k] = (int32_t)(((uint32_t)(uint16_t)top[k] << 16) | (uint16_t)next_random());
}

static void check_second_order(void) {
  tally_t t = {"ctl_ik_second_order", 0, 0};
  uint16_t accepted[SO_KINDS] = {0};
  const int32_t det_min = ctl_so_const.det_min;
  for (uint16_t i = 0; i < 4000; ++i) {
    const uint8_t kind = (uint8_t)(i % SO_KINDS);
    ctl_angle_t knot[3], now[3], q[3], x1[3], x2[3];
    int32_t d[3], l[3];
    ctl_fk_terms_t ft;
    uint16_t keep = (uint16_t)next_random();
    if ((next_random() & 3) == 0) keep = (next_random() & 1) ? 65535u : 0u;
    knot[0] = so_angle(-0.35, 1.55);
    knot[1] = so_angle(-0.1, 2.5);
    knot[2] = so_angle(-0.35, 1.55);
    for (uint8_t k = 0; k < 3; ++k) { /* small: to 0.035 rad, 0.04 rad */
      d[k] = (int32_t)(next_random() % 747650UL) - 373825L;
      l[k] = (int32_t)(next_random() % 854460UL) - 427230L;
    }
    switch (kind) {
      case 1: /* one offset at the 2^20 range limit */
        (next_random() & 1 ? d : l)[next_random() % 3] = so_edge[next_random() % 4];
        break;
      case 2: { /* a running sum at +-4096 */
        static const int16_t at[] = {4095, 4096, -4096, -4097};
        so_sum_at(next_random() & 1 ? d : l, at[next_random() % 4]);
        break;
      }
      case 3: /* the sum of |K_i| W_i near 2^16: d (A, -A, A), keep near 1 */
        d[0] = d[2] = (int32_t)(next_random() % (1UL << 20));
        d[1] = -d[0];
        l[0] = l[1] = l[2] = 0;
        keep = (uint16_t)(65535u - (next_random() & 0x3ff));
        break;
      case 4: /* anything */
        for (uint8_t k = 0; k < 3; ++k) {
          d[k] = (next_random() & 1) ? (int32_t)next_random() : so_edge[next_random() % 9];
          l[k] = (next_random() & 1) ? (int32_t)next_random() : so_edge[next_random() % 9];
        }
        break;
      case 5: /* larger tracking errors, to 0.1 rad: the bound decides */
        for (uint8_t k = 0; k < 3; ++k) d[k] = (int32_t)(next_random() % (2UL << 20)) - (1L << 20);
        break;
      default:
        break;
    }
    for (uint8_t k = 0; k < 3; ++k) {
      now[k] = (int32_t)((uint32_t)knot[k] - (uint32_t)l[k]);
      q[k] = (int32_t)((uint32_t)now[k] + (uint32_t)d[k]);
    }
    ctl_fk_terms(knot, &ft);
    if (kind == 6 || kind == 3) { /* made-up link terms: det at its limit, or far above it (det / 2^9
                                   * beyond 16 bits: any 1/det, E beyond 2^16 with the bound far from it) */
      static const int32_t dd[] = {-1, 0, 1, 1000000000L};
      const uint8_t c = (uint8_t)(next_random() % 6);
      so_link_terms(&ft, c < 4 ? (int32_t)((uint32_t)det_min + (uint32_t)dd[c])
                               : (int32_t)((1UL << 25) + (next_random() % (1UL << 29))));
    } else if (kind == 7) { /* any link terms */
      int32_t *tv = (int32_t *)(void *)&ft;
      for (uint8_t k = 0; k < 6; ++k) tv[k] = (int32_t)next_random();
    }
    for (uint8_t k = 0; k < 3; ++k) x1[k] = x2[k] = (int32_t)next_random();
    const uint8_t r1 = ctl_ik_second_order(knot, &ft, now, q, keep, x1);
    const uint8_t r2 = twin_ik_second_order(knot, &ft, now, q, keep, x2);
    ++t.checked;
    if (r1 != r2) mismatch(&t, i, 0xff, r1, r2);
    if (r1 == 0 && r2 == 0) {
      ++accepted[kind];
      for (uint8_t k = 0; k < 3; ++k)
        if (x1[k] != x2[k]) mismatch(&t, i, k, (uint32_t)x1[k], (uint32_t)x2[k]);
    }
  }
  /* at the limit of E and the bound: with one set of offsets and made-up link terms, the det at
   * which the twin goes from declining to accepting (bisected between det_min and 2^30), then
   * both at that det and its neighbours */
  uint16_t limits = 0;
  for (uint16_t i = 0; i < 1200; ++i) {
    ctl_angle_t knot[3], now[3], q[3], x1[3], x2[3];
    ctl_fk_terms_t ft;
    const uint16_t keep = (uint16_t)next_random();
    static const uint32_t spans[] = {100000UL, 300000UL, 600000UL, 1200000UL}; /* offsets to 0.005 .. 0.056 rad */
    const uint32_t span = spans[i & 3];
    for (uint8_t k = 0; k < 3; ++k) {
      knot[k] = (int32_t)next_random();
      now[k] = (int32_t)((uint32_t)knot[k] - (next_random() % span) + span / 2);
      q[k] = (int32_t)((uint32_t)now[k] + (next_random() % span) - span / 2);
    }
    if ((i & 7) == 7) { /* |D| + |L| up to 8190 (max m's square into its top bytes' carries) */
      const int32_t dl = (int32_t)((2900UL + next_random() % 1195UL) << 8), ll = (int32_t)((2900UL + next_random() % 1195UL) << 8);
      now[0] = (int32_t)((uint32_t)knot[0] - (uint32_t)(next_random() & 1 ? ll : -ll));
      q[0] = (int32_t)((uint32_t)now[0] + (uint32_t)(next_random() & 1 ? dl : -dl));
    }
    const uint32_t seed = next_random();
    int32_t lo = det_min, hi = 1L << 30;
    rng = seed;
    so_link_terms(&ft, lo);
    const uint8_t at_lo = twin_ik_second_order(knot, &ft, now, q, keep, x2);
    rng = seed;
    so_link_terms(&ft, hi);
    if (!at_lo || twin_ik_second_order(knot, &ft, now, q, keep, x2)) continue;
    while (hi - lo > 1) { /* declines at lo, accepts at hi */
      const int32_t mid = lo + (hi - lo) / 2;
      rng = seed;
      so_link_terms(&ft, mid);
      if (twin_ik_second_order(knot, &ft, now, q, keep, x2)) lo = mid;
      else hi = mid;
    }
    ++limits;
    for (int8_t k = -2; k <= 1; ++k) {
      rng = seed;
      so_link_terms(&ft, hi + k);
      const uint8_t r1 = ctl_ik_second_order(knot, &ft, now, q, keep, x1);
      const uint8_t r2 = twin_ik_second_order(knot, &ft, now, q, keep, x2);
      ++t.checked;
      if (r1 != r2) mismatch(&t, i, 0x80 | (uint8_t)(k + 2), r1, r2);
      if (r1 == 0 && r2 == 0)
        for (uint8_t j = 0; j < 3; ++j)
          if (x1[j] != x2[j]) mismatch(&t, i, 0x40 | j, (uint32_t)x1[j], (uint32_t)x2[j]);
    }
  }
  printf("kernels %s %u %u accepted by kind", t.name, t.checked, t.bad);
  for (uint8_t k = 0; k < SO_KINDS; ++k) printf(" %u", accepted[k]);
  printf(", %u limits of the bound\n", limits);
}

/* ctl_pressures_fx calls the table look-ups: here a fixture that both it and its twin call,
 * terms from the angles' bits (the int16 / int32 extremes for some angles) */
void ctl_all_joint_terms_fx(const ctl_angle_t a[3], ctl_joint_fx_t t[3]) {
  for (uint8_t k = 0; k < 3; ++k) {
    uint32_t h = (uint32_t)a[k] * 2654435761UL + k;
    int16_t *f = &t[k].e;
    for (uint8_t i = 0; i < 5; ++i) {
      h ^= h << 13;
      h ^= h >> 17;
      h ^= h << 5;
      f[i] = (a[k] & 0x300) == 0 ? (int16_t)((h & 1) ? 32767 : -32768) : (int16_t)(h >> 8);
    }
    t[k].tau = (a[k] & 0xc00) == 0 ? ((h & 2) ? INT32_MAX : INT32_MIN) : (int32_t)(h * 2246822519UL);
  }
}

/* the whole pressure block: configurations with the trig extremes, targets as
 * check_forces_pressures, tau_ff absent every fourth; the pressures compared */
static void check_pressures_fx(void) {
  tally_t t = {"ctl_pressures_fx", 0, 0};
  for (uint16_t i = 0; i < 2000; ++i) {
    ctl_config_fx_t k;
    int32_t x[3], ff[3], p1[3], p2[3];
    int16_t tr[6];
    for (uint8_t j = 0; j < 6; ++j) tr[j] = i < 8 ? (int16_t)((i & 1) ? 32767 : -32768) : random_s16(i + j);
    k.s2 = tr[0];
    k.c2 = tr[1];
    k.s3 = tr[2];
    k.c3 = tr[3];
    k.s23 = tr[4];
    k.c23 = tr[5];
    for (uint8_t j = 0; j < 3; ++j) {
      k.a[j] = (int32_t)next_random();
      x[j] = force_angle(i, (uint8_t)(i + j));
      ff[j] = (int32_t)next_random();
      p1[j] = p2[j] = (int32_t)next_random(); /* output only */
    }
    const int32_t *f = (i & 3) == 3 ? 0 : ff;
    ctl_pressures_fx(&k, x, f, p1);
    twin_pressures_fx(&k, x, f, p2);
    ++t.checked;
    for (uint8_t j = 0; j < 3; ++j)
      if (p1[j] != p2[j]) mismatch(&t, i, j, (uint32_t)p1[j], (uint32_t)p2[j]);
  }
  report(&t);
}

int main(void) {
  bench_io_start();
  CHECK_PRODUCT(ctl_mul_s16_s16, twin_mul_s16_s16, int16_t, int16_t);
  CHECK_PRODUCT(ctl_mul_s16_u16, twin_mul_s16_u16, int16_t, uint16_t);
  CHECK_PRODUCT(ctl_mul_u16_u16, twin_mul_u16_u16, uint16_t, uint16_t);
  CHECK_PRODUCT(ctl_mul_s32_u16, twin_mul_s32_u16, int32_t, uint16_t);
  CHECK_PRODUCT(ctl_div_q16, twin_div_q16, uint32_t, uint16_t);
  check_dot();
  check_sincos_q15();
  check_link_sincos();
  check_fk_terms();
  check_lerp_row();
  check_angle();
  check_angles3();
  check_fixed();
  check_shifts();
  check_shifts_below();
  check_all_finite();
  check_torques_q30();
  check_jr_offdiag();
  check_lerp_row_at();
  check_forces_pressures();
  check_integral_step();
  check_pressure_loop();
  check_jr_forces_pressures();
  check_paper_target();
  check_fk_pose();
  check_config_fx();
  check_wanted_pose();
  check_second_order();
  check_pressures_fx();
  bench_io_finish();
  return 0;
}
