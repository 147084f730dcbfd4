#include "core/sensors.h"

#include "core/supervisor.h"
#include "exo_params.h"

static const uint8_t imu_channel[SENSORS_IMUS] = SENSORS_IMU_CHANNELS_INIT;
static const uint8_t prs_channel[SENSORS_PRS] = SENSORS_PRS_CHANNELS_INIT;

static const mpu6050_config_t imu_config = {
    EXO_SENSORS_MPU_DLPF_CFG, EXO_SENSORS_MPU_SAMPLE_RATE_HZ, EXO_SENSORS_MPU_GYRO_RANGE_DPS,
    EXO_SENSORS_MPU_ACCEL_RANGE_G, EXO_SENSORS_MPU_FROZEN_READS};

/* A failed transaction leaves the mux state unknown; a timeout means a stuck bus. */
static uint8_t fail(sensors_t *s, sensor_status_t st, uint8_t device) {
  s->mux.known = false;
  if (st == SENSOR_TIMEOUT) hal_i2c_recover();
  return FAULT_SENSOR(st, device);
}

/* The device on the lowest mux channel that may be connected, else the mux itself. */
static uint8_t device_on_connected_channel(const sensors_t *s) {
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    if (s->mux.written & (1u << imu_channel[i])) return FAULT_DEVICE_IMU(i);
  }
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    if (s->mux.written & (1u << prs_channel[c])) return FAULT_DEVICE_PRS(c);
  }
  return FAULT_DEVICE_MUX;
}

/* Selects the channel of a device (0..6). The mux read-back verifies every select during
 * bring-up, and in the loop one device's select a tick, in turn (each every 7 ticks): a
 * read-back costs as much bus time as a gyro read. A mux error names the mux, except a stalled
 * bus while a channel is connected: a device behind it holds the bus (the mux itself cannot be
 * reached then). */
static uint8_t select(sensors_t *s, uint8_t channel, uint8_t device) {
  bool verify = s->verify_all || device == s->verify_device;
  sensor_status_t st = tca9548a_select(&s->mux, channel, verify);
  if (st == SENSOR_OK) return FAULT_NONE;
  uint8_t blamed = st == SENSOR_TIMEOUT ? device_on_connected_channel(s) : FAULT_DEVICE_MUX;
  return fail(s, st, blamed);
}

static uint8_t prs_trigger(sensors_t *s, uint8_t c) {
  sensor_status_t st = mprls_trigger(&s->prs[c]);
  if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_PRS(c));
  s->prs_trigger_us[c] = hal_micros();
  s->prs_wait[c] = s->prs_ticks;
  s->prs_busy[c] = 0;
  return FAULT_NONE;
}

uint8_t sensors_begin(sensors_t *s, uint16_t loop_rate_hz) {
  uint32_t period_us = 1000000ul / (loop_rate_hz ? loop_rate_hz : 1u);
  /* Ticks from trigger to read: strictly more than the conversion time at the same offset. */
  s->prs_ticks = (uint8_t)(EXO_SENSORS_MPRLS_CONVERSION_US / period_us + 1u);
  s->verify_all = true;
  s->verify_device = 0;
  uint8_t connected = s->mux.written; /* survives a re-boot: the mux keeps its state */
  tca9548a_init(&s->mux, EXO_SENSORS_MUX_ADDR);
  s->mux.written = connected;
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    uint8_t f = select(s, imu_channel[i], FAULT_DEVICE_IMU(i));
    if (f) return f;
    sensor_status_t st = mpu6050_probe(&s->imu[i], EXO_SENSORS_MPU_ADDR);
    if (st == SENSOR_OK) st = mpu6050_reset(&s->imu[i]);
    if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_IMU(i));
  }
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    mprls_init(&s->prs[c], EXO_SENSORS_MPRLS_ADDR, EXO_SENSORS_MPRLS_P_MIN_PA,
               EXO_SENSORS_MPRLS_P_MAX_PA, EXO_SENSORS_MPRLS_P_REF_PA,
               EXO_SENSORS_MPRLS_FROZEN_READS);
    s->p_valid[c] = false;
    s->p_pa[c] = 0.0f; /* nothing stale is supervised after a clear */
  }
  return FAULT_NONE;
}

uint8_t sensors_configure(sensors_t *s) {
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    uint8_t f = select(s, imu_channel[i], FAULT_DEVICE_IMU(i));
    if (f) return f;
    sensor_status_t st = mpu6050_configure(&s->imu[i], &imu_config);
    if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_IMU(i));
  }
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    uint8_t f = select(s, prs_channel[c], FAULT_DEVICE_PRS(c));
    if (!f) f = prs_trigger(s, c);
    if (f) return f;
    /* Stagger: the three reads fall on different ticks when prs_ticks > 1. */
    s->prs_wait[c] = (uint8_t)(s->prs_ticks + c % s->prs_ticks);
  }
  s->verify_all = false;
  return FAULT_NONE;
}

