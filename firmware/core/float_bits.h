/*
 * A float's IEEE-754 single bit pattern and back (memcpy: no aliasing rule broken, a register
 * move once compiled). A non-negative float orders like its bits and the sign is the top bit,
 * so range tests and clamps on the bits need no soft-float compare (~80 cycles on the AVR).
 */
#ifndef EXO_FLOAT_BITS_H
#define EXO_FLOAT_BITS_H

#include <stdint.h>
#include <string.h>

#define FLOAT_ABS_BITS 0x7fffffffUL
#define FLOAT_SIGN_BIT 0x80000000UL
#define FLOAT_INF_BITS 0x7f800000UL

static inline uint32_t float_bits(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  return b;
}

static inline float bits_float(uint32_t b) {
  float f;
  memcpy(&f, &b, sizeof f);
  return f;
}

/* v / 2^frac_bits as a float (frac_bits <= 60; v = 0 gives 0): the power of two comes off the
 * exponent field (inline, so a constant frac_bits folds: one int -> float conversion; a variable
 * one costs a 7-bit shift). */
static inline float float_of_fixed(int32_t v, uint8_t frac_bits) {
  uint32_t b = float_bits((float)v);
  if (v != 0) b -= (uint32_t)((uint16_t)frac_bits << 7) << 16; /* << 23: a byte move, no 23-step loop */
  return bits_float(b);
}

#endif /* EXO_FLOAT_BITS_H */
