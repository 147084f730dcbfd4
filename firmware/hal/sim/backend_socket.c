/*
 * hal/sim's socket backend: the firmware side of host_sim's lock-step protocol
 * (lockstep_wire.h). Per control tick one TICK goes out (PWM, UART bytes, device writes) and
 * one WORLD comes back (clock, UART bytes, bus faults, device register images). Between two
 * exchanges every I2C transaction is answered here from the images: the multiplexer's channel
 * mask, register-file pointers and conversion-busy bits are kept locally, and everything the
 * firmware wrote goes back to the world's device models in the next TICK.
 *
 * Fixed buffers only; a vanished world ends the run (quit), it never hangs the firmware.
 */
#define _POSIX_C_SOURCE 200809L
#include "hal/sim/sim_backend.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "hal/sim/lockstep_io.h"
#include "hal/sim/lockstep_wire.h"

#define MSG_CAP 8192u
/* Bus time per transaction at 400 kHz: start + address + bytes, 9 bits each, + stop. */
#define I2C_US_PER_BYTE 23u
#define I2C_US_OVERHEAD 30u

typedef struct {
  uint8_t kind, addr, channel, flags;
  uint16_t len;
  uint8_t ptr; /* REGFILE register pointer; kept across transactions and ticks */
  uint8_t image[LOCKSTEP_MAX_IMAGE];
} sock_device_t;

typedef struct {
  int fd;
  uint64_t tick_start_us;
  uint32_t tick_elapsed_us; /* bus time spent inside the current tick */
  uint8_t mux_mask;
  uint8_t n_dev;
  sock_device_t dev[LOCKSTEP_MAX_DEVICES];
  uint16_t n_writes;
  uint16_t wlog_len;
  uint8_t wlog[LOCKSTEP_MAX_WRITES * (LOCKSTEP_WRITE_HEADER + LOCKSTEP_MAX_WRITE_LEN)];
  uint32_t n_transactions;
  uint8_t msg[MSG_CAP];
} sock_state_t;

static sock_state_t g_sock;

/* ---- byte order and framing ------------------------------------------------------------- */

static bool send_msg(uint8_t type, const uint8_t *payload, uint32_t len) {
  return lockstep_send_msg(g_sock.fd, type, payload, len);
}

/* Receives one message into g_sock.msg; returns its length or -1. */
static long recv_msg(uint8_t want_type) {
  uint8_t type;
  uint32_t len;
  if (!lockstep_recv_head(g_sock.fd, &type, &len)) return -1;
  if (type != want_type || len > MSG_CAP) {
    fprintf(stderr, "exo sim: unexpected message type %u length %lu from the world\n", type,
            (unsigned long)len);
    return -1;
  }
  if (!lockstep_io_all(g_sock.fd, g_sock.msg, len, false)) return -1;
  return (long)len;
}

/* ---- WORLD ------------------------------------------------------------------------------ */

/* Parses a WORLD message; UART bytes go to rx (up to cap). false on a malformed message. */
static bool parse_world(long len, sim_tick_io_t *io) {
  const uint8_t *p = g_sock.msg, *end = g_sock.msg + len;
  if (len < (long)LOCKSTEP_WORLD_HEADER) return false;
  const uint64_t now = lockstep_get_u64(p + LOCKSTEP_WORLD_NOW);
  const uint16_t elapsed = lockstep_get_u16(p + LOCKSTEP_WORLD_ELAPSED);
  const bool quit = p[LOCKSTEP_WORLD_QUIT] != 0;
  const uint16_t n_rx = lockstep_get_u16(p + LOCKSTEP_WORLD_N_RX);
  p += LOCKSTEP_WORLD_HEADER;
  if (n_rx > end - p) return false;
  if (io != NULL) {
    const uint16_t take = n_rx < io->uart_rx_cap ? n_rx : io->uart_rx_cap;
    if (take > 0) memcpy(io->uart_rx, p, take);
    io->uart_rx_len = take;
    io->now_us = now;
    io->ticks_elapsed = elapsed;
    io->quit = quit;
  }
  p += n_rx;
  if (p >= end || *p > LOCKSTEP_MAX_DEVICES) return false;
  const uint8_t n_dev = *p++;
  for (uint8_t i = 0; i < n_dev; ++i) {
    if (end - p < 6) return false;
    sock_device_t *d = &g_sock.dev[i];
    const uint16_t img = lockstep_get_u16(p + 4);
    if (img > LOCKSTEP_MAX_IMAGE || img > end - p - 6) return false;
    if (i >= g_sock.n_dev || d->addr != p[1] || d->channel != p[2]) d->ptr = 0; /* a new device */
    d->kind = p[0];
    d->addr = p[1];
    d->channel = p[2];
    d->flags = p[3];
    d->len = img;
    memcpy(d->image, p + 6, img);
    p += 6 + img;
  }
  g_sock.n_dev = n_dev;
  g_sock.tick_start_us = now;
  g_sock.tick_elapsed_us = 0;
  return true;
}

