/* Lock-step client of the simulator's world, byte-level I2C from its images (avrh_lockstep.h). */
#define _POSIX_C_SOURCE 200809L
#include "avrh_lockstep.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "hal/sim/lockstep_io.h"

#define DEVICE_HEADER 6u /* kind, addr, channel, flags, u16 len */
#define MUX_CHANNELS 8u

static bool fail(char *err, unsigned errlen, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
  return false;
}

/* ---- framing ------------------------------------------------------------------------------ */

static bool send_msg(avrh_lockstep_t *ls, uint8_t type, uint8_t *payload, uint32_t len) {
  return lockstep_send_msg(ls->fd, type, payload, len);
}

static long recv_world(avrh_lockstep_t *ls) {
  uint8_t type;
  uint32_t len;
  if (!lockstep_recv_head(ls->fd, &type, &len) || type != LOCKSTEP_MSG_WORLD || len > AVRH_LS_MSG_CAP)
    return -1;
  return lockstep_io_all(ls->fd, ls->msg, len, false) ? (long)len : -1;
}

/* The WORLD in ls->msg: UART bytes into w (when given), the device images into ls. */
static bool parse_world(avrh_lockstep_t *ls, long len, avrh_ls_world_t *w) {
  const uint8_t *p = ls->msg, *end = ls->msg + len;
  if (len < (long)LOCKSTEP_WORLD_HEADER)
    return false;
  uint16_t n_rx = lockstep_get_u16(p + LOCKSTEP_WORLD_N_RX);
  if (w) {
    w->now_us = lockstep_get_u64(p + LOCKSTEP_WORLD_NOW);
    w->quit = p[LOCKSTEP_WORLD_QUIT] != 0;
    w->uart_rx_len = n_rx < w->uart_rx_cap ? n_rx : w->uart_rx_cap;
    if (n_rx > end - (p + LOCKSTEP_WORLD_HEADER))
      return false;
    memcpy(w->uart_rx, p + LOCKSTEP_WORLD_HEADER, w->uart_rx_len);
  }
  p += LOCKSTEP_WORLD_HEADER + n_rx;
  if (p >= end || *p > LOCKSTEP_MAX_DEVICES)
    return false;
  uint8_t n_dev = *p++;
  for (uint8_t i = 0; i < n_dev; i++) {
    if (end - p < (long)DEVICE_HEADER)
      return false;
    uint16_t img = lockstep_get_u16(p + 4);
    if (img > LOCKSTEP_MAX_IMAGE || img > end - p - DEVICE_HEADER)
      return false;
    avrh_ls_device_t *d = &ls->dev[i];
    if (i >= ls->n_dev || d->addr != p[1] || d->channel != p[2])
      d->ptr = 0; /* a new device */
    d->kind = p[0];
    d->addr = p[1];
    d->channel = p[2];
    d->flags = p[3];
    d->len = img;
    memcpy(d->image, p + DEVICE_HEADER, img);
    p += DEVICE_HEADER + img;
  }
  ls->n_dev = n_dev;
  return true;
}

bool avrh_lockstep_connect(avrh_lockstep_t *ls, const char *path, char *err, unsigned errlen) {
  memset(ls, 0, sizeof *ls);
  ls->cur = -1;
  struct sockaddr_un sa;
  memset(&sa, 0, sizeof sa);
  if (!path || strlen(path) >= sizeof sa.sun_path)
    return fail(err, errlen, "socket path missing or too long");
  sa.sun_family = AF_UNIX;
  memcpy(sa.sun_path, path, strlen(path) + 1);
  ls->fd = socket(AF_UNIX, SOCK_STREAM, 0);
  if (ls->fd < 0 || connect(ls->fd, (const struct sockaddr *)&sa, sizeof sa) != 0) {
    fail(err, errlen, "cannot connect to %s: %s", path, strerror(errno));
    avrh_lockstep_close(ls);
    return false;
  }
  uint8_t hello[6];
  lockstep_put_u32(hello, LOCKSTEP_MAGIC);
  lockstep_put_u16(hello + 4, LOCKSTEP_VERSION);
  long len = send_msg(ls, LOCKSTEP_MSG_HELLO, hello, sizeof hello) ? recv_world(ls) : -1;
  if (len < 0 || !parse_world(ls, len, NULL)) {
    fail(err, errlen, "no valid WORLD from %s", path);
    avrh_lockstep_close(ls);
    return false;
  }
  return true;
}

