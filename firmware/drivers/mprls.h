/*
 * MPRLS (Honeywell MPR, I2C) driver: trigger a conversion (0xAA 0x00 0x00), read status and
 * the 24-bit output at least the conversion time later (the caller schedules it across
 * ticks; nothing here waits), check the status bits, transfer function A (10 %..90 % of 2^24
 * over p_min..p_max) minus p_ref gives gauge pressure, in integers: 2^-9 Pa (the controller's
 * unit; a float conversion only where a person or a float check reads it).
 */
#ifndef EXO_MPRLS_H
#define EXO_MPRLS_H

#include <stdint.h>

#include "core/float_bits.h"
#include "drivers/sensor_status.h"

#define MPRLS_STATUS_POWERED 0x40u
#define MPRLS_STATUS_BUSY 0x20u
#define MPRLS_STATUS_INTEGRITY 0x04u
#define MPRLS_STATUS_SATURATION 0x01u

typedef struct {
  uint8_t addr;
  int32_t offset_q9;      /* p_min - p_ref, 2^-9 Pa */
  uint32_t per_count_m;   /* (p_max - p_min) / (80 % of 2^24) = per_count_m 2^(per_count_shift - 41) Pa */
  uint8_t per_count_shift;
  uint16_t frozen_reads;
  uint16_t same_count;
  uint32_t last_count;
} mprls_t;

#define MPRLS_COUNTS_SPAN 13421772.0f /* 80 % of 2^24 */

/* Inline: called with the parameter file's constants, the scale folds at compile time. */
static inline void mprls_init(mprls_t *dev, uint8_t addr, float p_min_pa, float p_max_pa, float p_ref_pa,
                uint16_t frozen_reads) {
  dev->addr = addr;
  dev->offset_q9 = (int32_t)((p_min_pa - p_ref_pa) * 512.0f);
  /* the count's 2^-9 Pa as m 2^(s - 32), m < 2^32: s from the exponent field (per_count in
   * [2^(e-1), 2^e), s = e within 0..6: a count difference times 2^s stays within int32), m the
   * float moved up by 32 - s on its exponent (no float multiply, no loop) */
  const uint32_t b = float_bits((p_max_pa - p_min_pa) / MPRLS_COUNTS_SPAN * 512.0f);
  const int16_t e = (int16_t)(b >> 23) - 126;
  const uint8_t s = e <= 0 ? 0 : (e > 6 ? 6 : (uint8_t)e);
  dev->per_count_shift = s;
  if ((b >> 31) || e < -90) dev->per_count_m = 0; /* p_max <= p_min, or a vanishing span */
  else if (e > 6) dev->per_count_m = 0xFFFFFFFFul; /* beyond 2 MPa over the span: saturated */
  else dev->per_count_m = (uint32_t)bits_float(b + ((uint32_t)(32 - s) << 23));
  dev->frozen_reads = frozen_reads;
  dev->same_count = 0;
  dev->last_count = 0xFFFFFFFFul;
}

sensor_status_t mprls_trigger(mprls_t *dev);
/* SENSOR_OK with *p_q9 (gauge, 2^-9 Pa), SENSOR_BUSY (try later), or a fault. */
sensor_status_t mprls_read(mprls_t *dev, int32_t *p_q9);

/* The same in halves, for a queued list (hal_i2c_submit): the read of status and output into
 * raw, and the trigger of the next conversion, skipped by the bus unless that status says the
 * conversion finished without error (busy: the caller reads again later, as after
 * mprls_read's SENSOR_BUSY). mprls_read_done then checks and converts what was read. */
#define MPRLS_READ_BYTES 4u
#define MPRLS_TRIGGER_SKIP (MPRLS_STATUS_BUSY | MPRLS_STATUS_INTEGRITY | MPRLS_STATUS_SATURATION)
void mprls_read_txn(const mprls_t *dev, uint8_t raw[MPRLS_READ_BYTES], hal_i2c_txn_t *x);
void mprls_trigger_txn(const mprls_t *dev, hal_i2c_txn_t *x);
sensor_status_t mprls_read_done(mprls_t *dev, const uint8_t raw[MPRLS_READ_BYTES], int32_t *p_q9);

#endif /* EXO_MPRLS_H */
