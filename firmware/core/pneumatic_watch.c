/* Leak and supply-loss detection; see pneumatic_watch.h. */
#include "core/pneumatic_watch.h"

#include "exo_params.h"

/* The chamber volume model of the parameter file, V(q) = V0 + V' q (at least 0.2 V0, as the
 * plant has it), relative to V0: a constant expression per chamber. */
static const float growth_per_rad[3] = {
    EXO_PNEUMATICS_CHAMBER_VOLUME_PER_RAD_M3_0 / EXO_PNEUMATICS_CHAMBER_VOLUME_M3_0,
    EXO_PNEUMATICS_CHAMBER_VOLUME_PER_RAD_M3_1 / EXO_PNEUMATICS_CHAMBER_VOLUME_M3_1,
    EXO_PNEUMATICS_CHAMBER_VOLUME_PER_RAD_M3_2 / EXO_PNEUMATICS_CHAMBER_VOLUME_M3_2};

/* The chamber's air in pascals at its rest volume, p_abs V(q) / V0 - p_atm (isothermal): it
 * stays put while the joint bends with the valves closed and falls only when air leaves. */
__attribute__((noinline)) static float content_pa(uint8_t c, float p_pa, float q) {
  float v = 1.0f + growth_per_rad[c] * q;
  if (v < 0.2f) v = 0.2f;
  return (p_pa + EXO_PNEUMATICS_ATMOSPHERE_PA) * v - EXO_PNEUMATICS_ATMOSPHERE_PA;
}

/* [loop] leak_* in microseconds and Pa/s, folded at compile time */
#define SETTLE_US ((uint32_t)(EXO_LOOP_LEAK_SETTLE_S * 1e6 + 0.5))
#define WINDOW_US ((uint32_t)(EXO_LOOP_LEAK_WINDOW_S * 1e6 + 0.5))
#define DROP_LIMIT_PA_PER_S ((uint32_t)(EXO_LOOP_LEAK_DROP_LIMIT_PA_PER_S + 0.5))

/* microseconds as whole ticks, rounded, within 1..100 (the tick counter is 8 bits) */
static uint8_t ticks_of(uint32_t us, uint16_t tick_hz) {
  const uint32_t t = (us * tick_hz + 500000ul) / 1000000ul;
  return t < 1u ? 1u : (t > 100u ? 100u : (uint8_t)t);
}

void pneumatic_watch_reset(pneumatic_watch_t *w, uint16_t tick_hz) {
  for (uint8_t c = 0; c < 3; ++c) w->closed_ticks[c] = 0;
  if (tick_hz == 0) tick_hz = 1;
  w->settle_ticks = ticks_of(SETTLE_US, tick_hz);
  w->window_ticks = ticks_of(WINDOW_US, tick_hz);
  w->drop_limit_pa = (float)(DROP_LIMIT_PA_PER_S * w->window_ticks / tick_hz);
}

uint8_t pneumatic_watch_step(pneumatic_watch_t *w, const float p_pa[3], const float q[3],
                             const uint16_t exhaust_duty[3]) {
  for (uint8_t c = 0; c < 3; ++c) {
    if (exhaust_duty[c] != 0) {
      w->closed_ticks[c] = 0;
      continue;
    }
    const uint8_t n = ++w->closed_ticks[c];
    if (n == w->settle_ticks) {
      w->content_start_pa[c] = content_pa(c, p_pa[c], q[c]);
    } else if (n == w->settle_ticks + w->window_ticks) {
      const float now = content_pa(c, p_pa[c], q[c]);
      if (w->content_start_pa[c] - now > w->drop_limit_pa) return FAULT_PNEUMATIC(c);
      w->content_start_pa[c] = now; /* next window */
      w->closed_ticks[c] = w->settle_ticks;
    }
  }
  return FAULT_NONE;
}
