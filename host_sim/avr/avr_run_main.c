/*
 * avr_run: the firmware ELF in the harness without the plant. USART0 output goes to stdout,
 * the cycle budget to stderr (and JSON with --json). A smoke run of an image; the closed loop
 * is avr_hil.
 *
 *   avr_run ELF [--seconds S] [--warmup S] [--map phases.map] [--json out.json] [--pty-link]
 *               [--bench] [--send TEXT]
 *
 * Without --bench no I2C target answers (every address is NACKed: the fault path). --bench
 * attaches the bench rig (host_sim/bench: mux, four MPU6050, three MPRLS) at rest: gravity
 * on every IMU, chambers at ambient, with a little noise so no reading looks frozen.
 * --send queues TEXT (with "\n" escapes) for the firmware's console at start-up.
 * --pty-link puts USART0 on a pseudo-terminal (its path on stderr) paced to the wall clock.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avrh_bench.h"
#include "avrh_pty.h"
#include "bench_rig.h"
#include "avrh_report.h"

static avrh_i2c_answer_t nobody(void *ctx, uint8_t addr7, bool read) {
  (void)ctx;
  (void)addr7;
  (void)read;
  return AVRH_I2C_NACK;
}
static bool nack(void *ctx, uint8_t byte) {
  (void)ctx;
  (void)byte;
  return false;
}
static uint8_t idle_bus(void *ctx, bool ack) {
  (void)ctx;
  (void)ack;
  return 0xFF;
}
static void no_stop(void *ctx) { (void)ctx; }

#define REST_STEP_CYCLES (AVRH_F_CPU / 1000u) /* the rest world moves every 1 ms */
#define GRAVITY_M_S2 9.80665
#define REST_ACCEL_NOISE_M_S2 0.02
#define REST_GYRO_NOISE_RAD_S 0.002
#define REST_PRESSURE_NOISE_PA 20.0

/* Small deterministic noise in [-amp, amp] (a 32-bit LCG: the run is reproducible). */
static double noise(uint32_t *state, double amp) {
  *state = *state * 1664525u + 1013904223u;
  return amp * ((double)(*state >> 8) / (double)(1u << 24) * 2.0 - 1.0);
}

static void rest_world(bench_rig_t *rig, uint32_t *seed, uint64_t now_us) {
  for (int i = 0; i < BENCH_IMUS; i++) {
    for (int k = 0; k < 3; k++) {
      rig->imu[i].accel_m_s2[k] = (k == 2 ? GRAVITY_M_S2 : 0.0) + noise(seed, REST_ACCEL_NOISE_M_S2);
      rig->imu[i].gyro_rad_s[k] = noise(seed, REST_GYRO_NOISE_RAD_S);
    }
    rig->imu[i].temp_c = 25.0;
  }
  for (int i = 0; i < BENCH_PRS; i++)
    rig->prs[i].pressure_pa = noise(seed, REST_PRESSURE_NOISE_PA);
  bench_rig_advance(rig, now_us);
}

/* "\n" and "\r" escapes, so a console line can be given on the command line. */
static uint32_t unescape(const char *in, uint8_t *out, uint32_t cap) {
  uint32_t n = 0;
  for (; *in && n < cap; in++) {
    if (in[0] == '\\' && (in[1] == 'n' || in[1] == 'r')) {
      out[n++] = in[1] == 'n' ? '\n' : '\r';
      in++;
    } else {
      out[n++] = (uint8_t)*in;
    }
  }
  return n;
}

static int usage(void) {
  fprintf(stderr, "usage: avr_run ELF [--seconds S] [--warmup S] [--map FILE] [--json FILE]"
                  " [--pty-link] [--bench] [--send TEXT]\n");
  return 2;
}

static bool parse_seconds(const char *s, double *out) {
  char *end = NULL;
  double v = strtod(s, &end);
  if (!end || *end || !(v >= 0.0) || v > 3600.0)
    return false;
  *out = v;
  return true;
}

static void drain_uart(avrh_machine_t *m) {
  uint8_t buf[512];
  uint32_t n;
  while ((n = avrh_uart_take(&m->uart, buf, sizeof buf)) > 0)
    fwrite(buf, 1, n, stdout);
}