void avrh_lockstep_close(avrh_lockstep_t *ls) {
  if (ls->fd >= 0)
    close(ls->fd);
  ls->fd = -1;
}

/* ---- byte-level I2C from the images ------------------------------------------------------- */

static bool routed(const avrh_lockstep_t *ls, const avrh_ls_device_t *d) {
  return d->channel == LOCKSTEP_CHANNEL_DIRECT ||
         (d->channel < MUX_CHANNELS && (ls->mux_mask & (1u << d->channel)));
}

static bool held_low(const avrh_lockstep_t *ls) {
  for (uint8_t i = 0; i < ls->n_dev; i++)
    if ((ls->dev[i].flags & LOCKSTEP_DEV_HELD_LOW) && routed(ls, &ls->dev[i]))
      return true;
  return false;
}

static int find_device(const avrh_lockstep_t *ls, uint8_t addr) {
  for (uint8_t i = 0; i < ls->n_dev; i++)
    if (ls->dev[i].addr == addr && routed(ls, &ls->dev[i]))
      return i;
  return -1;
}

static uint16_t us_into_tick(const avrh_lockstep_t *ls) {
  uint64_t us = (*ls->cycle - ls->tick_start_cycle) / ls->cycles_per_us;
  return us < 0xFFFFu ? (uint16_t)us : 0xFFFFu;
}

/* The written part of a transaction goes to the world (the first writes of a tick only). */
static void log_write(avrh_lockstep_t *ls) {
  if (ls->cur < 0 || ls->wlen == 0 || ls->n_writes >= LOCKSTEP_MAX_WRITES)
    return;
  uint8_t *w = &ls->wlog[ls->wlog_len];
  w[0] = (uint8_t)ls->cur;
  lockstep_put_u16(w + 1, us_into_tick(ls));
  w[3] = ls->wlen;
  memcpy(w + LOCKSTEP_WRITE_HEADER, ls->wbuf, ls->wlen);
  ls->wlog_len = (uint16_t)(ls->wlog_len + LOCKSTEP_WRITE_HEADER + ls->wlen);
  ls->n_writes++;
}

static void end_transaction(avrh_lockstep_t *ls) {
  if (ls->cur >= 0 && ls->wlen > 0) {
    avrh_ls_device_t *d = &ls->dev[ls->cur];
    if (d->kind == LOCKSTEP_KIND_MUX)
      ls->mux_mask = ls->wbuf[ls->wlen - 1]; /* the TCA9548A switches at STOP */
    log_write(ls);
  }
  ls->cur = -1;
  ls->wlen = ls->rpos = 0;
  ls->reading = false;
}

static avrh_i2c_answer_t ls_start(void *ctx, uint8_t addr7, bool read) {
  avrh_lockstep_t *ls = ctx;
  bool continues = read && ls->cur >= 0 && !ls->reading && ls->dev[ls->cur].addr == addr7;
  if (continues) {
    log_write(ls); /* write, repeated START, read: the pointer write is logged once */
    ls->wlen = 0;
  } else {
    end_transaction(ls);
    ls->n_transactions++;
  }
  if (held_low(ls))
    return AVRH_I2C_STUCK;
  int i = find_device(ls, addr7);
  if (i < 0 || (ls->dev[i].flags & LOCKSTEP_DEV_ABSENT))
    return AVRH_I2C_NACK;
  ls->cur = i;
  ls->reading = read;
  ls->rpos = 0;
  return AVRH_I2C_ACK;
}

