/* Internal to hal/avr: what one file of the AVR HAL needs from another. */
#ifndef EXO_HAL_AVR_H
#define EXO_HAL_AVR_H

#ifndef F_CPU
#define F_CPU 16000000UL
#endif

#include <avr/io.h>
#include <stdint.h>

void hal_avr_clock_init(void);    /* Timer5: the microsecond clock */

/* Timer5 counts (0.5 µs each, wrapping every 32.768 ms): a cheap deadline for busy waits.
 * No ISR touches Timer5's 16-bit registers, so the TEMP-register read is safe here. */
#define HAL_AVR_COUNTS_PER_US 2u
static inline uint16_t hal_avr_clock_counts(void) { return TCNT5; }
void hal_avr_pwm_pins_off(void);  /* the six valve pins as outputs, low */

#endif /* EXO_HAL_AVR_H */
