/*
 * Where the cycles of a control step go: the building blocks of the law timed one by one on
 * the AVR (simavr, Timer1 at clk/1 as in control_bench_avr.c), at the first configuration of
 * the bench trajectory. One line per block: "ph <name> <cycles>", then "done".
 *   make control-phases   ->  build/bench/control_phases.txt
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "control/controller.h"
#include "control/ctl_math.h"
#include "control/law.h"
#include "control/model.h"
#include "control/model_tables.h"
#include "control/pressure_loop.h"
#include "avr_bench_io.h"
#include "control_bench_inputs.h"

static volatile float fa = 0.7f, fb = 1.3f; /* volatile: not folded */
static volatile float sink;
static uint32_t overhead;

#define TIME(name, stmt)                                                              \
  do {                                                                                \
    const uint32_t t0 = cycles_now();                                                 \
    stmt;                                                                             \
    printf("ph %s %lu\n", name, (unsigned long)(cycles_now() - t0 - overhead));       \
  } while (0)

int main(void) {
  overhead = bench_io_start();

  float a = fa, b = fb, r, s, c, y[3], yn[3], yx[3];
  const float *q = bench_q[1];
  TIME("fmul", r = a * b);
  sink = r;
  TIME("fadd", r = a + b);
  sink = r;
  TIME("fdiv", r = a / b);
  sink = r;
  TIME("sqrtf", r = sqrtf(b));
  sink = r;
  ctl_angle_t an;
  TIME("ctl_angle", an = ctl_angle(a));
  TIME("ctl_sincos_angle", ctl_sincos_angle(an, &s, &c));
  sink = s + c;
  TIME("ctl_atan2", r = ctl_atan2(a, b));
  sink = r;
  ctl_kin_t k;
  TIME("ctl_kin_from_q", ctl_kin_from_q(q, &k));
  TIME("ctl_fk (from a kin)", ctl_fk(&k, y));
  TIME("ctl_fk_q", ctl_fk_q(q, y));
  sink = y[0];
  ctl_joint_terms_t j[3];
  TIME("ctl_all_joint_terms", ctl_all_joint_terms(k.a, j));
  sink = j[1].tau;
  ctl_model_terms_t m;
  TIME("ctl_model_terms", ctl_model_terms(&k, &m));
  TIME("ctl_coupling_apply", ctl_coupling_apply(&k, m.jr, q, y));
  sink = y[0];

  ctl_fk_q(bench_qd[1], yn);
  ctl_fk_q(bench_qd[2], yx);
  const float kv[3] = {0.5f, 0.5f, 0.5f}, ff[3] = {1e-4f, 1e-4f, 1e-4f};
  const ctl_law_in_t in = {q, yn, yx, kv, ff};
  ctl_law_out_t out;
  TIME("ctl_law_paper", ctl_law_paper(&in, &out));
  TIME("ctl_law_exact", ctl_law_exact(&in, &out));
  settings_t st = {0};
  st.pressure_gain_per_pa = 5e-5f;
  st.p_max_pa = 100000.0f;
  const float pm[3] = {20000.0f, 20000.0f, 20000.0f};
  ctrl_output_t o;
  TIME("ctl_pressure_loop", ctl_pressure_loop(&st, out.p, pm, &o));
  sink = o.valve_demand[0];
  printf("done\n");
  while (!(UCSR0A & _BV(TXC0)) && !(UCSR0A & _BV(UDRE0))) {
  }
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
