/* settings_defaults() until firmware/core/settings.c exists (then that one is used). */
#include "core/settings.h"
#include "exo_params.h"

void settings_defaults(settings_t *s) {
  static const float kv[3] = EXO_CONTROLLER_KV_INIT;
  s->loop_rate_hz = 100;
  s->overrun_limit = 10;
  s->telemetry_div = 0;
  s->baud = 115200;
  s->i2c_hz = 400000;
  s->pwm_freq_hz = 20;
  s->valve_deadband = 0.05f;
  s->valve_duty_min = 0.05f;
  s->valve_duty_max = 1.0f;
  s->p_max_pa = EXO_CONTROLLER_P_MAX_PA;
  s->pressure_gain_per_pa = EXO_CONTROLLER_PRESSURE_GAIN_PER_PA;
  s->law = EXO_CONTROLLER_LAW;
  s->feedforward = EXO_CONTROLLER_FEEDFORWARD;
  for (int i = 0; i < 3; ++i) s->kv[i] = kv[i];
  s->integral_gain = EXO_CONTROLLER_INTEGRAL_GAIN;
  s->fusion_tau_s = 0.5f;
  s->joint_margin_rad = 0.1f;
}
