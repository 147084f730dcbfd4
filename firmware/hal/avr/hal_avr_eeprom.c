/* hal/avr, EEPROM: block access; writes only cells that change, kicking the watchdog. */
#include <avr/eeprom.h>
#include <avr/wdt.h>

#include "hal/hal.h"

void hal_eeprom_read(uint16_t addr, void *dst, uint16_t len) {
  if (addr >= HAL_EEPROM_SIZE) return;
  if (len > HAL_EEPROM_SIZE - addr) len = (uint16_t)(HAL_EEPROM_SIZE - addr);
  eeprom_read_block(dst, (const void *)addr, len);
}

void hal_eeprom_write(uint16_t addr, const void *src, uint16_t len) {
  if (addr >= HAL_EEPROM_SIZE) return;
  if (len > HAL_EEPROM_SIZE - addr) len = (uint16_t)(HAL_EEPROM_SIZE - addr);
  const uint8_t *p = (const uint8_t *)src;
  for (uint16_t i = 0; i < len; ++i) {
    eeprom_update_byte((uint8_t *)(addr + i), p[i]); /* 3.4 ms when the cell changes */
    wdt_reset();
  }
}
