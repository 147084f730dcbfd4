/*
 * Register-level model of the sensor I2C bus of the exo-digit: a TCA9548A multiplexer and the
 * devices behind its channels. C99, so the C++ simulator, the C++ tests and a simavr harness
 * can all use it. The world (a test, the simulator) sets each device's physical inputs and calls
 * bench_rig_advance() with virtual time; the firmware talks to it through bench_bus_transfer(),
 * one I2C transaction at a time, and gets the same status codes as hal_i2c_transfer().
 *
 * Every device (and the mux) carries a bench_faults_t the world may set at any time.
 */
#ifndef EXO_BENCH_BUS_H
#define EXO_BENCH_BUS_H

#include <stdbool.h>
#include <stdint.h>

#include "hal/hal.h" /* hal_i2c_status_t */

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  bool absent;    /* the device does not acknowledge its address */
  bool data_nack; /* it acknowledges the address but refuses every written data byte */
  bool held_low;  /* it holds SDA low: every transaction while its channel is on times out */
  bool frozen;    /* its output registers stop updating */
} bench_faults_t;

/* One device on the bus: register-level callbacks on a model object. */
typedef struct {
  uint8_t addr;    /* 7-bit */
  int8_t channel;  /* mux channel 0..7, or -1 for the upstream bus */
  bench_faults_t *faults;
  void *model;
  /* A write of n >= 0 bytes (n == 0: address-only probe). Returns HAL_I2C_OK or DATA_NACK. */
  hal_i2c_status_t (*write)(void *model, const uint8_t *data, uint8_t n, uint64_t now_us);
  void (*read)(void *model, uint8_t *data, uint8_t n, uint64_t now_us);
} bench_device_t;

#define BENCH_MAX_DEVICES 12
#define BENCH_MUX_CHANNELS 8

typedef struct {
  uint8_t mux_addr;
  uint8_t mux_control;       /* bit n: channel n routed */
  bench_faults_t mux_faults;
  bench_device_t devices[BENCH_MAX_DEVICES];
  uint8_t device_count;
  uint32_t bus_hz;           /* for the virtual duration of a transaction */
  /* counters the tests read */
  uint32_t transactions;
  uint32_t timeouts;
  uint32_t recoveries;       /* bench_bus_recover() calls (the firmware's hal_i2c_recover) */
} bench_bus_t;

void bench_bus_init(bench_bus_t *bus, uint8_t mux_addr);
/* Returns false when the table is full. */
bool bench_bus_add(bench_bus_t *bus, const bench_device_t *device);
/* One transaction: write wlen bytes, then (repeated START) read rlen bytes. */
hal_i2c_status_t bench_bus_transfer(bench_bus_t *bus, uint8_t addr, const uint8_t *wbuf,
                                    uint8_t wlen, uint8_t *rbuf, uint8_t rlen, uint64_t now_us);
/* The acknowledge of an address byte alone, without side effects on the device: OK (a device
 * or the mux answers), ADDR_NACK, or TIMEOUT (bus held low). For byte-level masters (simavr). */
hal_i2c_status_t bench_bus_probe(const bench_bus_t *bus, uint8_t addr);
/* Whether a data byte written to addr now would be acknowledged. */
bool bench_bus_data_ack(const bench_bus_t *bus, uint8_t addr);
/* Nine SCL pulses and a STOP: counts the call; does not clear a held_low fault (the world
 * decides whether the device lets go). */
void bench_bus_recover(bench_bus_t *bus);
/* Virtual time the transaction takes on the wire (bits at bus_hz), or the HAL timeout. */
uint32_t bench_bus_duration_us(const bench_bus_t *bus, uint8_t wlen, uint8_t rlen,
                               hal_i2c_status_t status);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BENCH_BUS_H */
