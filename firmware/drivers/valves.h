/*
 * The six solenoid valves: per chamber c (0 MCP, 1 PIP, 2 DIP) an inflate valve on PWM channel
 * c and an exhaust valve on channel 3 + c. A signed demand -1..+1 opens one of the two; the
 * two of a chamber are never open together (the one to close is written first).
 * Safe state: every inflate valve closed, every exhaust valve open.
 */
#ifndef EXO_VALVES_H
#define EXO_VALVES_H

#include <stdint.h>

#include "hal/hal.h"

#define VALVES_CHAMBERS 3

typedef struct {
  float deadband; /* |demand| below it: both closed (pressure held) */
  float duty_min; /* duty just past the deadband, 0..1 */
  float duty_max; /* duty at |demand| = 1, 0..1 */
} valves_shape_t;

void valves_init(uint16_t pwm_freq_hz); /* PWM on, then the safe state */
void valves_safe(void);
void valves_apply(const float demand[VALVES_CHAMBERS], const valves_shape_t *shape);
/* A demand in Q15 (the controller's valve_demand_q15: -32767 exhaust .. +32767 inflate fully
 * open) as valve pulses, one per PWM period (drivers/valve_modulator.h): call once per control
 * tick at tick_hz. The deadband and duty_max apply; duty_min is replaced by the modulator's
 * smallest opening ([valves] min_open_s). */
void valves_modulate(const int16_t demand_q15[VALVES_CHAMBERS], const valves_shape_t *shape,
                     uint16_t tick_hz);
/* Duty of a demand magnitude 0..1 in HAL units (0..HAL_PWM_DUTY_FULL). */
uint16_t valves_duty(float magnitude, const valves_shape_t *shape);
/* Duties as last written: inflate 0..2, exhaust 3..5. */
void valves_get(uint16_t duty[HAL_PWM_CHANNELS]);

#endif /* EXO_VALVES_H */
