/*
 * hal/avr, time: Timer5 free-running at F_CPU/8 (0.5 µs a count) is the microsecond clock;
 * Timer1 in CTC mode at F_CPU/64 is the control tick. hal_tick_wait() sleeps (idle mode: the
 * timers and the USART keep running) until the tick ISR has counted a new tick.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

static volatile uint32_t clock_overflows; /* Timer5 overflows: 32768 µs each */
static volatile uint16_t ticks;           /* control ticks since hal_tick_start() */
static uint16_t ticks_seen;

ISR(TIMER5_OVF_vect) { clock_overflows++; }
ISR(TIMER1_COMPA_vect) { ticks++; }

void hal_avr_clock_init(void) {
  TCCR5A = 0;
  TCCR5B = _BV(CS51); /* normal mode, /8 */
  TCNT5 = 0;
  TIFR5 = _BV(TOV5);
  TIMSK5 = _BV(TOIE5);
  clock_overflows = 0;
}

uint32_t hal_micros(void) {
  uint8_t sreg = SREG;
  cli();
  uint16_t count = TCNT5;
  uint32_t ovf = clock_overflows;
  /* An overflow that happened after cli() but before the read is still pending. */
  if ((TIFR5 & _BV(TOV5)) && count < 0x8000u) ovf++;
  SREG = sreg;
  /* ovf * 32768 + count / 2 (mod 2^32), without the 15-step shift loop gcc makes of it: the
   * low 16 bits of ovf and the count side by side, halved; ovf's bit 16 lands in bit 31. */
  uint32_t us = (((uint32_t)(uint16_t)ovf << 16) | count) >> 1;
  if (ovf & 0x10000ul) us |= 0x80000000ul;
  return us;
}

void hal_tick_start(uint16_t rate_hz) {
  if (rate_hz < 50) rate_hz = 50;
  if (rate_hz > 500) rate_hz = 500;
  uint8_t sreg = SREG;
  cli();
  TCCR1A = 0;
  TCCR1B = 0;
  TCNT1 = 0;
  OCR1A = (uint16_t)((F_CPU / 64u) / rate_hz - 1u); /* 250 kHz: 1249 at 200 Hz */
  TIFR1 = _BV(OCF1A);
  TIMSK1 = _BV(OCIE1A);
  TCCR1B = _BV(WGM12) | _BV(CS11) | _BV(CS10); /* CTC on OCR1A, /64 */
  hal_avr_pwm_restart();
  ticks = 0;
  ticks_seen = 0;
  SREG = sreg;
}

uint16_t hal_tick_wait(void) {
  set_sleep_mode(SLEEP_MODE_IDLE);
  for (;;) {
    cli();
    uint16_t now = ticks;
    if (now != ticks_seen) {
      sei();
      uint16_t elapsed = (uint16_t)(now - ticks_seen);
      ticks_seen = now;
      return elapsed;
    }
    sleep_enable();
    sei(); /* the instruction after sei runs before any interrupt: no lost wake-up */
    sleep_cpu();
    sleep_disable();
  }
}
