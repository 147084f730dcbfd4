/*
 * AVR cycle benchmark of one control step (law + pressure loop), run in simavr:
 *   simavr -m atmega2560 -f 16000000 control_bench.elf   (USART0 on stderr)
 * It also checks its pressures against the double twin's (bench_p_expected_pa).
 * Timer1 runs at clk/1; its overflows are counted in an ISR, so a step of any length is
 * timed exactly (the empty-call overhead is measured and subtracted). One line per
 * configuration:  "cyc <law> <index> <cycles> <flags> <|p - p_twin| in mPa>", then "done";
 * cli + sleep ends the run.
 * Inputs: build/bench/control_bench_inputs.h (configurations along the paper trajectory,
 * written by host/control_maps --bench-header).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>

#include "control/controller.h"
#include "avr_bench_io.h"
#include "control_bench_inputs.h"

static settings_t bench_settings(uint8_t law) {
  settings_t s = {0};
  s.law = law;
  s.feedforward = 1;
  s.kv[0] = s.kv[1] = s.kv[2] = 0.5f;
  s.pressure_gain_per_pa = 5e-5f;
  s.p_max_pa = 100000.0f;
  return s;
}

static volatile float sink; /* keeps the results alive */

int main(void) {
  const uint32_t overhead = bench_io_start();
  for (uint8_t law = 0; law < 2; ++law) {
    settings_t s = bench_settings(law);
    controller_t c;
    controller_init(&c);
    for (uint8_t i = 0; i + 1 < BENCH_N; ++i) {
      ctrl_measurement_t m;
      reference_knot_t now = {0}, next = {0};
      for (uint8_t j = 0; j < 3; ++j) {
        m.q[j] = bench_q[i][j];
        m.qd[j] = 0.0f;
        m.p_pa[j] = 20000.0f;
        now.q_d[j] = bench_qd[i][j];
        next.q_d[j] = bench_qd[i + 1][j];
        next.tau_ff[j] = 1e-4f;
      }
      ctrl_output_t out;
      const uint32_t start = cycles_now();
      controller_step(&c, &s, &m, &now, &next, &out);
      const uint32_t cycles = cycles_now() - start - overhead;
      sink = out.p_cmd_pa[0] + out.valve_demand[2];
      float dev = 0.0f; /* against the double twin, Pa */
      for (uint8_t j = 0; j < 3; ++j) {
        const float d = fabsf(out.p_cmd_pa[j] - bench_p_expected_pa[law][i][j]);
        if (!(d <= dev)) dev = d; /* NaN propagates as a huge deviation */
      }
      printf("cyc %u %u %lu %u %ld\n", law, i, (unsigned long)cycles, out.flags,
             dev < 1e6f ? (long)(dev * 1000.0f) : 999999999L);
    }
  }
  printf("done\n");
  while (!(UCSR0A & _BV(TXC0)) && !(UCSR0A & _BV(UDRE0))) {
  }
  cli();
  sleep_enable();
  sleep_cpu();
  return 0;
}