/* ---- I2C served from the images ---------------------------------------------------------- */

static bool routed(const sock_device_t *d) {
  return d->channel == LOCKSTEP_CHANNEL_DIRECT ||
         (d->channel < 8 && (g_sock.mux_mask & (1u << d->channel)));
}

static bool bus_held_low(void) {
  for (uint8_t i = 0; i < g_sock.n_dev; ++i)
    if ((g_sock.dev[i].flags & LOCKSTEP_DEV_HELD_LOW) && routed(&g_sock.dev[i])) return true;
  return false;
}

static sock_device_t *find_device(uint8_t addr) {
  for (uint8_t i = 0; i < g_sock.n_dev; ++i) {
    sock_device_t *d = &g_sock.dev[i];
    if (d->addr == addr && routed(d)) return d;
  }
  return NULL;
}

static void log_write(uint8_t index, const uint8_t *wbuf, uint8_t wlen) {
  const uint8_t len = wlen < LOCKSTEP_MAX_WRITE_LEN ? wlen : LOCKSTEP_MAX_WRITE_LEN;
  if (g_sock.n_writes >= LOCKSTEP_MAX_WRITES) return; /* the world sees the first ones only */
  const uint32_t at = g_sock.tick_elapsed_us < 0xFFFFu ? g_sock.tick_elapsed_us : 0xFFFFu;
  g_sock.wlog[g_sock.wlog_len++] = index;
  lockstep_put_u16(&g_sock.wlog[g_sock.wlog_len], (uint16_t)at);
  g_sock.wlog_len = (uint16_t)(g_sock.wlog_len + 2u);
  g_sock.wlog[g_sock.wlog_len++] = len;
  memcpy(&g_sock.wlog[g_sock.wlog_len], wbuf, len);
  g_sock.wlog_len = (uint16_t)(g_sock.wlog_len + len);
  g_sock.n_writes++;
}

static void serve_regfile(sock_device_t *d, const uint8_t *wbuf, uint8_t wlen, uint8_t *rbuf,
                          uint8_t rlen) {
  if (wlen > 0) d->ptr = wbuf[0];
  for (uint8_t k = 1; k < wlen; ++k, ++d->ptr)
    if (d->ptr < d->len) d->image[d->ptr] = wbuf[k];
  for (uint8_t k = 0; k < rlen; ++k, ++d->ptr) rbuf[k] = d->ptr < d->len ? d->image[d->ptr] : 0;
}

static hal_i2c_status_t sock_i2c_transfer(void *ctx, uint8_t addr, const uint8_t *wbuf,
                                          uint8_t wlen, uint8_t *rbuf, uint8_t rlen) {
  (void)ctx;
  g_sock.n_transactions++;
  if (bus_held_low()) {
    g_sock.tick_elapsed_us += HAL_I2C_TIMEOUT_US;
    return HAL_I2C_TIMEOUT;
  }
  g_sock.tick_elapsed_us += I2C_US_OVERHEAD + I2C_US_PER_BYTE * (1u + wlen + rlen);
  sock_device_t *d = find_device(addr);
  if (d == NULL || (d->flags & LOCKSTEP_DEV_ABSENT)) return HAL_I2C_ADDR_NACK;
  if (d->flags & LOCKSTEP_DEV_DATA_NACK) return HAL_I2C_DATA_NACK;
  if (wlen > 0) log_write((uint8_t)(d - g_sock.dev), wbuf, wlen);
  switch (d->kind) {
    case LOCKSTEP_KIND_MUX:
      if (wlen > 0) g_sock.mux_mask = wbuf[wlen - 1];
      for (uint8_t k = 0; k < rlen; ++k) rbuf[k] = g_sock.mux_mask;
      break;
    case LOCKSTEP_KIND_REGFILE:
      serve_regfile(d, wbuf, wlen, rbuf, rlen);
      break;
    default: /* STREAM */
      if (wlen > 0 && d->len > 0) d->image[0] |= LOCKSTEP_STREAM_BUSY_BIT;
      for (uint8_t k = 0; k < rlen; ++k) rbuf[k] = k < d->len ? d->image[k] : 0;
      break;
  }
  return HAL_I2C_OK;
}

