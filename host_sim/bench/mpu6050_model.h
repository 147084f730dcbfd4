/*
 * MPU6050 register model: WHO_AM_I, PWR_MGMT_1 (reset, sleep, clock), SMPLRT_DIV, CONFIG
 * (DLPF), GYRO_CONFIG / ACCEL_CONFIG full-scale ranges, the 14-byte burst from ACCEL_XOUT_H
 * with auto-increment, and the sample clock. Inputs are physical, in the sensor frame and SI
 * units; the model quantises them, low-pass filters them at the configured DLPF and latches
 * them into the output registers once per sample period. It adds no noise (the world does).
 */
#ifndef EXO_BENCH_MPU6050_MODEL_H
#define EXO_BENCH_MPU6050_MODEL_H

#include "bench_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MPU6050_MODEL_REGS 128

typedef struct {
  /* physical inputs, set by the world */
  double gyro_rad_s[3];    /* angular rate about x, y, z */
  double accel_m_s2[3];    /* specific force (a - g) along x, y, z */
  double temp_c;
  /* injectable behaviour */
  bench_faults_t faults;
  uint8_t who_am_i;        /* 0x68; set another value to inject an identity mismatch */
  /* state */
  uint8_t regs[MPU6050_MODEL_REGS];
  uint8_t pointer;         /* register address for the next read / write */
  double filt[7];          /* DLPF state: ax, ay, az, T, gx, gy, gz */
  bool filt_primed;
  /* The sample clock: a grid from the world's start at the configured rate, its phase the
   * device's own. The part's phase is set by its wake-up and drifts with its +-1 % oscillator;
   * a model phase set by the instant the firmware's write arrived would move every figure with
   * the firmware's code timing (which the native build does not have and the closed loop
   * amplifies: docs/avr_hil.md), so the rig gives each IMU a fixed one instead. */
  uint16_t clock_phase_q16; /* of a period */
  uint64_t period_us;       /* of the last advance, 0 asleep */
  uint64_t last_us;         /* the latest time advanced to */
  uint64_t next_sample_us;
  uint32_t samples;        /* output-register updates so far */
  uint32_t resets;
} mpu6050_model_t;

void mpu6050_model_init(mpu6050_model_t *m);
/* Latches every sample whose time has come up to now_us. */
void mpu6050_model_advance(mpu6050_model_t *m, uint64_t now_us);
/* Describes the model as a bus device at addr on a mux channel. */
bench_device_t mpu6050_model_device(mpu6050_model_t *m, uint8_t addr, int8_t channel);
/* Output data rate in Hz as configured (0 while asleep). */
double mpu6050_model_rate_hz(const mpu6050_model_t *m);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BENCH_MPU6050_MODEL_H */
