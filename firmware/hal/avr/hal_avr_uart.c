/*
 * hal/avr, USART0 (the USB serial): interrupt-driven RX and TX rings. Single producer / single
 * consumer each, one-byte indices (atomic on the AVR): the ISR owns one end, the loop the other.
 * Baud: the UBRR and U2X pair with the smallest error (250k / 500k / 1M are exact with U2X).
 */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

/* RX carries the reference stream: at 250000 baud 125 bytes arrive per 5 ms tick and the
 * link takes at most two REF frames (158 bytes) a tick, so 256 bytes hold a tick and a half of
 * the line with no flow control. 256 also wraps the one-byte indices by themselves. TX carries
 * a telemetry frame every telemetry_div ticks and FLOW (89 + 28 bytes at most in one tick): 128. */
#define RX_SIZE 256u
#define TX_SIZE 128u /* a power of two */

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail; /* ISR writes head, loop reads tail */
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail; /* loop writes head, ISR reads tail */
static volatile uint16_t rx_overruns;
_Static_assert(RX_SIZE == 256u, "the RX indices wrap by themselves: RX_SIZE must be 256");
_Static_assert((TX_SIZE & (TX_SIZE - 1u)) == 0u && TX_SIZE <= 256u, "TX_SIZE: a power of two");

/* The RX vector runs once per received byte (a reference frame is about 80 a tick), so it is
 * written in assembly: only the four registers and SREG it uses are saved (the compiler's version also
 * saves r0, r1, RAMPZ and one more, about 15 cycles a byte). It is the C below:
 *   byte = UDR0; next = rx_head + 1 (RX_SIZE 256: wraps by itself);
 *   if (next == rx_tail) rx_overruns++; else { rx_buf[rx_head] = byte; rx_head = next; } */
ISR(USART0_RX_vect, ISR_NAKED) {
  __asm__ __volatile__(
      HAL_AVR_ISR_SAVE
      "lds r25, %[udr]\n\t"
      "lds r30, %[head]\n\t"
      "mov r24, r30\n\t"
      "inc r24\n\t"
      "lds r31, %[tail]\n\t"
      "cp r24, r31\n\t"
      "breq 1f\n\t"
      "ldi r31, 0\n\t"
      "subi r30, lo8(-(%[buf]))\n\t"
      "sbci r31, hi8(-(%[buf]))\n\t"
      "st Z, r25\n\t"
      "sts %[head], r24\n\t"
      "rjmp 2f\n\t"
      "1:\n\t"
      "lds r24, %[ovf]\n\t"
      "lds r25, %[ovf]+1\n\t"
      "adiw r24, 1\n\t"
      "sts %[ovf]+1, r25\n\t"
      "sts %[ovf], r24\n\t"
      "2:\n\t"
      HAL_AVR_ISR_RESTORE
      "reti\n\t"
      :
      : [udr] "n"(_SFR_MEM_ADDR(UDR0)), [head] "i"(&rx_head), [tail] "i"(&rx_tail),
        [buf] "i"(rx_buf), [ovf] "i"(&rx_overruns));
}

/* The UDRE vector, once per byte sent, written out the same way:
 *   tail = tx_tail; if (tail == tx_head) UCSR0B &= ~UDRIE0 (nothing left: stop);
 *   else { UDR0 = tx_buf[tail]; tx_tail = (tail + 1) & (TX_SIZE - 1); } */
