/* Valve modulation; see valve_modulator.h. Inside, times are in units of 8 µs (VALVE_MOD_UNIT_US)
 * so that every sum and compare is 16-bit on the AVR (a 100 ms period is 12,500 units). */
#include "drivers/valve_modulator.h"

#include <string.h>

#include "hal/hal.h"

void valve_mod_reset(valve_mod_t *m) {
  memset(m->ch, 0, sizeof m->ch);
  m->decided = false;
}

void valve_mod_init(valve_mod_t *m, const valve_mod_config_t *cfg) {
  m->cfg = *cfg; /* period > 0 (valves.c: at most 100 Hz) */
  /* HAL duty units per time unit in Q16: a coil time becomes a duty with one multiply */
  m->duty_per_unit_q16 = ((uint32_t)HAL_PWM_DUTY_FULL << 16) / m->cfg.period;
  m->last_phase = 0;
  valve_mod_reset(m);
}

/* The pulse for the next period as a signed duty; takes what it delivers off owed (the rest is
 * carried: sigma-delta). */
static int16_t plan_pulse(valve_mod_t *m, int16_t *owed_p, int16_t *live, uint16_t duty_max) {
  const int16_t owed = *owed_p;
  uint16_t open = (uint16_t)(owed < 0 ? -owed : owed);
  *live = 0;
  if (open == 0 || open < m->cfg.fire_at) return 0; /* carried to a later period */
  if (open < m->cfg.min_open) open = m->cfg.min_open;
  uint16_t coil = valve_mod_coil(&m->cfg, open);
  if (coil > m->cfg.period) coil = m->cfg.period;
  uint32_t duty = ((uint32_t)coil * m->duty_per_unit_q16 + 0x8000u) >> 16;
  if (duty >= duty_max) { /* saturated: what is owed beyond the largest pulse is not kept */
    duty = duty_max;
    *owed_p = 0;
  } else {
    *owed_p = (int16_t)(owed < 0 ? owed + (int16_t)open : owed - (int16_t)open);
  }
  *live = (int16_t)coil; /* runs from the next period on */
  return owed < 0 ? -(int16_t)duty : (int16_t)duty;
}

void valve_mod_step(valve_mod_t *m, const int16_t demand_q15[VALVE_MOD_CHAMBERS], uint32_t phase_us,
                    uint16_t duty_max, int16_t duty[VALVE_MOD_CHAMBERS]) {
  const uint16_t phase = (uint16_t)(phase_us / VALVE_MOD_UNIT_US);
  if (phase < m->last_phase) m->decided = false; /* a new period: the planned pulses run */
  m->last_phase = phase;
  /* The last tick that starts before the next period does, with a guard of an eighth of a tick
   * for the write to land in time. */
  const uint16_t guard = m->cfg.tick / 8u;
  const uint16_t remaining = phase < m->cfg.period ? (uint16_t)(m->cfg.period - phase) : 0u;
  const bool decide = !m->decided && remaining > guard && remaining <= m->cfg.tick + guard;
  if (decide) m->decided = true;
  const int16_t limit = (int16_t)m->cfg.period; /* owed stays within one period either way */
  for (uint8_t c = 0; c < VALVE_MOD_CHAMBERS; ++c) {
    int16_t *owed = &m->ch[c].owed, *live = &m->ch[c].live;
    const int16_t d = demand_q15[c];
    const int16_t add = (int16_t)(((uint32_t)(d < 0 ? -(int32_t)d : d) * m->cfg.tick + 0x4000u) >> 15);
    int16_t o = d < 0 ? (int16_t)(*owed - add) : (int16_t)(*owed + add);
    if (o > limit) o = limit;
    if (o < -limit) o = (int16_t)-limit;
    *owed = o;
    duty[c] = VALVE_MOD_KEEP;
    if (decide) {
      duty[c] = plan_pulse(m, owed, live, duty_max);
    } else if (!m->decided && *live != 0 && phase >= (uint16_t)*live) {
      *live = 0; /* the pulse is over: a missed decision must not repeat it */
      duty[c] = 0;
    }
  }
}
