/*
 * The settings' EEPROM image (docs/protocol.md, "EEPROM layout"): magic, layout version, table
 * signature, payload in table order, CRC-16. Loading never yields a partial or out-of-range
 * settings_t; saving is incremental (a few bytes per control tick) so the loop never stalls.
 */
#ifndef EXO_SETTINGS_STORE_H
#define EXO_SETTINGS_STORE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SETTINGS_STORE_ADDR 0u
#define SETTINGS_STORE_VERSION 2u /* 2: the accelerometer offsets */
#define SETTINGS_STORE_MAX 128u /* bytes of the largest image */

typedef enum {
  STORE_LOADED = 0, /* the image was valid: *s holds it */
  STORE_EMPTY,      /* no image (erased EEPROM): defaults */
  STORE_OLD,        /* another layout version or table: defaults */
  STORE_CORRUPT,    /* bad CRC or a value out of range: defaults */
} store_load_t;

/* Serialises s into out (SETTINGS_STORE_MAX bytes); returns the image length. */
uint16_t settings_store_image(const settings_t *s, uint8_t *out);
/* Reads the EEPROM image into *s; on anything but STORE_LOADED, *s gets settings_defaults(). */
store_load_t settings_store_load(settings_t *s);

/* Incremental save: begin, then step once per tick until it returns false. */
void settings_store_begin(const settings_t *s);
bool settings_store_step(void);
/* After the last step: true when the EEPROM reads back the whole image. */
bool settings_store_verified(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SETTINGS_STORE_H */
