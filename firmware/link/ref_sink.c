/*
 * The link's view of the reference buffer (core/refbuf). The link and the main loop run in the
 * same (non-interrupt) context, so emptying the buffer from here cannot race the consumer.
 */
#include "link/ref_sink.h"

#include "core/refbuf.h"

bool link_ref_push(const reference_knot_t *k) { return refbuf_push(k); }

uint16_t link_ref_free(void) { return refbuf_free(); }

uint16_t link_ref_capacity(void) { return REFBUF_CAPACITY; }

void link_ref_clear(void) {
  reference_knot_t dropped;
  for (uint8_t i = 0; i < REFBUF_CAPACITY && refbuf_pop(&dropped); ++i) {
  }
}
