/*
 * The native firmware (exo_fw on hal/sim, main.c's loop) on the in-process bench rig, its UART
 * exposed as a pseudo-terminal: pc_bridge's end-to-end tests talk to it as to a board.
 *
 *   link_bench_pty --pty PATH [--speed X]
 * The world holds the finger still in a slightly flexed pose (gravity on the accelerometers,
 * datasheet-level noise, 2 kPa in the chambers). --speed runs virtual time up to X times faster
 * than the wall clock (default 1). $EXO_SIM_EEPROM (hal/sim) keeps the EEPROM across runs: a
 * restart is a power cycle. Ends on SIGTERM/SIGINT.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bench_backend.h"
#include "core/app.h"
#include "hal/hal.h"
#include "hal/sim/sim_backend.h"
#include "pty_open.h"

static volatile sig_atomic_t quit;
static void on_signal(int sig) { (void)sig; quit = 1; }

static struct {
  int master, slave;
  const char *link;
  double speed;
  struct timespec t0;
  uint8_t pending[4096]; /* bytes from the pty the bench had no room for yet */
  uint16_t pending_len;
  uint32_t rng;
} host;

static double noise(void) { /* a cheap uniform noise in [-1, 1] */
  host.rng = host.rng * 1664525u + 1013904223u;
  return (double)(host.rng >> 8) / (double)(1u << 23) - 1.0;
}

static void still_world(bench_rig_t *rig) {
  static const double phi[4] = {0.05, 0.10, 0.15, 0.20};
  const double g = 9.80665;
  for (int i = 0; i < 4; ++i) {
    mpu6050_model_t *m = &rig->imu[i];
    m->gyro_rad_s[0] = 0.0005 * noise();
    m->gyro_rad_s[1] = 0.0005 * noise();
    m->gyro_rad_s[2] = 0.0005 * noise();
    m->accel_m_s2[0] = -g * sin(phi[i]) + 0.02 * noise();
    m->accel_m_s2[1] = -g * cos(phi[i]) + 0.02 * noise();
    m->accel_m_s2[2] = 0.02 * noise();
  }
  for (int c = 0; c < 3; ++c) rig->prs[c].pressure_pa = 2000.0 + 20.0 * noise();
}

static void shuttle_uart(bench_backend_t *bb) {
  if (bb->uart_from_fw_len > 0) {
    ssize_t w = write(host.master, bb->uart_from_fw, bb->uart_from_fw_len);
    (void)w; /* a pty with nobody reading drops output, like a board with no host */
    bb->uart_from_fw_len = 0;
  }
  if (host.pending_len < sizeof host.pending) {
    ssize_t n = read(host.master, host.pending + host.pending_len, sizeof host.pending - host.pending_len);
    if (n > 0) host.pending_len = (uint16_t)(host.pending_len + n);
  }
  const uint16_t took = bench_backend_send(bb, (const char *)host.pending, host.pending_len);
  memmove(host.pending, host.pending + took, host.pending_len - took);
  host.pending_len = (uint16_t)(host.pending_len - took);
}

/* Each tick takes at least its period / speed of wall time. A tick that came late is not made
 * up for by a burst of fast ones (a loaded machine would then drain the reference buffer
 * faster than any host refills it): virtual time only ever runs at speed x or slower. */
static void pace(uint64_t now_us) {
  static uint64_t last_us;
  const double period_s = (double)(now_us - last_us) * 1e-6 / host.speed;
  last_us = now_us;
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  double wait_s = period_s - ((double)(t.tv_sec - host.t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - host.t0.tv_nsec));
  if (wait_s > 0.0) {
    struct timespec s = {(time_t)wait_s, (long)((wait_s - (double)(time_t)wait_s) * 1e9)};
    nanosleep(&s, NULL);
  }
  clock_gettime(CLOCK_MONOTONIC, &host.t0); /* t0: when the last tick ended */
}

static void world_step(void *user, bench_backend_t *bb, uint64_t now_us, const sim_tick_io_t *io) {
  (void)user;
  (void)io;
  still_world(&bb->rig);
  shuttle_uart(bb);
  pace(now_us);
  if (quit) {
    unlink(host.link);
    bb->quit_after_ticks = bb->ticks; /* hal/sim exits at this tick */
  }
}

int main(int argc, char **argv) {
  static bench_backend_t bb;
  host.speed = 1.0;
  host.rng = 12345u;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--pty")) host.link = argv[i + 1];
    else if (!strcmp(argv[i], "--speed")) host.speed = atof(argv[i + 1]);
  }
  if (!host.link || !(host.speed > 0.0)) {
    fprintf(stderr, "usage: link_bench_pty --pty PATH [--speed X]\n");
    return 2;
  }
  if (pty_open(host.link, &host.master, &host.slave) != 0) {
    fprintf(stderr, "link_bench_pty: cannot create a pty at %s: %s\n", host.link, strerror(errno));
    return 1;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  clock_gettime(CLOCK_MONOTONIC, &host.t0);
  bench_backend_init(&bb, world_step, NULL);
  still_world(&bb.rig);
  hal_sim_attach(&bb.backend);
  hal_sim_set_reset_cause(HAL_RESET_POWER_ON);
  app_init();
  for (;;) { /* main.c's loop; hal/sim exits when the world quits */
    app_note_ticks(hal_tick_wait());
    app_step();
  }
}
