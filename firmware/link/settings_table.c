#include "link/settings_table.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "link/text.h"

#define RAD_TO_DEG 57.29578f
#define OFF(field) ((uint8_t)offsetof(settings_t, field))
#define OFF_KV(i) ((uint8_t)(offsetof(settings_t, kv) + (i) * sizeof(float)))
#define OFF_ACCEL(imu, axis) ((uint8_t)(offsetof(settings_t, imu_accel_offset) + (2 * (imu) + (axis)) * sizeof(float)))
#define MG_PER_M_S2 101.971621f /* 1000 / 9.80665 */
static const ROM char no_unit[] = ""; /* one copy: literals in flash are not merged */
static const ROM char accel_offset_unit[] = "mg";
static const ROM char accel_offset_help[] = "accelerometer zero-g offset, from $acal";
#define ACCEL_OFFSET_ENTRY(name, imu, axis)                                                           \
  {ROM_STR(name), accel_offset_unit, accel_offset_help, OFF_ACCEL(imu, axis), SETTING_F32, 0, MG_PER_M_S2, \
   -SETTINGS_ACCEL_OFFSET_MAX_M_S2, SETTINGS_ACCEL_OFFSET_MAX_M_S2}

/* Ranges: what the hardware and the control law can take, never wider than settings_validate()
 * (core/settings.c) accepts; not tuning advice. */
static const ROM setting_entry_t table[] = {
    {ROM_STR("loop_rate_hz"), ROM_STR("Hz"), ROM_STR("control tick rate"), OFF(loop_rate_hz), SETTING_U16,
     SETTING_IDLE_ONLY | SETTING_AT_BOOT, 1.0f, 50.0f, 500.0f},
    {ROM_STR("overrun_limit"), no_unit, ROM_STR("consecutive overruns before fault"), OFF(overrun_limit), SETTING_U16, 0, 1.0f,
     1.0f, 1000.0f},
    {ROM_STR("telemetry_div"), no_unit, ROM_STR("telemetry frame every N ticks, 0 off"), OFF(telemetry_div), SETTING_U16, 0,
     1.0f, 0.0f, 1000.0f},
    {ROM_STR("baud"), ROM_STR("baud"), ROM_STR("serial link baud rate"), OFF(baud), SETTING_U32, SETTING_IDLE_ONLY | SETTING_AT_BOOT,
     1.0f, 9600.0f, 1000000.0f},
    {ROM_STR("i2c_hz"), ROM_STR("Hz"), ROM_STR("I2C bus clock, 100000 or 400000"), OFF(i2c_hz), SETTING_U32,
     SETTING_IDLE_ONLY | SETTING_AT_BOOT, 1.0f, 100000.0f, 400000.0f},
    {ROM_STR("pwm_freq_hz"), ROM_STR("Hz"), ROM_STR("valve PWM frequency"), OFF(pwm_freq_hz), SETTING_U16,
     SETTING_IDLE_ONLY | SETTING_AT_BOOT, 1.0f, 10.0f, 100.0f},
    {ROM_STR("valve_deadband"), no_unit, ROM_STR("demand below this closes both valves"), OFF(valve_deadband), SETTING_F32, 0,
     1.0f, 0.0f, 0.5f},
    {ROM_STR("valve_duty_min"), no_unit, ROM_STR("smallest non-zero valve duty"), OFF(valve_duty_min), SETTING_F32, 0, 1.0f,
     0.0f, 1.0f},
    {ROM_STR("valve_duty_max"), no_unit, ROM_STR("largest valve duty"), OFF(valve_duty_max), SETTING_F32, 0, 1.0f, 0.0f, 1.0f},
    {ROM_STR("p_max_kpa"), ROM_STR("kPa"), ROM_STR("chamber pressure limit"), OFF(p_max_pa), SETTING_F32, 0, 1.0e-3f, 1000.0f,
     SETTINGS_P_MAX_CEILING_PA},
    {ROM_STR("pressure_gain_per_kpa"), ROM_STR("1/kPa"), ROM_STR("valve demand per kPa of pressure error"),
     OFF(pressure_gain_per_pa), SETTING_F32, 0, 1.0e3f, 0.0f, 1.0e-2f},
    {ROM_STR("law"), no_unit, ROM_STR("control law: 0 paper, 1 exact inversion"), OFF(law), SETTING_U8, SETTING_IDLE_ONLY, 1.0f,
     0.0f, 1.0f},
    {ROM_STR("feedforward"), no_unit, ROM_STR("1 adds the streamed tau_ff"), OFF(feedforward), SETTING_U8, 0, 1.0f, 0.0f, 1.0f},
    {ROM_STR("kv_x"), no_unit, ROM_STR("IOFL output error gain, x"), OFF_KV(0), SETTING_F32, 0, 1.0f, 0.0f, 1.0f},
    {ROM_STR("kv_y"), no_unit, ROM_STR("IOFL output error gain, y"), OFF_KV(1), SETTING_F32, 0, 1.0f, 0.0f, 1.0f},
    {ROM_STR("kv_theta"), no_unit, ROM_STR("IOFL output error gain, theta"), OFF_KV(2), SETTING_F32, 0, 1.0f, 0.0f, 1.0f},
    {ROM_STR("ki"), no_unit, ROM_STR("joint error integral gain"), OFF(integral_gain), SETTING_F32, 0, 1.0f,
     0.0f, 0.5f},
    {ROM_STR("fusion_tau_s"), ROM_STR("s"), ROM_STR("complementary filter time constant"), OFF(fusion_tau_s), SETTING_F32, 0, 1.0f,
     0.02f, 20.0f},
    {ROM_STR("joint_margin_deg"), ROM_STR("deg"), ROM_STR("tolerance beyond the joint range before fault"), OFF(joint_margin_rad),
     SETTING_F32, 0, RAD_TO_DEG, 0.0f, 0.5f},
    /* The base IMU (on the hand) does not turn in the sweep: its offset is the mounting zero's. */
    ACCEL_OFFSET_ENTRY("imu1_offset_x_mg", 1, 0), ACCEL_OFFSET_ENTRY("imu1_offset_y_mg", 1, 1),
    ACCEL_OFFSET_ENTRY("imu2_offset_x_mg", 2, 0), ACCEL_OFFSET_ENTRY("imu2_offset_y_mg", 2, 1),
    ACCEL_OFFSET_ENTRY("imu3_offset_x_mg", 3, 0), ACCEL_OFFSET_ENTRY("imu3_offset_y_mg", 3, 1),
};

