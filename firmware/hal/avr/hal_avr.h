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
void hal_avr_pwm_pins_off(void);  /* the six valve pins as outputs, low */

#endif /* EXO_HAL_AVR_H */
