#include "core/app_boot.h"

#include "core/supervisor.h"
#include "exo_params.h"
#include "hal/hal.h"

void boot_start(boot_t *b, bool check_reset_cause) {
  b->phase = BOOT_RESET_CAUSE;
  b->ticks_left = 0;
  b->calib_ticks = 0;
  b->check_reset = check_reset_cause;
}

void boot_calibrate_only(boot_t *b) {
  b->phase = BOOT_CALIBRATE;
  b->calib_ticks = 0;
  b->ticks_left = 1; /* ask for a new window at the next step */
}

static uint16_t calibration_samples(const settings_t *set) {
  float n = EXO_SENSORS_CALIB_TIME_S * (float)set->loop_rate_hz;
  return n < 1.0f ? 1u : (uint16_t)n;
}

boot_event_t boot_step(boot_t *b, sensors_t *s, const settings_t *set) {
  boot_event_t ev = {FAULT_NONE, 0, false};
  switch (b->phase) {
    case BOOT_RESET_CAUSE:
      if (b->check_reset && hal_reset_cause() == HAL_RESET_WATCHDOG) {
        ev.fault = FAULT_WATCHDOG_RESET;
        return ev;
      }
      b->phase = BOOT_PROBE;
      return ev;
    case BOOT_PROBE:
      ev.fault = sensors_begin(s, set->loop_rate_hz);
      b->ticks_left = (uint16_t)(EXO_LOOP_BOOT_SETTLE_S * (float)set->loop_rate_hz + 1.0f);
      b->phase = BOOT_SETTLE;
      return ev;
    case BOOT_SETTLE:
      if (--b->ticks_left == 0) b->phase = BOOT_CONFIGURE;
      return ev;
    case BOOT_CONFIGURE:
      ev.fault = sensors_configure(s);
      b->phase = BOOT_CALIBRATE;
      b->ticks_left = 1;
      return ev;
    case BOOT_CALIBRATE:
    default:
      ev.fault = sensors_poll(s, 0x0Fu); /* calibration ends with an accelerometer start */
      if (ev.fault) return ev;
      if (b->calib_ticks < 0xFFFFu) b->calib_ticks++;
      b->window = calibration_samples(set);
      if (b->ticks_left) { /* a new window starts with this sample */
        b->ticks_left = 0;
        ev.calibrate_begin = b->window;
      }
      ev.have_samples = true;
      return ev;
  }
}

uint8_t boot_not_still(boot_t *b) {
  b->ticks_left = 1;
  uint32_t limit = (uint32_t)BOOT_CALIBRATION_WINDOWS * b->window;
  return b->calib_ticks >= limit ? FAULT_NOT_STILL : FAULT_NONE;
}
