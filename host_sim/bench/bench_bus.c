#include "bench_bus.h"

#include <string.h>

void bench_bus_init(bench_bus_t *bus, uint8_t mux_addr) {
  memset(bus, 0, sizeof *bus);
  bus->mux_addr = mux_addr;
  bus->bus_hz = 400000u;
}

bool bench_bus_add(bench_bus_t *bus, const bench_device_t *device) {
  if (bus->device_count >= BENCH_MAX_DEVICES) return false;
  bus->devices[bus->device_count++] = *device;
  return true;
}

static bool channel_routed(const bench_bus_t *bus, int8_t channel) {
  return channel < 0 || (bus->mux_control & (1u << (uint8_t)channel)) != 0;
}

/* A device holding SDA low on a routed channel stalls the whole upstream bus. */
static bool bus_stuck(const bench_bus_t *bus) {
  if (bus->mux_faults.held_low) return true;
  for (uint8_t i = 0; i < bus->device_count; ++i) {
    const bench_device_t *d = &bus->devices[i];
    if (d->faults && d->faults->held_low && channel_routed(bus, d->channel)) return true;
  }
  return false;
}

static const bench_device_t *find_routed(const bench_bus_t *bus, uint8_t addr) {
  for (uint8_t i = 0; i < bus->device_count; ++i) {
    const bench_device_t *d = &bus->devices[i];
    if (d->addr == addr && channel_routed(bus, d->channel)) return d;
  }
  return NULL;
}

static bench_device_t *find_device(bench_bus_t *bus, uint8_t addr) {
  return (bench_device_t *)find_routed(bus, addr);
}

hal_i2c_status_t bench_bus_probe(const bench_bus_t *bus, uint8_t addr) {
  if (bus_stuck(bus)) return HAL_I2C_TIMEOUT;
  if (addr == bus->mux_addr) return bus->mux_faults.absent ? HAL_I2C_ADDR_NACK : HAL_I2C_OK;
  const bench_device_t *d = find_routed(bus, addr);
  if (!d || (d->faults && d->faults->absent)) return HAL_I2C_ADDR_NACK;
  return HAL_I2C_OK;
}

bool bench_bus_data_ack(const bench_bus_t *bus, uint8_t addr) {
  if (bench_bus_probe(bus, addr) != HAL_I2C_OK) return false;
  if (addr == bus->mux_addr) return !bus->mux_faults.data_nack;
  const bench_device_t *d = find_routed(bus, addr);
  return !(d->faults && d->faults->data_nack);
}

static hal_i2c_status_t mux_transfer(bench_bus_t *bus, const uint8_t *wbuf, uint8_t wlen,
                                     uint8_t *rbuf, uint8_t rlen) {
  if (bus->mux_faults.absent) return HAL_I2C_ADDR_NACK;
  if (wlen > 0) {
    if (bus->mux_faults.data_nack) return HAL_I2C_DATA_NACK;
    /* The control register takes the last byte written; effective after STOP. */
    bus->mux_control = wbuf[wlen - 1];
  }
  for (uint8_t i = 0; i < rlen; ++i) rbuf[i] = bus->mux_control;
  return HAL_I2C_OK;
}

static hal_i2c_status_t device_transfer(bench_device_t *d, const uint8_t *wbuf, uint8_t wlen,
                                        uint8_t *rbuf, uint8_t rlen, uint64_t now_us) {
  if (d->faults && d->faults->absent) return HAL_I2C_ADDR_NACK;
  if (wlen > 0 || rlen == 0) {
    if (d->faults && d->faults->data_nack && wlen > 0) return HAL_I2C_DATA_NACK;
    hal_i2c_status_t st = d->write(d->model, wbuf, wlen, now_us);
    if (st != HAL_I2C_OK) return st;
  }
  if (rlen > 0) d->read(d->model, rbuf, rlen, now_us);
  return HAL_I2C_OK;
}

hal_i2c_status_t bench_bus_transfer(bench_bus_t *bus, uint8_t addr, const uint8_t *wbuf,
                                    uint8_t wlen, uint8_t *rbuf, uint8_t rlen, uint64_t now_us) {
  bus->transactions++;
  if (bus_stuck(bus)) {
    bus->timeouts++;
    return HAL_I2C_TIMEOUT;
  }
  if (addr == bus->mux_addr) return mux_transfer(bus, wbuf, wlen, rbuf, rlen);
  bench_device_t *d = find_device(bus, addr);
  if (!d) return HAL_I2C_ADDR_NACK;
  return device_transfer(d, wbuf, wlen, rbuf, rlen, now_us);
}

void bench_bus_recover(bench_bus_t *bus) { bus->recoveries++; }

uint32_t bench_bus_duration_us(const bench_bus_t *bus, uint8_t wlen, uint8_t rlen,
                               hal_i2c_status_t status) {
  if (status == HAL_I2C_TIMEOUT) return HAL_I2C_TIMEOUT_US;
  /* START, address byte(s) + ACK, data bytes + ACK, STOP: 9 bits a byte plus framing. */
  uint32_t bytes = (uint32_t)wlen + rlen + (wlen ? 1u : 0u) + (rlen ? 1u : 0u);
  uint32_t bits = bytes * 9u + 2u;
  uint32_t hz = bus->bus_hz ? bus->bus_hz : 400000u;
  return (bits * 1000000u + hz - 1u) / hz;
}
