#include "link/text.h"

#include <math.h>

#define TEXT_PARSE_MAX 24u

char text_lower(char c) { return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c; }

uint8_t text_uint(char out[TEXT_NUM_MAX], uint32_t v) {
  char rev[10];
  uint8_t n = 0;
  do {
    rev[n++] = (char)('0' + (uint8_t)(v % 10u));
    v /= 10u;
  } while (v != 0u && n < sizeof rev);
  for (uint8_t i = 0; i < n; ++i) out[i] = rev[n - 1u - i];
  out[n] = '\0';
  return n;
}

static uint8_t put_str(char *out, const char *s) {
  uint8_t n = 0;
  while (s[n] != '\0') {
    out[n] = s[n];
    ++n;
  }
  out[n] = '\0';
  return n;
}

/* v >= 0, finite, < 1e9: fixed notation with `decimals` decimals, trailing zeros trimmed. */
static uint8_t fixed(char *out, float v, uint8_t decimals) {
  uint32_t scale = 1;
  for (uint8_t i = 0; i < decimals; ++i) scale *= 10u;
  /* split before scaling so the integer part keeps its precision */
  uint32_t ip = (uint32_t)v;
  uint32_t fp = (uint32_t)((v - (float)ip) * (float)scale + 0.5f);
  if (fp >= scale) {
    ip += 1u;
    fp -= scale;
  }
  uint8_t n = text_uint(out, ip);
  uint8_t d = decimals;
  while (d > 0u && fp % 10u == 0u) {
    fp /= 10u;
    --d;
  }
  if (d == 0u) return n;
  out[n++] = '.';
  for (uint8_t i = d; i > 0u; --i) {
    uint32_t div = 1;
    for (uint8_t k = 1; k < i; ++k) div *= 10u;
    out[n++] = (char)('0' + (uint8_t)((fp / div) % 10u));
  }
  out[n] = '\0';
  return n;
}

uint8_t text_float(char out[TEXT_NUM_MAX], float v, uint8_t decimals) {
  if (decimals > 6u) decimals = 6u;
  if (isnan(v)) return put_str(out, "nan");
  uint8_t n = 0;
  if (v < 0.0f) {
    out[n++] = '-';
    v = -v;
  }
  if (isinf(v)) return (uint8_t)(n + put_str(out + n, "inf"));
  float small = 1.0f;
  for (uint8_t i = 0; i < decimals; ++i) small *= 0.1f;
  if (v < 1.0e9f && (v == 0.0f || v >= small * 10.0f)) {
    /* float32 holds about 7 significant digits: print no more */
    uint8_t int_digits = 1;
    for (float p = 10.0f; v >= p && int_digits < 9u; p *= 10.0f) ++int_digits;
    const uint8_t max_dec = (uint8_t)(int_digits >= 7u ? 0u : 7u - int_digits);
    return (uint8_t)(n + fixed(out + n, v, decimals < max_dec ? decimals : max_dec));
  }
  /* exponent form: d.ddddde[-]xx */
  int8_t e = 0;
  while (v >= 10.0f && e < 40) {
    v /= 10.0f;
    ++e;
  }
  while (v < 1.0f && e > -46) {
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

bool text_parse_float(const char *s, uint8_t len, float *out) {
  if (len == 0u || len > TEXT_PARSE_MAX) return false;
  uint8_t i = 0;
  bool neg = false;
  if (s[i] == '+' || s[i] == '-') neg = s[i++] == '-';
  float mant = 0.0f;
  int16_t exp10 = 0;
  uint8_t digits = 0;
  while (i < len && digit(s[i])) {
    mant = mant * 10.0f + (float)(s[i++] - '0');
    ++digits;
  }
  if (i < len && s[i] == '.') {
    ++i;
    while (i < len && digit(s[i])) {
      mant = mant * 10.0f + (float)(s[i++] - '0');
      --exp10;
      ++digits;
    }
  }
  if (digits == 0u) return false;
  if (i < len && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < len && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    int16_t e = 0;
    uint8_t edigits = 0;
    while (i < len && digit(s[i])) {
      if (e < 1000) e = (int16_t)(e * 10 + (s[i] - '0'));
      ++i;
      ++edigits;
    }
    if (edigits == 0u) return false;
    exp10 = (int16_t)(exp10 + (eneg ? -e : e));
  }
  if (i != len) return false;
  float v = mant;
  /* bounded: |exp10| <= 1000 + 24, and the loops stop once the value over/underflows */
  for (; exp10 > 0 && isfinite(v); --exp10) v *= 10.0f;
  for (; exp10 < 0 && v != 0.0f; ++exp10) v /= 10.0f;
  if (!isfinite(v)) return false;
  *out = neg ? -v : v;
  return true;
}
