/* Internal to hal/avr: what one file of the AVR HAL needs from another. */
#ifndef EXO_HAL_AVR_H
#define EXO_HAL_AVR_H

#ifndef F_CPU
#define F_CPU 16000000UL
#endif

void hal_avr_clock_init(void);    /* Timer5: the microsecond clock */
void hal_avr_pwm_pins_off(void);  /* the six valve pins as outputs, low */

#endif /* EXO_HAL_AVR_H */
