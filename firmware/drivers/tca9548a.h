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

#endif /* EXO_TCA9548A_H */
