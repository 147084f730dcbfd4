/*
 * Number <-> text for the console, without printf/strtod (avr-libc's printf has no %f by
 * default and strtod pulls in a lot). Bounded, no allocation, locale-free.
 */
#ifndef EXO_LINK_TEXT_H
#define EXO_LINK_TEXT_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TEXT_NUM_MAX 16 /* longest number text_float/text_uint write, with the NUL */

/* Writes v with up to `decimals` decimals (trailing zeros trimmed), or in exponent form when
 * |v| is too large or too small for that; "nan"/"inf" for non-finite values. Returns the length. */
uint8_t text_float(char out[TEXT_NUM_MAX], float v, uint8_t decimals);
uint8_t text_uint(char out[TEXT_NUM_MAX], uint32_t v);

/* Parses a whole decimal number ([+-]digits[.digits][e[+-]digits]) from s[0..len). False for
 * anything else, for non-finite results and for more than 24 characters. */
bool text_parse_float(const char *s, uint8_t len, float *out);

/* ASCII lower case in place. */
char text_lower(char c);

#ifdef __cplusplus
}
#endif

#endif /* EXO_LINK_TEXT_H */
