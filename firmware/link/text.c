#include "link/text.h"

#include <math.h>

#include "core/float_bits.h"
#include "core/rom.h"

#define TEXT_PARSE_MAX 24u

char text_lower(char c) { return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c; }

static uint8_t put_str(char *out, const char *s) {
  uint8_t n = 0;
  while (s[n] != '\0') {
    out[n] = s[n];
    ++n;
  }
  out[n] = '\0';
  return n;
}

/* The four decimal digits of x < 10^4, least significant first: x / 10 as (x 6554) >> 16, exact
 * below 10^4, a 16 x 16-bit product instead of a division (a 32-bit one costs ~600 cycles on the
 * AVR, and every digit took two). */
static void four_digits(char rev[4], uint16_t x) {
  for (uint8_t i = 0; i < 4u; ++i) {
    const uint16_t q = (uint16_t)(((uint32_t)x * 6554u) >> 16);
    rev[i] = (char)('0' + (uint8_t)(x - q * 10u));
    x = q;
  }
}

/* n / 10^decimals in fixed notation, trailing zeros of the fraction trimmed: n in three chunks of
 * four digits (two 32-bit divisions), each chunk by products. */
static __attribute__((noinline)) uint8_t scaled(char *out, uint32_t n, uint8_t decimals) {
  char rev[12];
  const uint32_t hi = n / 10000u;
  const uint16_t top = (uint16_t)(hi / 10000u); /* < 430 */
  four_digits(rev, (uint16_t)(n - hi * 10000u));
  four_digits(rev + 4, (uint16_t)(hi - (uint32_t)top * 10000u));
  four_digits(rev + 8, top);
  uint8_t k = 12; /* digits, without the leading zeros but one before the point */
  while (k > decimals + 1u && rev[k - 1u] == '0') --k;
  uint8_t low = 0; /* the fraction's trailing zeros */
  while (low < decimals && rev[low] == '0') ++low;
  decimals = (uint8_t)(decimals - low);
  uint8_t len = 0;
  while (k > low) {
    if (k - low == decimals) out[len++] = '.';
    out[len++] = rev[--k];
  }
  out[len] = '\0';
  return len;
}

/* v >= 0 rounded to `decimals` decimals, as scaled() writes it; v * 10^decimals < 2^32. The
 * integer part is split off before scaling, so it keeps its precision. */
static const ROM uint32_t pow10_u32[7] = {1ul, 10ul, 100ul, 1000ul, 10000ul, 100000ul, 1000000ul};

static uint8_t fixed(char *out, float v, uint8_t decimals) { /* decimals <= 6 */
  const uint32_t scale = pow10_u32[decimals];
  const uint32_t ip = (uint32_t)v;
  const uint32_t fp = (uint32_t)((v - (float)ip) * (float)scale + 0.5f);
  return scaled(out, ip * scale + fp, decimals);
}

uint8_t text_uint(char out[TEXT_NUM_MAX], uint32_t v) { return scaled(out, v, 0); }

/* 10^k for k = -6..9. The tests below compare bit patterns: a non-negative float orders like
 * its bits, and a soft-float compare costs more flash and time. */
static const ROM float pow10_tab[16] = {1e-6f, 1e-5f, 1e-4f, 1e-3f, 1e-2f, 1e-1f, 1e0f, 1e1f,
                                        1e2f,  1e3f,  1e4f,  1e5f,  1e6f,  1e7f,  1e8f, 1e9f};
#define POW10_BITS(k) float_bits(pow10_tab[6 + (k)])

uint8_t text_float(char out[TEXT_NUM_MAX], float v, uint8_t decimals) {
  if (decimals > 6u) decimals = 6u;
  uint32_t b = float_bits(v) & FLOAT_ABS_BITS;
  if (b > FLOAT_INF_BITS) return put_str(out, "nan");
  uint8_t n = 0;
  if (b != 0u && (float_bits(v) & FLOAT_SIGN_BIT)) out[n++] = '-';
  v = bits_float(b);
  if (b == FLOAT_INF_BITS) return (uint8_t)(n + put_str(out + n, "inf"));
  if (b < POW10_BITS(9) && (b == 0u || b >= POW10_BITS(1 - (int8_t)decimals))) {
    /* float32 holds about 7 significant digits: print no more */
    uint8_t int_digits = 1;
    while (int_digits < 9u && b >= POW10_BITS(int_digits)) ++int_digits;
    const uint8_t max_dec = (uint8_t)(int_digits >= 7u ? 0u : 7u - int_digits);
    return (uint8_t)(n + fixed(out + n, v, decimals < max_dec ? decimals : max_dec));
  }
  /* exponent form: d.ddddde[-]xx */
  int8_t e = 0;
  while (float_bits(v) >= POW10_BITS(1) && e < 40) {
    v /= 10.0f;
    ++e;
  }
  while (float_bits(v) < POW10_BITS(0) && e > -46) {
    v *= 10.0f;
    --e;
  }
  n = (uint8_t)(n + fixed(out + n, v, 4));
  out[n++] = 'e';
  if (e < 0) {
    out[n++] = '-';
    e = (int8_t)-e;
  }
  n = (uint8_t)(n + text_uint(out + n, (uint32_t)e));
  return n;
}

static bool digit(char c) { return c >= '0' && c <= '9'; }

/* The digits go into an integer (nine significant ones; the rest only move the decimal
 * exponent), which becomes a float once and is scaled by its power of ten. */
bool text_parse_float(const char *s, uint8_t len, float *out) {
  if (len == 0u || len > TEXT_PARSE_MAX) return false;
  uint8_t i = 0;
  bool neg = false;
  if (s[i] == '+' || s[i] == '-') neg = s[i++] == '-';
  uint32_t mant = 0;
  int16_t exp10 = 0;
  uint8_t digits = 0;
  bool point = false;
  for (; i < len; ++i) {
    if (s[i] == '.' && !point) {
      point = true;
      continue;
    }
    if (!digit(s[i])) break;
    ++digits;
    if (mant < 100000000u) {
      mant = mant * 10u + (uint8_t)(s[i] - '0');
      if (point) --exp10;
    } else if (!point) {
      ++exp10;
    }
  }
  if (digits == 0u) return false;
  if (i < len && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < len && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    int16_t e = 0;
    uint8_t edigits = 0;
    for (; i < len && digit(s[i]); ++i, ++edigits)
      if (e < 1000) e = (int16_t)(e * 10 + (s[i] - '0'));
    if (edigits == 0u) return false;
    exp10 = (int16_t)(exp10 + (eneg ? -e : e));
  }
  if (i != len) return false;
  float v = (float)mant;
  /* bounded: |exp10| <= 1000 + 24, and the loops stop once the value over/underflows */
  for (; exp10 > 0 && isfinite(v); --exp10) v *= 10.0f;
  for (; exp10 < 0 && v != 0.0f; ++exp10) v /= 10.0f;
  if (!isfinite(v)) return false;
  *out = neg ? -v : v;
  return true;
}
