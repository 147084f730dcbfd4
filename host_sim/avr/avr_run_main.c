/*
 * avr_run: the firmware ELF alone in the harness, no I2C target answering (every address is
 * NACKed), USART0 output to stdout, the cycle budget to stderr (and JSON with --json).
 * A smoke run of an image and of its fault path; the closed loop is avr_hil.
 *
 *   avr_run ELF [--seconds S] [--warmup S] [--map phases.map] [--json out.json]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static int usage(void) {
  fprintf(stderr, "usage: avr_run ELF [--seconds S] [--warmup S] [--map FILE] [--json FILE]\n");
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
  avrh_machine_t m;
  char err[256];
  if (!avrh_machine_open(&m, &cfg, err, sizeof err)) {
    fprintf(stderr, "avr_run: %s\n", err);
    return 1;
  }
  bool alive = avrh_machine_run_until(&m, (uint64_t)(warmup * AVRH_F_CPU));
  avrh_profile_clear_totals(&m.prof);
  uint64_t end = (uint64_t)((warmup + seconds) * AVRH_F_CPU);
  while (alive && avrh_machine_cycle(&m) < end) {
    alive = avrh_machine_run_until(&m, avrh_machine_cycle(&m) + AVRH_F_CPU / 100);
    drain_uart(&m);
  }
  fflush(stdout);
  avrh_report_t r;
  avrh_report_make(&m, &r);
  avrh_report_print(&r, stderr);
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
