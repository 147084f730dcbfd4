/*
 * simavr 1.6's timer flag registers (TIFRn) clear every pending flag of the timer on any write:
 * its write handler drops the value and clears each flag that is set, whatever bit was written.
 * On the ATmega2560 a flag is cleared only by writing a 1 to its own bit. The image writes
 * TIFR5 = _BV(OCF5B) in the TWI vector (the bus deadline, hal_avr_twi.c); when Timer5 overflowed
 * within that vector, simavr also dropped the pending TOV5, the overflow interrupt never ran and
 * hal_micros() lost 32,768 us for good (telemetry loop_us 65535, a wrong fusion dt, the PWM
 * phase of hal_pwm_phase_us moved by 12.8 ms of its 20 ms period). The harness wraps each
 * timer's TIFR write handler and raises again every flag that was pending and not written 1.
 */
#ifndef AVRH_TIFR_H
#define AVRH_TIFR_H

#include <sim_avr.h>

/* Wraps the TIFR write handler of every timer simavr made for this core; returns how many. */
unsigned avrh_tifr_attach(avr_t *avr);

#endif
