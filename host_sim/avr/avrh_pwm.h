/*
 * Valve duties from the six output-compare pin waveforms (OC3A/B/C = PE3/PE4/PE5 inflate,
 * OC4A/B/C = PH3/PH4/PH5 exhaust). Each pin's edges are timed in core cycles; the duty of a
 * channel is the high time of its last complete period (rising edge to rising edge) over
 * that period. A pin without an edge for longer than the hold time is held: duty 0 or full;
 * so is a pin whose COMnx bits have taken it off the timer (read from TCCRnA), at once.
 */
#ifndef AVRH_PWM_H
#define AVRH_PWM_H

#include <stdint.h>

#include <sim_avr.h>
#include <sim_irq.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_PWM_CHANNELS 6
#define AVRH_PWM_FULL 10000u /* duty unit 0.01 %, as hal.h */

typedef struct avrh_pwm_s avrh_pwm_t;

typedef struct {
  avrh_pwm_t *owner;
  avr_t *avr;
  uint8_t level;
  uint64_t last_rise, last_fall, last_edge;
  uint64_t period;     /* cycles, last complete period; 0 = none yet */
  uint64_t high;       /* cycles high in that period */
  uint64_t edges;
} avrh_pwm_pin_t;

struct avrh_pwm_s {
  avrh_pwm_pin_t pins[AVRH_PWM_CHANNELS];
  uint64_t hold_cycles; /* no edge for this long: the pin is held */
  avr_t *avr;
  uint64_t restart_cycle; /* the last write of TCNT3: Timer3/4 (re)started from BOTTOM there */
  uint64_t restarts;
};

void avrh_pwm_attach(avrh_pwm_t *p, avr_t *avr, uint64_t hold_cycles);
/* Duty of channel ch (0..5) now, 0..AVRH_PWM_FULL. */
uint16_t avrh_pwm_duty(const avrh_pwm_t *p, unsigned ch, uint64_t now);
/* Frequency of the last complete period, Hz (0 when held or unknown). */
double avrh_pwm_freq_hz(const avrh_pwm_t *p, unsigned ch, uint64_t now, uint32_t f_cpu);

/* What the timers will drive from their next BOTTOM, as the simulator's plant takes a tick's
 * duty with pneumatics.pwm_compare_buffered (the value written now acts from the next period):
 * the compare register over TOP + 1 while the pin is on the timer, else its PORT bit (0 or
 * full, at once). The pin waveforms above give the same duty one to two periods later. */
uint16_t avrh_pwm_compare_duty(const avrh_pwm_t *p, unsigned ch);
/* Timer3's period in core cycles from its prescaler and ICR3 (0 while it is stopped). */
uint64_t avrh_pwm_period_cycles(const avrh_pwm_t *p);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_PWM_H */
