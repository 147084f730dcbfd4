/*
 * hal/sim: the HAL contract for the native build. It keeps what belongs to the MCU (UART
 * FIFOs, PWM duties, EEPROM image, LED, watchdog, the last virtual time) and forwards what the
 * world must answer (I2C, the lock-step tick) to a sim_backend_t: the in-process bench in the
 * tests, the socket client of host_sim for build/native/exo.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal/hal.h"
#include "hal/sim/sim_backend.h"

#pragma weak hal_sim_socket_backend

#define UART_RX_CAP 512u
#define UART_TX_CAP 1024u

static struct {
  const sim_backend_t *backend;
  hal_reset_cause_t next_reset_cause, reset_cause;
  uint64_t boot_us;   /* virtual time at hal_init() */
  uint64_t tick_us;   /* start of the current tick */
  uint16_t tick_rate_hz;
  uint32_t wdt_kicks;
  int critical_depth;
  bool led;
  uint16_t pwm_freq_hz;
  uint16_t pwm_duty[HAL_PWM_CHANNELS];
  uint8_t rx[UART_RX_CAP];
  uint16_t rx_head, rx_len;
  uint8_t tx[UART_TX_CAP];
  uint16_t tx_len;
  uint8_t rx_tick[UART_RX_CAP]; /* what the backend delivers at a tick */
} sim;

static uint8_t eeprom[HAL_EEPROM_SIZE];
static bool eeprom_loaded;

void hal_sim_attach(const sim_backend_t *backend) { sim.backend = backend; }
void hal_sim_set_reset_cause(hal_reset_cause_t cause) { sim.next_reset_cause = cause; }
uint8_t *hal_sim_eeprom_image(void) { return eeprom; }
uint16_t hal_sim_pwm_duty(uint8_t channel) {
  return channel < HAL_PWM_CHANNELS ? sim.pwm_duty[channel] : 0;
}
uint16_t hal_sim_pwm_freq_hz(void) { return sim.pwm_freq_hz; }
bool hal_sim_led(void) { return sim.led; }
uint32_t hal_sim_watchdog_kicks(void) { return sim.wdt_kicks; }
int hal_sim_critical_depth(void) { return sim.critical_depth; }

/* ---- EEPROM: an image in memory, mirrored to $EXO_SIM_EEPROM when set ------------------- */

/* A power-up: the image comes back from the file when there is one (erased cells read 0xFF);
 * without $EXO_SIM_EEPROM the in-memory image survives hal_init() like real EEPROM. */
static void eeprom_power_up(void) {
  const char *path = getenv("EXO_SIM_EEPROM");
  bool from_file = path && *path;
  if (!from_file && eeprom_loaded) return;
  eeprom_loaded = true;
  memset(eeprom, 0xFF, sizeof eeprom);
  if (!from_file) return;
  FILE *f = fopen(path, "rb");
  if (!f) return; /* first power-up: the file appears at the first write */
  size_t n = fread(eeprom, 1, sizeof eeprom, f);
  (void)n;
  fclose(f);
}

static void eeprom_load(void) {
  if (!eeprom_loaded) eeprom_power_up();
}

static void eeprom_store(void) {
  const char *path = getenv("EXO_SIM_EEPROM");
  if (!path || !*path) return;
  FILE *f = fopen(path, "wb");
  if (!f || fwrite(eeprom, 1, sizeof eeprom, f) != sizeof eeprom) {
    fprintf(stderr, "hal/sim: cannot write EEPROM image %s\n", path);
  }
  if (f) fclose(f);
}

void hal_eeprom_read(uint16_t addr, void *dst, uint16_t len) {
  eeprom_load();
  uint8_t *out = (uint8_t *)dst;
  for (uint16_t i = 0; i < len; ++i) out[i] = eeprom[(uint16_t)(addr + i) % HAL_EEPROM_SIZE];
}

void hal_eeprom_write(uint16_t addr, const void *src, uint16_t len) {
  eeprom_load();
  const uint8_t *in = (const uint8_t *)src;
  for (uint16_t i = 0; i < len; ++i) eeprom[(uint16_t)(addr + i) % HAL_EEPROM_SIZE] = in[i];
  eeprom_store();
}

/* ---- board ------------------------------------------------------------------------------ */

static uint64_t backend_now(void) {
  if (sim.backend && sim.backend->now_us) return sim.backend->now_us(sim.backend->ctx);
  return sim.tick_us;
}

