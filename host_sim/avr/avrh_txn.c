/* Byte-level I2C over a transaction-level target (see avrh_txn.h). */
#include "avrh_txn.h"

#include <string.h>

static hal_i2c_status_t send(avrh_txn_t *t, uint8_t *rbuf, uint8_t rlen) {
  return t->target.transfer(t->target.ctx, t->addr, t->wbuf, t->wlen, rbuf, rlen);
}

static void finish(avrh_txn_t *t) {
  if (t->active && !t->reading && t->wlen > 0)
    send(t, NULL, 0);
  if (t->active)
    t->transactions++;
  t->active = t->reading = t->ahead_valid = false;
  t->wlen = t->rcount = 0;
}

static avrh_i2c_answer_t on_start(void *ctx, uint8_t addr7, bool read) {
  avrh_txn_t *t = ctx;
  if (read && t->active && !t->reading && t->addr == addr7) { /* write, repeated START, read */
    t->reading = true;
    return AVRH_I2C_ACK;
  }
  finish(t);
  hal_i2c_status_t st = t->target.transfer(t->target.ctx, addr7, NULL, 0, NULL, 0);
  if (st == HAL_I2C_TIMEOUT)
    return AVRH_I2C_STUCK;
  if (st != HAL_I2C_OK && st != HAL_I2C_DATA_NACK)
    return AVRH_I2C_NACK;
  t->active = true;
  t->reading = read;
  t->addr = addr7;
  t->data_refused = st == HAL_I2C_DATA_NACK ||
                    (t->target.refuses_data && t->target.refuses_data(t->target.ctx, addr7));
  return AVRH_I2C_ACK;
}

static bool on_write(void *ctx, uint8_t byte) {
  avrh_txn_t *t = ctx;
  if (!t->active || t->reading || t->wlen == AVRH_TXN_WMAX || t->data_refused)
    return false;
  t->wbuf[t->wlen++] = byte;
  return true;
}

static uint8_t read_replayed(avrh_txn_t *t) {
  uint8_t rbuf[UINT8_MAX];
  uint8_t n = ++t->rcount;
  return send(t, rbuf, n) == HAL_I2C_OK ? rbuf[n - 1] : 0xFF;
}

static uint8_t read_ahead(avrh_txn_t *t) {
  uint8_t n = t->target.read_ahead < AVRH_TXN_RMAX ? t->target.read_ahead : AVRH_TXN_RMAX;
  if (!t->ahead_valid) {
    if (send(t, t->ahead, n) != HAL_I2C_OK)
      memset(t->ahead, 0xFF, sizeof t->ahead);
    t->ahead_valid = true;
  }
  return t->rcount < n ? t->ahead[t->rcount++] : 0xFF;
}

static uint8_t on_read(void *ctx, bool ack) {
  (void)ack; /* the target learns the length from the transaction, not from the NACK */
  avrh_txn_t *t = ctx;
  if (!t->active || t->rcount == UINT8_MAX)
    return 0xFF;
  return t->target.read_ahead ? read_ahead(t) : read_replayed(t);
}

static void on_stop(void *ctx) { finish(ctx); }

avrh_i2c_bus_t avrh_txn_bus(avrh_txn_t *t, const avrh_txn_target_t *target) {
  memset(t, 0, sizeof *t);
  t->target = *target;
  return (avrh_i2c_bus_t){t, on_start, on_write, on_read, on_stop};
}
