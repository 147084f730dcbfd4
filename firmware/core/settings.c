/* Run-time settings: defaults from params/exo_digit.toml (exo_params.h), range checks. */
#include "core/settings.h"

#include "exo_params.h"

void settings_defaults(settings_t *s) {
  static const float kv[3] = EXO_CONTROLLER_KV_INIT;
  s->loop_rate_hz = EXO_LOOP_RATE_HZ;
  s->overrun_limit = EXO_LOOP_OVERRUN_LIMIT;
  s->telemetry_div = EXO_LOOP_TELEMETRY_DIV;
  s->baud = EXO_LOOP_BAUD;
  s->i2c_hz = EXO_SENSORS_I2C_HZ;
  s->pwm_freq_hz = EXO_VALVES_PWM_FREQ_HZ;
  s->valve_deadband = EXO_VALVES_DEADBAND;
  s->valve_duty_min = EXO_VALVES_DUTY_MIN;
  s->valve_duty_max = EXO_VALVES_DUTY_MAX;
  s->p_max_pa = EXO_CONTROLLER_P_MAX_PA;
  s->pressure_gain_per_pa = EXO_CONTROLLER_PRESSURE_GAIN_PER_PA;
  s->law = EXO_CONTROLLER_LAW;
  s->feedforward = EXO_CONTROLLER_FEEDFORWARD;
  for (uint8_t i = 0; i < 3; ++i) s->kv[i] = kv[i];
  s->integral_gain = EXO_CONTROLLER_INTEGRAL_GAIN;
  s->fusion_tau_s = EXO_SENSORS_FUSION_TAU_S;
  s->joint_margin_rad = EXO_LOOP_JOINT_MARGIN_RAD;
  for (uint8_t i = 0; i < SETTINGS_IMUS; ++i) s->imu_accel_offset[i][0] = s->imu_accel_offset[i][1] = 0.0f;
}

/* lo <= x <= hi, and false for NaN. */
static int in_range(float x, float lo, float hi) { return x >= lo && x <= hi; }

/* Worst-case wire bits of one tick: 4 IMU bursts and 3 MPRLS read + trigger, each with its
 * mux select and read-back, 9 bits a byte (docs/firmware.md, "I2C budget"). */
#define TICK_I2C_BITS 1200u

static settings_field_t check_loop(const settings_t *s) {
  if (s->loop_rate_hz < 50 || s->loop_rate_hz > 500) return SETTINGS_FIELD_LOOP_RATE_HZ;
  if (s->overrun_limit < 1 || s->overrun_limit > 1000) return SETTINGS_FIELD_OVERRUN_LIMIT;
  if (s->telemetry_div > 1000) return SETTINGS_FIELD_TELEMETRY_DIV;
  if (s->baud < 9600u || s->baud > 1000000u) return SETTINGS_FIELD_BAUD;
  if (s->i2c_hz != 100000u && s->i2c_hz != 400000u) return SETTINGS_FIELD_I2C_HZ;
  /* The bus may take at most 70 % of the tick. */
  if ((uint32_t)TICK_I2C_BITS * s->loop_rate_hz * 10u > s->i2c_hz * 7u) return SETTINGS_FIELD_I2C_HZ;
  return SETTINGS_FIELD_NONE;
}

static settings_field_t check_valves(const settings_t *s) {
  if (s->pwm_freq_hz < 10 || s->pwm_freq_hz > 100) return SETTINGS_FIELD_PWM_FREQ_HZ;
  if (!in_range(s->valve_deadband, 0.0f, 0.5f)) return SETTINGS_FIELD_VALVE_DEADBAND;
  if (!in_range(s->valve_duty_min, 0.0f, 1.0f)) return SETTINGS_FIELD_VALVE_DUTY_MIN;
  if (!in_range(s->valve_duty_max, s->valve_duty_min, 1.0f) || s->valve_duty_max <= 0.0f) {
    return SETTINGS_FIELD_VALVE_DUTY_MAX;
  }
  return SETTINGS_FIELD_NONE;
}

static settings_field_t check_control(const settings_t *s) {
  if (!in_range(s->p_max_pa, 1000.0f, SETTINGS_P_MAX_CEILING_PA)) return SETTINGS_FIELD_P_MAX_PA;
  if (!in_range(s->pressure_gain_per_pa, 0.0f, 1.0f)) return SETTINGS_FIELD_PRESSURE_GAIN;
  if (s->law > LAW_EXACT) return SETTINGS_FIELD_LAW;
  if (s->feedforward > 1) return SETTINGS_FIELD_FEEDFORWARD;
  for (uint8_t i = 0; i < 3; ++i) {
    if (!in_range(s->kv[i], 0.0f, 1.0f)) return SETTINGS_FIELD_KV;
  }
  if (!in_range(s->integral_gain, 0.0f, 0.5f)) return SETTINGS_FIELD_INTEGRAL_GAIN;
  if (!in_range(s->fusion_tau_s, 0.02f, 20.0f)) return SETTINGS_FIELD_FUSION_TAU_S;
  if (!in_range(s->joint_margin_rad, 0.0f, 0.5f)) return SETTINGS_FIELD_JOINT_MARGIN_RAD;
  for (uint8_t i = 0; i < SETTINGS_IMUS; ++i) {
    for (uint8_t a = 0; a < 2; ++a) {
      const float d = s->imu_accel_offset[i][a];
      if (!in_range(d, -SETTINGS_ACCEL_OFFSET_MAX_M_S2, SETTINGS_ACCEL_OFFSET_MAX_M_S2)) {
        return SETTINGS_FIELD_IMU_ACCEL_OFFSET;
      }
    }
  }
  return SETTINGS_FIELD_NONE;
}

settings_field_t settings_validate(const settings_t *s) {
  settings_field_t f = check_loop(s);
  if (f == SETTINGS_FIELD_NONE) f = check_valves(s);
  if (f == SETTINGS_FIELD_NONE) f = check_control(s);
  return f;
}

const char *settings_field_name(settings_field_t field) {
  static const char *const names[] = {
      "none",          "loop_rate_hz",   "overrun_limit",   "telemetry_div",
      "baud",          "i2c_hz",         "pwm_freq_hz",     "valve_deadband",
      "valve_duty_min", "valve_duty_max", "p_max_pa",        "pressure_gain_per_pa",
      "law",           "feedforward",    "kv",              "integral_gain",
      "fusion_tau_s",  "joint_margin_rad", "imu_accel_offset",
  };
  return (unsigned)field < sizeof names / sizeof names[0] ? names[field] : "?";
}