static void attach_default_backend(void) {
  if (sim.backend) return;
  const char *path = getenv("EXO_SIM_SOCKET");
  if (path && *path && hal_sim_socket_backend) sim.backend = hal_sim_socket_backend(path);
  if (sim.backend) return;
  if (path && *path && hal_sim_socket_backend) {
    fprintf(stderr, "hal/sim: cannot connect to the simulator at %s\n", path);
  } else {
    fprintf(stderr, "hal/sim: no simulator backend: set EXO_SIM_SOCKET or run under host_sim\n");
  }
  exit(2);
}

void hal_init(void) {
  attach_default_backend();
  eeprom_power_up();
  sim.reset_cause = sim.next_reset_cause;
  sim.next_reset_cause = HAL_RESET_POWER_ON;
  sim.tick_us = backend_now();
  sim.boot_us = sim.tick_us;
  sim.tick_rate_hz = 0;
  sim.wdt_kicks = 0;
  sim.critical_depth = 0;
  sim.led = false;
  sim.pwm_freq_hz = 0;
  memset(sim.pwm_duty, 0, sizeof sim.pwm_duty);
  sim.rx_head = sim.rx_len = 0;
  sim.tx_len = 0;
}

hal_reset_cause_t hal_reset_cause(void) { return sim.reset_cause; }
void hal_watchdog_kick(void) { sim.wdt_kicks++; }
void hal_led_set(bool on) { sim.led = on; }

hal_irq_state_t hal_critical_enter(void) { return (hal_irq_state_t)(sim.critical_depth++ == 0); }
void hal_critical_exit(hal_irq_state_t saved) {
  if (sim.critical_depth > 0) sim.critical_depth--;
  (void)saved;
}

/* ---- time --------------------------------------------------------------------------------- */

uint32_t hal_micros(void) { return (uint32_t)(backend_now() - sim.boot_us); }

void hal_tick_start(uint16_t rate_hz) {
  if (rate_hz < 50) rate_hz = 50;
  if (rate_hz > 500) rate_hz = 500;
  sim.tick_rate_hz = rate_hz;
  sim.tick_us = backend_now();
}

static void deliver_rx(const uint8_t *bytes, uint16_t n) {
  for (uint16_t i = 0; i < n && sim.rx_len < UART_RX_CAP; ++i) {
    sim.rx[(sim.rx_head + sim.rx_len) % UART_RX_CAP] = bytes[i];
    sim.rx_len++;
  }
}

uint16_t hal_tick_wait(void) {
  sim_tick_io_t io;
  memset(&io, 0, sizeof io);
  memcpy(io.pwm_duty, sim.pwm_duty, sizeof io.pwm_duty);
  io.pwm_freq_hz = sim.pwm_freq_hz;
  io.tick_rate_hz = sim.tick_rate_hz ? sim.tick_rate_hz : 200u;
  io.uart_tx = sim.tx;
  io.uart_tx_len = sim.tx_len;
  io.uart_rx = sim.rx_tick;
  io.uart_rx_cap = (uint16_t)(UART_RX_CAP - sim.rx_len);
  io.ticks_elapsed = 1;
  sim.backend->tick(sim.backend->ctx, &io);
  sim.tx_len = 0;
  if (io.quit) exit(0);
  deliver_rx(sim.rx_tick, io.uart_rx_len < io.uart_rx_cap ? io.uart_rx_len : io.uart_rx_cap);
  sim.tick_us = io.now_us;
  return io.ticks_elapsed ? io.ticks_elapsed : 1u;
}

/* ---- I2C ---------------------------------------------------------------------------------- */

void hal_i2c_init(uint32_t bus_hz) { (void)bus_hz; }

hal_i2c_status_t hal_i2c_transfer(uint8_t addr, const uint8_t *wbuf, uint8_t wlen, uint8_t *rbuf,
                                  uint8_t rlen) {
  if (addr > 0x7Fu || (wlen && !wbuf) || (rlen && !rbuf) || (wlen == 0 && rlen == 0)) {
    return HAL_I2C_BUS_ERROR;
  }
  return sim.backend->i2c_transfer(sim.backend->ctx, addr, wbuf, wlen, rbuf, rlen);
}

/* The list runs at once, in order, up to the first failure: the same results as on the AVR,
 * where it runs from the TWI interrupt while the caller works. */
