/*
 * placeholder until the control-law issue lands
 *
 * A proportional joint-angle law so the loop runs end to end: valve demand from q_d - q
 * (MCP, PIP, DIP each drive their own chamber), pressure command = the measured pressure.
 */
#include "control/controller.h"

#define PLACEHOLDER_GAIN_PER_RAD 2.0f /* full valve opening at 0.5 rad of error */

void controller_init(controller_t *c) {
  for (int i = 0; i < 3; ++i) c->y_d_prev[i] = 0.0f;
  c->have_prev = 0;
}

static float clamp_unit(float x) {
  if (!(x > -1.0f)) return -1.0f; /* also NaN: vent */
  return x < 1.0f ? x : 1.0f;
}

void controller_step(controller_t *c, const settings_t *s, const ctrl_measurement_t *m,
                     const reference_knot_t *now, const reference_knot_t *next,
                     ctrl_output_t *out) {
  (void)next;
  out->flags = 0;
  for (int j = 0; j < 3; ++j) {
    float p = m->p_pa[j];
    if (!(p >= 0.0f)) p = 0.0f;
    if (p > s->p_max_pa) {
      p = s->p_max_pa;
      out->flags |= CTRL_FLAG_CLAMPED;
    }
    out->p_cmd_pa[j] = p;
    /* Above p_max only exhausting is allowed. */
    float demand = clamp_unit(PLACEHOLDER_GAIN_PER_RAD * (now->q_d[j] - m->q[j]));
    if (m->p_pa[j] >= s->p_max_pa && demand > 0.0f) demand = 0.0f;
    out->valve_demand[j] = demand;
    c->y_d_prev[j] = now->q_d[j];
  }
  c->have_prev = 1;
}
