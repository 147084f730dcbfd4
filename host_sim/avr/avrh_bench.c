/* The bench bus behind the transaction bridge (see avrh_bench.h). */
#include "avrh_bench.h"

static hal_i2c_status_t bench_transfer(void *ctx, uint8_t addr, const uint8_t *wbuf,
                                       uint8_t wlen, uint8_t *rbuf, uint8_t rlen) {
  avrh_bench_t *b = ctx;
  uint64_t now_us = *b->cycle / (b->f_cpu / 1000000u);
  return bench_bus_transfer(b->bus, addr, wbuf, wlen, rbuf, rlen, now_us);
}

/* The bench's probe ACKs a device with a data_nack fault: ask its faults (the mux's for the
 * mux address, else those of the device at addr on a routed channel). */
static bool bench_refuses_data(void *ctx, uint8_t addr) {
  const bench_bus_t *bus = ((avrh_bench_t *)ctx)->bus;
  if (addr == bus->mux_addr)
    return bus->mux_faults.data_nack;
  for (uint8_t i = 0; i < bus->device_count; i++) {
    const bench_device_t *d = &bus->devices[i];
    bool routed = d->channel < 0 || (bus->mux_control & (1u << (uint8_t)d->channel));
    if (d->addr == addr && routed)
      return d->faults && d->faults->data_nack;
  }
  return false;
}

avrh_i2c_bus_t avrh_bench_bus(avrh_bench_t *b, bench_bus_t *bus, const uint64_t *cycle,
                              uint32_t f_cpu) {
  b->bus = bus;
  b->cycle = cycle;
  b->f_cpu = f_cpu;
  avrh_txn_target_t target = {b, bench_transfer, bench_refuses_data, 0};
  return avrh_txn_bus(&b->txn, &target);
}