static uint8_t poll_pressure(sensors_t *s, uint8_t c) {
  if (s->prs_wait[c] > 1) {
    s->prs_wait[c]--;
    return FAULT_NONE;
  }
  if ((uint32_t)(hal_micros() - s->prs_trigger_us[c]) < EXO_SENSORS_MPRLS_CONVERSION_US) {
    return FAULT_NONE; /* early by a few µs of jitter: next tick */
  }
  uint8_t f = select(s, prs_channel[c], FAULT_DEVICE_PRS(c));
  if (f) return f;
  float p;
  sensor_status_t st = mprls_read(&s->prs[c], &p);
  if (st == SENSOR_BUSY) {
    if (++s->prs_busy[c] < EXO_SENSORS_MPRLS_BUSY_LIMIT) return FAULT_NONE;
    return fail(s, st, FAULT_DEVICE_PRS(c));
  }
  if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_PRS(c));
  s->p_pa[c] = p;
  s->p_valid[c] = true;
  return prs_trigger(s, c);
}

/* The blame for a failed select, as select() gives it. */
static uint8_t select_failed(sensors_t *s, sensor_status_t st) {
  uint8_t blamed = st == SENSOR_TIMEOUT ? device_on_connected_channel(s) : FAULT_DEVICE_MUX;
  return fail(s, st, blamed);
}

static void queue_imus(sensors_t *s, uint8_t accel_mask) {
  sensors_queue_t *q = &s->queue;
  tca9548a_t ahead = s->mux;
  uint8_t n = 0;
  q->full_mask = accel_mask;
  q->imus = 0;
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    bool verify = s->verify_all || FAULT_DEVICE_IMU(i) == s->verify_device;
    q->first[i] = n;
    if (tca9548a_plan_select(&ahead, imu_channel[i], verify, &q->select[i], &q->txn[n]) !=
        SENSOR_OK) {
      break; /* reported when the IMUs before it are checked */
    }
    n = (uint8_t)(n + q->select[i].txns);
    mpu6050_read_txn(&s->imu[i], (accel_mask & (1u << i)) != 0, q->raw[i], &q->txn[n++]);
    q->imus++;
  }
  q->pending = n > 0 && hal_i2c_submit(q->txn, n);
}

uint8_t sensors_start(sensors_t *s, uint8_t accel_mask) {
  if (++s->verify_device >= SENSORS_IMUS + SENSORS_PRS) s->verify_device = 0;
  s->queue.pending = false;
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    uint8_t f = poll_pressure(s, c);
    if (f) return f;
  }
  queue_imus(s, accel_mask);
  return FAULT_NONE;
}

/* After a fault found at IMU i the list went on: the mux routes what the later selects wrote. */
static void note_later_writes(sensors_t *s, uint8_t i) {
  const sensors_queue_t *q = &s->queue;
  for (uint8_t k = (uint8_t)(i + 1u); k < q->imus; ++k) {
    if (q->select[k].txns && q->txn[q->first[k]].status == HAL_I2C_OK)
      s->mux.written = q->select[k].control;
  }
}

uint8_t sensors_finish(sensors_t *s) {
  sensors_queue_t *q = &s->queue;
  if (!q->pending) return select_failed(s, SENSOR_BUS_ERROR); /* nothing went on the bus */
  hal_i2c_wait();
  q->pending = false;
  for (uint8_t i = 0; i < q->imus; ++i) {
    const hal_i2c_txn_t *x = &q->txn[q->first[i]];
    sensor_status_t st = tca9548a_select_done(&s->mux, &q->select[i], x);
    if (st != SENSOR_OK) return select_failed(s, st);
    x += q->select[i].txns;
    st = (sensor_status_t)x->status;
    if (st == SENSOR_OK) {
      st = mpu6050_read_done(&s->imu[i], (q->full_mask & (1u << i)) != 0, q->raw[i],
                             &s->imu_sample[i]);
      if (st != SENSOR_OK) note_later_writes(s, i);
    }
    if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_IMU(i));
  }
  if (q->imus < SENSORS_IMUS) return select_failed(s, SENSOR_BUS_ERROR); /* bad mux channel */
  return FAULT_NONE;
}

uint8_t sensors_poll(sensors_t *s, uint8_t accel_mask) {
  uint8_t f = sensors_start(s, accel_mask);
  return f ? f : sensors_finish(s);
}
