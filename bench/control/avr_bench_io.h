/*
 * What the AVR control benchmarks share (one program each, run in simavr): a 32-bit cycle
 * counter on Timer1 at clk/1 whose overflows are counted by polling its flag, and stdout on
 * USART0 at 1 Mbaud (U2X). Include it in exactly one translation unit of a benchmark program.
 * No interrupt runs: an overflow ISR landing inside a timed step added its ~45 cycles to that
 * step, so a configuration's max moved whenever code elsewhere in the run changed length. Every
 * timed region starts with cycles_start() and is shorter than 32 768 cycles.
 */
#ifndef EXO_AVR_BENCH_IO_H
#define EXO_AVR_BENCH_IO_H

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>
#include <stdio.h>

static uint16_t overflows;

/* The counter when TCNT1 is read. A wrap found pending came before t when t is in the lower
 * half, just after it otherwise: exact for a region shorter than 32 768 cycles that starts with
 * cycles_start() (every timed step and block is). */
static uint32_t cycles_now(void) {
  const uint16_t t = TCNT1;
  uint16_t o = overflows;
  if (TIFR1 & _BV(TOV1)) {
    TIFR1 = _BV(TOV1);
    overflows = (uint16_t)(o + 1u);
    if (t < 0x8000u) o = overflows;
  }
  return ((uint32_t)o << 16) | t;
}

/* The start of a timed region: a first reading takes any wrap pending from before it. */
static uint32_t cycles_start(void) {
  (void)cycles_now();
  return cycles_now();
}

static int uart_putc(char ch, FILE *f) {
  (void)f;
  while (!(UCSR0A & _BV(UDRE0))) {
  }
  UDR0 = (uint8_t)ch;
  return 0;
}
static FILE uart_out = FDEV_SETUP_STREAM(uart_putc, NULL, _FDEV_SETUP_WRITE);

/* stdout on USART0, the cycle counter running; returns the cost of one cycles_now() pair. */
static uint32_t bench_io_start(void) {
  UCSR0A = _BV(U2X0);
  UBRR0 = 1; /* 1 Mbaud at 16 MHz with U2X */
  UCSR0B = _BV(TXEN0);
  stdout = &uart_out;
  TCCR1A = 0;
  TCCR1B = _BV(CS10); /* clk/1 */
  TIMSK1 = 0;
  const uint32_t t0 = cycles_start();
  return cycles_now() - t0;
}

/* "done", then the core asleep with interrupts off once the line is out: simavr ends the run. */
static void bench_io_finish(void) {
  printf("done\n");
  while (!(UCSR0A & _BV(TXC0)) && !(UCSR0A & _BV(UDRE0))) {
  }
  cli();
  sleep_enable();
  sleep_cpu();
}

#endif /* EXO_AVR_BENCH_IO_H */
