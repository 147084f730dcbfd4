#include "link/settings_store.h"

#include <string.h>

#include "hal/hal.h"
#include "link/crc16.h"
#include "link/settings_table.h"

#define STORE_MAGIC_0 0x58u /* 'X' */
#define STORE_MAGIC_1 0x45u /* 'E' */
#define STORE_HEADER 8u
#define STORE_BYTES_PER_STEP 1u   /* EEPROM writes per tick: ~3.4 ms each on the AVR */
#define STORE_COMPARES_PER_STEP 16u

/* CRC of every entry's name and stored size: changes whenever the table does. */
static uint16_t table_signature(void) {
  uint16_t crc = CRC16_INIT;
  for (uint8_t i = 0; i < settings_table_count(); ++i) {
    const ROM setting_entry_t *e = settings_table_entry(i);
    for (const ROM char *c = e->name; *c != '\0'; ++c) {
      const uint8_t byte = (uint8_t)*c;
      crc = crc16_update(crc, &byte, 1);
    }
    const uint8_t size = settings_table_size(e);
    crc = crc16_update(crc, &size, 1);
  }
  return crc;
}

static uint16_t payload_length(void) {
  uint16_t n = 0;
  for (uint8_t i = 0; i < settings_table_count(); ++i) n = (uint16_t)(n + settings_table_size(settings_table_entry(i)));
  return n;
}

static void put_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

static uint16_t get_u16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }

uint16_t settings_store_image(const settings_t *s, uint8_t *out) {
  out[0] = STORE_MAGIC_0;
  out[1] = STORE_MAGIC_1;
  out[2] = SETTINGS_STORE_VERSION;
  out[3] = settings_table_count();
  put_u16(out + 4, table_signature());
  put_u16(out + 6, payload_length());
  uint16_t n = STORE_HEADER;
  for (uint8_t i = 0; i < settings_table_count(); ++i) {
    const ROM setting_entry_t *e = settings_table_entry(i);
    const uint8_t size = settings_table_size(e);
    /* little-endian on the AVR and on x86: the bytes of the field as they are */
    memcpy(out + n, (const uint8_t *)s + e->offset, size);
    n = (uint16_t)(n + size);
  }
  put_u16(out + n, crc16(out, n));
  return (uint16_t)(n + 2u);
}

static store_load_t parse(const uint8_t *img, settings_t *s) {
  if (img[0] != STORE_MAGIC_0 || img[1] != STORE_MAGIC_1) return STORE_EMPTY;
  const uint16_t n = (uint16_t)(STORE_HEADER + payload_length());
  if (img[2] != SETTINGS_STORE_VERSION || img[3] != settings_table_count() ||
      get_u16(img + 4) != table_signature() || get_u16(img + 6) != payload_length())
    return STORE_OLD;
  if (crc16(img, n) != get_u16(img + n)) return STORE_CORRUPT;
  settings_t trial;
  settings_defaults(&trial); /* fields the table does not hold (none today) keep defaults */
  uint16_t at = STORE_HEADER;
  for (uint8_t i = 0; i < settings_table_count(); ++i) {
    const ROM setting_entry_t *e = settings_table_entry(i);
    const uint8_t size = settings_table_size(e);
    memcpy((uint8_t *)&trial + e->offset, img + at, size);
    at = (uint16_t)(at + size);
  }
  if (!settings_table_valid(&trial)) return STORE_CORRUPT;
  settings_assign(s, &trial);
  return STORE_LOADED;
}

store_load_t settings_store_load(settings_t *s) {
  uint8_t img[SETTINGS_STORE_MAX];
  hal_eeprom_read(SETTINGS_STORE_ADDR, img, SETTINGS_STORE_MAX);
  const store_load_t r = parse(img, s);
  if (r != STORE_LOADED) settings_defaults(s);
  return r;
}

static struct {
  uint8_t img[SETTINGS_STORE_MAX];
  uint16_t len;
  uint16_t at; /* next byte to compare */
  bool verified;
} save;

void settings_store_begin(const settings_t *s) {
  save.len = settings_store_image(s, save.img);
  save.at = 0;
  save.verified = false;
}

bool settings_store_step(void) {
  uint8_t writes = 0;
  for (uint8_t k = 0; k < STORE_COMPARES_PER_STEP && save.at < save.len; ++k) {
    uint8_t have;
    hal_eeprom_read((uint16_t)(SETTINGS_STORE_ADDR + save.at), &have, 1);
    if (have != save.img[save.at]) {
      if (writes == STORE_BYTES_PER_STEP) break; /* this byte waits for the next tick */
      hal_eeprom_write((uint16_t)(SETTINGS_STORE_ADDR + save.at), &save.img[save.at], 1);
      ++writes;
    }
    ++save.at;
  }
  if (save.at < save.len) return true;
  uint8_t back[SETTINGS_STORE_MAX];
  hal_eeprom_read(SETTINGS_STORE_ADDR, back, save.len);
  save.verified = memcmp(back, save.img, save.len) == 0;
  return false;
}

bool settings_store_verified(void) { return save.verified; }
