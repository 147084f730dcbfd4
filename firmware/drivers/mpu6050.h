/*
 * MPU6050 driver on the HAL: probe (WHO_AM_I = 0x68), reset, configure (PLL clock, sample-rate
 * divider, DLPF, full-scale ranges, verified by read-back), and one 14-byte burst from
 * ACCEL_XOUT_H scaled to SI. A burst identical to the previous one `frozen_reads` times in a
 * row is frozen data (a live sensor's noise changes the low bits every sample).
 */
#ifndef EXO_MPU6050_H
#define EXO_MPU6050_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/sensor_status.h"

#define MPU6050_WHO_AM_I_VALUE 0x68u

typedef struct {
  uint8_t dlpf_cfg;        /* 0..6 */
  uint16_t sample_rate_hz; /* output data rate; 1 kHz / (1 + SMPLRT_DIV) with the DLPF on */
  uint16_t gyro_range_dps; /* 250, 500, 1000, 2000 */
  uint8_t accel_range_g;   /* 2, 4, 8, 16 */
  uint16_t frozen_reads;
} mpu6050_config_t;

typedef struct {
  float accel_m_s2[3]; /* specific force, sensor frame */
  float gyro_rad_s[3];
  float temp_c;
  /* accel x or y of the last burst at full scale (+-accel_range_g): that reading is the range's
   * end, not the specific force (an impact, or a motion faster than a finger's) */
  bool accel_clipped;
} mpu6050_sample_t;

typedef struct {
  uint8_t addr;
  float accel_scale; /* m/s^2 per LSB */
  float gyro_scale;  /* rad/s per LSB */
  uint16_t frozen_reads;
  uint16_t same_count;
  uint8_t last[14];
} mpu6050_t;

sensor_status_t mpu6050_probe(mpu6050_t *dev, uint8_t addr);
/* Device reset; wait 100 ms (in ticks: never block the loop) before configure. */
sensor_status_t mpu6050_reset(mpu6050_t *dev);
sensor_status_t mpu6050_configure(mpu6050_t *dev, const mpu6050_config_t *cfg);
sensor_status_t mpu6050_read(mpu6050_t *dev, mpu6050_sample_t *out);
/* The loop's reads in halves, for a queued list (hal_i2c_submit): the transaction that reads
 * the burst (full) or GYRO_ZOUT alone into raw (MPU6050_BURST_BYTES), and, once it is done,
 * the frozen-data check (on every byte read) and the scaling of what the planar fusion uses:
 * accel x, y and gyro z (full), gyro z (not full); the other fields of out are left as they
 * were (mpu6050_read scales them all). */
#define MPU6050_BURST_BYTES 14u
void mpu6050_read_txn(const mpu6050_t *dev, bool full, uint8_t *raw, hal_i2c_txn_t *x);
sensor_status_t mpu6050_read_done(mpu6050_t *dev, bool full, const uint8_t *raw,
                                  mpu6050_sample_t *out);
/* Only GYRO_ZOUT (2 bytes instead of 14) into out->gyro_rad_s[2], for the ticks that need no
 * accelerometer; counts towards frozen data like a burst. */
sensor_status_t mpu6050_read_gyro_z(mpu6050_t *dev, mpu6050_sample_t *out);

#endif /* EXO_MPU6050_H */
