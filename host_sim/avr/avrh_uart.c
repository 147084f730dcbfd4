/* USART bridge (see avrh_uart.h). */
#include "avrh_uart.h"

#include <avr_uart.h>
#include <sim_io.h>

static bool queue_put(avrh_byte_queue_t *q, uint8_t b) {
  if (q->head - q->tail >= AVRH_UART_QUEUE) {
    q->dropped++;
    return false;
  }
  q->buf[q->head++ & (AVRH_UART_QUEUE - 1)] = b;
  return true;
}

static bool queue_get(avrh_byte_queue_t *q, uint8_t *b) {
  if (q->head == q->tail)
    return false;
  *b = q->buf[q->tail++ & (AVRH_UART_QUEUE - 1)];
  return true;
}

/* Feeds one byte per XON: simavr raises XON again while its receive FIFO has room. */
static void feed(avrh_uart_t *u) {
  uint8_t b;
  if (u->xon && queue_get(&u->to_avr, &b)) {
    u->rx_bytes++;
    avr_raise_irq(u->irq_in, b);
  }
}

static void on_output(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  avrh_uart_t *u = param;
  u->tx_bytes++;
  queue_put(&u->from_avr, (uint8_t)value);
}

static void on_xon(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)value;
  avrh_uart_t *u = param;
  u->xon = true;
  feed(u);
}

static void on_xoff(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)value;
  ((avrh_uart_t *)param)->xon = false;
}

void avrh_uart_attach(avrh_uart_t *u, avr_t *avr, char port) {
  uint32_t flags = 0; /* no stdio echo, no host usleep() when the firmware polls */
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(port), &flags);
  u->irq_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(port), UART_IRQ_INPUT);
  u->xon = true;
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(port), UART_IRQ_OUTPUT),
                          on_output, u);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(port), UART_IRQ_OUT_XON),
                          on_xon, u);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ(port), UART_IRQ_OUT_XOFF),
                          on_xoff, u);
}

uint32_t avrh_uart_send(avrh_uart_t *u, const uint8_t *data, uint32_t len) {
  uint32_t n = 0;
  while (n < len && u->to_avr.head - u->to_avr.tail < AVRH_UART_QUEUE)
    queue_put(&u->to_avr, data[n++]);
  feed(u);
  return n;
}

uint32_t avrh_uart_take(avrh_uart_t *u, uint8_t *out, uint32_t cap) {
  uint32_t n = 0;
  while (n < cap && queue_get(&u->from_avr, &out[n]))
    n++;
  return n;
}
