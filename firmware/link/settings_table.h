/*
 * The console's view of settings_t: one entry per field (array fields one per element), with
 * its console name, unit, range and help. Values are SI inside; the console shows and takes
 * them in console units (value_console = value_si * scale, e.g. kPa, deg). The ranges are the
 * firmware's policy; SETTINGS_P_MAX_CEILING_PA caps p_max and no entry can go beyond it.
 */
#ifndef EXO_SETTINGS_TABLE_H
#define EXO_SETTINGS_TABLE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/rom.h"
#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { SETTING_U8 = 0, SETTING_U16, SETTING_U32, SETTING_F32 } setting_type_t;

#define SETTING_IDLE_ONLY 0x01u /* cannot change while running */
#define SETTING_AT_BOOT 0x02u   /* takes effect at the next reset (after $save) */

typedef struct {
  const ROM char *name; /* console name, lower case, with the console unit when it has one */
  const ROM char *unit; /* console unit, "" when dimensionless */
  const ROM char *help;
  uint8_t offset;   /* of the value inside settings_t */
  uint8_t type;     /* setting_type_t */
  uint8_t flags;
  float scale;      /* console value = SI value * scale */
  float min_si, max_si;
} setting_entry_t;

typedef enum {
  SETTING_OK = 0,
  SETTING_OUT_OF_RANGE,
  SETTING_NOT_WHOLE,    /* an integer setting given a fraction */
  SETTING_INCONSISTENT, /* in range, but contradicts another setting */
} setting_result_t;

uint8_t settings_table_count(void);
const ROM setting_entry_t *settings_table_entry(uint8_t index);
/* Case-insensitive lookup of name[0..len); NULL when unknown. */
const ROM setting_entry_t *settings_table_find(const char *name, uint8_t len);
/* Stored size of one entry in bytes (EEPROM image). */
uint8_t settings_table_size(const ROM setting_entry_t *e);

float settings_table_get_si(const ROM setting_entry_t *e, const settings_t *s);
/* Sets from an SI value when in range and consistent; otherwise *s is left as it was. */
setting_result_t settings_table_set_si(const ROM setting_entry_t *e, settings_t *s, float si);
/* Sets from a console-unit value (converted with e->scale, then as settings_table_set_si). */
setting_result_t settings_table_set_console(const ROM setting_entry_t *e, settings_t *s, float value);
/* True when every entry is in range and the cross-checks hold: a settings_t that can run. */
bool settings_table_valid(const settings_t *s);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SETTINGS_TABLE_H */
