/* Byte-level I2C over the bench's transaction-level bus (see avrh_bench.h). */
#include "avrh_bench.h"

#include <string.h>

static uint64_t now_us(const avrh_bench_t *b) { return *b->cycle / (b->f_cpu / 1000000u); }

/* The faults of whatever answers addr now (the mux, or a device on a routed channel). */
static const bench_faults_t *faults_at(const bench_bus_t *bus, uint8_t addr) {
  if (addr == bus->mux_addr)
    return &bus->mux_faults;
  for (uint8_t i = 0; i < bus->device_count; i++) {
    const bench_device_t *d = &bus->devices[i];
    bool routed = d->channel < 0 || (bus->mux_control & (1u << (uint8_t)d->channel));
    if (d->addr == addr && routed)
      return d->faults;
  }
  return NULL;
}

static void finish(avrh_bench_t *b) {
  if (b->active && !b->reading && b->wlen > 0)
    bench_bus_transfer(b->bus, b->addr, b->wbuf, b->wlen, NULL, 0, now_us(b));
  if (b->active)
    b->transactions++;
  b->active = b->reading = false;
  b->wlen = b->rcount = 0;
}

static avrh_i2c_answer_t on_start(void *ctx, uint8_t addr7, bool read) {
  avrh_bench_t *b = ctx;
  if (read && b->active && !b->reading && b->addr == addr7) { /* write, repeated START, read */
    b->reading = true;
    return AVRH_I2C_ACK;
  }
  finish(b);
  hal_i2c_status_t st = bench_bus_transfer(b->bus, addr7, NULL, 0, NULL, 0, now_us(b));
  if (st == HAL_I2C_TIMEOUT)
    return AVRH_I2C_STUCK;
  if (st != HAL_I2C_OK)
    return AVRH_I2C_NACK;
  b->active = true;
  b->reading = read;
  b->addr = addr7;
  return AVRH_I2C_ACK;
}

static bool on_write(void *ctx, uint8_t byte) {
  avrh_bench_t *b = ctx;
  const bench_faults_t *f = faults_at(b->bus, b->addr);
  if (!b->active || b->reading || b->wlen == AVRH_BENCH_WMAX || (f && f->data_nack))
    return false;
  b->wbuf[b->wlen++] = byte;
  return true;
}

static uint8_t on_read(void *ctx, bool ack) {
  (void)ack;
  avrh_bench_t *b = ctx;
  uint8_t rbuf[UINT8_MAX];
  if (!b->active || b->rcount == UINT8_MAX)
    return 0xFF;
  uint8_t n = ++b->rcount;
  if (bench_bus_transfer(b->bus, b->addr, b->wbuf, b->wlen, rbuf, n, now_us(b)) != HAL_I2C_OK)
    return 0xFF;
  return rbuf[n - 1];
}

static void on_stop(void *ctx) { finish(ctx); }

avrh_i2c_bus_t avrh_bench_bus(avrh_bench_t *b, bench_bus_t *bus, const uint64_t *cycle,
                              uint32_t f_cpu) {
  memset(b, 0, sizeof *b);
  b->bus = bus;
  b->cycle = cycle;
  b->f_cpu = f_cpu;
  return (avrh_i2c_bus_t){b, on_start, on_write, on_read, on_stop};
}
