/*
 * The application: supervisor state machine and the fixed-rate loop body.
 *
 *   BOOT   probe + reset the sensors, wait for the MPU6050 reset, configure, calibrate the gyro
 *          biases while still; valves safe. A watchdog reset seen here is a fault.
 *   IDLE   sensors read and fused every tick, pressure supervised; valves safe.
 *   RUN    + joint ranges supervised, one reference knot a tick, controller -> valves.
 *   FAULT  valves safe, sensors left alone; only APP_CMD_CLEAR leaves it, through BOOT again
 *          (so a cause that is still there faults again with its own code).
 */
#include "core/app.h"

#include <string.h>

#include "core/accel_cal.h"
#include "core/app_boot.h"
#include "core/fixed_math.h"
#include "core/fusion.h"
#include "core/pneumatic_watch.h"
#include "core/refbuf.h"
#include "core/sensors.h"
#include "core/supervisor.h"
#include "drivers/valves.h"
#include "exo_params.h"
#include "hal/hal.h"
#include "link/link.h"

static struct {
  settings_t settings;
  app_state_t state;
  uint8_t fault;
  boot_t boot;
  sensors_t sensors;
  fusion_t fusion;
  accel_cal_t accel_cal; /* the $acal sweep */
  controller_t controller;
  pneumatic_watch_t pneu; /* leak / supply loss in RUN */
  reference_knot_t knot; /* the knot of this tick (held when the buffer runs dry) */
  bool have_knot;
  bool stopped;          /* '!' seen: RUN refused until '~' */
  bool resume_to_run;    /* the stop interrupted RUN */
  uint8_t pending_fault; /* raised outside app_step (overruns) */
  uint16_t overruns, overrun_streak;
  uint32_t loop_us, loop_us_max;
  float q[3], qd[3];
  uint16_t ticks_since_sample; /* control ticks since the last fused samples were read */
  ctrl_output_t out;
  uint16_t led_phase;
} app;

settings_t *app_settings(void) { return &app.settings; }
void app_settings_written(void) {
  if (app.state == APP_RUN) controller_settings_changed(&app.controller, &app.settings);
}

static valves_shape_t valve_shape(void) {
  valves_shape_t v = {app.settings.valve_deadband, app.settings.valve_duty_min,
                      app.settings.valve_duty_max};
  return v;
}

static void enter_fault(uint8_t code) {
  valves_safe();
  if (app.state != APP_FAULT) app.fault = code;
  app.state = APP_FAULT;
}

static void enter_idle(void) {
  valves_safe();
  app.state = APP_IDLE;
}

/* This tick's readings in the fusion's fixed point: every gyro, the accelerometers of the links
 * in accel_mask (bit i: link i) with their offsets removed and whether they clipped; the others
 * are not read this tick (the sensor bank skipped their bytes, and their conversions would be
 * wasted). */
static void fusion_from_samples(fusion_fx_imu_t in[FUSION_LINKS], uint8_t accel_mask) {
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    const mpu6050_sample_t *m = &app.sensors.imu_sample[i];
    in[i].gyro_z = fixed_of(m->gyro_rad_s[2], FUSION_RATE_Q);
    in[i].accel_clipped = 0;
    if (!(accel_mask & (1u << i))) continue;
    in[i].accel_clipped = m->accel_clipped;
    for (uint8_t k = 0; k < 2; ++k) {
      in[i].accel[k] = fixed_of(m->accel_m_s2[k] - app.settings.imu_accel_offset[i][k], FUSION_ACCEL_Q);
    }
  }
}

static void restart_fusion(void) {
  app.ticks_since_sample = 0;
  int32_t offsets[FUSION_LINKS];
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) offsets[i] = app.fusion.link[i].offset;
  fusion_init(&app.fusion, 1.0f / (float)app.settings.loop_rate_hz, app.settings.fusion_tau_s,
              EXO_SENSORS_FUSION_BIAS_TAU_S, EXO_SENSORS_FUSION_ACCEL_EVERY);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) app.fusion.link[i].offset = offsets[i];
}