static void sock_i2c_recover(void *ctx) {
  (void)ctx;
  g_sock.tick_elapsed_us += 100u; /* nine clocks and a stop; a held bus stays held */
}

static uint64_t sock_now_us(void *ctx) {
  (void)ctx;
  return g_sock.tick_start_us + g_sock.tick_elapsed_us;
}

/* ---- the tick exchange ------------------------------------------------------------------- */

static void sock_tick(void *ctx, sim_tick_io_t *io) {
  (void)ctx;
  uint8_t out[16 + LOCKSTEP_MAX_UART + sizeof g_sock.wlog + 8];
  uint16_t n_tx = io->uart_tx_len < LOCKSTEP_MAX_UART ? io->uart_tx_len : LOCKSTEP_MAX_UART;
  if (io->uart_tx_len > LOCKSTEP_MAX_UART)
    fprintf(stderr, "exo sim: %u UART bytes in one tick, %u sent\n", io->uart_tx_len, n_tx);
  uint32_t n = 0;
  for (int ch = 0; ch < HAL_PWM_CHANNELS; ++ch, n += 2) lockstep_put_u16(out + n, io->pwm_duty[ch]);
  lockstep_put_u16(out + n, io->pwm_freq_hz); /* the TICK layout of lockstep_wire.h */
  lockstep_put_u16(out + n + 2, io->tick_rate_hz);
  lockstep_put_u16(out + n + 4, io->uart_rx_cap);
  lockstep_put_u16(out + n + 6, n_tx);
  n += 8;
  if (n_tx > 0) memcpy(out + n, io->uart_tx, n_tx);
  n += n_tx;
  lockstep_put_u16(out + n, g_sock.n_writes);
  n += 2;
  memcpy(out + n, g_sock.wlog, g_sock.wlog_len);
  n += g_sock.wlog_len;
  lockstep_put_u32(out + n, g_sock.n_transactions);
  n += 4;
  g_sock.n_writes = 0;
  g_sock.wlog_len = 0;
  g_sock.n_transactions = 0;

  long len = -1;
  if (send_msg(LOCKSTEP_MSG_TICK, out, n)) len = recv_msg(LOCKSTEP_MSG_WORLD);
  if (len < 0 || !parse_world(len, io)) {
    if (len >= 0) fprintf(stderr, "exo sim: malformed WORLD message\n");
    io->uart_rx_len = 0;
    io->ticks_elapsed = 1;
    io->quit = true; /* the world has gone: end the run */
  }
}

static const sim_backend_t k_socket_backend = {
    .ctx = NULL,
    .i2c_transfer = sock_i2c_transfer,
    .i2c_recover = sock_i2c_recover,
    .tick = sock_tick,
    .now_us = sock_now_us,
};

const sim_backend_t *hal_sim_socket_backend(const char *path) {
  struct sockaddr_un sa;
  if (path == NULL || strlen(path) >= sizeof sa.sun_path) {
    fprintf(stderr, "exo sim: socket path missing or too long\n");
    return NULL;
  }
  memset(&g_sock, 0, sizeof g_sock);
  memset(&sa, 0, sizeof sa);
  sa.sun_family = AF_UNIX;
  memcpy(sa.sun_path, path, strlen(path) + 1);
  g_sock.fd = socket(AF_UNIX, SOCK_STREAM, 0);
  if (g_sock.fd < 0 || connect(g_sock.fd, (const struct sockaddr *)&sa, sizeof sa) != 0) {
    fprintf(stderr, "exo sim: cannot connect to %s: %s\n", path, strerror(errno));
    if (g_sock.fd >= 0) close(g_sock.fd);
    return NULL;
  }
  uint8_t hello[6];
  lockstep_put_u32(hello, LOCKSTEP_MAGIC);
  lockstep_put_u16(hello + 4, LOCKSTEP_VERSION);
  const long len = send_msg(LOCKSTEP_MSG_HELLO, hello, sizeof hello) ? recv_msg(LOCKSTEP_MSG_WORLD) : -1;
  if (len < 0 || !parse_world(len, NULL)) {
    fprintf(stderr, "exo sim: no valid WORLD from %s\n", path);
    close(g_sock.fd);
    return NULL;
  }
  return &k_socket_backend;
}
