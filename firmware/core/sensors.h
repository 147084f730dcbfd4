/*
 * The sensor bank: the TCA9548A, four MPU6050 and three MPRLS on their mux channels, brought
 * up over several ticks (never blocking the loop) and read once per tick. MPRLS conversions
 * are pipelined: each sensor is triggered, read `prs_ticks` ticks later (at least the
 * conversion time), and triggered again at once; the three are staggered across ticks.
 * Every call returns a fault code (core/supervisor.h) or FAULT_NONE; a bus timeout also
 * recovers the bus before returning.
 */
#ifndef EXO_SENSORS_H
#define EXO_SENSORS_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/mprls.h"
#include "drivers/mpu6050.h"
#include "drivers/tca9548a.h"
#include "exo_params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SENSORS_IMUS 4
#define SENSORS_PRS 3
/* Mux channels of the IMUs (base, proximal, middle, distal) and the MPRLS (MCP, PIP, DIP), from
 * params [sensors]; the bench rig wires its models the same way. */
#define SENSORS_IMU_CHANNELS_INIT                                                         \
  {(uint8_t)EXO_SENSORS_IMU_MUX_CHANNEL_0, (uint8_t)EXO_SENSORS_IMU_MUX_CHANNEL_1,        \
   (uint8_t)EXO_SENSORS_IMU_MUX_CHANNEL_2, (uint8_t)EXO_SENSORS_IMU_MUX_CHANNEL_3}
#define SENSORS_PRS_CHANNELS_INIT                                                         \
  {(uint8_t)EXO_SENSORS_PRS_MUX_CHANNEL_0, (uint8_t)EXO_SENSORS_PRS_MUX_CHANNEL_1,        \
   (uint8_t)EXO_SENSORS_PRS_MUX_CHANNEL_2}

/* A tick's reads as one queued list, worked through by the bus while the loop does other work:
 * per IMU its mux select (0..2 transactions) and its read, then per MPRLS due its select, its
 * read and the trigger of its next conversion (skipped by the bus unless the read found the
 * conversion done). One device's select a tick is read back: at most 18 transactions. */
#define SENSORS_DEVICES (SENSORS_IMUS + SENSORS_PRS)
#define SENSORS_TXN_MAX (SENSORS_DEVICES + 1u + SENSORS_IMUS + 2u * SENSORS_PRS)
typedef struct {
  tca9548a_plan_t select[SENSORS_DEVICES]; /* IMUs, then the MPRLS */
  hal_i2c_txn_t txn[SENSORS_TXN_MAX];
  uint8_t raw[SENSORS_IMUS][MPU6050_BURST_BYTES];
  uint8_t prs_raw[SENSORS_PRS][MPRLS_READ_BYTES];
  uint8_t full_mask;             /* IMUs read with the whole burst */
  uint8_t imu_txns;              /* transactions of the IMUs: the MPRLS' follow */
  uint8_t prs_mask;              /* MPRLS queued (bit c) */
  uint8_t txns;
  uint32_t t_us;                 /* when the list was submitted */
  bool pending;                  /* submitted, not yet finished */
} sensors_queue_t;

typedef struct {
  tca9548a_t mux;
  mpu6050_t imu[SENSORS_IMUS];
  mprls_t prs[SENSORS_PRS];
  mpu6050_sample_t imu_sample[SENSORS_IMUS];
  int32_t p_q9[SENSORS_PRS]; /* gauge, 2^-9 Pa (the controller's input) */
  float p_pa[SENSORS_PRS];   /* the same in Pa (the supervisor's and the reports') */
  bool p_valid[SENSORS_PRS];
  uint32_t prs_trigger_us[SENSORS_PRS]; /* the start of the list that triggered it */
  uint8_t prs_wait[SENSORS_PRS]; /* ticks left before the read */
  uint8_t prs_busy[SENSORS_PRS]; /* reads in a row that found the conversion unfinished */
  uint8_t prs_ticks;
  uint8_t prs_phase; /* the tick's place in the read cycle (0..prs_ticks - 1): its slot */
  bool verify_all;       /* bring-up: every mux select read back */
  uint8_t verify_device; /* in the loop: the device whose select is read back this tick */
  sensors_queue_t queue;
} sensors_t;

/* Probes every device and resets the IMUs; wait the settle time before sensors_configure. */
uint8_t sensors_begin(sensors_t *s, uint16_t loop_rate_hz);
/* Configures the IMUs and starts the first conversions. */
uint8_t sensors_configure(sensors_t *s);
/* One tick: the IMUs (a full 14-byte burst for those in accel_mask, bit i: IMU i, GYRO_ZOUT
 * alone for the others), then the due MPRLS reads and triggers. */
uint8_t sensors_poll(sensors_t *s, uint8_t accel_mask);
/* sensors_poll in halves: the tick's reads queued on the bus (sensors_start); then
 * sensors_finish_imus waits for the IMU part of the list and checks it (the samples are then
 * read), sensors_finish_pressures for the rest (p_pa, p_valid); sensors_finish does both. Work
 * that touches neither the bus nor what is still being read may run in between: the MPRLS
 * part of the list runs during the fusion. The faults are those of sensors_poll, the first
 * one in bus order (IMUs first). */
uint8_t sensors_start(sensors_t *s, uint8_t accel_mask);
uint8_t sensors_finish_imus(sensors_t *s);
uint8_t sensors_finish_pressures(sensors_t *s);
uint8_t sensors_finish(sensors_t *s);

#ifdef __cplusplus
}
#endif

#endif /* EXO_SENSORS_H */
