/* TCA9548A I2C multiplexer: one control byte, bit n routes channel n; effective after STOP. */
#ifndef EXO_TCA9548A_H
#define EXO_TCA9548A_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/sensor_status.h"

typedef struct {
  uint8_t addr;
  uint8_t control; /* last control byte written and verified */
  bool known;      /* false after an error: the next select writes again */
  uint8_t written; /* last control byte the mux acknowledged (verified or not): the channels
                      that may be connected when the bus stalls */
} tca9548a_t;

void tca9548a_init(tca9548a_t *mux, uint8_t addr);
/* Routes exactly one channel (0..7); writes only when it changes; with `verify` (or after an
 * error) reads the control byte back and compares. */
sensor_status_t tca9548a_select(tca9548a_t *mux, uint8_t channel, bool verify);
sensor_status_t tca9548a_deselect(tca9548a_t *mux);

/* tca9548a_select in halves, for a queued list (hal_i2c_submit). A plan is made against the
 * state the mux will have when the list reaches it (`ahead`, advanced by the plan, starts as a
 * copy of the mux): 0, 1 (write) or 2 (write, read-back) transactions into x. Once they ran,
 * tca9548a_select_done brings the mux up to date with the same outcome as tca9548a_select. */
typedef struct {
  uint8_t control;  /* the byte written (the write transaction points at it) */
  uint8_t readback;
  uint8_t txns;     /* 0: the mux already routes it */
  bool verify;
} tca9548a_plan_t;
sensor_status_t tca9548a_plan_select(tca9548a_t *ahead, uint8_t channel, bool verify,
                                     tca9548a_plan_t *plan, hal_i2c_txn_t x[2]);
sensor_status_t tca9548a_select_done(tca9548a_t *mux, const tca9548a_plan_t *plan,
                                     const hal_i2c_txn_t x[2]);

#endif /* EXO_TCA9548A_H */
