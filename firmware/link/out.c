#include "link/out.h"

#include "hal/hal.h"

static struct {
  uint8_t buf[OUT_RING_SIZE];
  uint16_t head; /* next byte to send */
  uint16_t used;
} ring;

void out_init(void) {
  ring.head = 0;
  ring.used = 0;
}

uint16_t out_room(void) { return (uint16_t)(OUT_RING_SIZE - ring.used); }

bool out_write(const char *s, uint16_t n) {
  if (n > out_room()) return false;
  for (uint16_t i = 0; i < n; ++i) ring.buf[(ring.head + ring.used + i) % OUT_RING_SIZE] = (uint8_t)s[i];
  ring.used = (uint16_t)(ring.used + n);
  return true;
}

void out_flush(void) {
  while (ring.used > 0u) {
    /* the contiguous run up to the end of the buffer, then the wrapped rest on the next pass */
    uint16_t run = (uint16_t)(OUT_RING_SIZE - ring.head);
    if (run > ring.used) run = ring.used;
    const uint16_t sent = hal_uart_write(&ring.buf[ring.head], run);
    ring.head = (uint16_t)((ring.head + sent) % OUT_RING_SIZE);
    ring.used = (uint16_t)(ring.used - sent);
    if (sent < run) return;
  }
}
