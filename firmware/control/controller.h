/*
 * The controller as the main loop sees it: measured joint angles and chamber pressures in,
 * pressure commands and signed valve demands out, once per control tick.
 *
 * Implemented in firmware/control/ (the IOFL law of the exo-digit paper, Eq. 12-21, plus the
 * inner pressure loop of its Section 4). Portable C, no AVR header: float angles in, the
 * pressures in fixed point as the sensors give them; the step in fixed point, and its outputs too, in the units the valve driver and the
 * integral take (docs/control.md): floats only where a person reads them (ctrl_p_cmd_pa).
 */
#ifndef EXO_CONTROLLER_H
#define EXO_CONTROLLER_H

#include <stdint.h>

#include "control/integral.h"
#include "control/kinematics.h"
#include "control/law.h"
#include "core/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One knot of the reference stream (serial-link frames, host RNEA). */
typedef struct {
  float t_s;       /* time of the knot, s */
  float q_d[3];    /* desired joint angles MCP, PIP, DIP, rad */
  float qd_d[3];   /* rad/s */
  float qdd_d[3];  /* rad/s^2 */
  float tau_ff[3]; /* dynamics feed-forward on the three soft segments, N·m */
} reference_knot_t;

typedef struct {
  float q[3];        /* fused joint angles, rad */
  float qd[3];       /* joint rates, rad/s */
  int32_t p_q9[3];   /* chamber gauge pressures, 2^-9 Pa (as the MPRLS driver gives them) */
} ctrl_measurement_t;

#define CTRL_FLAG_SINGULAR 0x01u  /* det L_G h (or the model Jacobian) too small: held */
#define CTRL_FLAG_CLAMPED 0x02u   /* a pressure command hit 0 or p_max */
#define CTRL_FLAG_NONFINITE 0x04u /* a non-finite intermediate was caught: vented */

#define CTRL_DEMAND_FULL 32767 /* |valve_demand_q15| at a fully open valve */

typedef struct {
  int32_t p_cmd_q9[3];         /* pressure the law asks for, within [0, CTL_P_CMD_SHARE p_max], 2^-9 Pa */
  int16_t valve_demand_q15[3]; /* -CTRL_DEMAND_FULL (exhaust fully open) .. +CTRL_DEMAND_FULL (inflate), 2^-15 */
  uint8_t flags;               /* CTRL_FLAG_* */
} ctrl_output_t;

/* The outputs as a person reads them (status, tests): Pa, and the demand in [-1, 1]. */
float ctrl_p_cmd_pa(const ctrl_output_t *out, uint8_t chamber);
float ctrl_valve_demand(const ctrl_output_t *out, uint8_t chamber);

/* The pressure loop's settings as the control step takes them (control/pressure_loop.h),
 * converted when the settings change. */
typedef struct {
  int32_t p_cmd_max_q9; /* CTL_P_CMD_SHARE p_max, 2^-9 Pa */
  /* the pressure gain as an integer product: demand 2^-demand_frac = (dp 2^-9 Pa x gain_m) >> 16,
   * so gain = gain_m 2^-(demand_frac + 7) /Pa (gain_m rounded to 16 bits: <= 2^-16 relative) */
  uint16_t gain_m;
  uint8_t demand_frac; /* <= CTL_DEMAND_FRAC_MAX */
} ctl_loop_gains_t;

/* Per-run state of the law: the last `next` knot, reused as `now` (its angles, and the pose
 * the last step aimed at, once computed), and the integral action. */
typedef struct {
  /* the step's scratch: the law's output and tau_ff in Q30, here and not in the step's stack
   * frame, which the AVR reaches directly for 63 bytes only (each access beyond costs a pointer
   * adjustment) */
  ctl_law_out_t law;
  int32_t tau_ff_q30[3];
  float q_d_prev[3];         /* that knot's q_d, to recognise it (bitwise) */
  ctl_angle_t a_d[2][3];     /* its table angles in a_d[now_slot], the step's next knot's in the
                              * other (the slots swap instead of a copy) */
  uint8_t now_slot;
  ctl_pose_fx_t y_d_prev;    /* the reference pose of this tick's knot when y_valid: exact law
                              * h(q_d_prev + integral shift), the pose the last step aimed at
                              * (its y_next); paper law h(q_d_prev) */
  uint8_t have_prev;
  uint8_t y_valid;
  ctl_integral_t integral;   /* joint-error integral (control/integral.h) */
  /* the gains as the fixed-point step takes them, converted by controller_init and again when
   * the settings' revision moves (a live write, settings.h) */
  const settings_t *gains_from; /* the settings they came from, and its revision then */
  uint8_t gains_revision;
  uint8_t gains_valid;
  uint16_t keep_q16[3];       /* 1 - kv */
  uint16_t gain_q16;          /* integral gain */
  uint8_t dead_beat;          /* every kv is 1 */
  ctl_loop_gains_t loop;      /* control/pressure_loop.h */
} controller_t;

/* A new run (every entry into RUN): no integral, the gains converted from s (off the control
 * step; a non-finite setting leaves them invalid and the first step vents), and the knot the
 * first step will take as `now` (first, when known; NULL: none) converted as a last step's
 * `next` would have been, so the first step costs what the others do. A different `now` (or a
 * non-finite `first`) is converted by the step, as without it. */
void controller_init(controller_t *c, const settings_t *s, const reference_knot_t *first);
/* The settings s changed (a write while running): the gains are converted from s now, so that
 * the next step finds them current and costs what a steady step costs. Without this call the
 * step converts them itself. */
void controller_settings_changed(controller_t *c, const settings_t *s);
/* One step. `now` is the knot for this tick, `next` the knot for the next tick (y_d_{k+1});
 * the feed-forward used is next->tau_ff (the torque for the configuration being reached).
 * The gains are converted again when s is not the settings they came from or its revision
 * moved: a write of s's gains between steps must go through the settings module (or call
 * settings_changed), or the step keeps the old gains.
 * Never writes a non-finite value to `out`: a non-finite input or intermediate vents. */
void controller_step(controller_t *c, const settings_t *s, const ctrl_measurement_t *m,
                     const reference_knot_t *now, const reference_knot_t *next,
                     ctrl_output_t *out);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CONTROLLER_H */
