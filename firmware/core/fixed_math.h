/*
 * Fixed-point helpers of the fusion and the accelerometer calibration, written for avr-gcc 5.4
 * on a soft-float MCU: float -> fixed by the exponent field, and 32 x 16-bit scalings from two
 * 16 x 16-bit products. (The names carry no phase prefix of
 * host_sim/avr/phases.map: their cycles count for the caller's phase.)
 */
#ifndef EXO_FIXED_MATH_H
#define EXO_FIXED_MATH_H

#include <stdint.h>

#include "core/float_bits.h"

#ifdef __cplusplus
extern "C" {
#endif

/* x 2^q as an int32 toward zero, from the mantissa and the exponent field (no float multiply,
 * no library conversion: ~90 cycles on the AVR). Saturated to +-(2^31 - 1) beyond; 0 for NaN
 * and infinities. */
int32_t fixed_of(float x, uint8_t q);

/* (a b) / 2^16 rounded down for a = hi 2^16 + lo, lo >= 0: two 16 x 16 products, out of line on
 * 16-bit operands (inline, avr-gcc 5.4 widens halves taken from a 32-bit value to its 32 x 32
 * multiply, 3x the cycles; products of plain 16-bit locals it leaves to its 16 x 16 helpers). */
int32_t fixed_scale_parts_u16(int16_t hi, uint16_t lo, uint16_t b);
int32_t fixed_scale_parts_s16(int16_t hi, uint16_t lo, int16_t b);
static inline int32_t fixed_scale_u16(int32_t a, uint16_t b) {
  return fixed_scale_parts_u16((int16_t)(a >> 16), (uint16_t)a, b);
}
static inline int32_t fixed_scale_s16(int32_t a, int16_t b) {
  return fixed_scale_parts_s16((int16_t)(a >> 16), (uint16_t)a, b);
}

#ifdef __cplusplus
}
#endif

#endif /* EXO_FIXED_MATH_H */
