/*
 * The application: the fixed-rate loop that reads the sensors, fuses, runs the controller,
 * drives the valves and serves the serial link. main.c on both targets is
 *     app_init(); for (;;) { hal_tick_wait(); app_step(); }
 * (hal_tick_wait's return value feeds app_note_ticks()).
 */
#ifndef EXO_APP_H
#define EXO_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "control/controller.h"
#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { APP_BOOT = 0, APP_IDLE, APP_RUN, APP_FAULT } app_state_t;

/* Requests from the console (serial link) or tests; acted on at the next app_step(). */
typedef enum {
  APP_CMD_RUN = 0,   /* IDLE -> RUN */
  APP_CMD_IDLE,      /* RUN -> IDLE (vent) */
  APP_CMD_CLEAR,     /* FAULT -> IDLE, when the cause is gone */
  APP_CMD_STOP,      /* real-time '!': vent now, hold in IDLE */
  APP_CMD_RESUME,    /* real-time '~' */
  APP_CMD_ZERO,      /* mounting offsets from the current (extended) pose */
  APP_CMD_CALIBRATE, /* gyro bias while still */
  APP_CMD_ACCEL_CAL, /* IDLE or RUN: start the accelerometer sweep (core/accel_cal.h) */
  APP_CMD_ACCEL_CAL_END, /* end it: the fitted offsets of IMUs 1-3 into the settings */
} app_cmd_t;

/* A snapshot for telemetry and the '?' status. SI units. */
typedef struct {
  uint32_t t_us;
  uint8_t state;        /* app_state_t */
  uint8_t fault;        /* fault reason code (core/supervisor.h), 0 = none */
  float q[3];           /* rad */
  float q_d[3];         /* rad */
  float p_pa[3];        /* Pa */
  float p_cmd_pa[3];    /* Pa */
  uint16_t duty[6];     /* 0.01 % units, inflate 0..2, exhaust 3..5 */
  uint32_t loop_us;     /* last loop time */
  uint32_t loop_us_max; /* worst loop time */
  uint16_t overruns;
} app_status_t;

void app_init(void);
void app_step(void);
void app_note_ticks(uint16_t elapsed);
bool app_command(app_cmd_t cmd); /* false when refused in the current state */
void app_get_status(app_status_t *out);
settings_t *app_settings(void);  /* the live settings (the console validates before writing) */
/* After a write of app_settings() (through the settings module, which moves their revision):
 * a running controller converts its gains now, in the console's part of the tick, so that no
 * control step pays for the conversion. */
void app_settings_written(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_APP_H */
