/*
 * Run-time settings: one struct, SI units, defaults generated from params/exo_digit.toml.
 * The console ($$, $name=value) and the EEPROM copy (serial-link issue) work on this struct
 * through a table of names, units, ranges and help texts; nothing else writes it.
 *
 * Compiled safety ceilings (SETTINGS_*_CEILING) bound the ranges: no setting can raise them.
 */
#ifndef EXO_SETTINGS_H
#define EXO_SETTINGS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SETTINGS_P_MAX_CEILING_PA 150000.0f /* hard ceiling on any chamber pressure */
#define SETTINGS_IMUS 4                     /* base (hand), proximal, middle, distal link */
#define SETTINGS_ACCEL_OFFSET_MAX_M_S2 1.5f /* 150 mg: three times the datasheet's zero-g tolerance */

typedef enum { LAW_PAPER = 0, LAW_EXACT = 1 } control_law_t;

typedef struct {
  /* loop */
  uint16_t loop_rate_hz;      /* control tick, Hz */
  uint16_t overrun_limit;     /* consecutive overruns before FAULT */
  uint16_t telemetry_div;     /* one telemetry frame every N ticks; 0 = off */
  uint32_t baud;              /* serial link, baud */
  uint32_t i2c_hz;            /* 100000 or 400000 */
  /* valves */
  uint16_t pwm_freq_hz;       /* valve PWM frequency, Hz (10..100) */
  float valve_deadband;       /* |demand| below this -> both valves of a chamber closed, 0..1 */
  float valve_duty_min;       /* smallest non-zero duty, 0..1 */
  float valve_duty_max;       /* largest duty, 0..1 */
  /* pressure loop */
  float p_max_pa;             /* chamber pressure limit (<= SETTINGS_P_MAX_CEILING_PA), Pa */
  float pressure_gain_per_pa; /* valve demand per Pa of pressure error, 1/Pa */
  /* control law */
  uint8_t law;                /* control_law_t */
  uint8_t feedforward;        /* 0 off, 1 add the streamed tau_ff */
  uint8_t revision;           /* moved on by every write (settings_changed): whoever caches a
                               * conversion of these settings (the controller's gains) converts
                               * again when it moves; not a setting (no table entry, not saved).
                               * The one write that leaves it: accel_cal_finish's offsets, read
                               * live every tick (a calibration in RUN converts no gains) */
  float kv[3];                /* IOFL error gains (x, y, theta), see docs/control.md */
  float integral_gain;        /* joint-error integral per tick, 0 off (control/integral.h) */
  /* fusion */
  float fusion_tau_s;         /* complementary filter time constant, s */
  float imu_accel_offset[SETTINGS_IMUS][2]; /* zero-g offset per IMU, its x and y, m/s^2:
                                             * subtracted before the fusion ($acal fits 1-3) */
  /* supervisor */
  float joint_margin_rad;     /* tolerance beyond the anatomical range before FAULT, rad */
} settings_t;

/* Fills s with the documented defaults (a write: the revision moves on). */
void settings_defaults(settings_t *s);
/* Records a write of s (revision + 1): every writer calls it, settings_defaults and
 * settings_assign here, and code (a test) that writes a field of a live settings_t itself. */
static inline void settings_changed(settings_t *s) { s->revision = (uint8_t)(s->revision + 1u); }
/* *dst = *src as a write of dst (the console's validated trial, the EEPROM image): dst's
 * revision moves on from its own, whatever src's is. */
void settings_assign(settings_t *dst, const settings_t *src);

/* Which field a validation refused (SETTINGS_FIELD_NONE: all in range). */
typedef enum {
  SETTINGS_FIELD_NONE = 0,
  SETTINGS_FIELD_LOOP_RATE_HZ,
  SETTINGS_FIELD_OVERRUN_LIMIT,
  SETTINGS_FIELD_TELEMETRY_DIV,
  SETTINGS_FIELD_BAUD,
  SETTINGS_FIELD_I2C_HZ,
  SETTINGS_FIELD_PWM_FREQ_HZ,
  SETTINGS_FIELD_VALVE_DEADBAND,
  SETTINGS_FIELD_VALVE_DUTY_MIN,
  SETTINGS_FIELD_VALVE_DUTY_MAX,
  SETTINGS_FIELD_P_MAX_PA,
  SETTINGS_FIELD_PRESSURE_GAIN,
  SETTINGS_FIELD_LAW,
  SETTINGS_FIELD_FEEDFORWARD,
  SETTINGS_FIELD_KV,
  SETTINGS_FIELD_INTEGRAL_GAIN,
  SETTINGS_FIELD_FUSION_TAU_S,
  SETTINGS_FIELD_JOINT_MARGIN_RAD,
  SETTINGS_FIELD_IMU_ACCEL_OFFSET,
} settings_field_t;

/* Checks every range (and that the I2C traffic of one tick fits the tick); returns the first
 * field out of range. Leaves s untouched. */
settings_field_t settings_validate(const settings_t *s);
/* The field's name in the struct, for messages ("loop_rate_hz"). */
const char *settings_field_name(settings_field_t field);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SETTINGS_H */
