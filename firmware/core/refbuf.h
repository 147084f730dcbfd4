/*
 * The reference buffer: an ISR-safe single-producer / single-consumer ring of reference knots.
 * The serial link pushes knots decoded from frames; the main loop pops one knot per tick while
 * RUN and, when the buffer runs dry, holds the last knot (an underrun). Indices are 8-bit and
 * each is written by one side only, so no lock is needed on the AVR; the counters are updated
 * in critical sections.
 */
#ifndef EXO_REFBUF_H
#define EXO_REFBUF_H

#include <stdbool.h>
#include <stdint.h>

#include "control/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define REFBUF_CAPACITY 16u /* knots; a power of two; 52 B each */

typedef struct {
  uint32_t pushed, popped;
  uint16_t overflows; /* pushes refused because the buffer was full */
  uint16_t gaps;      /* knots whose t_s did not follow the previous one */
  uint16_t underruns; /* ticks that found the buffer empty */
} refbuf_stats_t;

void refbuf_init(void);
/* Producer: false (and an overflow counted) when full. Counts a gap when the knot's time is
 * not after the previous pushed knot's. */
bool refbuf_push(const reference_knot_t *knot);
/* Consumer: the oldest knot without removing it; false when empty. */
bool refbuf_peek(reference_knot_t *out);
/* The knot after the oldest (for y_d at k + 1); false when fewer than two are queued. */
bool refbuf_peek_next(reference_knot_t *out);
bool refbuf_pop(reference_knot_t *out);
uint8_t refbuf_count(void);
uint8_t refbuf_free(void);
void refbuf_note_underrun(void);
void refbuf_stats(refbuf_stats_t *out);

#ifdef __cplusplus
}
#endif

#endif /* EXO_REFBUF_H */
