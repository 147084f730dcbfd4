#include "drivers/valves.h"

#include <stdbool.h>

static uint16_t current[HAL_PWM_CHANNELS];
static bool known; /* current[] matches the hardware (false until the first safe state) */

/* Writes only changes: a PWM update costs a 32-bit division on the AVR. */
static void set(uint8_t channel, uint16_t duty) {
  if (known && current[channel] == duty) return;
  current[channel] = duty;
  hal_pwm_set(channel, duty);
}

/* Close first, then open: there is never a moment with both valves of a chamber open. */
static void set_chamber(uint8_t c, uint16_t inflate, uint16_t exhaust) {
  if (inflate == 0) {
    set(c, 0);
    set((uint8_t)(VALVES_CHAMBERS + c), exhaust);
  } else {
    set((uint8_t)(VALVES_CHAMBERS + c), 0);
    set(c, inflate);
  }
}

void valves_safe(void) {
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) set_chamber(c, 0, HAL_PWM_DUTY_FULL);
}

void valves_init(uint16_t pwm_freq_hz) {
  hal_pwm_init(pwm_freq_hz);
  known = false; /* every channel is written once */
  valves_safe();
  known = true;
}

uint16_t valves_duty(float magnitude, const valves_shape_t *shape) {
  if (!(magnitude >= shape->deadband)) return 0; /* also NaN */
  if (magnitude >= 1.0f) magnitude = 1.0f;
  float span = 1.0f - shape->deadband;
  float frac = span > 0.0f ? (magnitude - shape->deadband) / span : 1.0f;
  float duty = shape->duty_min + (shape->duty_max - shape->duty_min) * frac;
  if (duty >= 1.0f) return HAL_PWM_DUTY_FULL;
  if (duty <= 0.0f) return 0;
  return (uint16_t)(duty * (float)HAL_PWM_DUTY_FULL + 0.5f);
}

void valves_apply(const float demand[VALVES_CHAMBERS], const valves_shape_t *shape) {
  for (uint8_t c = 0; c < VALVES_CHAMBERS; ++c) {
    float d = demand[c];
    if (!(d == d) || d > 1e30f || d < -1e30f) { /* non-finite: vent this chamber */
      set_chamber(c, 0, HAL_PWM_DUTY_FULL);
    } else if (d >= 0.0f) {
      set_chamber(c, valves_duty(d, shape), 0);
    } else {
      set_chamber(c, 0, valves_duty(-d, shape));
    }
  }
}

void valves_get(uint16_t duty[HAL_PWM_CHANNELS]) {
  for (uint8_t i = 0; i < HAL_PWM_CHANNELS; ++i) duty[i] = current[i];
}