static void start_boot(bool check_reset_cause) {
  valves_safe();
  app.state = APP_BOOT;
  app.fault = FAULT_NONE;
  app.overrun_streak = 0;
  boot_start(&app.boot, check_reset_cause);
}

void app_init(void) {
  memset(&app, 0, sizeof app); /* a power-up, also when a test boots again */
  hal_init();
  settings_defaults(&app.settings);
  valves_init(app.settings.pwm_freq_hz); /* safe state before anything else */
  hal_uart_init(app.settings.baud);
  hal_i2c_init(app.settings.i2c_hz);
  refbuf_init();
  restart_fusion();
  link_init(); /* loads the saved settings (EEPROM) and applies the baud rate */
  /* The saved settings that act on peripherals already set up with the defaults. */
  valves_init(app.settings.pwm_freq_hz);
  hal_i2c_init(app.settings.i2c_hz);
  start_boot(true);
  hal_tick_start(app.settings.loop_rate_hz);
}

void app_note_ticks(uint16_t elapsed) {
  const uint16_t since = (uint16_t)(app.ticks_since_sample + elapsed);
  app.ticks_since_sample = since < elapsed ? 0xFFFFu : since;
  if (elapsed <= 1) {
    app.overrun_streak = 0;
    return;
  }
  if (app.overruns < 0xFFFFu) app.overruns++;
  if (app.overrun_streak < 0xFFFFu) app.overrun_streak++;
  /* Bring-up transactions may take long (a missing device costs a timeout): only a running
   * loop is supervised. */
  if (app.state != APP_BOOT && app.overrun_streak >= app.settings.overrun_limit) {
    app.pending_fault = FAULT_LOOP_OVERRUN;
  }
}

/* BOOT: one step of the bring-up sequence (core/app_boot.c). */
static void step_boot(void) {
  fusion_fx_imu_t in[FUSION_LINKS];
  boot_event_t ev = boot_step(&app.boot, &app.sensors, &app.settings);
  if (ev.fault) {
    enter_fault(ev.fault);
    return;
  }
  if (ev.calibrate_begin) {
    restart_fusion();
    fusion_calibrate_begin(&app.fusion, ev.calibrate_begin, EXO_SENSORS_STILL_GYRO_RAD_S);
  }
  if (!ev.have_samples) return;
  app.ticks_since_sample = 0; /* the calibration's samples: IDLE's first update spans one tick */
  uint8_t f = supervisor_check_pressure(app.sensors.p_pa, app.settings.p_max_pa);
  if (f) {
    enter_fault(f);
    return;
  }
  fusion_from_samples(in, (uint8_t)((1u << FUSION_LINKS) - 1u)); /* the calibration sums all four */
  fusion_calib_t c = fusion_calibrate_add_fx(&app.fusion, in);
  if (c == FUSION_CALIB_DONE) {
    enter_idle();
  } else if (c == FUSION_CALIB_NOT_STILL) {
    f = boot_not_still(&app.boot);
    if (f) enter_fault(f);
  }
}

/* The oldest queued knot becomes this tick's knot; false when the buffer is empty. */
static bool take_knot(void) {
  reference_knot_t k;
  if (!refbuf_pop(&k)) return false;
  app.knot = k;
  app.have_knot = true;
  return true;
}

/* The knots for this tick: pop one; an empty buffer holds the last one. */
static void next_knots(reference_knot_t *next) {
  if (!take_knot()) refbuf_note_underrun();
  if (!refbuf_peek(next)) *next = app.knot;
}

/* The pose measured, within the anatomical ranges (a straight finger's noise reads a little
 * below 0: the law would steer to the mirrored elbow of that pose, off the finger's branch). */
