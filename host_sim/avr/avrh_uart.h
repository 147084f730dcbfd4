/*
 * USART0 of the simulated core as two byte queues: what the firmware transmitted (drained by
 * the harness towards the streamer or a pty) and what the host sends it (fed into simavr's
 * receiver only while it signals room, XON, so no byte is lost at any baud rate).
 */
#ifndef AVRH_UART_H
#define AVRH_UART_H

#include <stdbool.h>
#include <stdint.h>

#include <sim_avr.h>
#include <sim_irq.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_UART_QUEUE 4096u /* power of two */

typedef struct {
  uint8_t buf[AVRH_UART_QUEUE];
  uint32_t head, tail; /* free-running; count = head - tail */
  uint64_t dropped;
} avrh_byte_queue_t;

typedef struct {
  avr_irq_t *irq_in;
  bool xon;
  avrh_byte_queue_t to_avr;   /* host -> firmware */
  avrh_byte_queue_t from_avr; /* firmware -> host */
  uint64_t tx_bytes, rx_bytes;
} avrh_uart_t;

void avrh_uart_attach(avrh_uart_t *u, avr_t *avr, char port);
/* Queues bytes for the firmware; returns how many fitted. */
uint32_t avrh_uart_send(avrh_uart_t *u, const uint8_t *data, uint32_t len);
/* Takes up to cap bytes the firmware sent. */
uint32_t avrh_uart_take(avrh_uart_t *u, uint8_t *out, uint32_t cap);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_UART_H */
