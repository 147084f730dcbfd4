/*
 * An in-process sim_backend_t over a bench_rig_t, for tests: virtual time advances by the wire
 * time of every I2C transaction (the HAL timeout for a stalled one) and by one control period
 * at each tick; a world-step callback sets the devices' physical inputs at every tick.
 */
#ifndef EXO_BENCH_BACKEND_H
#define EXO_BENCH_BACKEND_H

#include "bench_rig.h"
#include "hal/sim/sim_backend.h"

#ifdef __cplusplus
extern "C" {
#endif

struct bench_backend;
/* Called at every tick, after virtual time moved to now_us and before the devices advance. */
typedef void (*bench_world_step_fn)(void *user, struct bench_backend *bb, uint64_t now_us,
                                    const sim_tick_io_t *io);

#define BENCH_UART_CAP 1024

typedef struct bench_backend {
  bench_rig_t rig;
  sim_backend_t backend;      /* pass &bb->backend to hal_sim_attach() */
  uint64_t now_us;            /* virtual time */
  uint64_t tick_start_us;     /* start of the current control period */
  uint32_t ticks;
  uint16_t extra_ticks;       /* injected: the next tick reports this many more ticks */
  bench_world_step_fn step;
  void *user;
  /* last firmware outputs seen at a tick */
  uint16_t pwm_duty[HAL_PWM_CHANNELS];
  uint16_t pwm_freq_hz;
  /* serial: bytes for the firmware, bytes it sent */
  uint8_t uart_to_fw[BENCH_UART_CAP];
  uint16_t uart_to_fw_len;
  uint8_t uart_from_fw[BENCH_UART_CAP];
  uint16_t uart_from_fw_len;
  uint32_t quit_after_ticks;  /* 0: never */
} bench_backend_t;

void bench_backend_init(bench_backend_t *bb, bench_world_step_fn step, void *user);
/* Queues bytes the firmware reads after the next tick. Returns how many fit. */
uint16_t bench_backend_send(bench_backend_t *bb, const char *bytes, uint16_t len);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BENCH_BACKEND_H */
