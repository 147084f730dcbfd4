/*
 * The program make control-profile runs under tools/control/pc_profile: PROFILE_STEPS steady
 * controller steps of one configuration (as control_phases_avr.c's rows: the bench trajectory's
 * third knot after a step at the second), each from the same controller state, so that every
 * step does the same work. The configuration: PROFILE_LAW (LAW_PAPER / LAW_EXACT), and kv and
 * the integral gain from PROFILE_KV / PROFILE_KI when defined (else the settings' defaults),
 * the y output's kv from PROFILE_KV_Y when defined (kv differing between the outputs).
 * cli + sleep ends the run.
 */
#include <avr/interrupt.h>
#include <avr/sleep.h>
#include <stdint.h>

#include "control/controller.h"
#include "control_bench_inputs.h"

#ifndef PROFILE_LAW
#define PROFILE_LAW LAW_EXACT
#endif
#define PROFILE_STEPS 64

static volatile int32_t sink; /* keeps the results alive */

int main(void) {
  settings_t s;
  settings_defaults(&s);
  s.law = PROFILE_LAW;
#ifdef PROFILE_KV
  for (uint8_t i = 0; i < 3; ++i) s.kv[i] = PROFILE_KV;
#endif
#ifdef PROFILE_KV_Y
  s.kv[1] = PROFILE_KV_Y;
#endif
#ifdef PROFILE_KI
  s.integral_gain = PROFILE_KI;
#endif
  settings_changed(&s);
  ctrl_measurement_t m;
  reference_knot_t now = {0}, next = {0};
  for (uint8_t i = 0; i < 3; ++i) {
    m.q[i] = bench_q[1][i];
    m.qd[i] = 0.0f;
    m.p_q9[i] = 20000L << 9;
    now.q_d[i] = bench_qd[1][i];
    next.q_d[i] = bench_qd[2][i];
    next.tau_ff[i] = 1e-4f;
  }
  controller_t first;
  controller_init(&first, &s, &now);
  ctrl_output_t o;
  controller_step(&first, &s, &m, &now, &next, &o);
  for (uint8_t i = 0; i < 3; ++i) {
    m.q[i] = bench_q[2][i];
    now.q_d[i] = bench_qd[2][i];
    next.q_d[i] = bench_qd[3][i];
  }
  for (uint8_t k = 0; k < PROFILE_STEPS; ++k) {
    controller_t c = first; /* outside the profiled call */
    controller_step(&c, &s, &m, &now, &next, &o);
    sink = o.p_cmd_q9[0];
  }
  cli();
  sleep_cpu();
  return 0;
}
