/*
 * MPRLS (Honeywell MPR, I2C) driver: trigger a conversion (0xAA 0x00 0x00), read status and
 * the 24-bit output at least the conversion time later (the caller schedules it across
 * ticks; nothing here waits), check the status bits, transfer function A (10 %..90 % of 2^24
 * over p_min..p_max) minus p_ref gives gauge pressure in Pa.
 */
#ifndef EXO_MPRLS_H
#define EXO_MPRLS_H

#include <stdint.h>

#include "drivers/sensor_status.h"

#define MPRLS_STATUS_POWERED 0x40u
#define MPRLS_STATUS_BUSY 0x20u
#define MPRLS_STATUS_INTEGRITY 0x04u
#define MPRLS_STATUS_SATURATION 0x01u

typedef struct {
  uint8_t addr;
  float p_offset_pa;   /* p_min - p_ref */
  float pa_per_count;  /* (p_max - p_min) / (80 % of 2^24) */
  uint16_t frozen_reads;
  uint16_t same_count;
  uint32_t last_count;
} mprls_t;

void mprls_init(mprls_t *dev, uint8_t addr, float p_min_pa, float p_max_pa, float p_ref_pa,
                uint16_t frozen_reads);
sensor_status_t mprls_trigger(mprls_t *dev);
/* SENSOR_OK with *p_pa, SENSOR_BUSY (try later), or a fault. */
sensor_status_t mprls_read(mprls_t *dev, float *p_pa);

#endif /* EXO_MPRLS_H */
