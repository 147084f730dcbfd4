/*
 * Fakes of what the link calls (hal UART/EEPROM, app, reference buffer), for the link's unit
 * tests and fuzz targets: the link's sources run alone, byte for byte observable.
 */
#ifndef EXO_LINK_FAKE_H
#define EXO_LINK_FAKE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/app.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FAKE_RX_SIZE 65536u
#define FAKE_TX_SIZE 65536u
#define FAKE_REF_CAPACITY 64u

typedef struct {
  /* UART */
  uint8_t rx[FAKE_RX_SIZE];
  uint32_t rx_head, rx_len;
  uint8_t tx[FAKE_TX_SIZE];
  uint32_t tx_len;
  uint16_t tx_free; /* what hal_uart_tx_free() reports: the TX ring's free room */
  uint32_t baud;
  /* EEPROM */
  uint8_t eeprom[4096];
  uint32_t eeprom_writes;
  bool eeprom_broken; /* writes are lost (a worn-out cell) */
  /* app */
  app_status_t status;
  settings_t settings;
  int commands[16]; /* count per app_cmd_t */
  int settings_written; /* app_settings_written() calls */
  bool refuse;      /* app_command() refuses everything */
  /* reference buffer */
  reference_knot_t refs[FAKE_REF_CAPACITY];
  uint16_t ref_head, ref_count;
  uint16_t ref_underruns;
} fake_t;

extern fake_t fake;

/* Everything to power-on state: EEPROM erased (0xFF), app IDLE with defaults. */
void fake_reset(void);
/* Keeps the EEPROM, like a power cycle. */
void fake_power_cycle(void);
void fake_rx(const uint8_t *data, uint32_t len);
/* Drains the TX ring by len bytes' room (what the UART sent in a tick). */
void fake_tx_drain(void);
/* The consumer: pops one knot, false when empty. */
bool fake_ref_pop(reference_knot_t *k);

#ifdef __cplusplus
}
#endif

#endif /* EXO_LINK_FAKE_H */
