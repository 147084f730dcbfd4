/*
 * hal/avr, USART0 (the USB serial): interrupt-driven RX and TX rings. Single producer / single
 * consumer each, one-byte indices (atomic on the AVR): the ISR owns one end, the loop the other.
 * Baud: the UBRR and U2X pair with the smallest error (250k / 500k / 1M are exact with U2X).
 */
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

#define RX_SIZE 128u /* powers of two */
#define TX_SIZE 256u

static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail; /* ISR writes head, loop reads tail */
static volatile uint8_t tx_buf[TX_SIZE];
static volatile uint8_t tx_head, tx_tail; /* loop writes head, ISR reads tail */
static volatile uint16_t rx_overruns;

/* The ISRs read their own index once into a register: a volatile is reloaded at every use. */
ISR(USART0_RX_vect) {
  const uint8_t byte = UDR0;
  const uint8_t head = rx_head;
  const uint8_t next = (uint8_t)((head + 1u) & (RX_SIZE - 1u));
  if (next == rx_tail) {
    rx_overruns++;
    return;
  }
  rx_buf[head] = byte;
  rx_head = next;
}

ISR(USART0_UDRE_vect) {
  const uint8_t tail = tx_tail;
  if (tail == tx_head) {
    UCSR0B &= (uint8_t)~_BV(UDRIE0);
    return;
  }
  UDR0 = tx_buf[tail];
  tx_tail = (uint8_t)(tail + 1u); /* TX_SIZE 256: wraps by itself */
}

/* |actual - wanted| for a divisor: F_CPU / (div * (ubrr + 1)). */
static uint32_t baud_error(uint32_t baud, uint32_t div, uint16_t *ubrr) {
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
  rx_tail = (uint8_t)((rx_tail + 1u) & (RX_SIZE - 1u));
  return 1;
}

/* The run from the tail up to the head or the end of the ring. The ISR only writes past the
 * head, so the bytes handed out stay put until consumed. */
uint16_t hal_uart_rx_peek(const uint8_t **data) {
  const uint8_t tail = rx_tail, head = rx_head;
  *data = (const uint8_t *)&rx_buf[tail];
  return head >= tail ? (uint8_t)(head - tail) : (uint8_t)(RX_SIZE - tail);
}

void hal_uart_rx_consume(uint16_t n) { rx_tail = (uint8_t)((rx_tail + n) & (RX_SIZE - 1u)); }

uint16_t hal_uart_tx_free(void) { return (uint16_t)(TX_SIZE - 1u - (uint8_t)(tx_head - tx_tail)); }

/* The room is read once (the ISR only adds to it) and the head published once, after the data. */
uint16_t hal_uart_write(const uint8_t *data, uint16_t len) {
  uint8_t head = tx_head;
  const uint8_t room = (uint8_t)(TX_SIZE - 1u - (uint8_t)(head - tx_tail));
  const uint8_t n = len < room ? (uint8_t)len : room;
  for (uint8_t i = 0; i < n; ++i) tx_buf[head++] = data[i]; /* TX_SIZE 256: wraps by itself */
  tx_head = head;
  if (n) UCSR0B |= _BV(UDRIE0); /* read-modify-write of UCSR0B: the ISR only clears UDRIE0 */
  return n;
}
