/*
 * The boundary between hal/sim and whatever serves the simulated world.
 *
 * hal/sim keeps the state that belongs to the MCU (UART FIFOs, PWM duties, EEPROM image,
 * the virtual clock as last told) and forwards to a backend only what the world must answer:
 * I2C transactions and the lock-step tick. Two backends exist:
 *   - the in-process bench (host_sim/bench), used by the unit tests;
 *   - the socket client of host_sim (the host-in-the-loop simulator), used by build/native/exo.
 * A backend is attached at run time (hal_sim_attach) before hal_init(); without one, hal_init()
 * attaches the socket backend when $EXO_SIM_SOCKET names a socket, and exits with an error
 * otherwise.
 */
#ifndef EXO_SIM_BACKEND_H
#define EXO_SIM_BACKEND_H

#include <stdbool.h>
#include <stdint.h>

#include "hal/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What crosses the boundary once per control tick (the lock-step exchange). */
typedef struct {
  /* firmware -> world */
  uint16_t pwm_duty[HAL_PWM_CHANNELS]; /* 0.01 % units, as last set */
  uint16_t pwm_freq_hz;
  uint16_t tick_rate_hz;               /* as given to hal_tick_start() */
  const uint8_t *uart_tx;              /* bytes the firmware queued since the last tick */
  uint16_t uart_tx_len;
  /* world -> firmware */
  uint8_t *uart_rx;                    /* buffer for bytes that arrived during the tick */
  uint16_t uart_rx_cap;
  uint16_t uart_rx_len;
  uint64_t now_us;                     /* virtual time at the start of the new tick */
  uint16_t ticks_elapsed;              /* 1 normally; > 1 when the world models an overrun */
  bool quit;                           /* the world has ended the run: exit(0) */
} sim_tick_io_t;

typedef struct {
  void *ctx;
  /* Same contract as hal_i2c_transfer(); happens at the current virtual time. */
  hal_i2c_status_t (*i2c_transfer)(void *ctx, uint8_t addr, const uint8_t *wbuf, uint8_t wlen,
                                   uint8_t *rbuf, uint8_t rlen);
  void (*i2c_recover)(void *ctx);
  /* Called at hal_tick_wait(): the world advances one control period. */
  void (*tick)(void *ctx, sim_tick_io_t *io);
  /* Time within a tick (optional, NULL: the tick's start time). */
  uint64_t (*now_us)(void *ctx);
} sim_backend_t;

void hal_sim_attach(const sim_backend_t *backend);
/* Test hooks: the reset cause the next hal_init() reports, and the EEPROM image. */
void hal_sim_set_reset_cause(hal_reset_cause_t cause);
uint8_t *hal_sim_eeprom_image(void);
/* Test hooks: what the MCU side holds now. */
uint16_t hal_sim_pwm_duty(uint8_t channel);
uint16_t hal_sim_pwm_freq_hz(void);
bool hal_sim_led(void);
uint32_t hal_sim_watchdog_kicks(void);
int hal_sim_critical_depth(void);

/* The socket backend (backend_socket.c, host-in-the-loop issue) provides this; hal/sim refers
 * to it weakly, so a build without it still links (and hal_init() reports the missing
 * backend). Returns NULL when the socket cannot be opened. */
const sim_backend_t *hal_sim_socket_backend(const char *path);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SIM_BACKEND_H */
