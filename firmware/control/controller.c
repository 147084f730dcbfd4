/*
 * The controller of controller.h: the IOFL law selected by settings (paper / exact), the
 * RNEA feed-forward, then the inner pressure loop. Every input is checked before use and
 * every output after: a non-finite value anywhere vents all chambers (CTRL_FLAG_NONFINITE).
 * The floats are converted once on the way in (angles, torques, gains) and once on the way
 * out (pressures); the law in between is integer arithmetic (docs/control.md).
 */
#include "control/controller.h"

#include <string.h>

#include "control/ctl_math.h"
#include "control/integral.h"
#include "control/law.h"
#include "control/model.h"
#include "control/pressure_loop.h"

void controller_init(controller_t *c) {
  memset(c, 0, sizeof *c);
  ctl_integral_reset(&c->integral);
}

static bool inputs_finite(const settings_t *s, const ctrl_measurement_t *m, const reference_knot_t *now,
                          const reference_knot_t *next) {
  return ctl_all_finite(m->q, 3) && ctl_all_finite(m->p_pa, 3) && ctl_all_finite(now->q_d, 3) &&
         ctl_all_finite(next->q_d, 3) && ctl_all_finite(next->tau_ff, 3) && ctl_all_finite(s->kv, 3) &&
         ctl_all_finite(&s->integral_gain, 1) && ctl_all_finite(&s->pressure_gain_per_pa, 1) &&
         ctl_all_finite(&s->p_max_pa, 1);
}

static void angles(const float q[3], ctl_angle_t a[3]) {
  for (uint8_t i = 0; i < 3; ++i) a[i] = ctl_angle(q[i]);
}

static int32_t torque_q30(float tau) {
  const int32_t t = ctl_fixed(tau, 30);
  return t > CTL_TAU_FF_MAX_Q30 ? CTL_TAU_FF_MAX_Q30 : (t < -CTL_TAU_FF_MAX_Q30 ? -CTL_TAU_FF_MAX_Q30 : t);
}

/* The knot of this tick: the previous tick's `next` when it is the same (the usual case: the
 * stream advances by one knot per tick), compared bitwise (finite, checked). */
static uint8_t knot_is_prev(const controller_t *c, const float q_d[3]) {
  return c->have_prev && memcmp(q_d, c->q_d_prev, sizeof c->q_d_prev) == 0;
}

/* The gains in fixed point, converted again only when the settings changed (bitwise). */
static void update_gains(controller_t *c, const settings_t *s) {
  if (c->gains_valid && memcmp(c->kv, s->kv, sizeof c->kv) == 0 &&
      memcmp(&c->integral_gain, &s->integral_gain, sizeof c->integral_gain) == 0 &&
      memcmp(&c->p_max_pa, &s->p_max_pa, sizeof c->p_max_pa) == 0 &&
      memcmp(&c->pressure_gain_per_pa, &s->pressure_gain_per_pa, sizeof c->pressure_gain_per_pa) == 0)
    return;
  memcpy(c->kv, s->kv, sizeof c->kv);
  c->integral_gain = s->integral_gain;
  c->p_max_pa = s->p_max_pa;
  c->pressure_gain_per_pa = s->pressure_gain_per_pa;
  ctl_loop_gains(s, &c->loop);
  c->dead_beat = 1;
  for (uint8_t i = 0; i < 3; ++i) {
    c->keep_q16[i] = ctl_keep_q16(s->kv[i]);
    if (c->keep_q16[i]) c->dead_beat = 0;
  }
  c->gain_q16 = ctl_integral_gain_q16(s->integral_gain);
  c->gains_valid = 1;
}

void controller_step(controller_t *c, const settings_t *s, const ctrl_measurement_t *m,
                     const reference_knot_t *now, const reference_knot_t *next, ctrl_output_t *out) {
  out->flags = 0;
  if (!inputs_finite(s, m, now, next)) {
    ctl_vent(out);
    out->flags = CTRL_FLAG_NONFINITE;
    c->have_prev = 0;
    return;
  }
  ctl_law_in_t in;
  ctl_angle_t a_now[3], a_next[3];
  ctl_pose_fx_t y_now;
  int32_t tau_ff[3];
  angles(m->q, in.q);
  angles(next->q_d, a_next);
  const uint8_t same = knot_is_prev(c, now->q_d);
  if (same)
    memcpy(a_now, c->a_d_prev, sizeof a_now);
  else
    angles(now->q_d, a_now);
  update_gains(c, s);
  ctl_integral_step(&c->integral, c->gain_q16, in.q, a_now, a_next, in.knot);
  in.dead_beat = c->dead_beat;
  for (uint8_t i = 0; i < 3; ++i) {
    in.keep[i] = c->keep_q16[i];
    tau_ff[i] = torque_q30(next->tau_ff[i]);
  }
  in.tau_ff = s->feedforward ? tau_ff : 0;
  /* y_d_k = h(q_d at k): only the paper law and kv < 1 read it */
  in.knot_now = a_now;
  in.y_now = &y_now;
  if (s->law == LAW_PAPER || !in.dead_beat) {
    if (same && c->y_valid)
      y_now = c->y_d_prev;
    else
      ctl_fk_fx(a_now, &y_now);
  }

  ctl_law_out_t law;
  if (s->law == LAW_PAPER)
    ctl_law_paper(&in, &law);
  else
    ctl_law_exact(&in, &law);

  /* next tick's `now`: its angles, and its pose when the law computed it for the same knot
   * (no integral shift) */
  memcpy(c->q_d_prev, next->q_d, sizeof c->q_d_prev);
  memcpy(c->a_d_prev, a_next, sizeof a_next);
  c->y_valid = law.y_next_valid && memcmp(in.knot, a_next, sizeof a_next) == 0;
  if (c->y_valid) c->y_d_prev = law.y_next;
  c->have_prev = 1;

  if (law.singular) out->flags |= CTRL_FLAG_SINGULAR;
  /* the law's pressures are integers (finite by construction); the loop's outputs are
   * clamped floats of finite inputs */
  ctl_pressure_loop_q9(&c->loop, law.p_q9, m->p_pa, out);
  ctl_integral_note_output(&c->integral, out->p_cmd_pa, c->loop.p_cmd_max_pa);
}
