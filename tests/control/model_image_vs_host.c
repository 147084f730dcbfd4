/*
 * The fixed-point model's pressures (ctl_config_fx + ctl_pressures_fx: the tables, their
 * interpolation, the kernels) on a grid around the straight finger, printed one line a
 * configuration: "p <index> <p1> <p2> <p3>" in 2^-9 Pa, then "done". The same program runs on
 * the AVR (simavr, the image's flags, assembly kernels) and on the host (C twins):
 * make control-image-model-check holds the two within a bound. The tables are folded by each
 * compiler, and avr-gcc 5.4's double is 32-bit: this is where a table the image folds badly
 * (a 0/0 form's cancellation next to q = 0) would show (docs/control.md, "The tables in the
 * image").
 */
#include <stdint.h>
#include <stdio.h>

#include "control/ctl_kernels.h"
#include "control/model.h"
#ifdef __AVR__
#include "avr_bench_io.h"
#endif

/* rad: both sides of 0 down to a tenth of a table row, out to where the series forms end */
static const float kOffsets[] = {-0.05f, -0.03f, -0.02f, -0.012f, -0.006f, -0.002f, 0.0f, 0.002f,
                                 0.006f, 0.012f, 0.02f, 0.03f, 0.05f, 0.08f, 0.12f};
#define N_OFFSETS (sizeof kOffsets / sizeof kOffsets[0])

int main(void) {
#ifdef __AVR__
  bench_io_start();
#endif
  unsigned index = 0;
  for (uint8_t i = 0; i < N_OFFSETS; ++i)
    for (uint8_t j = 0; j < N_OFFSETS; ++j)
      for (uint8_t k = 0; k < N_OFFSETS; ++k, ++index) {
        const ctl_angle_t a[3] = {ctl_angle(0.3f + kOffsets[i]), ctl_angle(kOffsets[j]), ctl_angle(kOffsets[k])};
        ctl_config_fx_t c;
        ctl_config_fx(a, &c);
        int32_t p[3];
        ctl_pressures_fx(&c, a, 0, p);
        printf("p %u %ld %ld %ld\n", index, (long)p[0], (long)p[1], (long)p[2]);
      }
#ifdef __AVR__
  bench_io_finish();
#else
  printf("done\n");
#endif
  return 0;
}