#define TABLE_COUNT ((uint8_t)(sizeof table / sizeof table[0]))

uint8_t settings_table_count(void) { return TABLE_COUNT; }

const ROM setting_entry_t *settings_table_entry(uint8_t index) {
  return index < TABLE_COUNT ? &table[index] : NULL;
}

const ROM setting_entry_t *settings_table_find(const char *name, uint8_t len) {
  for (uint8_t i = 0; i < TABLE_COUNT; ++i) {
    const ROM char *n = table[i].name;
    uint8_t k = 0;
    while (k < len && n[k] != '\0' && text_lower(name[k]) == n[k]) ++k;
    if (k == len && n[k] == '\0') return &table[i];
  }
  return NULL;
}

uint8_t settings_table_size(const ROM setting_entry_t *e) {
  static const uint8_t sizes[] = {1, 2, 4, 4};
  return sizes[e->type & 3u];
}

float settings_table_get_si(const ROM setting_entry_t *e, const settings_t *s) {
  const uint8_t *p = (const uint8_t *)s + e->offset;
  switch (e->type) {
    case SETTING_U8: return (float)*p;
    case SETTING_U16: {
      uint16_t v;
      memcpy(&v, p, sizeof v);
      return (float)v;
    }
    case SETTING_U32: {
      uint32_t v;
      memcpy(&v, p, sizeof v);
      return (float)v;
    }
    default: {
      float v;
      memcpy(&v, p, sizeof v);
      return v;
    }
  }
}

static void store(const ROM setting_entry_t *e, settings_t *s, float si) {
  uint8_t *p = (uint8_t *)s + e->offset;
  switch (e->type) {
    case SETTING_U8: *p = (uint8_t)si; break;
    case SETTING_U16: {
      const uint16_t v = (uint16_t)si;
      memcpy(p, &v, sizeof v);
      break;
    }
    case SETTING_U32: {
      const uint32_t v = (uint32_t)si;
      memcpy(p, &v, sizeof v);
      break;
    }
    default: memcpy(p, &si, sizeof si); break;
  }
}

static bool in_range(const ROM setting_entry_t *e, float si) {
  return isfinite(si) && si >= e->min_si && si <= e->max_si;
}

/* Rules that involve more than one setting or a set of allowed values (duty_min <= duty_max,
 * I2C 100 or 400 kHz with room for a tick's transfers, the ceilings): core/settings.c's. */
static bool consistent(const settings_t *s) { return settings_validate(s) == SETTINGS_FIELD_NONE; }

setting_result_t settings_table_set_si(const ROM setting_entry_t *e, settings_t *s, float si) {
  if (!in_range(e, si)) return SETTING_OUT_OF_RANGE;
  if (e->type != SETTING_F32 && si != floorf(si)) return SETTING_NOT_WHOLE;
  settings_t trial = *s;
  store(e, &trial, si);
  if (!consistent(&trial)) return SETTING_INCONSISTENT;
  settings_assign(s, &trial);
  return SETTING_OK;
}

setting_result_t settings_table_set_console(const ROM setting_entry_t *e, settings_t *s, float value) {
  float si = value / e->scale;
  /* an integer typed in console units must land exactly on the integer */
  if (e->type != SETTING_F32) si = value;
  /* the range is checked in SI; allow for the rounding of the unit conversion at the edges */
  const float tol = 1.0e-6f * fmaxf(fabsf(e->min_si), fabsf(e->max_si));
  if (si < e->min_si && si >= e->min_si - tol) si = e->min_si;
  if (si > e->max_si && si <= e->max_si + tol) si = e->max_si;
  return settings_table_set_si(e, s, si);
}

bool settings_table_valid(const settings_t *s) {
  for (uint8_t i = 0; i < TABLE_COUNT; ++i) {
    const float v = settings_table_get_si(&table[i], s);
    if (!in_range(&table[i], v)) return false;
  }
  return consistent(s);
}
