/*
 * Pneumatic supervision in RUN: a chamber whose pressure falls fast while its exhaust valve has
 * been closed is losing air where it should not: a leak (the pressure drops between inflate
 * pulses) or a lost supply (an open inflate valve connects the chamber to an empty line).
 * The drop is taken in the chamber's air, not its pressure: with the exhaust closed the
 * chamber's growth with bending lowers its pressure too (a valve pulse can jerk a joint by
 * several degrees in a few ticks), so the pressure is scaled by the volume model of the
 * parameter file at the measured joint angle ([pneumatics] chamber_volume_*).
 */
#ifndef EXO_PNEUMATIC_WATCH_H
#define EXO_PNEUMATIC_WATCH_H

#include <stdint.h>

#include "core/supervisor.h" /* FAULT_PNEUMATIC */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  float content_start_pa[3]; /* the chamber's air at the start of the current window */
  uint8_t closed_ticks[3]; /* ticks in a row with the exhaust valve closed (wraps to settle_ticks) */
  /* [loop] leak_* of the parameter file in ticks of the loop rate the watch was reset for */
  uint8_t settle_ticks;  /* exhaust closed this long first (its release delay) */
  uint8_t window_ticks;  /* then the drop is measured over windows of this many ticks */
  float drop_limit_pa;   /* per window */
} pneumatic_watch_t;

/* Starts the watch afresh for a loop at tick_hz (> 0). */
void pneumatic_watch_reset(pneumatic_watch_t *w, uint16_t tick_hz);
/* One tick: the chamber pressures and joint angles just measured and the exhaust duties that
 * were applied during the tick that led to them. FAULT_PNEUMATIC(c) for the first failing
 * chamber, else FAULT_NONE. */
uint8_t pneumatic_watch_step(pneumatic_watch_t *w, const float p_pa[3], const float q[3],
                             const uint16_t exhaust_duty[3]);

#ifdef __cplusplus
}
#endif

#endif /* EXO_PNEUMATIC_WATCH_H */