static void hold_current_pose(void) {
  reference_knot_t *k = &app.knot;
  for (uint8_t j = 0; j < 3; ++j) {
    k->q_d[j] = app.q[j];
    k->qd_d[j] = k->qdd_d[j] = k->tau_ff[j] = 0.0f;
  }
  supervisor_clamp_to_range(k->q_d);
  k->t_s = 0.0f;
  app.have_knot = true;
}

static void step_run(void) {
  uint8_t f = supervisor_check_joints(app.q, app.settings.joint_margin_rad);
  if (f) {
    enter_fault(f);
    return;
  }
  uint16_t duty[HAL_PWM_CHANNELS];
  valves_get(duty); /* as applied during the tick that led to these pressures */
  f = pneumatic_watch_step(&app.pneu, app.sensors.p_pa, app.q, &duty[VALVES_CHAMBERS]);
  if (f) {
    enter_fault(f);
    return;
  }
  reference_knot_t next;
  next_knots(&next);
  ctrl_measurement_t m;
  for (uint8_t j = 0; j < 3; ++j) {
    m.q[j] = app.q[j];
    m.qd[j] = app.qd[j];
    m.p_q9[j] = app.sensors.p_q9[j];
  }
  controller_step(&app.controller, &app.settings, &m, &app.knot, &next, &app.out);
  if (app.out.flags & CTRL_FLAG_NONFINITE) {
    enter_fault(FAULT_CONTROLLER);
    return;
  }
  valves_shape_t shape = valve_shape();
  valves_modulate(app.out.valve_demand_q15, &shape, app.settings.loop_rate_hz);
}

/* IDLE and RUN: read, fuse, supervise. */
/* The gyro integration spans the ticks since the last samples, not the nominal tick: after an
 * overrun the step that follows spans more than one period (fusion_set_dt_ticks). */
static void note_sample_ticks(void) {
  fusion_set_dt_ticks(&app.fusion, app.ticks_since_sample);
  app.ticks_since_sample = 0;
}

static bool step_sensing(void) {
  note_sample_ticks();
  /* In the $acal sweep the fusion corrects the link the calibration samples: one accelerometer
   * burst and one link-acceleration chain a tick, as outside the sweep. */
  const uint8_t cal_due = accel_cal_due(&app.accel_cal);
  fusion_correct_links(&app.fusion, cal_due);
  const uint8_t accel_due = fusion_accel_due(&app.fusion); /* includes cal_due */
  uint8_t f = sensors_start(&app.sensors, accel_due);
  if (!f) {
    link_prefetch(); /* the serial work that needs no samples, while the IMU reads run */
    f = sensors_finish_imus(&app.sensors);
  }
  if (f) {
    enter_fault(f);
    return false;
  }
  fusion_fx_imu_t fx[FUSION_LINKS]; /* while the bus reads the pressures */
  fusion_from_samples(fx, accel_due);
  fusion_remove_link_accel_fx(&app.fusion, fx, accel_due);
  fusion_update_fx(&app.fusion, fx);
  accel_cal_add_fx(&app.accel_cal, fx, app.fusion.dt_q20, cal_due);
  fusion_joints(&app.fusion, app.q, app.qd);
  f = sensors_finish_pressures(&app.sensors);
  if (!f) f = supervisor_check_pressure(app.sensors.p_pa, app.settings.p_max_pa);
  if (f) {
    enter_fault(f);
    return false;
  }
  return true;
}

static void update_led(void) {
  uint16_t half = app.state == APP_FAULT ? app.settings.loop_rate_hz / 8u
                                         : app.settings.loop_rate_hz / 2u;
  if (++app.led_phase >= 2u * (half ? half : 1u)) app.led_phase = 0;
  bool blink = app.led_phase < half;
  hal_led_set(app.state == APP_RUN || ((app.state == APP_FAULT || app.state == APP_BOOT) && blink));
}

