// Settings: defaults from the parameter file, and the range checks the console will use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

extern "C" {
#include "core/settings.h"
#include "exo_params.h"
#include "link/settings_table.h"
}

TEST(Settings, DefaultsComeFromTheParameterFileAndValidate) {
  settings_t s;
  settings_defaults(&s);
  EXPECT_EQ(s.loop_rate_hz, EXO_LOOP_RATE_HZ);
  EXPECT_EQ(s.pwm_freq_hz, EXO_VALVES_PWM_FREQ_HZ);
  EXPECT_EQ(s.i2c_hz, (uint32_t)EXO_SENSORS_I2C_HZ);
  EXPECT_FLOAT_EQ(s.p_max_pa, EXO_CONTROLLER_P_MAX_PA);
  EXPECT_FLOAT_EQ(s.kv[2], EXO_CONTROLLER_KV_2);
  EXPECT_FLOAT_EQ(s.fusion_tau_s, EXO_SENSORS_FUSION_TAU_S);
  EXPECT_EQ(settings_validate(&s), SETTINGS_FIELD_NONE);
}

TEST(Settings, EachOutOfRangeFieldIsNamed) {
  struct Case {
    void (*spoil)(settings_t*);
    settings_field_t field;
    const char* name;
  };
  const Case cases[] = {
      {[](settings_t* s) { s->loop_rate_hz = 20; }, SETTINGS_FIELD_LOOP_RATE_HZ, "loop_rate_hz"},
      {[](settings_t* s) { s->overrun_limit = 0; }, SETTINGS_FIELD_OVERRUN_LIMIT, "overrun_limit"},
      {[](settings_t* s) { s->baud = 300; }, SETTINGS_FIELD_BAUD, "baud"},
      {[](settings_t* s) { s->i2c_hz = 250000; }, SETTINGS_FIELD_I2C_HZ, "i2c_hz"},
      {[](settings_t* s) { s->i2c_hz = 100000; }, SETTINGS_FIELD_I2C_HZ, "i2c_hz"},  // too slow for 200 Hz
      {[](settings_t* s) { s->pwm_freq_hz = 200; }, SETTINGS_FIELD_PWM_FREQ_HZ, "pwm_freq_hz"},
      {[](settings_t* s) { s->valve_deadband = -0.1f; }, SETTINGS_FIELD_VALVE_DEADBAND, "valve_deadband"},
      {[](settings_t* s) { s->valve_duty_max = 0.01f; }, SETTINGS_FIELD_VALVE_DUTY_MAX, "valve_duty_max"},
      {[](settings_t* s) { s->p_max_pa = 200000.0f; }, SETTINGS_FIELD_P_MAX_PA, "p_max_pa"},
      {[](settings_t* s) { s->p_max_pa = NAN; }, SETTINGS_FIELD_P_MAX_PA, "p_max_pa"},
      {[](settings_t* s) { s->law = 7; }, SETTINGS_FIELD_LAW, "law"},
      {[](settings_t* s) { s->kv[1] = 1.5f; }, SETTINGS_FIELD_KV, "kv"},
      {[](settings_t* s) { s->integral_gain = -0.1f; }, SETTINGS_FIELD_INTEGRAL_GAIN, "integral_gain"},
      {[](settings_t* s) { s->fusion_tau_s = 0.0f; }, SETTINGS_FIELD_FUSION_TAU_S, "fusion_tau_s"},
      {[](settings_t* s) { s->joint_margin_rad = 1.0f; }, SETTINGS_FIELD_JOINT_MARGIN_RAD, "joint_margin_rad"},
  };
  for (const Case& c : cases) {
    settings_t s;
    settings_defaults(&s);
    c.spoil(&s);
    settings_t copy = s;
    EXPECT_EQ(settings_validate(&s), c.field) << c.name;
    EXPECT_STREQ(settings_field_name(c.field), c.name);
    EXPECT_EQ(memcmp(&copy, &s, sizeof s), 0);  // left intact
  }
}

TEST(Settings, SlowBusIsFineAtALowerLoopRate) {
  settings_t s;
  settings_defaults(&s);
  s.i2c_hz = 100000;
  s.loop_rate_hz = 25;  // refused: below 50
  EXPECT_EQ(settings_validate(&s), SETTINGS_FIELD_LOOP_RATE_HZ);
  s.loop_rate_hz = 50;  // about 1200 bits a tick: 60 % of a 50 Hz tick at 100 kHz
  EXPECT_EQ(settings_validate(&s), SETTINGS_FIELD_NONE);
  s.loop_rate_hz = 100;
  EXPECT_EQ(settings_validate(&s), SETTINGS_FIELD_I2C_HZ);
}

// Every write through the settings module moves the revision on (the controller converts its
// gains again when it moves); a refused write leaves s, revision included, as it was.
TEST(Settings, EveryWriteMovesTheRevisionOn) {
  settings_t s;
  s.revision = 41;
  settings_defaults(&s);
  EXPECT_EQ(s.revision, 42);
  settings_t other;
  settings_defaults(&other);
  other.revision = 42;  // the same revision as s: assign still moves s on from its own
  other.kv[0] = 0.5f;
  settings_assign(&s, &other);
  EXPECT_EQ(s.revision, 43);
  EXPECT_FLOAT_EQ(s.kv[0], 0.5f);
  const setting_entry_t* kv = settings_table_find("kv_y", 4);
  ASSERT_NE(kv, nullptr);
  EXPECT_EQ(settings_table_set_console(kv, &s, 0.25f), SETTING_OK);
  EXPECT_EQ(s.revision, 44);
  const settings_t copy = s;
  EXPECT_NE(settings_table_set_console(kv, &s, 7.0f), SETTING_OK);  // out of range
  EXPECT_EQ(memcmp(&copy, &s, sizeof s), 0);
  s.revision = 255;
  settings_changed(&s);
  EXPECT_EQ(s.revision, 0);
}
