/* Internal to hal/avr: what one file of the AVR HAL needs from another. */
#ifndef EXO_HAL_AVR_H
#define EXO_HAL_AVR_H

#ifndef F_CPU
#define F_CPU 16000000UL
#endif

#include <avr/io.h>
#include <stdint.h>

void hal_avr_clock_init(void);    /* Timer5: the microsecond clock */

/* Timer5 counts (0.5 µs each, wrapping every 32.768 ms): the TWI deadlines. The TWI vector
 * reads TCNT5 and writes OCR5B, so elsewhere Timer5's 16-bit registers (which share one TEMP
 * register) are only accessed with interrupts off. */
#define HAL_AVR_COUNTS_PER_US 2u
void hal_avr_pwm_pins_off(void);
/* Timer3/4 back to BOTTOM with the control tick's start (interrupts off): the PWM periods then
 * begin on ticks, so the tick before a period (where the valve modulator plans it) is always
 * one tick period before it, as on the native build. */
void hal_avr_pwm_restart(void);

/* Entry and exit of the vectors written in assembly (ISR_NAKED): SREG and the four registers
 * they use (r24, r25 and Z), nothing else. RAMPZ is left alone: Z only serves LD/ST there, which
 * ignore it on the ATmega2560. */
#define HAL_AVR_ISR_SAVE \
  "push r24\n\t" "in r24, __SREG__\n\t" "push r24\n\t" "push r25\n\t" "push r30\n\t" "push r31\n\t"
#define HAL_AVR_ISR_RESTORE \
  "pop r31\n\t" "pop r30\n\t" "pop r25\n\t" "pop r24\n\t" "out __SREG__, r24\n\t" "pop r24\n\t"  /* the six valve pins as outputs, low */

#endif /* EXO_HAL_AVR_H */
