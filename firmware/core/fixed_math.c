#include "core/fixed_math.h"

int32_t fixed_of(float x, uint8_t q) {
  const uint32_t b = float_bits(x);
  /* the biased exponent from the two top bytes (a 32-bit shift by 23 would be a 23-step loop);
   * |x| 2^q = m 2^(e - 150 + q) with the 24-bit mantissa m */
  const uint8_t e = (uint8_t)((uint8_t)((uint8_t)(b >> 24) << 1) | ((uint8_t)(b >> 16) >> 7));
  int16_t left = (int16_t)e - 150 + q;
  if (e == 0xFFu || left <= -24) return 0; /* NaN, Inf (no sensor reads it), below 1 */
  uint32_t m = INT32_MAX;                  /* saturated: >= 2^31 */
  if (left <= 7) {
    m = (b & 0x7fffffUL) | 0x800000UL;
    for (; left <= -8; left += 8) m >>= 8; /* whole bytes first */
    if (left < 0) m >>= (uint8_t)-left;
    else m <<= (uint8_t)left;
  }
  return (b & FLOAT_SIGN_BIT) ? -(int32_t)m : (int32_t)m;
}

/* hi b + (lo b) / 2^16: the low product is taken whole, so the sum is the floor of (a b) / 2^16 */
int32_t fixed_scale_parts_u16(int16_t hi, uint16_t lo, uint16_t b) {
  return (int32_t)hi * (int32_t)b + (int32_t)(((uint32_t)lo * b) >> 16);
}
int32_t fixed_scale_parts_s16(int16_t hi, uint16_t lo, int16_t b) {
  return (int32_t)hi * b + (((int32_t)lo * b) >> 16);
}
