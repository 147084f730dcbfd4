/*
 * The controller of controller.h: the IOFL law selected by settings (paper / exact), the
 * RNEA feed-forward, then the inner pressure loop. Every input is checked before use and
 * every output after: a non-finite value anywhere vents all chambers (CTRL_FLAG_NONFINITE).
 * The floats are converted once on the way in (angles, torques, gains); the law, the pressure
 * loop, the measured pressures and the outputs are integers (docs/control.md).
 */
#include "control/controller.h"

#include <stddef.h>
#include <string.h>

#include "control/ctl_math.h"
#include "control/integral.h"
#include "control/law.h"
#include "control/model.h"
#include "control/pressure_loop.h"
#include "core/float_bits.h"

/* three floats bitwise equal (three word xors, no loop) */
static bool same_floats3(const float a[3], const float b[3]) {
  return ((float_bits(a[0]) ^ float_bits(b[0])) | (float_bits(a[1]) ^ float_bits(b[1])) |
          (float_bits(a[2]) ^ float_bits(b[2]))) == 0;
}

/* dst = src for three floats and for a pose, word by word (a struct or memcpy copy is a byte
 * loop on the AVR: 7 cycles a byte) */
static void copy_floats3(float dst[3], const float src[3]) {
  dst[0] = src[0];
  dst[1] = src[1];
  dst[2] = src[2];
}
static void copy_pose(ctl_pose_fx_t *dst, const ctl_pose_fx_t *src) {
  dst->x = src->x;
  dst->y = src->y;
  dst->th = src->th;
}

/* a == b for three angles (word compares: no loop) */
static bool same_angles(const ctl_angle_t a[3], const ctl_angle_t b[3]) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* The knot of this tick: the previous tick's `next` when it is the same (the usual case: the
 * stream advances by one knot per tick), compared bitwise (finite, checked). */
static uint8_t knot_is_prev(const controller_t *c, const float q_d[3]) {
  _Static_assert(sizeof c->q_d_prev == 3 * sizeof(float), "the knot is three floats");
  return c->have_prev && same_floats3(q_d, c->q_d_prev);
}

/* The per-tick inputs, converted and checked in one pass each (ctl_angles3, ctl_torques_q30):
 * q, the next knot into its slot (read only once the step succeeds: a failed step clears
 * have_prev), its feed-forward torques, and this tick's knot only when it is not the last tick's
 * `next` (checked then; its slot and pose refilled). The settings' floats are checked in
 * update_gains, when they change. */
static bool inputs_converted(controller_t *c, const ctrl_measurement_t *m, const reference_knot_t *now,
                             bool now_is_prev, const reference_knot_t *next, ctl_angle_t q[3]) {
  if (!ctl_angles3(m->q, q) || !ctl_angles3(next->q_d, c->a_d[c->now_slot ^ 1]) ||
      !ctl_torques_q30(next->tau_ff, c->tau_ff_q30))
    return false;
  if (now_is_prev) return true;
  c->y_valid = 0;
  return ctl_angles3(now->q_d, c->a_d[c->now_slot]);
}

_Static_assert(offsetof(settings_t, integral_gain) == offsetof(settings_t, kv) + 3 * sizeof(float) &&
                   offsetof(settings_t, pressure_gain_per_pa) == offsetof(settings_t, p_max_pa) + sizeof(float),
               "update_gains checks kv and integral_gain, p_max_pa and pressure_gain_per_pa as two float runs");

/* The gains in fixed point from s, and where they came from. False (and the cache left
 * invalid) for a non-finite setting: each step tries again, and vents, until it is fixed. */
static bool update_gains(controller_t *c, const settings_t *s) {
  c->gains_valid = 0;
  if (!ctl_all_finite(s->kv, 4) || !ctl_all_finite(&s->p_max_pa, 2)) return false; /* two runs of floats */
  ctl_loop_gains(s, &c->loop);
  c->dead_beat = 1;
  for (uint8_t i = 0; i < 3; ++i) {
    c->keep_q16[i] = ctl_keep_q16(s->kv[i]);
    if (c->keep_q16[i]) c->dead_beat = 0;
  }
  c->gain_q16 = ctl_integral_gain_q16(s->integral_gain);
  c->gains_from = s;
  c->gains_revision = s->revision;
  c->gains_valid = 1;
  return true;
}

/* The cached gains are s's as it is now: converted from s, and no write since. */
static bool gains_current(const controller_t *c, const settings_t *s) {
  return c->gains_valid && c->gains_from == s && c->gains_revision == s->revision;
}

