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

/* The same in halves, for a queued list (hal_i2c_submit): the read of status and output into
 * raw, and the trigger of the next conversion, skipped by the bus unless that status says the
 * conversion finished without error (busy: the caller reads again later, as after
 * mprls_read's SENSOR_BUSY). mprls_read_done then checks and converts what was read. */
#define MPRLS_READ_BYTES 4u
#define MPRLS_TRIGGER_SKIP (MPRLS_STATUS_BUSY | MPRLS_STATUS_INTEGRITY | MPRLS_STATUS_SATURATION)
void mprls_read_txn(const mprls_t *dev, uint8_t raw[MPRLS_READ_BYTES], hal_i2c_txn_t *x);
void mprls_trigger_txn(const mprls_t *dev, hal_i2c_txn_t *x);
sensor_status_t mprls_read_done(mprls_t *dev, const uint8_t raw[MPRLS_READ_BYTES], float *p_pa);

#endif /* EXO_MPRLS_H */
