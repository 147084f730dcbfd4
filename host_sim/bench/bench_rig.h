/*
 * The default sensor wiring of the exo-digit (docs/firmware.md): a TCA9548A, four MPU6050
 * (base, proximal, middle, distal link) and three MPRLS (MCP, PIP, DIP chamber) on the mux
 * channels and addresses of params/exo_digit.toml [sensors].
 */
#ifndef EXO_BENCH_RIG_H
#define EXO_BENCH_RIG_H

#include "bench_bus.h"
#include "mprls_model.h"
#include "mpu6050_model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BENCH_IMUS 4
#define BENCH_PRS 3

typedef struct {
  bench_bus_t bus;
  mpu6050_model_t imu[BENCH_IMUS];
  mprls_model_t prs[BENCH_PRS];
} bench_rig_t;

void bench_rig_init(bench_rig_t *rig);
void bench_rig_advance(bench_rig_t *rig, uint64_t now_us);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BENCH_RIG_H */
