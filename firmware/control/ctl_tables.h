/*
 * The sine and link-scaled sine tables of ctl_math.c as the kernels read them
 * (control/ctl_kernels.h: the C twins in ctl_kernels.c, the assembly in
 * hal/avr/ctl_kernels.S, which relies on the row layouts below), and the split of a table
 * angle into quadrant, sample and fraction.
 */
#ifndef EXO_CTL_TABLES_H
#define EXO_CTL_TABLES_H

#include <stdint.h>

#include "control/ctl_math.h"
#include "control/ctl_rom.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CTL_TAB_N 256 /* samples per quarter wave (plus the end point) */

typedef struct {
  uint32_t v; /* sin, Q31 */
  uint16_t d; /* to the next sample, Q23 */
} ctl_sin_row_t;

#if CTL_TABLES_FOLDED
extern const CTL_ROM ctl_sin_row_t ctl_sin_tab[CTL_TAB_N + 1];
/* L sin for L = 2 l1, 2 l2, l3, 2^-32 m (ctl_link_sincos) */
extern const CTL_ROM int32_t ctl_link_tab[3][CTL_TAB_N + 1];
#define CTL_ENSURE_TABLES() ((void)0)
#else
extern ctl_sin_row_t ctl_sin_tab[CTL_TAB_N + 1];
extern int32_t ctl_link_tab[3][CTL_TAB_N + 1];
void ctl_tables_ensure(void); /* fills them once (a compiler that cannot fold them) */
#define CTL_ENSURE_TABLES() ctl_tables_ensure()
#endif

#if defined(__AVR__)
_Static_assert(sizeof(ctl_sin_row_t) == 6, "hal/avr/ctl_kernels.S reads 6-byte sine rows");
#endif

/* The angle a as a table index: the quadrant, the sample within it and the fraction. */
typedef struct {
  uint8_t quadrant, k;
  uint16_t frac;
} ctl_tab_index_t;

static inline ctl_tab_index_t ctl_tab_index(ctl_angle_t a) {
  const int16_t n = (int16_t)(a >> 16); /* table steps, floor: arithmetic shift */
  ctl_tab_index_t i = {(uint8_t)((uint8_t)(n >> 8) & 3), (uint8_t)n, (uint16_t)a};
  return i;
}

/* sin and cos (Q31) within the quadrant: cos is sin(pi/2 - angle), the same interpolation
 * read backwards */
static inline void ctl_sin_quarter(ctl_tab_index_t i, uint32_t *sb, uint32_t *cb) {
  *sb = ctl_sin_tab[i.k].v + (ctl_mul_u16_u16(ctl_sin_tab[i.k].d, i.frac) >> 8);
  *cb = ctl_sin_tab[CTL_TAB_N - i.k].v - (ctl_mul_u16_u16(ctl_sin_tab[CTL_TAB_N - 1 - i.k].d, i.frac) >> 8);
}

/* (s, c) of the quadrant q from the first quadrant's (sb, cb) */
#define CTL_QUADRANT(q, sb, cb, s, c)      \
  switch (q) {                             \
    case 0: *s = sb; *c = cb; break;       \
    case 1: *s = cb; *c = -(sb); break;    \
    case 2: *s = -(sb); *c = -(cb); break; \
    default: *s = -(cb); *c = sb; break;   \
  }

#ifdef __cplusplus
}
#endif

#endif /* EXO_CTL_TABLES_H */
