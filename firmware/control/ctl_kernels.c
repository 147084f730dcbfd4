/* The portable C twins of the control kernels (ctl_kernels.h); the AVR image links
 * firmware/hal/avr/ctl_kernels.S instead. */
#include "control/ctl_kernels.h"

#include "control/ctl_tables.h"

int32_t ctl_mul_s16_u16(int16_t a, uint16_t b) { return (int32_t)a * (int32_t)b; }
uint32_t ctl_mul_u16_u16(uint16_t a, uint16_t b) { return (uint32_t)a * b; }
int32_t ctl_mul_s16_s16(int16_t a, int16_t b) { return (int32_t)a * b; }

int32_t ctl_mul_s32_u16(int32_t a, uint16_t b) {
  /* a = hi 2^16 + lo: (a b) / 2^16 = hi b + (lo b) / 2^16, floor (the low product is >= 0) */
  return ctl_mul_s16_u16((int16_t)(a >> 16), b) + (int32_t)(ctl_mul_u16_u16((uint16_t)a, b) >> 16);
}

/* the top half, rounded; 1 saturates at 32767 */
static int16_t q31_to_q15(uint32_t v) { return v >= 0x7fff8000UL ? 32767 : (int16_t)((v + 0x8000u) >> 16); }

void ctl_sincos_q15(int32_t a, int16_t *s, int16_t *c) {
  CTL_ENSURE_TABLES();
  const ctl_tab_index_t i = ctl_tab_index(a);
  uint32_t b, p;
  ctl_sin_quarter(i, &b, &p);
  const int16_t sb = q31_to_q15(b), cb = q31_to_q15(p);
  CTL_QUADRANT(i.quadrant, sb, cb, s, c);
}

/* v + ((int16)((next - v) / 2^8) f) / 2^8: the steps of the link tables (below 2^15 of 1/256
 * units for L < 0.125 m, asserted in ctl_math.c) are the difference to the next sample */
static int32_t lerp_s32(int32_t v, int32_t next, uint16_t f) {
  /* modulo 2^32 (unsigned): defined for any table contents, as the assembly */
  const int16_t d = (int16_t)(((uint32_t)next - (uint32_t)v) >> 8);
  return (int32_t)((uint32_t)v + (uint32_t)(ctl_mul_s16_u16(d, f) >> 8));
}

void ctl_link_sincos(uint8_t link, int32_t a, int32_t *s, int32_t *c) {
  CTL_ENSURE_TABLES();
  const ctl_tab_index_t i = ctl_tab_index(a);
  const CTL_ROM int32_t *tab = ctl_link_tab[link];
  /* cos is sin(pi/2 - angle): the same interpolation read backwards */
  const int32_t up = tab[CTL_TAB_N - i.k];
  const int32_t sb = lerp_s32(tab[i.k], tab[i.k + 1], i.frac);
  const int16_t d = (int16_t)(((uint32_t)up - (uint32_t)tab[CTL_TAB_N - 1 - i.k]) >> 8);
  const int32_t cb = (int32_t)((uint32_t)up - (uint32_t)(ctl_mul_s16_u16(d, i.frac) >> 8));
  CTL_QUADRANT(i.quadrant, sb, cb, s, c);
}

int32_t ctl_lerp_row(const CTL_ROM int16_t *row, uint16_t f, int16_t *out, uint8_t pairs) {
  for (uint8_t i = 0; i < pairs; ++i, row += 2)
    out[i] = (int16_t)(row[0] + (int16_t)((ctl_mul_s16_u16(row[1], f) + 0x800000L) >> 24));
  const CTL_ROM int32_t *t = (const CTL_ROM int32_t *)row;
  return lerp_s32(t[0], t[pairs + 1], f); /* the next row: pairs int32 words and t further on */
}
