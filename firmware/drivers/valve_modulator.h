/*
 * Valve modulation: the pressure loop's signed demand (+ inflate, - exhaust, as a fraction of
 * the time a valve should be open) becomes one pulse per PWM period per chamber.
 *   - Dead-time compensation: the solenoid opens pull_in after its coil is energised and closes
 *     drop_out after it is released, so a coil time t gives an opening t - pull_in + drop_out
 *     (none at all when t < pull_in). The modulator plans openings and drives coil times.
 *   - Carry-over (sigma-delta): the demanded opening accumulates tick by tick; a pulse fires
 *     once fire_at is owed (rounded up to the smallest opening, min_open), and what it delivers
 *     is taken off (the owed may go negative), so demands below one quantum are delivered later
 *     instead of being lost.
 *   - Once per PWM period: the pulse for the next period is decided at the last tick before
 *     that period starts (the board's compare value is double-buffered and takes effect at the
 *     next period), and the channels are written to 0 once the running pulse is over, so a
 *     missed decision never repeats an old pulse. Needs a tick shorter than the period
 *     (defaults: 5 ms and 20 ms).
 * Integer arithmetic, 16-bit in the tick.
 */
#ifndef EXO_VALVE_MODULATOR_H
#define EXO_VALVE_MODULATOR_H

#include <stdbool.h>
#include <stdint.h>

#define VALVE_MOD_CHAMBERS 3

#define VALVE_MOD_UNIT_US 8u /* time unit: 16-bit sums (a 100 ms period is 12,500 units) */
#define VALVE_MOD_UNITS_PER_S (1000000ul / VALVE_MOD_UNIT_US)

/* Times in units of VALVE_MOD_UNIT_US. */
typedef struct {
  uint16_t period;   /* PWM period */
  uint16_t tick;     /* control tick */
  uint16_t pull_in;  /* coil on -> valve open (the firmware's knowledge of the valve) */
  uint16_t drop_out; /* coil off -> valve closed */
  uint16_t min_open; /* smallest effective opening fired (> drop_out: the shortest there is) */
  uint16_t fire_at;  /* owed opening that fires a pulse (<= min_open: rounds up to it) */
} valve_mod_config_t;

typedef struct {
  valve_mod_config_t cfg;
  uint32_t duty_per_unit_q16; /* HAL duty units per time unit, Q16 */
  struct {
    int16_t owed; /* opening demanded and not yet delivered, + inflate */
    int16_t live; /* coil time of the pulse running (or, after the decision, of the next); 0: none */
  } ch[VALVE_MOD_CHAMBERS];
  uint16_t last_phase;
  bool decided; /* this period's pulse is planned */
} valve_mod_t;

/* A tick's duty for a chamber that leaves both of its channels as they are. */
#define VALVE_MOD_KEEP INT16_MIN

/* cfg is copied; a fresh state owes nothing and plans nothing. */
void valve_mod_init(valve_mod_t *m, const valve_mod_config_t *cfg);
/* Forgets what is owed and planned (after the safe state: the next pulse starts from zero). */
void valve_mod_reset(valve_mod_t *m);
/* One control tick. demand_q15: -32767..32767 (+-1 = open all the time); phase_us: time since
 * the current PWM period began (hal_pwm_phase_us); duty_max: largest coil duty in HAL units.
 * Sets duty[] to the signed duty to write for each chamber (+ inflate, - exhaust, 0 both
 * closed) or VALVE_MOD_KEEP. */
void valve_mod_step(valve_mod_t *m, const int16_t demand_q15[VALVE_MOD_CHAMBERS], uint32_t phase_us,
                    uint16_t duty_max, int16_t duty[VALVE_MOD_CHAMBERS]);
/* The coil time that gives an effective opening `open` (dead-time compensation):
 * open = coil - pull_in + drop_out for coil > pull_in. */
static inline uint16_t valve_mod_coil(const valve_mod_config_t *cfg, uint16_t open) {
  if (open == 0) return 0;
  const uint16_t coil = (uint16_t)(open + cfg->pull_in);
  return coil > cfg->drop_out ? (uint16_t)(coil - cfg->drop_out) : 0u;
}

#endif /* EXO_VALVE_MODULATOR_H */
