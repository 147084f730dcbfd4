/*
 * hal/avr, board: reset cause from MCUSR, watchdog, status LED (PB7 = D13), critical sections,
 * and hal_init() which brings every peripheral up with the valves off.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

/* MCUSR is read and cleared before main(): a watchdog reset leaves WDRF set and the watchdog
 * running at its shortest timeout, which would reset again during C start-up. */
static uint8_t mcusr_at_boot __attribute__((section(".noinit")));

void hal_avr_early_init(void) __attribute__((naked, used, section(".init3")));
void hal_avr_early_init(void) {
  mcusr_at_boot = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

hal_reset_cause_t hal_reset_cause(void) {
  if (mcusr_at_boot & _BV(WDRF)) return HAL_RESET_WATCHDOG;
  if (mcusr_at_boot & _BV(BORF)) return HAL_RESET_BROWN_OUT;
  if (mcusr_at_boot & _BV(EXTRF)) return HAL_RESET_EXTERNAL;
  return HAL_RESET_POWER_ON;
}

void hal_init(void) {
  cli();
  hal_avr_pwm_pins_off(); /* valve pins low before anything else */
  DDRB |= _BV(PB7);
  PORTB &= (uint8_t)~_BV(PB7);
  hal_avr_clock_init();
  wdt_enable(WDTO_250MS);
  sei();
}

void hal_watchdog_kick(void) { wdt_reset(); }

void hal_led_set(bool on) {
  if (on) {
    PORTB |= _BV(PB7);
  } else {
    PORTB &= (uint8_t)~_BV(PB7);
  }
}

hal_irq_state_t hal_critical_enter(void) {
  hal_irq_state_t saved = SREG;
  cli();
  return saved;
}

void hal_critical_exit(hal_irq_state_t saved) { SREG = saved; }
