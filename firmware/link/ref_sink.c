/* The link's view of the reference buffer (core/refbuf): the calls of link/ref_sink.h. */
#include "link/ref_sink.h"

#include "core/refbuf.h"

bool link_ref_push(const reference_knot_t *k) { return refbuf_push(k); }
uint16_t link_ref_free(void) { return refbuf_free(); }
uint16_t link_ref_capacity(void) { return REFBUF_CAPACITY; }
/* refbuf_init() empties the ring and zeroes its counters: a new stream starts from nothing */
void link_ref_clear(void) { refbuf_init(); }

uint16_t link_ref_underruns(void) {
  refbuf_stats_t st;
  refbuf_stats(&st);
  return st.underruns;
}