int main(int argc, char **argv) {
  avrh_config_t cfg = {.phase_map_path = EXO_AVR_PHASE_MAP,
                       .bus = {NULL, nobody, nack, idle_bus, no_stop}};
  double seconds = 1.0, warmup = 0.0;
  const char *json = NULL;
  bool use_pty = false, use_bench = false;
  const char *send = NULL;
  for (int i = 1; i < argc; i++) {
    bool more = i + 1 < argc;
    if (strcmp(argv[i], "--seconds") == 0 && more) {
      if (!parse_seconds(argv[++i], &seconds))
        return usage();
    } else if (strcmp(argv[i], "--warmup") == 0 && more) {
      if (!parse_seconds(argv[++i], &warmup))
        return usage();
    } else if (strcmp(argv[i], "--map") == 0 && more) {
      cfg.phase_map_path = argv[++i];
    } else if (strcmp(argv[i], "--bench") == 0) {
      use_bench = true;
    } else if (strcmp(argv[i], "--send") == 0 && more) {
      send = argv[++i];
    } else if (strcmp(argv[i], "--pty-link") == 0) {
      use_pty = true;
    } else if (strcmp(argv[i], "--json") == 0 && more) {
      json = argv[++i];
    } else if (argv[i][0] != '-' && !cfg.elf_path) {
      cfg.elf_path = argv[i];
    } else {
      return usage();
    }
  }
  if (!cfg.elf_path)
    return usage();
  static bench_rig_t rig;
  static avrh_bench_t bench;
  static const uint64_t no_cycles = 0;
  uint32_t seed = 1;
  if (use_bench) {
    bench_rig_init(&rig);
    cfg.bus = avrh_bench_bus(&bench, &rig.bus, &no_cycles, AVRH_F_CPU);
    rest_world(&rig, &seed, 0);
  }
  avrh_machine_t m;
  char err[256];
  if (!avrh_machine_open(&m, &cfg, err, sizeof err)) {
    fprintf(stderr, "avr_run: %s\n", err);
    return 1;
  }
  bench.cycle = &m.avr->cycle; /* the bridge's clock is the core's from now on */
  if (send) {
    uint8_t line[512];
    avrh_uart_send(&m.uart, line, unescape(send, line, sizeof line));
  }
  avrh_pty_t pty = {.fd = -1};
  if (use_pty) {
    if (!avrh_pty_open(&pty, err, sizeof err)) {
      fprintf(stderr, "avr_run: %s\n", err);
      avrh_machine_close(&m);
      return 1;
    }
    fprintf(stderr, "avr_run: USART0 on %s\n", pty.path);
  }
  uint64_t warm_end = (uint64_t)(warmup * AVRH_F_CPU);
  uint64_t end = (uint64_t)((warmup + seconds) * AVRH_F_CPU);
  bool alive = true, warm = warm_end == 0;
  while (alive && avrh_machine_cycle(&m) < end) {
    alive = avrh_machine_run_until(&m, avrh_machine_cycle(&m) + REST_STEP_CYCLES);
    if (use_bench)
      rest_world(&rig, &seed, avrh_machine_cycle(&m) / (AVRH_F_CPU / 1000000u));
    if (!warm && avrh_machine_cycle(&m) >= warm_end) {
      avrh_profile_clear_totals(&m.prof);
      warm = true;
    }
    if (use_pty)
      avrh_pty_pump(&pty, &m.uart, avrh_machine_time_s(&m));
    else
      drain_uart(&m);
  }
  avrh_pty_close(&pty);
  fflush(stdout);
  uint64_t now = avrh_machine_cycle(&m);
  fprintf(stderr, "valve pins (inflate MCP PIP DIP, exhaust MCP PIP DIP):");
  for (unsigned ch = 0; ch < AVRH_PWM_CHANNELS; ch++)
    fprintf(stderr, " %.2f%%@%.1fHz", avrh_pwm_duty(&m.pwm, ch, now) / 100.0,
            avrh_pwm_freq_hz(&m.pwm, ch, now, AVRH_F_CPU));
  fprintf(stderr, "\nTWI: %llu addresses (%llu NACKed), %llu bytes written, %llu read\n",
          (unsigned long long)m.twi.stats.starts, (unsigned long long)m.twi.stats.addr_nacks,
          (unsigned long long)m.twi.stats.bytes_written,
          (unsigned long long)m.twi.stats.bytes_read);
  avrh_report_t r;
  avrh_report_make(&m, &r);
  avrh_report_print(&r, stderr);
  avrh_report_print_hot(&m, 12, stderr);
  if (!alive)
    fprintf(stderr, "avr_run: the core stopped at %.6f s (state %d)\n", avrh_machine_time_s(&m),
            avrh_machine_state(&m));
  int rc = alive ? 0 : 1;
  if (json && !avrh_report_write_json(&r, json)) {
    fprintf(stderr, "avr_run: cannot write %s\n", json);
    rc = 1;
  }
  avrh_machine_close(&m);
  return rc;
}
