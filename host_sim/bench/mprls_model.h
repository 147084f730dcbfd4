/*
 * MPRLS (Honeywell MPR series) model: 0xAA 0x00 0x00 starts a conversion that takes
 * conversion_us; while it runs the status byte has the busy bit; a read returns the status
 * byte and the 24-bit output of the last finished conversion (transfer function A: 10 %..90 %
 * of 2^24 over p_min..p_max). The input is the gauge pressure in Pa; p_ref_pa is added for an
 * absolute part. Faults: the bus faults plus the memory-integrity and math-saturation flags.
 */
#ifndef EXO_BENCH_MPRLS_MODEL_H
#define EXO_BENCH_MPRLS_MODEL_H

#include "bench_bus.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MPRLS_STATUS_POWERED 0x40u
#define MPRLS_STATUS_BUSY 0x20u
#define MPRLS_STATUS_INTEGRITY 0x04u
#define MPRLS_STATUS_SATURATION 0x01u

typedef struct {
  /* physical input, set by the world */
  double pressure_pa;   /* gauge */
  /* configuration */
  double p_min_pa, p_max_pa, p_ref_pa;
  uint32_t conversion_us;
  /* injectable behaviour */
  bench_faults_t faults;
  bool integrity_fail;
  bool saturation;
  /* state */
  bool busy;
  uint64_t done_at_us;
  uint32_t output;      /* 24-bit count of the last conversion */
  uint32_t conversions;
} mprls_model_t;

void mprls_model_init(mprls_model_t *m, double p_min_pa, double p_max_pa, double p_ref_pa,
                      uint32_t conversion_us);
void mprls_model_advance(mprls_model_t *m, uint64_t now_us);
bench_device_t mprls_model_device(mprls_model_t *m, uint8_t addr, int8_t channel);
/* The count the transfer function gives for a gauge pressure (clamped to 24 bits). */
uint32_t mprls_model_counts(const mprls_model_t *m, double gauge_pa);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BENCH_MPRLS_MODEL_H */
