/*
 * The bench's transaction-level bus (host_sim/bench, bench_bus_transfer) as the byte-level
 * I2C bus the TWI bridge talks to. A write-only transaction goes to the bench at STOP (or at
 * the next START), as the TCA9548A and the MPRLS act on STOP. A read is answered byte by
 * byte: byte k comes from a replay of the whole transaction (the written bytes, then k + 1
 * bytes read), so the bench's register pointer ends where the firmware's reads left it
 * whatever the length the master chooses (the firmware's drivers always write the register
 * pointer first, or read devices whose frame does not move, which replay handles exactly).
 */
#ifndef AVRH_BENCH_H
#define AVRH_BENCH_H

#include <stdbool.h>
#include <stdint.h>

#include "avrh_twi.h"
#include "bench_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_BENCH_WMAX 32

typedef struct {
  bench_bus_t *bus;
  const uint64_t *cycle;  /* the core's cycle counter: bench time is cycle / 16 µs */
  uint32_t f_cpu;
  uint8_t addr;
  bool active, reading;
  uint8_t wbuf[AVRH_BENCH_WMAX];
  uint8_t wlen, rcount;
  uint64_t transactions;   /* complete transactions the firmware made */
} avrh_bench_t;

/* The bus view for avrh_config_t.bus; `cycle` is read at every call. */
avrh_i2c_bus_t avrh_bench_bus(avrh_bench_t *b, bench_bus_t *bus, const uint64_t *cycle,
                              uint32_t f_cpu);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_BENCH_H */
