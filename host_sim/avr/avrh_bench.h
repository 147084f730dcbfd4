/*
 * The bench's register-level device models (host_sim/bench) as the harness's I2C bus: the
 * transaction bridge (avrh_txn.h, replayed reads) over bench_bus_transfer at the core's time.
 */
#ifndef AVRH_BENCH_H
#define AVRH_BENCH_H

#include <stdint.h>

#include "avrh_txn.h"
#include "bench_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  avrh_txn_t txn;
  bench_bus_t *bus;
  const uint64_t *cycle; /* the core's cycle counter: bench time is cycle / 16 µs */
  uint32_t f_cpu;
} avrh_bench_t;

/* The bus view for avrh_config_t.bus; `cycle` is read at every call. */
avrh_i2c_bus_t avrh_bench_bus(avrh_bench_t *b, bench_bus_t *bus, const uint64_t *cycle,
                              uint32_t f_cpu);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_BENCH_H */
