/* Leak and supply-loss detection; see pneumatic_watch.h. */
#include "core/pneumatic_watch.h"

void pneumatic_watch_reset(pneumatic_watch_t *w) {
  for (uint8_t c = 0; c < 3; ++c) w->closed_ticks[c] = 0;
}

uint8_t pneumatic_watch_step(pneumatic_watch_t *w, const float p_pa[3], const uint16_t exhaust_duty[3]) {
  for (uint8_t c = 0; c < 3; ++c) {
    if (exhaust_duty[c] != 0) {
      w->closed_ticks[c] = 0;
      continue;
    }
    const uint8_t n = ++w->closed_ticks[c];
    if (n == PNEU_SETTLE_TICKS) {
      w->p_start_pa[c] = p_pa[c];
    } else if (n == PNEU_SETTLE_TICKS + PNEU_WINDOW_TICKS) {
      if (w->p_start_pa[c] - p_pa[c] > PNEU_DROP_LIMIT_PA) return FAULT_PNEUMATIC(c);
      w->p_start_pa[c] = p_pa[c]; /* next window */
      w->closed_ticks[c] = PNEU_SETTLE_TICKS;
    }
  }
  return FAULT_NONE;
}
