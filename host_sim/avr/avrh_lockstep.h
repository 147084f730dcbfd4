/*
 * The simulator world's lock-step protocol (firmware/hal/sim/lockstep_wire.h), client side,
 * for the AVR image: one TICK (valve duties, tick rate, UART bytes, the device writes of the
 * tick with their exact time into it) for one WORLD (UART bytes, device register images and
 * fault flags). Between two exchanges the TWI bridge is answered byte by byte from the images
 * as the world defines them: the TCA9548A's channel mask, MPU6050 register files (pointer and
 * auto-increment; register writes apply at once and go to the world), MPRLS streams (reads
 * from byte 0; a command sets the busy bit until the next WORLD). hal/sim's socket backend is
 * the same protocol for whole transactions; the AVR's TWI is byte by byte, and its writes are
 * timed by the core's cycle counter, not by an estimate of the bus time.
 */
#ifndef AVRH_LOCKSTEP_H
#define AVRH_LOCKSTEP_H

#include <stdbool.h>
#include <stdint.h>

#include "avrh_twi.h"
#include "hal/sim/lockstep_wire.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_LS_MSG_CAP 8192u

typedef struct {
  uint8_t kind, addr, channel, flags;
  uint16_t len;
  uint8_t ptr; /* register-file pointer, kept across transactions and ticks */
  uint8_t image[LOCKSTEP_MAX_IMAGE];
} avrh_ls_device_t;

/* What the harness hands over at a tick. */
typedef struct {
  uint16_t duty[6];
  uint16_t pwm_freq_hz, tick_rate_hz, uart_rx_cap;
  const uint8_t *uart_tx;
  uint16_t uart_tx_len;
} avrh_ls_tick_t;

/* What the world answers. */
typedef struct {
  uint64_t now_us;
  bool quit;
  uint8_t *uart_rx;   /* the caller's buffer */
  uint16_t uart_rx_cap, uart_rx_len;
} avrh_ls_world_t;

typedef struct {
  int fd;
  const uint64_t *cycle;     /* the core's cycle counter */
  uint32_t cycles_per_us;
  uint64_t tick_start_cycle; /* the last exchange */
  avrh_ls_device_t dev[LOCKSTEP_MAX_DEVICES];
  uint8_t n_dev, mux_mask;
  /* the transaction in progress */
  int cur;                   /* device index, -1 none */
  bool reading;
  uint8_t rpos, wlen;
  uint8_t wbuf[LOCKSTEP_MAX_WRITE_LEN];
  /* the tick's write log and transaction count */
  uint8_t wlog[LOCKSTEP_MAX_WRITES * (LOCKSTEP_WRITE_HEADER + LOCKSTEP_MAX_WRITE_LEN)];
  uint16_t wlog_len, n_writes;
  uint32_t n_transactions;
  uint8_t msg[AVRH_LS_MSG_CAP];
} avrh_lockstep_t;

/* Connects to the world at path, says HELLO and takes the first WORLD. */
bool avrh_lockstep_connect(avrh_lockstep_t *ls, const char *path, char *err, unsigned errlen);
void avrh_lockstep_close(avrh_lockstep_t *ls);
/* The bus view for avrh_config_t.bus; `cycle` is read at every call (set it once the core
 * exists, before it runs). */
avrh_i2c_bus_t avrh_lockstep_bus(avrh_lockstep_t *ls, const uint64_t *cycle, uint32_t f_cpu);
/* One TICK for one WORLD. false (with a message) when the world has gone or spoke wrongly. */
bool avrh_lockstep_exchange(avrh_lockstep_t *ls, const avrh_ls_tick_t *tick,
                            avrh_ls_world_t *world, char *err, unsigned errlen);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_LOCKSTEP_H */
