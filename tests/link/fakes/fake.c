#include "fake.h"

#include <string.h>

#include "hal/hal.h"
#include "link/ref_sink.h"

fake_t fake;

#define FAKE_TX_RING 512u /* like a UART TX ring of 512 bytes drained between ticks */

void fake_power_cycle(void) {
  fake.rx_head = fake.rx_len = 0;
  fake.tx_len = 0;
  fake.tx_free = FAKE_TX_RING;
  memset(&fake.status, 0, sizeof fake.status);
  fake.status.state = APP_IDLE;
  settings_defaults(&fake.settings);
  memset(fake.commands, 0, sizeof fake.commands);
  fake.settings_written = 0;
  fake.refuse = false;
  fake.ref_head = fake.ref_count = 0;
  fake.ref_underruns = 0;
}

void fake_reset(void) {
  memset(fake.eeprom, 0xFF, sizeof fake.eeprom);
  fake.eeprom_writes = 0;
  fake.eeprom_broken = false;
  fake_power_cycle();
}

void fake_rx(const uint8_t *data, uint32_t len) {
  if (fake.rx_head > 0u) { /* compact */
    memmove(fake.rx, fake.rx + fake.rx_head, fake.rx_len - fake.rx_head);
    fake.rx_len -= fake.rx_head;
    fake.rx_head = 0;
  }
  if (len > FAKE_RX_SIZE - fake.rx_len) len = FAKE_RX_SIZE - fake.rx_len;
  memcpy(fake.rx + fake.rx_len, data, len);
  fake.rx_len += len;
}

void fake_tx_drain(void) { fake.tx_free = FAKE_TX_RING; }

/* ---- hal ---------------------------------------------------------------------------------- */

void hal_uart_init(uint32_t baud) { fake.baud = baud; }

uint8_t hal_uart_getc(uint8_t *byte) {
  if (fake.rx_head == fake.rx_len) return 0;
  *byte = fake.rx[fake.rx_head++];
  return 1;
}

uint16_t hal_uart_rx_peek(const uint8_t **data) {
  *data = fake.rx + fake.rx_head;
  const uint32_t waiting = fake.rx_len - fake.rx_head; /* the fake holds up to 64 KiB */
  return waiting > 0xFFFFu ? 0xFFFFu : (uint16_t)waiting;
}

void hal_uart_rx_consume(uint16_t n) {
  if (n > fake.rx_len - fake.rx_head) n = (uint16_t)(fake.rx_len - fake.rx_head);
  fake.rx_head += n;
}

uint16_t hal_uart_write(const uint8_t *data, uint16_t len) {
  if (len > fake.tx_free) len = fake.tx_free;
  if (len > FAKE_TX_SIZE - fake.tx_len) len = (uint16_t)(FAKE_TX_SIZE - fake.tx_len);
  memcpy(fake.tx + fake.tx_len, data, len);
  fake.tx_len += len;
  fake.tx_free = (uint16_t)(fake.tx_free - len);
  return len;
}

uint16_t hal_uart_tx_free(void) { return fake.tx_free; }

void hal_eeprom_read(uint16_t addr, void *dst, uint16_t len) {
  for (uint16_t i = 0; i < len; ++i) ((uint8_t *)dst)[i] = fake.eeprom[(addr + i) % sizeof fake.eeprom];
}

void hal_eeprom_write(uint16_t addr, const void *src, uint16_t len) {
  if (fake.eeprom_broken) return;
  for (uint16_t i = 0; i < len; ++i) fake.eeprom[(addr + i) % sizeof fake.eeprom] = ((const uint8_t *)src)[i];
  fake.eeprom_writes += len;
}

/* ---- app ---------------------------------------------------------------------------------- */

bool app_command(app_cmd_t cmd) {
  fake.commands[cmd]++;
  if (fake.refuse) return false;
  switch (cmd) {
    case APP_CMD_RUN: fake.status.state = APP_RUN; break;
    case APP_CMD_IDLE:
    case APP_CMD_STOP: fake.status.state = APP_IDLE; break;
    default: break;
  }
  return true;
}

void app_get_status(app_status_t *out) { *out = fake.status; }
settings_t *app_settings(void) { return &fake.settings; }
void app_settings_written(void) { ++fake.settings_written; }

/* ---- reference buffer --------------------------------------------------------------------- */

bool link_ref_push(const reference_knot_t *k) {
  if (fake.ref_count == FAKE_REF_CAPACITY) return false;
  fake.refs[(fake.ref_head + fake.ref_count) % FAKE_REF_CAPACITY] = *k;
  fake.ref_count++;
  return true;
}

bool fake_ref_pop(reference_knot_t *k) {
  if (fake.ref_count == 0u) return false;
  *k = fake.refs[fake.ref_head];
  fake.ref_head = (uint16_t)((fake.ref_head + 1u) % FAKE_REF_CAPACITY);
  fake.ref_count--;
  return true;
}

uint16_t link_ref_free(void) { return (uint16_t)(FAKE_REF_CAPACITY - fake.ref_count); }
uint16_t link_ref_capacity(void) { return FAKE_REF_CAPACITY; }
void link_ref_clear(void) { fake.ref_head = fake.ref_count = 0; }
uint16_t link_ref_underruns(void) { return fake.ref_underruns; }
