/* Run-time settings: defaults from params/exo_digit.toml (exo_params.h), range checks. */
#include "core/settings.h"

#include <stddef.h>
#include <string.h>

#include "core/rom.h"
#include "exo_params.h"

/* The defaults as one ROM image (copied, not written field by field: 280 B of code on the AVR) */
static const ROM settings_t defaults = {
    .loop_rate_hz = EXO_LOOP_RATE_HZ,
    .overrun_limit = EXO_LOOP_OVERRUN_LIMIT,
    .telemetry_div = EXO_LOOP_TELEMETRY_DIV,
    .baud = EXO_LOOP_BAUD,
    .i2c_hz = EXO_SENSORS_I2C_HZ,
    .pwm_freq_hz = EXO_VALVES_PWM_FREQ_HZ,
    .valve_deadband = EXO_VALVES_DEADBAND,
    .valve_duty_min = EXO_VALVES_DUTY_MIN,
    .valve_duty_max = EXO_VALVES_DUTY_MAX,
    .p_max_pa = EXO_CONTROLLER_P_MAX_PA,
    .pressure_gain_per_pa = EXO_CONTROLLER_PRESSURE_GAIN_PER_PA,
    .law = EXO_CONTROLLER_LAW,
    .feedforward = EXO_CONTROLLER_FEEDFORWARD,
    .kv = EXO_CONTROLLER_KV_INIT,
    .integral_gain = EXO_CONTROLLER_INTEGRAL_GAIN,
    .fusion_tau_s = EXO_SENSORS_FUSION_TAU_S,
    .imu_accel_offset = {{0.0f, 0.0f}},
    .joint_margin_rad = EXO_LOOP_JOINT_MARGIN_RAD,
};

void settings_defaults(settings_t *s) {
  const uint8_t revision = s->revision;
  const ROM uint8_t *from = (const ROM uint8_t *)&defaults;
  uint8_t *to = (uint8_t *)s;
  for (uint8_t i = 0; i < sizeof defaults; ++i) to[i] = from[i]; /* a loop: a struct copy from ROM is unrolled */
  s->revision = revision;
  settings_changed(s);
}

void settings_assign(settings_t *dst, const settings_t *src) {
  const uint8_t revision = dst->revision;
  *dst = *src;
  dst->revision = revision;
  settings_changed(dst);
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

/* The float fields with fixed ranges, checked in this order by a loop over ROM tables (each
 * in_range() inline cost about 34 B of flash; an entry is 10 B). */
typedef struct {
  uint8_t offset; /* of the float in settings_t */
  uint8_t field;  /* settings_field_t */
  float lo, hi;
} float_range_t;
#define RANGE(member, field, lo, hi) {offsetof(settings_t, member), SETTINGS_FIELD_##field, lo, hi}
#define OFFSET_RANGES(i) RANGE(imu_accel_offset[i][0], IMU_ACCEL_OFFSET, -SETTINGS_ACCEL_OFFSET_MAX_M_S2, \
                               SETTINGS_ACCEL_OFFSET_MAX_M_S2), \
                         RANGE(imu_accel_offset[i][1], IMU_ACCEL_OFFSET, -SETTINGS_ACCEL_OFFSET_MAX_M_S2, \
                               SETTINGS_ACCEL_OFFSET_MAX_M_S2)

static const ROM float_range_t valve_ranges[] = {
    RANGE(valve_deadband, VALVE_DEADBAND, 0.0f, 0.5f),
    RANGE(valve_duty_min, VALVE_DUTY_MIN, 0.0f, 1.0f),
};
static const ROM float_range_t loop_gain_ranges[] = {
    RANGE(p_max_pa, P_MAX_PA, 1000.0f, SETTINGS_P_MAX_CEILING_PA),
    RANGE(pressure_gain_per_pa, PRESSURE_GAIN, 0.0f, 1.0f),
};
static const ROM float_range_t law_ranges[] = {
    RANGE(kv[0], KV, 0.0f, 1.0f), RANGE(kv[1], KV, 0.0f, 1.0f), RANGE(kv[2], KV, 0.0f, 1.0f),
    RANGE(integral_gain, INTEGRAL_GAIN, 0.0f, 0.5f),
    RANGE(fusion_tau_s, FUSION_TAU_S, 0.02f, 20.0f),
    RANGE(joint_margin_rad, JOINT_MARGIN_RAD, 0.0f, 0.5f),
    OFFSET_RANGES(0), OFFSET_RANGES(1), OFFSET_RANGES(2), OFFSET_RANGES(3),
};
_Static_assert(SETTINGS_IMUS == 4, "law_ranges lists four IMUs' offsets");
_Static_assert(sizeof(settings_t) < 256, "float_range_t's offsets are bytes");

/* The first of n ranges whose float is outside it (or NaN). */
static settings_field_t first_out_of_range(const settings_t *s, const ROM float_range_t *r, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i, ++r) {
    float v;
    memcpy(&v, (const uint8_t *)s + r->offset, sizeof v);
    if (!in_range(v, r->lo, r->hi)) return (settings_field_t)r->field;
  }
  return SETTINGS_FIELD_NONE;
}
#define FIRST_OUT_OF_RANGE(s, table) first_out_of_range(s, table, sizeof table / sizeof table[0])

static settings_field_t check_valves(const settings_t *s) {
  if (s->pwm_freq_hz < 10 || s->pwm_freq_hz > 100) return SETTINGS_FIELD_PWM_FREQ_HZ;
  const settings_field_t f = FIRST_OUT_OF_RANGE(s, valve_ranges);
  if (f != SETTINGS_FIELD_NONE) return f;
  if (!in_range(s->valve_duty_max, s->valve_duty_min, 1.0f) || s->valve_duty_max <= 0.0f) {
    return SETTINGS_FIELD_VALVE_DUTY_MAX;
  }
  return SETTINGS_FIELD_NONE;
}

static settings_field_t check_control(const settings_t *s) {
  const settings_field_t f = FIRST_OUT_OF_RANGE(s, loop_gain_ranges);
  if (f != SETTINGS_FIELD_NONE) return f;
  if (s->law > LAW_EXACT) return SETTINGS_FIELD_LAW;
  if (s->feedforward > 1) return SETTINGS_FIELD_FEEDFORWARD;
  return FIRST_OUT_OF_RANGE(s, law_ranges);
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
