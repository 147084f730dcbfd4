/*
 * The bring-up sequence of BOOT, one step per tick so the loop (watchdog, serial link) keeps
 * running: reset cause -> probe + reset sensors -> settle (MPU6050 reset, 100 ms) ->
 * configure -> calibrate while still (restarted when the hand moves; FAULT_NOT_STILL after
 * a bounded number of tries).
 */
#ifndef EXO_APP_BOOT_H
#define EXO_APP_BOOT_H

#include <stdbool.h>
#include <stdint.h>

#include "core/sensors.h"
#include "core/settings.h"

typedef enum { BOOT_RESET_CAUSE = 0, BOOT_PROBE, BOOT_SETTLE, BOOT_CONFIGURE, BOOT_CALIBRATE } boot_phase_t;

typedef struct {
  boot_phase_t phase;
  uint16_t ticks_left;  /* in BOOT_SETTLE */
  uint16_t calib_ticks; /* ticks spent calibrating so far */
  uint16_t window;      /* samples in one calibration window */
  bool check_reset;
} boot_t;

typedef struct {
  uint8_t fault;            /* FAULT_* or FAULT_NONE */
  uint16_t calibrate_begin; /* > 0: start a calibration window of this many samples */
  bool have_samples;        /* fresh IMU samples for the calibration */
} boot_event_t;

#define BOOT_CALIBRATION_WINDOWS 10 /* give up after this many windows' time */

void boot_start(boot_t *b, bool check_reset_cause);
void boot_calibrate_only(boot_t *b);
boot_event_t boot_step(boot_t *b, sensors_t *s, const settings_t *set);
/* The calibration window saw motion: start another, or FAULT_NOT_STILL once calibration has
 * taken BOOT_CALIBRATION_WINDOWS windows' time. */
uint8_t boot_not_still(boot_t *b);

#endif /* EXO_APP_BOOT_H */
