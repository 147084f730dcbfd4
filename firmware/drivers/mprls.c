#include "drivers/mprls.h"

#define COUNTS_MIN 1677722ul     /* 10 % of 2^24 */
#define COUNTS_SPAN 13421772.0f  /* 80 % of 2^24 */

void mprls_init(mprls_t *dev, uint8_t addr, float p_min_pa, float p_max_pa, float p_ref_pa,
                uint16_t frozen_reads) {
  dev->addr = addr;
  dev->p_offset_pa = p_min_pa - p_ref_pa;
  dev->pa_per_count = (p_max_pa - p_min_pa) / COUNTS_SPAN;
  dev->frozen_reads = frozen_reads;
  dev->same_count = 0;
  dev->last_count = 0xFFFFFFFFul;
}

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

sensor_status_t mprls_read_done(mprls_t *dev, const uint8_t raw[MPRLS_READ_BYTES], float *p_pa) {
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
  *p_pa = (float)((int32_t)count - (int32_t)COUNTS_MIN) * dev->pa_per_count + dev->p_offset_pa;
  if (dev->frozen_reads && dev->same_count >= dev->frozen_reads) return SENSOR_FROZEN;
  return SENSOR_OK;
}

sensor_status_t mprls_read(mprls_t *dev, float *p_pa) {
  uint8_t raw[MPRLS_READ_BYTES];
  sensor_status_t st = (sensor_status_t)hal_i2c_transfer(dev->addr, 0, 0, raw, MPRLS_READ_BYTES);
  return st == SENSOR_OK ? mprls_read_done(dev, raw, p_pa) : st;
}
