#include "bench_rig.h"

#include "core/sensors.h" /* the wiring */
#include "exo_params.h"

static const uint8_t imu_channel[BENCH_IMUS] = SENSORS_IMU_CHANNELS_INIT;
static const uint8_t prs_channel[BENCH_PRS] = SENSORS_PRS_CHANNELS_INIT;

void bench_rig_init(bench_rig_t *rig) {
  bench_bus_init(&rig->bus, EXO_SENSORS_MUX_ADDR);
  rig->bus.bus_hz = EXO_SENSORS_I2C_HZ;
  for (int i = 0; i < BENCH_IMUS; ++i) {
    mpu6050_model_init(&rig->imu[i]);
    rig->imu[i].clock_phase_q16 = (uint16_t)((2 * i + 1) * 8192); /* 1/8, 3/8, 5/8, 7/8: apart */
    bench_device_t d = mpu6050_model_device(&rig->imu[i], EXO_SENSORS_MPU_ADDR, (int8_t)imu_channel[i]);
    bench_bus_add(&rig->bus, &d);
  }
  for (int i = 0; i < BENCH_PRS; ++i) {
    mprls_model_init(&rig->prs[i], EXO_SENSORS_MPRLS_P_MIN_PA, EXO_SENSORS_MPRLS_P_MAX_PA,
                     EXO_SENSORS_MPRLS_P_REF_PA, EXO_SENSORS_MPRLS_CONVERSION_US);
    bench_device_t d = mprls_model_device(&rig->prs[i], EXO_SENSORS_MPRLS_ADDR, (int8_t)prs_channel[i]);
    bench_bus_add(&rig->bus, &d);
  }
}

void bench_rig_advance(bench_rig_t *rig, uint64_t now_us) {
  for (int i = 0; i < BENCH_IMUS; ++i) mpu6050_model_advance(&rig->imu[i], now_us);
  for (int i = 0; i < BENCH_PRS; ++i) mprls_model_advance(&rig->prs[i], now_us);
}
