#include "drivers/mprls.h"

#include "core/fixed_math.h"

#define COUNTS_MIN 1677722ul     /* 10 % of 2^24 */

static const uint8_t trigger_cmd[3] = {0xAA, 0x00, 0x00};

sensor_status_t mprls_trigger(mprls_t *dev) {
  return (sensor_status_t)hal_i2c_transfer(dev->addr, trigger_cmd, 3, 0, 0);
}

void mprls_read_txn(const mprls_t *dev, uint8_t raw[MPRLS_READ_BYTES], hal_i2c_txn_t *x) {
  *x = (hal_i2c_txn_t){dev->addr, 0, 0, raw, MPRLS_READ_BYTES, HAL_I2C_PENDING, 0};
}

void mprls_trigger_txn(const mprls_t *dev, hal_i2c_txn_t *x) {
  *x = (hal_i2c_txn_t){dev->addr, trigger_cmd, 3, 0, 0, HAL_I2C_PENDING, MPRLS_TRIGGER_SKIP};
}

static sensor_status_t check_status(uint8_t status) {
  if (!(status & MPRLS_STATUS_POWERED)) return SENSOR_NOT_POWERED;
  if (status & MPRLS_STATUS_INTEGRITY) return SENSOR_INTEGRITY;
  if (status & MPRLS_STATUS_SATURATION) return SENSOR_SATURATION;
  if (status & MPRLS_STATUS_BUSY) return SENSOR_BUSY;
  return SENSOR_OK;
}

/* offset + count above 10 % x the count's pressure: a 32 x 32-bit product's top half from two
 * 32 x 16 ones (no soft-float multiply and add: ~400 cycles on the AVR). */
static int32_t pressure_q9(const mprls_t *dev, int32_t counts_above_min) {
  const int32_t x = counts_above_min * (int32_t)(1L << dev->per_count_shift); /* < 2^31 */
  const int32_t hi = fixed_scale_u16(x, (uint16_t)(dev->per_count_m >> 16));
  const int32_t lo = fixed_scale_u16(x, (uint16_t)dev->per_count_m) >> 16;
  return dev->offset_q9 + hi + lo;
}

sensor_status_t mprls_read_done(mprls_t *dev, const uint8_t raw[MPRLS_READ_BYTES], int32_t *p_q9) {
  sensor_status_t st = check_status(raw[0]);
  if (st != SENSOR_OK) return st;
  uint32_t count = ((uint32_t)raw[1] << 16) | ((uint32_t)raw[2] << 8) | raw[3];
  if (count == dev->last_count) {
    if (dev->same_count < 0xFFFFu) dev->same_count++;
  } else {
    dev->same_count = 0;
    dev->last_count = count;
  }
  /* Signed difference first: a count below 10 % is a (slightly) negative pressure. */
  *p_q9 = pressure_q9(dev, (int32_t)count - (int32_t)COUNTS_MIN);
  if (dev->frozen_reads && dev->same_count >= dev->frozen_reads) return SENSOR_FROZEN;
  return SENSOR_OK;
}

sensor_status_t mprls_read(mprls_t *dev, int32_t *p_q9) {
  uint8_t raw[MPRLS_READ_BYTES];
  sensor_status_t st = (sensor_status_t)hal_i2c_transfer(dev->addr, 0, 0, raw, MPRLS_READ_BYTES);
  return st == SENSOR_OK ? mprls_read_done(dev, raw, p_q9) : st;
}
