#include "drivers/tca9548a.h"

void tca9548a_init(tca9548a_t *mux, uint8_t addr) {
  mux->addr = addr;
  mux->control = 0;
  mux->known = false;
  mux->written = 0;
}

static sensor_status_t write_control(tca9548a_t *mux, uint8_t control, bool verify) {
  if (mux->known && mux->control == control) return SENSOR_OK;
  if (!mux->known) verify = true;
  mux->known = false;
  uint8_t readback = 0;
  hal_i2c_status_t st = hal_i2c_transfer(mux->addr, &control, 1, 0, 0);
  if (st == HAL_I2C_OK) mux->written = control;
  if (st == HAL_I2C_OK && verify) st = hal_i2c_transfer(mux->addr, 0, 0, &readback, 1);
  if (st != HAL_I2C_OK) return (sensor_status_t)st;
  if (verify && readback != control) return SENSOR_ID_MISMATCH;
  mux->control = control;
  mux->known = true;
  return SENSOR_OK;
}

sensor_status_t tca9548a_select(tca9548a_t *mux, uint8_t channel, bool verify) {
  if (channel > 7) return SENSOR_BUS_ERROR;
  return write_control(mux, (uint8_t)(1u << channel), verify);
}

sensor_status_t tca9548a_deselect(tca9548a_t *mux) { return write_control(mux, 0, true); }
