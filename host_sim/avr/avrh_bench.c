/* The bench bus behind the transaction bridge (see avrh_bench.h). */
#include "avrh_bench.h"

static hal_i2c_status_t bench_transfer(void *ctx, uint8_t addr, const uint8_t *wbuf,
                                       uint8_t wlen, uint8_t *rbuf, uint8_t rlen) {
  avrh_bench_t *b = ctx;
  uint64_t now_us = *b->cycle / (b->f_cpu / 1000000u);
  return bench_bus_transfer(b->bus, addr, wbuf, wlen, rbuf, rlen, now_us);
}

/* The probe (an empty transfer) ACKs a device with a data_nack fault: ask the bench. */
static bool bench_refuses_data(void *ctx, uint8_t addr) {
  return !bench_bus_data_ack(((avrh_bench_t *)ctx)->bus, addr);
}

avrh_i2c_bus_t avrh_bench_bus(avrh_bench_t *b, bench_bus_t *bus, const uint64_t *cycle,
                              uint32_t f_cpu) {
  b->bus = bus;
  b->cycle = cycle;
  b->f_cpu = f_cpu;
  avrh_txn_target_t target = {b, bench_transfer, bench_refuses_data, 0};
  return avrh_txn_bus(&b->txn, &target);
}
