#include "drivers/tca9548a.h"

void tca9548a_init(tca9548a_t *mux, uint8_t addr) {
  mux->addr = addr;
  mux->control = 0;
  mux->known = false;
  mux->written = 0;
}

static void plan_control(tca9548a_t *ahead, uint8_t control, bool verify, tca9548a_plan_t *plan,
                         hal_i2c_txn_t x[2]) {
  plan->control = control;
  plan->readback = 0;
  if (ahead->known && ahead->control == control) {
    plan->txns = 0;
    return;
  }
  plan->verify = verify || !ahead->known;
  plan->txns = plan->verify ? 2u : 1u;
  x[0] = (hal_i2c_txn_t){ahead->addr, &plan->control, 1, 0, 0, HAL_I2C_PENDING, 0};
  x[1] = (hal_i2c_txn_t){ahead->addr, 0, 0, &plan->readback, 1, HAL_I2C_PENDING, 0};
  ahead->control = control; /* if the list gets there, the mux routes this */
  ahead->known = true;
}

sensor_status_t tca9548a_select_done(tca9548a_t *mux, const tca9548a_plan_t *plan,
                                     const hal_i2c_txn_t x[2]) {
  if (plan->txns == 0) return SENSOR_OK;
  mux->known = false;
  hal_i2c_status_t st = (hal_i2c_status_t)x[0].status;
  if (st == HAL_I2C_OK) mux->written = plan->control;
  if (st == HAL_I2C_OK && plan->verify) st = (hal_i2c_status_t)x[1].status;
  if (st != HAL_I2C_OK) return (sensor_status_t)st;
  if (plan->verify && plan->readback != plan->control) return SENSOR_ID_MISMATCH;
  mux->control = plan->control;
  mux->known = true;
  return SENSOR_OK;
}

sensor_status_t tca9548a_plan_select(tca9548a_t *ahead, uint8_t channel, bool verify,
                                     tca9548a_plan_t *plan, hal_i2c_txn_t x[2]) {
  if (channel > 7) return SENSOR_BUS_ERROR;
  plan_control(ahead, (uint8_t)(1u << channel), verify, plan, x);
  return SENSOR_OK;
}

/* One select at once: the plan's transactions as a list of their own (the read-back only
 * after a good write), then the same bookkeeping as a queued select. */
static sensor_status_t write_control(tca9548a_t *mux, uint8_t control, bool verify) {
  tca9548a_t ahead = *mux;
  tca9548a_plan_t plan;
  hal_i2c_txn_t x[2];
  plan_control(&ahead, control, verify, &plan, x);
  if (plan.txns > 0u) {
    if (!hal_i2c_submit(x, plan.txns)) x[0].status = HAL_I2C_BUS_ERROR;
    hal_i2c_wait();
  }
  return tca9548a_select_done(mux, &plan, x);
}

sensor_status_t tca9548a_select(tca9548a_t *mux, uint8_t channel, bool verify) {
  if (channel > 7) return SENSOR_BUS_ERROR;
  return write_control(mux, (uint8_t)(1u << channel), verify);
}

sensor_status_t tca9548a_deselect(tca9548a_t *mux) { return write_control(mux, 0, true); }
