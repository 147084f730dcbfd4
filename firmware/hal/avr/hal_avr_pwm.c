/*
 * hal/avr, valve PWM: Timer3 (OC3A/B/C = PE3/PE4/PE5 = D5/D2/D3, inflate MCP/PIP/DIP) and
 * Timer4 (OC4A/B/C = PH3/PH4/PH5 = D6/D7/D8, exhaust MCP/PIP/DIP), fast PWM with TOP in ICRn.
 * Prescaler 8 (0.5 µs) where the period fits 16 bits (>= 31 Hz), else 64 (4 µs): TOP is at
 * least 8332 counts over 10..100 Hz, a resolution of 0.012 % or finer. 0 % and 100 % are exact:
 * the pin leaves the timer and is driven low or high.
 */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

static uint16_t top;
/* The PWM period's phase from hal_micros(): both timers count the same crystal, and Timer3/4
 * restart from BOTTOM with the control tick (hal_avr_pwm_restart). */
static uint32_t period_us;
static uint32_t bottom_us; /* hal_micros() at a BOTTOM of Timer3/4 */
/* OCR counts per duty unit in Q16, (TOP + 1) * 65536 / HAL_PWM_DUTY_FULL rounded down: a duty
 * update is then a multiply and a byte shift instead of a 32-bit division (~600 cycles). The
 * floor loses less than one count; duty < FULL and TOP + 1 <= 64516 (31 Hz at /8) keep the
 * product under 2^32. */
static uint32_t ocr_per_duty_q16;

void hal_avr_pwm_pins_off(void) {
  PORTE &= (uint8_t)~(_BV(PE3) | _BV(PE4) | _BV(PE5));
  DDRE |= _BV(PE3) | _BV(PE4) | _BV(PE5);
  PORTH &= (uint8_t)~(_BV(PH3) | _BV(PH4) | _BV(PH5));
  DDRH |= _BV(PH3) | _BV(PH4) | _BV(PH5);
}

void hal_pwm_init(uint16_t freq_hz) {
  if (freq_hz < 10) freq_hz = 10;
  if (freq_hz > 100) freq_hz = 100;
  uint32_t counts8 = (F_CPU / 8u) / freq_hz;
  bool fast = counts8 <= 65536u;
  uint32_t counts = fast ? counts8 : counts8 / 8u; /* = (F_CPU / 64) / freq_hz */
  uint8_t cs = fast ? _BV(CS31) : (uint8_t)(_BV(CS31) | _BV(CS30)); /* same bits for Timer4 */
  uint8_t sreg = SREG;
  cli();
  hal_avr_pwm_pins_off();
  top = (uint16_t)(counts - 1u);
  period_us = fast ? counts / 2u : counts * 4u;
  ocr_per_duty_q16 = (counts << 16) / HAL_PWM_DUTY_FULL;
  TCCR3A = _BV(WGM31); /* mode 14: fast PWM, TOP = ICR3; outputs disconnected */
  TCCR3B = _BV(WGM33) | _BV(WGM32) | cs;
  ICR3 = top;
  TCCR4A = _BV(WGM41);
  TCCR4B = _BV(WGM43) | _BV(WGM42) | cs;
  ICR4 = top;
  hal_avr_pwm_restart();
  OCR3A = OCR3B = OCR3C = 0;
  OCR4A = OCR4B = OCR4C = 0;
  SREG = sreg;
}

void hal_avr_pwm_restart(void) {
  TCNT3 = 0;
  TCNT4 = 0;
  bottom_us = hal_micros(); /* both timers run from here, from BOTTOM */
}

typedef struct {
  volatile uint8_t *tccra;
  volatile uint16_t *ocr;
  volatile uint8_t *port;
  uint8_t com_bit; /* COMnx1 */
  uint8_t pin;
} pwm_channel_t;

static const pwm_channel_t channels[HAL_PWM_CHANNELS] = {
    {&TCCR3A, &OCR3A, &PORTE, COM3A1, PE3}, {&TCCR3A, &OCR3B, &PORTE, COM3B1, PE4},
    {&TCCR3A, &OCR3C, &PORTE, COM3C1, PE5}, {&TCCR4A, &OCR4A, &PORTH, COM4A1, PH3},
    {&TCCR4A, &OCR4B, &PORTH, COM4B1, PH4}, {&TCCR4A, &OCR4C, &PORTH, COM4C1, PH5},
};

void hal_pwm_set(uint8_t channel, uint16_t duty) {
  if (channel >= HAL_PWM_CHANNELS) return;
  const pwm_channel_t *c = &channels[channel];
  uint8_t sreg = SREG;
  cli(); /* 16-bit OCR writes go through the shared TEMP register */
  if (duty == 0 || duty >= HAL_PWM_DUTY_FULL) {
    *c->tccra &= (uint8_t)~_BV(c->com_bit);
    if (duty == 0) {
      *c->port &= (uint8_t)~_BV(c->pin);
    } else {
      *c->port |= _BV(c->pin);
    }
  } else {
    *c->ocr = (uint16_t)(((uint32_t)duty * ocr_per_duty_q16) >> 16);
    *c->tccra |= _BV(c->com_bit); /* non-inverting: high from BOTTOM to the compare match */
  }
  SREG = sreg;
}

/* The phase at the start of the current control tick, as on the native build: the periods
 * begin on ticks (hal_avr_pwm_restart), so the valve modulator decides on the same tick there
 * and here however far into the tick it runs (4.4 ms into the last tick before a period, past
 * its guard, it skipped the period's decision). Timer1 counts the tick in 4 µs steps. */
uint32_t hal_pwm_phase_us(void) {
  uint8_t sreg = SREG;
  cli();
  const uint16_t into_tick = TCNT1;
  const uint32_t now = hal_micros() - (uint32_t)into_tick * 4u;
  SREG = sreg;
  uint32_t since = now - bottom_us;
  if (since >= 4u * period_us) { /* after a long stall (boot, EEPROM): one division */
    bottom_us = now - since % period_us;
    since = now - bottom_us;
  }
  while (since >= period_us) { /* at most three times */
    bottom_us += period_us;
    since -= period_us;
  }
  return since;
}