void app_step(void) {
  uint32_t t0 = hal_micros();
  hal_watchdog_kick();
  if (app.pending_fault) {
    enter_fault(app.pending_fault);
    app.pending_fault = FAULT_NONE;
  }
  switch (app.state) {
    case APP_BOOT: step_boot(); break;
    case APP_IDLE:
      if (step_sensing()) valves_safe();
      break;
    case APP_RUN:
      if (step_sensing()) step_run();
      break;
    case APP_FAULT:
    default: valves_safe(); break;
  }
  link_poll();
  update_led();
  app.loop_us = hal_micros() - t0;
  if (app.loop_us > app.loop_us_max) app.loop_us_max = app.loop_us;
}

/* A new run of the controller; the knot its first step takes as `now` is the one next_knots()
 * pops then (the queue's head now), or the knot held when none is queued. */
static void start_controller(void) {
  reference_knot_t head;
  controller_init(&app.controller, &app.settings, refbuf_peek(&head) ? &head : &app.knot);
}

static bool command_run(void) {
  if (app.state != APP_IDLE || app.stopped) return false;
  if (supervisor_check_joints(app.q, app.settings.joint_margin_rad)) return false;
  pneumatic_watch_reset(&app.pneu, app.settings.loop_rate_hz);
  app.have_knot = false;
  if (!take_knot()) hold_current_pose();
  start_controller();
  app.state = APP_RUN;
  return true;
}

static bool command_stop(void) {
  valves_safe(); /* vent now, not at the next tick */
  app.resume_to_run = app.state == APP_RUN || (app.stopped && app.resume_to_run);
  if (app.state == APP_RUN) app.state = APP_IDLE;
  app.stopped = true;
  return true;
}

static bool command_resume(void) {
  if (!app.stopped) return false;
  app.stopped = false;
  bool back = app.resume_to_run && app.state == APP_IDLE;
  app.resume_to_run = false;
  if (!back) return true;
  app.state = APP_RUN;
  hold_current_pose();
  start_controller();
  return true;
}

bool app_command(app_cmd_t cmd) {
  switch (cmd) {
    case APP_CMD_RUN: return command_run();
    case APP_CMD_IDLE:
      if (app.state != APP_RUN && app.state != APP_IDLE) return false;
      enter_idle();
      return true;
    case APP_CMD_CLEAR:
      if (app.state != APP_FAULT) return false;
      start_boot(false);
      return true;
    case APP_CMD_STOP: return command_stop();
    case APP_CMD_RESUME: return command_resume();
    case APP_CMD_ZERO:
      if (app.state != APP_IDLE) return false;
      fusion_zero(&app.fusion);
      fusion_joints(&app.fusion, app.q, app.qd);
      return true;
    case APP_CMD_ACCEL_CAL:
      if (app.state != APP_IDLE && app.state != APP_RUN) return false;
      accel_cal_begin(&app.accel_cal, &app.fusion);
      return true;
    case APP_CMD_ACCEL_CAL_END: return accel_cal_finish(&app.accel_cal, &app.settings);
    case APP_CMD_CALIBRATE:
      if (app.state != APP_IDLE) return false;
      valves_safe();
      app.state = APP_BOOT;
      boot_calibrate_only(&app.boot);
      return true;
    default: return false;
  }
}

void app_get_status(app_status_t *out) {
  out->t_us = hal_micros();
  out->state = (uint8_t)app.state;
  out->fault = app.fault;
  for (uint8_t j = 0; j < 3; ++j) {
    out->q[j] = app.q[j];
    out->q_d[j] = app.have_knot ? app.knot.q_d[j] : 0.0f;
    out->p_pa[j] = app.sensors.p_pa[j];
    out->p_cmd_pa[j] = app.state == APP_RUN ? ctrl_p_cmd_pa(&app.out, j) : 0.0f;
  }
  valves_get(out->duty);
  out->loop_us = app.loop_us;
  out->loop_us_max = app.loop_us_max;
  out->overruns = app.overruns;
}
