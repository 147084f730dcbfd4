/*
 * The link's firmware sources on a pseudo-terminal, with the test fakes standing in for the
 * application (a small state machine that consumes one knot per tick while running): what
 * pc_bridge's tests talk to when the whole native firmware is not needed.
 *
 *   link_pty_device --pty PATH [--rate HZ] [--knots-out FILE]
 * PATH becomes a symlink to the pty's slave. $EXO_SIM_EEPROM names a file that holds the EEPROM
 * image across runs (a power cycle is a restart). Ends on SIGTERM/SIGINT; --knots-out writes
 * the t of every knot consumed, one per line.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fakes/fake.h"
#include "pty_open.h"
#include "link/link.h"

static volatile sig_atomic_t quit;
static void on_signal(int sig) { (void)sig; quit = 1; }

static void load_eeprom(const char *path) {
  FILE *f = path ? fopen(path, "rb") : NULL;
  if (!f) return;
  size_t n = fread(fake.eeprom, 1, sizeof fake.eeprom, f);
  (void)n;
  fclose(f);
}

static void save_eeprom(const char *path) {
  if (!path) return;
  char tmp[4096];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "wb");
  if (!f) return;
  fwrite(fake.eeprom, 1, sizeof fake.eeprom, f);
  fclose(f);
  rename(tmp, path);
}

/* The fake application: RUN consumes one knot per tick (holding the last when dry). */
static void app_tick(FILE *knots_out, uint32_t tick_us) {
  fake.status.t_us += tick_us;
  fake.status.loop_us = 120;
  if (fake.status.state != APP_RUN) return;
  reference_knot_t k;
  if (fake_ref_pop(&k)) {
    memcpy(fake.status.q_d, k.q_d, sizeof k.q_d);
    memcpy(fake.status.q, k.q_d, sizeof k.q_d); /* a perfect plant */
    if (knots_out) fprintf(knots_out, "%.9g\n", (double)k.t_s);
  } else {
    fake.ref_underruns++;
  }
}

int main(int argc, char **argv) {
  const char *pty = NULL, *knots_path = NULL;
  double rate = 100.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--pty")) pty = argv[i + 1];
    else if (!strcmp(argv[i], "--rate")) rate = atof(argv[i + 1]);
    else if (!strcmp(argv[i], "--knots-out")) knots_path = argv[i + 1];
    else {
      fprintf(stderr, "link_pty_device: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (!pty || rate < 1.0) {
    fprintf(stderr, "usage: link_pty_device --pty PATH [--rate HZ] [--knots-out FILE]\n");
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const char *eeprom_path = getenv("EXO_SIM_EEPROM");
  fake_reset();
  load_eeprom(eeprom_path);
  int master = -1, slave = -1;
  if (pty_open(pty, &master, &slave) != 0) {
    fprintf(stderr, "link_pty_device: cannot create a pty at %s: %s\n", pty, strerror(errno));
    return 1;
  }
  FILE *knots_out = knots_path ? fopen(knots_path, "w") : NULL;
  link_init();
  const uint32_t tick_us = (uint32_t)(1e6 / rate);
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  uint32_t writes = fake.eeprom_writes;
  while (!quit) {
    uint8_t buf[1024];
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) fake_rx(buf, (uint32_t)n);
    app_tick(knots_out, tick_us);
    link_poll();
    if (fake.tx_len > 0) {
      ssize_t w = write(master, fake.tx, fake.tx_len);
      (void)w;
      fake.tx_len = 0;
    }
    fake_tx_drain();
    if (fake.eeprom_writes != writes) {
      save_eeprom(eeprom_path);
      writes = fake.eeprom_writes;
    }
    next.tv_nsec += (long)tick_us * 1000L;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      next.tv_sec++;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
  }
  if (knots_out) fclose(knots_out);
  unlink(pty);
  close(slave);
  close(master);
  return 0;
}
