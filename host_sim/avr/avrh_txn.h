/*
 * Byte-level I2C (what the TWI bridge sees) over a transaction-level target (what the bench
 * and hal/sim's socket backend offer: hal_i2c_transfer's contract, write wlen bytes then read
 * rlen). Written bytes are collected and sent at STOP (or at the next START), as the TCA9548A
 * and the MPRLS act on STOP. The address phase is answered by an address-only probe
 * (wlen = rlen = 0). A read is answered byte by byte in one of two ways:
 *   replay      byte k comes from a replay of the whole transaction with k + 1 bytes to read,
 *               so a register pointer ends exactly where the firmware's reads left it whatever
 *               the length the master chooses (for targets whose writes have no side effect
 *               beyond the pointer: the bench);
 *   read-ahead  the first byte read sends the transaction once with `read_ahead` bytes to
 *               read and the bytes come from that buffer (for targets that log every write,
 *               like the socket backend's per-tick write log). A register pointer then runs
 *               ahead, which no driver of this firmware notices: each writes the pointer
 *               before it reads.
 */
#ifndef AVRH_TXN_H
#define AVRH_TXN_H

#include <stdbool.h>
#include <stdint.h>

#include "avrh_twi.h"
#include "hal/hal.h" /* hal_i2c_status_t */

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_TXN_WMAX 32
#define AVRH_TXN_RMAX 64

typedef struct {
  void *ctx;
  hal_i2c_status_t (*transfer)(void *ctx, uint8_t addr, const uint8_t *wbuf, uint8_t wlen,
                               uint8_t *rbuf, uint8_t rlen);
  /* Optional: true when the target at addr ACKs its address but refuses data bytes (for
   * targets whose probe does not say so). */
  bool (*refuses_data)(void *ctx, uint8_t addr);
  uint8_t read_ahead; /* 0: replay; else bytes read at once (<= AVRH_TXN_RMAX) */
} avrh_txn_target_t;

typedef struct {
  avrh_txn_target_t target;
  uint8_t addr;
  bool active, reading, data_refused;
  uint8_t wbuf[AVRH_TXN_WMAX];
  uint8_t wlen, rcount;
  uint8_t ahead[AVRH_TXN_RMAX];
  bool ahead_valid;
  uint64_t transactions; /* complete transactions the firmware made */
} avrh_txn_t;

/* The bus view for avrh_config_t.bus. */
avrh_i2c_bus_t avrh_txn_bus(avrh_txn_t *t, const avrh_txn_target_t *target);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_TXN_H */
