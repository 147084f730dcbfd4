/*
 * MPU6050 register map (InvenSense RM-MPU-6000A), the facts the driver and the bench's register
 * model (host_sim/bench/mpu6050_model.c) share.
 */
#ifndef EXO_MPU6050_REGS_H
#define EXO_MPU6050_REGS_H

enum {
  REG_SMPLRT_DIV = 0x19,
  REG_CONFIG = 0x1A,
  REG_GYRO_CONFIG = 0x1B,
  REG_ACCEL_CONFIG = 0x1C,
  REG_ACCEL_XOUT_H = 0x3B, /* burst of 14: ax, ay, az, temperature, gx, gy, gz (big-endian) */
  REG_GYRO_ZOUT_H = 0x47,
  REG_PWR_MGMT_1 = 0x6B,
  REG_WHO_AM_I = 0x75,
};

#define PWR_RESET 0x80u /* PWR_MGMT_1 bit 7 */
#define PWR_SLEEP 0x40u /* PWR_MGMT_1 bit 6 */
#define PWR_CLOCK_PLL_GYRO_X 0x01u

#endif /* EXO_MPU6050_REGS_H */
