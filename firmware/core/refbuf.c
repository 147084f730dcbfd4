#include "core/refbuf.h"

#include "hal/hal.h"

/* Free-running 8-bit indices (count = head - tail) make all REFBUF_CAPACITY slots usable;
 * the capacity must divide 256. */
static reference_knot_t slots[REFBUF_CAPACITY];
static volatile uint8_t head; /* written by the producer only */
static volatile uint8_t tail; /* written by the consumer only */
static refbuf_stats_t stats;
static float last_pushed_t;
static bool have_last;

void refbuf_init(void) {
  hal_irq_state_t s = hal_critical_enter();
  head = tail = 0;
  stats = (refbuf_stats_t){0, 0, 0, 0, 0};
  have_last = false;
  hal_critical_exit(s);
}

uint8_t refbuf_count(void) { return (uint8_t)(head - tail); }
uint8_t refbuf_free(void) { return (uint8_t)(REFBUF_CAPACITY - refbuf_count()); }

bool refbuf_push(const reference_knot_t *knot) {
  if (refbuf_count() >= REFBUF_CAPACITY) {
    hal_irq_state_t s = hal_critical_enter();
    stats.overflows++;
    hal_critical_exit(s);
    return false;
  }
  slots[head & (REFBUF_CAPACITY - 1u)] = *knot;
  hal_irq_state_t s = hal_critical_enter();
  if (have_last && !(knot->t_s > last_pushed_t)) stats.gaps++;
  last_pushed_t = knot->t_s;
  have_last = true;
  stats.pushed++;
  head = (uint8_t)(head + 1u); /* publish after the slot is written */
  hal_critical_exit(s);
  return true;
}

bool refbuf_peek(reference_knot_t *out) {
  if (refbuf_count() == 0) return false;
  *out = slots[tail & (REFBUF_CAPACITY - 1u)];
  return true;
}

bool refbuf_peek_next(reference_knot_t *out) {
  if (refbuf_count() < 2) return false;
  *out = slots[(uint8_t)(tail + 1u) & (REFBUF_CAPACITY - 1u)];
  return true;
}

bool refbuf_pop(reference_knot_t *out) {
  if (!refbuf_peek(out)) return false;
  hal_irq_state_t s = hal_critical_enter();
  tail = (uint8_t)(tail + 1u);
  stats.popped++;
  hal_critical_exit(s);
  return true;
}

void refbuf_note_underrun(void) {
  hal_irq_state_t s = hal_critical_enter();
  stats.underruns++;
  hal_critical_exit(s);
}

void refbuf_stats(refbuf_stats_t *out) {
  hal_irq_state_t s = hal_critical_enter();
  *out = stats;
  hal_critical_exit(s);
}