void controller_settings_changed(controller_t *c, const settings_t *s) { update_gains(c, s); }

void controller_init(controller_t *c, const settings_t *s, const reference_knot_t *first) {
  memset(c, 0, sizeof *c);
  ctl_integral_reset(&c->integral);
  update_gains(c, s);
  if (first && ctl_angles3(first->q_d, c->a_d[c->now_slot])) { /* what a step does with its `next` */
    memcpy(c->q_d_prev, first->q_d, sizeof c->q_d_prev);
    c->have_prev = 1;
  }
}

void controller_step(controller_t *c, const settings_t *s, const ctrl_measurement_t *m,
                     const reference_knot_t *now, const reference_knot_t *next, ctrl_output_t *out) {
  out->flags = 0;
  const bool now_is_prev = knot_is_prev(c, now->q_d);
  ctl_law_in_t in;
  if (!inputs_converted(c, m, now, now_is_prev, next, in.q) || (!gains_current(c, s) && !update_gains(c, s))) {
    ctl_vent(out);
    out->flags = CTRL_FLAG_NONFINITE;
    c->have_prev = 0;
    return;
  }
  /* this tick's knot is usually the last tick's `next`: its angles (and its pose, once
   * computed) are kept in c, and filled there in place when it is not */
  const ctl_angle_t *a_now = c->a_d[c->now_slot], *a_next = c->a_d[c->now_slot ^ 1];
  ctl_pose_fx_t *y_now = &c->y_d_prev;
  /* The reference of z_k (read with kv < 1 only; docs/control.md, "The shifted reference"):
   * the exact law's is the pose the last step aimed at, h(q_d,k + s_k) (its shifted knot, and
   * its y_next, cached), s_k the shift before this step's update; the paper law's stays
   * h(q_d,k): its linearised step passes only part of a shift on each tick. */
  ctl_angle_t k_now[3];
  if (!c->dead_beat) { /* kv = 1: neither knot_now nor y_now is read (and knot_now not set) */
    in.knot_now = k_now;
    const ctl_angle_t *ref = a_now;
    if (s->law != LAW_PAPER) {
      for (uint8_t i = 0; i < 3; ++i) k_now[i] = ctl_angle_add(a_now[i], c->integral.shift[i]);
      ref = k_now;
    }
    if (!c->y_valid) {
      ctl_fk_fx(ref, y_now);
      c->y_valid = 1;
    }
  }
  in.y_now = y_now;
  ctl_integral_step(&c->integral, c->gain_q16, in.q, a_now, a_next, in.knot);
  ctl_integral_keep_on_branch(&c->integral, a_next, in.knot);
  in.dead_beat = c->dead_beat;
  in.keep = c->keep_q16;
  in.tau_ff = s->feedforward ? c->tau_ff_q30 : 0;

  ctl_law_out_t *law = &c->law;
  if (s->law == LAW_PAPER)
    ctl_law_paper(&in, law);
  else
    ctl_law_exact(&in, law);

  /* next tick's `now` (the law has read this tick's from c): its angles, and the pose this
   * step aimed at, h(in.knot) = h(a_next + s_k+1), when the law computed it: the exact law's
   * next reference (in.knot is a_next plus the shift exactly, branch clamp included), the
   * paper law's when there is no shift; kv = 1 never reads it */
  copy_floats3(c->q_d_prev, next->q_d);
  c->now_slot ^= 1;
  c->y_valid = law->y_next_valid && !c->dead_beat && (s->law != LAW_PAPER || same_angles(in.knot, a_next));
  if (c->y_valid) copy_pose(&c->y_d_prev, &law->y_next);
  c->have_prev = 1;

  if (law->singular) out->flags |= CTRL_FLAG_SINGULAR;
  /* the law's pressures are integers (finite by construction), and so are the loop's outputs */
  ctl_pressure_loop_q9(&c->loop, law->p_q9, m->p_q9, out);
  ctl_integral_note_output(&c->integral, out->p_cmd_q9, c->loop.p_cmd_max_q9);
}

float ctrl_p_cmd_pa(const ctrl_output_t *out, uint8_t chamber) { return ctl_float(out->p_cmd_q9[chamber], 9); }

float ctrl_valve_demand(const ctrl_output_t *out, uint8_t chamber) {
  return ctl_float(out->valve_demand_q15[chamber], 15);
}
