/*
 * Where the cycles of a control step go: the building blocks of the law timed one by one on
 * the AVR (simavr, Timer1 at clk/1 as in control_bench_avr.c), at the first configuration of
 * the bench trajectory. One line per block: "ph <name> <cycles>", then "done".
 *   make control-phases   ->  build/bench/control_phases.txt
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "control/controller.h"
#include "control/ctl_math.h"
#include "control/ctl_model_kernels.h"
#include "control/kinematics.h"
#include "control/law.h"
#include "control/model.h"
#include "control/model_tables.h"
#include "control/pressure_loop.h"
#include "core/settings.h"
#include "avr_bench_io.h"
#include "control_bench_inputs.h"

static volatile float fa = 0.7f, fb = 1.3f; /* volatile: not folded */
static volatile float sink;
static uint32_t overhead;

#define TIME(name, stmt)                                                              \
  do {                                                                                \
    const uint32_t t0 = cycles_start();                                               \
    stmt;                                                                             \
    printf("ph %s %lu\n", name, (unsigned long)(cycles_now() - t0 - overhead));       \
  } while (0)

/* What happens to the settings between steady_step's two steps: nothing, or a live write
 * (settings_changed), the app telling the controller (controller_settings_changed) or not. */
enum { NO_WRITE, WRITE_UNTOLD, WRITE_TOLD };
static uint8_t write_between = NO_WRITE;

/* One controller_step timed at the bench trajectory's third knot after a step at the second (the
 * steady case: this knot was the last step's `next`); the measured q of the timed step is
 * bench_q[q_at]; first_known: controller_init takes the first step's knot, as the app does. */
static void steady_step(const char *name, settings_t *sd, uint8_t first_known, uint8_t q_at) {
  controller_t c;
  ctrl_measurement_t m;
  reference_knot_t now = {0}, next = {0};
  for (uint8_t i = 0; i < 3; ++i) {
    m.q[i] = bench_q[1][i];
    m.p_q9[i] = 20000L << 9;
    now.q_d[i] = bench_qd[1][i];
    next.q_d[i] = bench_qd[2][i];
    next.tau_ff[i] = 1e-4f;
  }
  controller_init(&c, sd, first_known ? &now : 0);
  ctrl_output_t o;
  controller_step(&c, sd, &m, &now, &next, &o);
  for (uint8_t i = 0; i < 3; ++i) {
    m.q[i] = bench_q[q_at][i];
    now.q_d[i] = bench_qd[2][i];
    next.q_d[i] = bench_qd[3][i];
  }
  if (write_between != NO_WRITE) settings_changed(sd);
  if (write_between == WRITE_TOLD) controller_settings_changed(&c, sd);
  TIME(name, controller_step(&c, sd, &m, &now, &next, &o));
  sink = (float)o.p_cmd_q9[0];
}