static bool ls_write(void *ctx, uint8_t byte) {
  avrh_lockstep_t *ls = ctx;
  if (ls->cur < 0 || ls->reading || ls->wlen == LOCKSTEP_MAX_WRITE_LEN)
    return false;
  avrh_ls_device_t *d = &ls->dev[ls->cur];
  if (d->flags & LOCKSTEP_DEV_DATA_NACK)
    return false;
  if (d->kind == LOCKSTEP_KIND_REGFILE) {
    if (ls->wlen == 0)
      d->ptr = byte;
    else if (d->ptr < d->len)
      d->image[d->ptr++] = byte;
    else
      d->ptr++;
  } else if (d->kind == LOCKSTEP_KIND_STREAM && d->len > 0) {
    d->image[0] |= LOCKSTEP_STREAM_BUSY_BIT;
  }
  ls->wbuf[ls->wlen++] = byte;
  return true;
}

static uint8_t ls_read(void *ctx, bool ack) {
  (void)ack;
  avrh_lockstep_t *ls = ctx;
  if (ls->cur < 0)
    return 0xFF;
  avrh_ls_device_t *d = &ls->dev[ls->cur];
  switch (d->kind) {
    case LOCKSTEP_KIND_MUX:
      return ls->mux_mask;
    case LOCKSTEP_KIND_REGFILE: {
      uint8_t v = d->ptr < d->len ? d->image[d->ptr] : 0;
      d->ptr++;
      return v;
    }
    default: { /* STREAM */
      uint8_t k = ls->rpos < UINT8_MAX ? ls->rpos++ : ls->rpos;
      return k < d->len ? d->image[k] : 0;
    }
  }
}

static void ls_stop(void *ctx) { end_transaction(ctx); }

avrh_i2c_bus_t avrh_lockstep_bus(avrh_lockstep_t *ls, const uint64_t *cycle, uint32_t f_cpu) {
  ls->cycle = cycle;
  ls->cycles_per_us = f_cpu / 1000000u;
  return (avrh_i2c_bus_t){ls, ls_start, ls_write, ls_read, ls_stop};
}

/* ---- the tick exchange -------------------------------------------------------------------- */

bool avrh_lockstep_exchange(avrh_lockstep_t *ls, const avrh_ls_tick_t *tick,
                            avrh_ls_world_t *world, char *err, unsigned errlen) {
  static uint8_t out[32 + LOCKSTEP_MAX_UART + sizeof ls->wlog];
  uint16_t n_tx = tick->uart_tx_len < LOCKSTEP_MAX_UART ? tick->uart_tx_len : LOCKSTEP_MAX_UART;
  uint32_t n = 0;
  for (int ch = 0; ch < 6; ch++, n += 2)
    lockstep_put_u16(out + n, tick->duty[ch]);
  lockstep_put_u16(out + n, tick->pwm_freq_hz); /* the TICK layout of lockstep_wire.h */
  lockstep_put_u16(out + n + 2, tick->tick_rate_hz);
  lockstep_put_u16(out + n + 4, tick->uart_rx_cap);
  lockstep_put_u16(out + n + 6, n_tx);
  n += 8;
  memcpy(out + n, tick->uart_tx, n_tx);
  n += n_tx;
  lockstep_put_u16(out + n, ls->n_writes);
  n += 2;
  memcpy(out + n, ls->wlog, ls->wlog_len);
  n += ls->wlog_len;
  lockstep_put_u32(out + n, ls->n_transactions);
  n += 4;
  ls->n_writes = ls->wlog_len = 0;
  ls->n_transactions = 0;
  long len = send_msg(ls, LOCKSTEP_MSG_TICK, out, n) ? recv_world(ls) : -1;
  if (len < 0)
    return fail(err, errlen, "the world has gone");
  if (!parse_world(ls, len, world))
    return fail(err, errlen, "malformed WORLD message");
  ls->tick_start_cycle = *ls->cycle;
  return true;
}
