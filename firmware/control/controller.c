/*
 * The controller of controller.h: the IOFL law selected by settings (paper / exact), the
 * RNEA feed-forward, then the inner pressure loop. Every input is checked before use and
 * every output after: a non-finite value anywhere vents all chambers (CTRL_FLAG_NONFINITE).
 */
#include "control/controller.h"

#include <string.h>

#include "control/ctl_math.h"
#include "control/integral.h"
#include "control/law.h"
#include "control/model.h"
#include "control/pressure_loop.h"

void controller_init(controller_t *c) {
  for (int i = 0; i < 3; ++i) {
    c->y_d_prev[i] = 0.0f;
    c->q_d_prev[i] = 0.0f;
  }
  c->have_prev = 0;
  ctl_integral_reset(&c->integral);
}

/* FK of a desired configuration, reusing the previous tick's FK of `next` when it is the
 * same knot (the usual case: the stream advances by one knot per tick). */
static void desired_pose(controller_t *c, const float q_d[3], float y[3]) {
  /* bitwise: the same knot is the same bits (finite, checked), without soft-float compares */
  if (c->have_prev && memcmp(q_d, c->q_d_prev, sizeof c->q_d_prev) == 0) {
    for (int i = 0; i < 3; ++i) y[i] = c->y_d_prev[i];
    return;
  }
  ctl_fk_q(q_d, y);
}

static bool inputs_finite(const settings_t *s, const ctrl_measurement_t *m, const reference_knot_t *now,
                          const reference_knot_t *next) {
  return ctl_all_finite(m->q, 3) && ctl_all_finite(m->p_pa, 3) && ctl_all_finite(now->q_d, 3) &&
         ctl_all_finite(next->q_d, 3) && ctl_all_finite(next->tau_ff, 3) && ctl_all_finite(s->kv, 3) && ctl_all_finite(&s->integral_gain, 1) &&
         ctl_all_finite(&s->pressure_gain_per_pa, 1) && ctl_all_finite(&s->p_max_pa, 1);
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
  float y_now[3], y_next[3], q_next[3];
  ctl_integral_step(&c->integral, s->integral_gain, m->q, now->q_d, next->q_d, q_next);
  desired_pose(c, now->q_d, y_now);
  desired_pose(c, q_next, y_next);
  for (int i = 0; i < 3; ++i) {
    c->q_d_prev[i] = q_next[i];
    c->y_d_prev[i] = y_next[i];
  }
  c->have_prev = 1;

  const ctl_law_in_t in = {m->q, y_now, y_next, s->kv, s->feedforward ? next->tau_ff : 0};
  ctl_law_out_t law;
  if (s->law == LAW_PAPER)
    ctl_law_paper(&in, &law);
  else
    ctl_law_exact(&in, &law);
  if (!ctl_all_finite(law.p, 3)) {
    ctl_vent(out);
    out->flags = CTRL_FLAG_NONFINITE;
    return;
  }
  if (law.singular) out->flags |= CTRL_FLAG_SINGULAR;
  ctl_pressure_loop(s, law.p, m->p_pa, out);
  ctl_integral_note_output(&c->integral, out->p_cmd_pa, ctl_p_max(s) * CTL_P_CMD_SHARE);
}
