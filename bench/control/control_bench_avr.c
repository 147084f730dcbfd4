/*
 * AVR cycle benchmark of one control step (law + pressure loop + input checks), run in simavr:
 *   simavr -m atmega2560 -f 16000000 control_bench.elf   (USART0 on stderr)
 * It also checks its pressures against the double twin's (bench_p_expected_pa, one table per
 * kv of bench_kv, without the integral action).
 * Timer1 runs at clk/1; its overflows are counted by polling (avr_bench_io.h: no interrupt
 * adds to a step), so a step below 32 768 cycles is timed exactly (the empty-call overhead is
 * measured and subtracted). Configurations, for
 * each law: 0 .. BENCH_CHECKED - 1 = the kv of bench_kv (0.5; 1; 0.5 with y's 0.6), integral
 * gain 0 and checked against the twin; BENCH_CHECKED = the settings' defaults
 * (settings_defaults(): kv 1, integral gain 0.03) with the law forced, not checked (the
 * integral shifts the target). One line per step:
 *   "cyc <law> <config> <index> <cycles> <flags> <|p - p_twin| in mPa, or -1>", then "done";
 * cli + sleep ends the run.
 * Inputs: build/bench/control_bench_inputs.h (configurations along the paper trajectory,
 * written by host/control_maps --bench-header).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>

#include "control/controller.h"
#include "avr_bench_io.h"
#include "control_bench_inputs.h"

#define CONFIGS (BENCH_CHECKED + 1)

static settings_t bench_settings(uint8_t law, uint8_t config) {
  settings_t s;
  settings_defaults(&s);
  s.law = law;
  s.feedforward = 1;
  if (config < BENCH_CHECKED) {
    for (uint8_t j = 0; j < 3; ++j) s.kv[j] = bench_kv[config][j];
    s.integral_gain = 0.0f;
    s.pressure_gain_per_pa = 5e-5f;
    s.p_max_pa = 100000.0f;
  }
  return s;
}

static volatile float sink; /* keeps the results alive */

int main(void) {
  const uint32_t overhead = bench_io_start();
  for (uint8_t law = 0; law < 2; ++law)
    for (uint8_t config = 0; config < CONFIGS; ++config) {
      settings_t s = bench_settings(law, config);
      controller_t c;
      reference_knot_t first = {0}; /* as the app's RUN entry: the first step's `now` is known */
      for (uint8_t j = 0; j < 3; ++j) first.q_d[j] = bench_qd[0][j];
      controller_init(&c, &s, &first);
      for (uint8_t i = 0; i + 1 < BENCH_N; ++i) {
        ctrl_measurement_t m;
        reference_knot_t now = {0}, next = {0};
        for (uint8_t j = 0; j < 3; ++j) {
          m.q[j] = bench_q[i][j];
          m.qd[j] = 0.0f;
          m.p_q9[j] = 20000L << 9;
          now.q_d[j] = bench_qd[i][j];
          next.q_d[j] = bench_qd[i + 1][j];
          next.tau_ff[j] = 1e-4f;
        }
        ctrl_output_t out;
        const uint32_t start = cycles_start();
        controller_step(&c, &s, &m, &now, &next, &out);
        const uint32_t cycles = cycles_now() - start - overhead;
        sink = (float)(out.p_cmd_q9[0] + out.valve_demand_q15[2]);
        long dev_mpa = -1; /* against the double twin */
        if (config < BENCH_CHECKED) {
          const float *expected = bench_p_expected_pa[config][law][i];
          float dev = 0.0f;
          for (uint8_t j = 0; j < 3; ++j) {
            const float d = fabsf(ctrl_p_cmd_pa(&out, j) - expected[j]);
            if (!(d <= dev)) dev = d; /* NaN propagates as a huge deviation */
          }
          dev_mpa = dev < 1e6f ? (long)(dev * 1000.0f) : 999999999L;
        }
        printf("cyc %u %u %u %lu %u %ld\n", law, config, i, (unsigned long)cycles, out.flags, dev_mpa);
      }
    }
  bench_io_finish();
  return 0;
}