int main(void) {
  overhead = bench_io_start();

  float a = fa, b = fb, r, s, c;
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
  TIME("ctl_fixed", an = ctl_fixed(a, 30));
  TIME("ctl_float", r = ctl_float(an, 30));
  sink = r;
  TIME("ctl_sincos_angle", ctl_sincos_angle(an, &s, &c));
  sink = s + c;
  int16_t s15, c15;
  TIME("ctl_sincos_q15", ctl_sincos_q15(an, &s15, &c15));
  int32_t ls, lc;
  TIME("ctl_link_sincos", ctl_link_sincos(1, an, &ls, &lc));
  sink = (float)(s15 + c15) + (float)(ls + lc);
  TIME("ctl_atan2", r = ctl_atan2(a, b));
  sink = r;
  ctl_angle_t qa[3], qn[3], qx[3];
  for (uint8_t i = 0; i < 3; ++i) {
    qa[i] = ctl_angle(q[i]);
    qn[i] = ctl_angle(bench_qd[1][i]);
    qx[i] = ctl_angle(bench_qd[2][i]);
  }
  ctl_pose_fx_t yp, yn;
  TIME("ctl_fk_fx", ctl_fk_fx(qa, &yp));
  sink = (float)yp.x;
  ctl_config_fx_t k;
  TIME("ctl_config_fx (3 Q15 sin/cos)", ctl_config_fx(qa, &k));
  ctl_joint_fx_t j[3];
  TIME("ctl_all_joint_terms_fx", ctl_all_joint_terms_fx(qa, j));
  sink = (float)j[1].tau;
  int16_t jr[6];
  int32_t tau[3];
  TIME("ctl_jr_offdiag (kernel: e12, e13, e23)", ctl_jr_offdiag(&k.s2, j, jr));
  sink = (float)jr[2];
  TIME("ctl_model_fx (tables + (J_R*)^T)", ctl_model_fx(&k, jr, tau));
  int32_t pq[3];
  TIME("ctl_pressures_fx (model + M x + B_R^-1)", ctl_pressures_fx(&k, qa, 0, pq));
  sink = (float)pq[0];
  ctl_model_fx_terms_t mt;
  for (uint8_t i = 0; i < 3; ++i) mt.j[i] = j[i];
  for (uint8_t i = 0; i < 6; ++i) mt.jr[i] = jr[i];
  TIME("ctl_forces_pressures (kernel: forces, M x, B_R^-1)", ctl_forces_pressures(&k.s2, &mt, qa, 0, pq));
  sink = (float)pq[0];

  ctl_fk_fx(qn, &yn);
  const ctl_angle_t qfar[3] = {ctl_angle_add(qx[0], 1L << 20), qx[1], qx[2]};
  const int32_t ff[3] = {1L << 16, 1L << 16, 1L << 16};
  ctl_law_in_t in;
  uint16_t keep[3];
  in.keep = keep;
  for (uint8_t i = 0; i < 3; ++i) {
    in.q[i] = qa[i];
    in.knot[i] = qx[i];
    keep[i] = ctl_keep_q16(0.5f);
  }
  in.knot_now = qn;
  in.y_now = &yn;
  in.dead_beat = 0;
  in.tau_ff = ff;
  ctl_law_out_t out;
  TIME("ctl_law_paper (kv 0.5)", ctl_law_paper(&in, &out));
  TIME("ctl_law_exact (kv 0.5)", ctl_law_exact(&in, &out));
  printf("ph exact_fallback %u\n", out.ik_fallback);
  keep[1] = ctl_keep_q16(0.6f); /* kv differing between the outputs: two Newton steps from the knot */
  TIME("ctl_law_exact (kv 0.5, 0.6 on y)", ctl_law_exact(&in, &out));
  printf("ph exact_kv_per_output_fallback %u\n", out.ik_fallback);
  keep[1] = keep[0];
  TIME("ctl_ik_analytic", ctl_ik_analytic(&out.y_next, qn));
  {
    ctl_fk_terms_t t;
    ctl_pose_fx_t w = out.y_next;
    ctl_angle_t xs[3];
    TIME("ctl_fk_terms", ctl_fk_terms(qx, &t));
    uint8_t so;
    ctl_angle_t q_now[3]; /* qn, which ctl_ik_analytic above overwrote */
    for (uint8_t i = 0; i < 3; ++i) q_now[i] = ctl_angle(bench_qd[1][i]);
    TIME("ctl_ik_second_order (kv 0.5)", so = ctl_ik_second_order(qx, &t, q_now, qa, keep[0], xs));
    printf("ph second_order_declined %u\n", so);
    TIME("ctl_ik_second_order (kv 0.5, declines: q 0.1 rad off)", so = ctl_ik_second_order(qx, &t, qx, qfar, keep[0], xs));
    printf("ph second_order_far_declined %u\n", so);
    ctl_pose_fx_t yq;
    ctl_fk_pose(&t, &yq);
    TIME("ctl_paper_target", ctl_paper_target(qx, &t, &yq, &w, xs));
    TIME("ctl_mul_s32_u16", an = ctl_mul_s32_u16(an, 12345));
    TIME("ctl_mul_s16_s16", an = ctl_mul_s16_s16((int16_t)an, 12345));
    {
      const int16_t da[3] = {(int16_t)an, -12345, 321}, db[3] = {-7, 23456, (int16_t)(an >> 3)};
      TIME("ctl_dot_s16 (3 terms)", an = ctl_dot_s16(da, db, 3));
    }
    TIME("ctl_div_q16", an = ctl_div_q16(683565275UL + (uint32_t)(an & 1), 20000));
    sink = (float)an;
  }
  for (uint8_t i = 0; i < 3; ++i) keep[i] = 0;
  in.dead_beat = 1;
  TIME("ctl_law_paper (kv 1)", ctl_law_paper(&in, &out));
  TIME("ctl_law_exact (kv 1)", ctl_law_exact(&in, &out));
  in.knot[1] = -qx[1]; /* the knot's elbow bent backwards: the mirrored-knot path */
  TIME("ctl_law_exact (kv 1, knot q2 < 0)", ctl_law_exact(&in, &out));
  printf("ph exact_mirror_fallback %u\n", out.ik_fallback);
  in.knot[1] = qx[1];
  settings_t st = {0};
  st.pressure_gain_per_pa = 5e-5f;
  st.p_max_pa = 100000.0f;
  const int32_t pm[3] = {20000L << 9, 20000L << 9, 20000L << 9};
  ctrl_output_t o;
  ctl_loop_gains_t lg;
  TIME("ctl_loop_gains (on a settings change)", ctl_loop_gains(&st, &lg));
  TIME("ctl_pressure_loop_q9", ctl_pressure_loop_q9(&lg, out.p_q9, pm, &o));
  sink = o.valve_demand_q15[0];
  settings_defaults(&st); /* its gain's shift to Q15 is not a whole byte */
  ctl_loop_gains(&st, &lg);
  TIME("ctl_pressure_loop_q9 (the default gain)", ctl_pressure_loop_q9(&lg, out.p_q9, pm, &o));
  sink = o.valve_demand_q15[0];
  {
    /* the controller around the law: the steady step of the bench's defaults */
    settings_t sd;
    settings_defaults(&sd);
    steady_step("controller_step (defaults, exact, steady)", &sd, 0, 1);
    write_between = WRITE_UNTOLD; /* a settings write between the steps, the gains converted in the step */
    steady_step("controller_step (defaults, after a write the step converts)", &sd, 0, 1);
    write_between = WRITE_TOLD; /* the app's console path: converted before the step */
    steady_step("controller_step (defaults, after a write controller_settings_changed took)", &sd, 0, 1);
    write_between = NO_WRITE;
    ctrl_measurement_t m;
    for (uint8_t i = 0; i < 3; ++i) m.q[i] = bench_q[1][i];
    bool fin;
    TIME("ctl_all_finite (3 floats)", fin = ctl_all_finite(m.q, 3));
    sink = fin;
    ctl_angle_t a3[3];
    TIME("3 x ctl_angle", for (uint8_t i = 0; i < 3; ++i) a3[i] = ctl_angle(m.q[i]));
    sink = (float)a3[0];
    TIME("ctl_angles3 (3 angles and the finite check)", fin = ctl_angles3(m.q, a3));
    sink = (float)a3[0] + fin;
    ctl_integral_t it;
    ctl_integral_reset(&it);
    TIME("ctl_integral_step", ctl_integral_step(&it, 655, a3, qn, qx, qa));
    sink = (float)qa[0];
  }
  /* appended rows (stepcut): the mirrored elbow's series, a straight finger's knot */
  in.knot[1] = -ctl_angle(0.02f);
  TIME("ctl_law_exact (kv 1, knot q2 = -0.02 rad: the mirrored series)", ctl_law_exact(&in, &out));
  printf("ph exact_mirror_series_fallback %u\n", out.ik_fallback);
  in.knot[1] = -ctl_angle(0.3f); /* the integral's shift at its clamp on a straight finger */
  TIME("ctl_law_exact (kv 1, knot q2 = -0.3 rad: the series with its q2^5 term)", ctl_law_exact(&in, &out));
  in.knot[1] = qx[1];
  {
    /* appended rows (lead): the sweep's rest, a straight knot with the finger bent a few degrees
     * (the AVR run's slowest steps): the law at a straight knot, the step with the integral's
     * shift cut back on q2 */
    for (uint8_t i = 0; i < 3; ++i) in.knot[i] = ctl_angle(2e-4f);
    TIME("ctl_law_exact (kv 1, a straight knot)", ctl_law_exact(&in, &out));
    settings_t sd;
    settings_defaults(&sd);
    controller_t c;
    controller_init(&c, &sd, 0);
    ctrl_measurement_t m;
    reference_knot_t knot = {0};
    for (uint8_t i = 0; i < 3; ++i) {
      m.q[i] = 0.06f;
      m.p_q9[i] = 5000L << 9;
      knot.q_d[i] = 2e-4f;
      knot.tau_ff[i] = 1e-5f;
    }
    ctrl_output_t o2;
    for (uint8_t k = 0; k < 20; ++k) controller_step(&c, &sd, &m, &knot, &knot, &o2);
    TIME("controller_step (defaults, a straight knot, the finger bent 3.4 deg)", controller_step(&c, &sd, &m, &knot, &knot, &o2));
  }
  {
    /* appended rows (papercut): the steady step of the other configurations the bench runs, as
     * control_bench_avr.c sets them (the defaults with the law forced; kv 0.5 / 1, integral 0) */
    static const struct {
      const char *name;
      uint8_t law, defaults;
      float kv;
    } cfg[] = {{"controller_step (paper, defaults, steady)", LAW_PAPER, 1, 1.0f},
               {"controller_step (paper, kv 1, steady)", LAW_PAPER, 0, 1.0f},
               {"controller_step (paper, kv 0.5, steady)", LAW_PAPER, 0, 0.5f},
               {"controller_step (exact, kv 0.5, steady)", LAW_EXACT, 0, 0.5f}};
    for (uint8_t n = 0; n < sizeof cfg / sizeof cfg[0]; ++n) {
      settings_t sd;
      settings_defaults(&sd);
      sd.law = cfg[n].law;
      if (!cfg[n].defaults) {
        sd.integral_gain = 0.0f;
        for (uint8_t i = 0; i < 3; ++i) sd.kv[i] = cfg[n].kv;
      }
      settings_changed(&sd);
      steady_step(cfg[n].name, &sd, 1, 2);
    }
  }
  bench_io_finish();
  return 0;
}