static uint8_t i2c_list_done;

static bool txn_valid(const hal_i2c_txn_t *list, uint8_t i) {
  const hal_i2c_txn_t *x = &list[i];
  if (x->addr > 0x7Fu || (x->wlen && !x->wbuf) || (x->rlen && !x->rbuf) ||
      (x->wlen == 0 && x->rlen == 0)) {
    return false;
  }
  return !x->skip_mask || (i > 0 && list[i - 1].rlen > 0 && !list[i - 1].skip_mask);
}

bool hal_i2c_submit(hal_i2c_txn_t *list, uint8_t count) {
  if (count == 0) return false;
  for (uint8_t i = 0; i < count; ++i) {
    if (!txn_valid(list, i)) return false;
  }
  for (uint8_t i = 0; i < count; ++i) list[i].status = HAL_I2C_PENDING;
  i2c_list_done = 0;
  while (i2c_list_done < count) {
    hal_i2c_txn_t *x = &list[i2c_list_done];
    if (x->skip_mask && (x[-1].rbuf[0] & x->skip_mask)) {
      x->status = HAL_I2C_SKIPPED;
    } else {
      x->status = (uint8_t)hal_i2c_transfer(x->addr, x->wbuf, x->wlen, x->rbuf, x->rlen);
      if (x->status != HAL_I2C_OK) break;
    }
    i2c_list_done++;
  }
  return true;
}

bool hal_i2c_busy(void) { return false; }

uint8_t hal_i2c_wait_first(uint8_t n) {
  (void)n;
  return i2c_list_done;
}

uint8_t hal_i2c_wait(void) { return i2c_list_done; }

void hal_i2c_recover(void) {
  if (sim.backend->i2c_recover) sim.backend->i2c_recover(sim.backend->ctx);
}

/* ---- UART --------------------------------------------------------------------------------- */

void hal_uart_init(uint32_t baud) { (void)baud; }

uint8_t hal_uart_getc(uint8_t *byte) {
  if (sim.rx_len == 0) return 0;
  *byte = sim.rx[sim.rx_head];
  sim.rx_head = (uint16_t)((sim.rx_head + 1u) % UART_RX_CAP);
  sim.rx_len--;
  return 1;
}

uint16_t hal_uart_rx_peek(const uint8_t **data) {
  *data = &sim.rx[sim.rx_head];
  const uint16_t to_end = (uint16_t)(UART_RX_CAP - sim.rx_head);
  return sim.rx_len < to_end ? sim.rx_len : to_end;
}

void hal_uart_rx_consume(uint16_t n) {
  if (n > sim.rx_len) n = sim.rx_len;
  sim.rx_head = (uint16_t)((sim.rx_head + n) % UART_RX_CAP);
  sim.rx_len = (uint16_t)(sim.rx_len - n);
}

uint16_t hal_uart_write(const uint8_t *data, uint16_t len) {
  uint16_t n = hal_uart_tx_free();
  if (len < n) n = len;
  memcpy(sim.tx + sim.tx_len, data, n);
  sim.tx_len = (uint16_t)(sim.tx_len + n);
  return n;
}

uint16_t hal_uart_tx_free(void) { return (uint16_t)(UART_TX_CAP - sim.tx_len); }

/* ---- PWM ---------------------------------------------------------------------------------- */

void hal_pwm_init(uint16_t freq_hz) {
  if (freq_hz < 10) freq_hz = 10;
  if (freq_hz > 100) freq_hz = 100;
  sim.pwm_freq_hz = freq_hz;
  memset(sim.pwm_duty, 0, sizeof sim.pwm_duty);
}

/* host_sim counts PWM periods from virtual time 0 (plant/pneumatics.cpp, pwm_high) and applies
 * the duties of a tick from the tick's start, not from the bus time spent inside it: the phase
 * where a duty written now acts is the tick's. */
uint32_t hal_pwm_phase_us(void) {
  if (sim.pwm_freq_hz == 0) return 0;
  return (uint32_t)(sim.tick_us % (1000000u / sim.pwm_freq_hz));
}

void hal_pwm_set(uint8_t channel, uint16_t duty) {
  if (channel >= HAL_PWM_CHANNELS) return;
  sim.pwm_duty[channel] = duty > HAL_PWM_DUTY_FULL ? HAL_PWM_DUTY_FULL : duty;
}