ISR(USART0_UDRE_vect, ISR_NAKED) {
  __asm__ __volatile__(
      HAL_AVR_ISR_SAVE
      "lds r30, %[tail]\n\t"
      "lds r24, %[head]\n\t"
      "cp r30, r24\n\t"
      "breq 1f\n\t"
      "mov r25, r30\n\t"
      "inc r25\n\t"
      "andi r25, %[mask]\n\t"
      "ldi r31, 0\n\t"
      "subi r30, lo8(-(%[buf]))\n\t"
      "sbci r31, hi8(-(%[buf]))\n\t"
      "ld r24, Z\n\t"
      "sts %[udr], r24\n\t"
      "sts %[tail], r25\n\t"
      "rjmp 2f\n\t"
      "1:\n\t"
      "lds r24, %[ucsrb]\n\t"
      "andi r24, %[no_udrie]\n\t"
      "sts %[ucsrb], r24\n\t"
      "2:\n\t"
      HAL_AVR_ISR_RESTORE
      "reti\n\t"
      :
      : [udr] "n"(_SFR_MEM_ADDR(UDR0)), [ucsrb] "n"(_SFR_MEM_ADDR(UCSR0B)),
        [no_udrie] "n"(0xFF & ~_BV(UDRIE0)), [head] "i"(&tx_head), [tail] "i"(&tx_tail),
        [buf] "i"(tx_buf), [mask] "M"(TX_SIZE - 1u));
}

/* |actual - wanted| for a divisor: F_CPU / (div * (ubrr + 1)). */
/* noinline: called twice, once per divisor; inlined it costs flash, not time (boot only). */
static __attribute__((noinline)) uint32_t baud_error(uint32_t baud, uint32_t div, uint16_t *ubrr) {
  uint32_t u = (F_CPU + div * baud / 2u) / (div * baud);
  if (u == 0) u = 1;
  if (u > 4096u) u = 4096u;
  *ubrr = (uint16_t)(u - 1u);
  uint32_t actual = F_CPU / (div * u);
  return actual > baud ? actual - baud : baud - actual;
}

void hal_uart_init(uint32_t baud) {
  uint16_t ubrr1x, ubrr2x;
  uint32_t err1x = baud_error(baud, 16u, &ubrr1x);
  uint32_t err2x = baud_error(baud, 8u, &ubrr2x);
  uint8_t sreg = SREG;
  cli();
  UCSR0B = 0;
  if (err2x <= err1x) {
    UCSR0A = _BV(U2X0);
    UBRR0 = ubrr2x;
  } else {
    UCSR0A = 0;
    UBRR0 = ubrr1x;
  }
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00); /* 8N1 */
  rx_head = rx_tail = 0;
  tx_head = tx_tail = 0;
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
  SREG = sreg;
}

uint8_t hal_uart_getc(uint8_t *byte) {
  if (rx_tail == rx_head) return 0;
  *byte = rx_buf[rx_tail];
  rx_tail = (uint8_t)(rx_tail + 1u);
  return 1;
}

/* The run from the tail up to the head or the end of the ring. The ISR only writes past the
 * head, so the bytes handed out stay put until consumed. */
uint16_t hal_uart_rx_peek(const uint8_t **data) {
  const uint8_t tail = rx_tail, head = rx_head;
  *data = (const uint8_t *)&rx_buf[tail];
  return head >= tail ? (uint16_t)(head - tail) : (uint16_t)(RX_SIZE - tail);
}

void hal_uart_rx_consume(uint16_t n) { rx_tail = (uint8_t)(rx_tail + n); }

static uint8_t tx_used(uint8_t head) { return (uint8_t)((uint8_t)(head - tx_tail) & (TX_SIZE - 1u)); }

uint16_t hal_uart_tx_free(void) { return (uint16_t)(TX_SIZE - 1u - tx_used(tx_head)); }

/* The room is read once (the ISR only adds to it) and the head published once, after the data. */
uint16_t hal_uart_write(const uint8_t *data, uint16_t len) {
  uint8_t head = tx_head;
  const uint8_t room = (uint8_t)(TX_SIZE - 1u - tx_used(head));
  const uint8_t n = len < room ? (uint8_t)len : room;
  for (uint8_t i = 0; i < n; ++i) {
    tx_buf[head] = data[i];
    head = (uint8_t)((head + 1u) & (TX_SIZE - 1u));
  }
  tx_head = head;
  if (n) UCSR0B |= _BV(UDRIE0); /* read-modify-write of UCSR0B: the ISR only clears UDRIE0 */
  return n;
}
