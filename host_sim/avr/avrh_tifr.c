/* Write-1-to-clear timer flags on simavr 1.6 (see avrh_tifr.h). */
#include "avrh_tifr.h"

#include <stdbool.h>

#include <avr_timer.h>
#include <sim_interrupts.h>
#include <string.h>

#define MAX_TIMERS 6u
#define TIMER_VECTORS (AVR_TIMER_COMP_COUNT + 2u)

typedef struct {
  avr_timer_t *timer;
  avr_io_write_t original;
  void *original_param;
} tifr_wrap_t;

static tifr_wrap_t wraps[MAX_TIMERS];
static unsigned wrap_count;

/* The timer's interrupt vectors whose flags live in its TIFR. */
static unsigned timer_vectors(avr_timer_t *t, avr_int_vector_t *v[TIMER_VECTORS]) {
  unsigned n = 0;
  v[n++] = &t->overflow;
  v[n++] = &t->icr;
  for (unsigned c = 0; c < AVR_TIMER_COMP_COUNT; c++)
    v[n++] = &t->comp[c].interrupt;
  return n;
}

static bool raised(avr_t *avr, const avr_int_vector_t *v) {
  return v->raised.reg && avr_regbit_get(avr, v->raised);
}

static void on_tifr_write(avr_t *avr, avr_io_addr_t addr, uint8_t value, void *param) {
  tifr_wrap_t *w = param;
  avr_int_vector_t *v[TIMER_VECTORS];
  unsigned n = timer_vectors(w->timer, v);
  bool keep[TIMER_VECTORS];
  for (unsigned i = 0; i < n; i++)
    keep[i] = raised(avr, v[i]) && !(value & (1u << v[i]->raised.bit));
  w->original(avr, addr, value, w->original_param);
  for (unsigned i = 0; i < n; i++)
    if (keep[i] && !raised(avr, v[i]))
      avr_raise_interrupt(avr, v[i]);
}

unsigned avrh_tifr_attach(avr_t *avr) {
  wrap_count = 0;
  for (avr_io_t *io = avr->io_port; io && wrap_count < MAX_TIMERS; io = io->next) {
    if (!io->kind || strcmp(io->kind, "timer") != 0)
      continue;
    avr_timer_t *t = (avr_timer_t *)io; /* avr_timer_t starts with its avr_io_t */
    avr_io_addr_t addr = t->overflow.raised.reg;
    if (addr < 32 || addr >= 32 + MAX_IOs)
      continue;
    unsigned a = AVR_DATA_TO_IO(addr);
    if (!avr->io[a].w.c)
      continue;
    wraps[wrap_count] = (tifr_wrap_t){t, avr->io[a].w.c, avr->io[a].w.param};
    avr->io[a].w.c = on_tifr_write;
    avr->io[a].w.param = &wraps[wrap_count];
    wrap_count++;
  }
  return wrap_count;
}
