#include "bench_backend.h"

#include <string.h>

static hal_i2c_status_t bb_i2c(void *ctx, uint8_t addr, const uint8_t *wbuf, uint8_t wlen,
                               uint8_t *rbuf, uint8_t rlen) {
  bench_backend_t *bb = (bench_backend_t *)ctx;
  hal_i2c_status_t st = bench_bus_transfer(&bb->rig.bus, addr, wbuf, wlen, rbuf, rlen, bb->now_us);
  bb->now_us += bench_bus_duration_us(&bb->rig.bus, wlen, rlen, st);
  return st;
}

static void bb_recover(void *ctx) {
  bench_backend_t *bb = (bench_backend_t *)ctx;
  bench_bus_recover(&bb->rig.bus);
  bb->now_us += 100; /* nine clocks at 100 kHz and a STOP */
}

static uint64_t bb_now(void *ctx) { return ((bench_backend_t *)ctx)->now_us; }

static void take_uart_tx(bench_backend_t *bb, const sim_tick_io_t *io) {
  uint16_t room = (uint16_t)(BENCH_UART_CAP - bb->uart_from_fw_len);
  uint16_t n = io->uart_tx_len < room ? io->uart_tx_len : room;
  if (n) memcpy(bb->uart_from_fw + bb->uart_from_fw_len, io->uart_tx, n);
  bb->uart_from_fw_len = (uint16_t)(bb->uart_from_fw_len + n);
}

static void give_uart_rx(bench_backend_t *bb, sim_tick_io_t *io) {
  uint16_t n = bb->uart_to_fw_len < io->uart_rx_cap ? bb->uart_to_fw_len : io->uart_rx_cap;
  if (n) memcpy(io->uart_rx, bb->uart_to_fw, n);
  memmove(bb->uart_to_fw, bb->uart_to_fw + n, (size_t)(bb->uart_to_fw_len - n));
  bb->uart_to_fw_len = (uint16_t)(bb->uart_to_fw_len - n);
  io->uart_rx_len = n;
}

/* The next tick boundary after the time the firmware used; overrun ticks are skipped. */
static void bb_tick(void *ctx, sim_tick_io_t *io) {
  bench_backend_t *bb = (bench_backend_t *)ctx;
  uint32_t rate = io->tick_rate_hz ? io->tick_rate_hz : 200u;
  uint64_t period = 1000000u / rate;
  uint16_t elapsed = 1;
  uint64_t next = bb->tick_start_us + period;
  while (next < bb->now_us && elapsed < 1000u) {
    next += period;
    elapsed++;
  }
  next += (uint64_t)bb->extra_ticks * period;
  elapsed = (uint16_t)(elapsed + bb->extra_ticks);
  bb->extra_ticks = 0;
  bb->tick_start_us = next;
  bb->now_us = next;
  bb->ticks++;
  memcpy(bb->pwm_duty, io->pwm_duty, sizeof bb->pwm_duty);
  bb->pwm_freq_hz = io->pwm_freq_hz;
  take_uart_tx(bb, io);
  if (bb->step) bb->step(bb->user, bb, bb->now_us, io);
  bench_rig_advance(&bb->rig, bb->now_us);
  give_uart_rx(bb, io);
  io->now_us = bb->now_us;
  io->ticks_elapsed = elapsed;
  io->quit = bb->quit_after_ticks != 0 && bb->ticks >= bb->quit_after_ticks;
}

void bench_backend_init(bench_backend_t *bb, bench_world_step_fn step, void *user) {
  memset(bb, 0, sizeof *bb);
  bench_rig_init(&bb->rig);
  bb->step = step;
  bb->user = user;
  bb->backend.ctx = bb;
  bb->backend.i2c_transfer = bb_i2c;
  bb->backend.i2c_recover = bb_recover;
  bb->backend.tick = bb_tick;
  bb->backend.now_us = bb_now;
}

uint16_t bench_backend_send(bench_backend_t *bb, const char *bytes, uint16_t len) {
  uint16_t room = (uint16_t)(BENCH_UART_CAP - bb->uart_to_fw_len);
  uint16_t n = len < room ? len : room;
  memcpy(bb->uart_to_fw + bb->uart_to_fw_len, bytes, n);
  bb->uart_to_fw_len = (uint16_t)(bb->uart_to_fw_len + n);
  return n;
}
