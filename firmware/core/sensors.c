#include "core/sensors.h"

#include "core/float_bits.h"
#include "core/supervisor.h"
#include "exo_params.h"

static const uint8_t imu_channel[SENSORS_IMUS] = SENSORS_IMU_CHANNELS_INIT;
static const uint8_t prs_channel[SENSORS_PRS] = SENSORS_PRS_CHANNELS_INIT;

static const mpu6050_config_t imu_config = {
    EXO_SENSORS_MPU_DLPF_CFG, EXO_SENSORS_MPU_SAMPLE_RATE_HZ, EXO_SENSORS_MPU_GYRO_RANGE_DPS,
    EXO_SENSORS_MPU_ACCEL_RANGE_G, EXO_SENSORS_MPU_FROZEN_READS};

/* A failed transaction leaves the mux state unknown; a timeout means a stuck bus. */
static __attribute__((noinline)) uint8_t fail(sensors_t *s, sensor_status_t st, uint8_t device) {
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

/* A select failed: a mux error names the mux, except a stalled bus while a channel is
 * connected: a device behind it holds the bus (the mux itself cannot be reached then). */
static uint8_t select_failed(sensors_t *s, sensor_status_t st) {
  uint8_t blamed = st == SENSOR_TIMEOUT ? device_on_connected_channel(s) : FAULT_DEVICE_MUX;
  return fail(s, st, blamed);
}

/* Selects the channel of a device at once (bring-up), every select read back. In the loop the
 * selects are queued (plan_select) and one device's is read back a tick, in turn (each every 7
 * ticks): a read-back costs as much bus time as a gyro read. */
static uint8_t select(sensors_t *s, uint8_t channel) {
  sensor_status_t st = tca9548a_select(&s->mux, channel, s->verify_all);
  return st == SENSOR_OK ? FAULT_NONE : select_failed(s, st);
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
    uint8_t f = select(s, imu_channel[i]);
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
    s->p_q9[c] = 0;
    s->p_pa[c] = 0.0f; /* nothing stale is supervised after a clear */
  }
  return FAULT_NONE;
}

uint8_t sensors_configure(sensors_t *s) {
  /* The conversions first: the IMUs' configuration takes several ms of bus time (about 6 on the
   * AVR), which would otherwise leave the first conversion unfinished at its first read. */
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    uint8_t f = select(s, prs_channel[c]);
    if (!f) f = prs_trigger(s, c);
    if (f) return f;
    /* Stagger: the first sensor's reads on other ticks than the other two's (prs_ticks > 1). */
    s->prs_wait[c] = (uint8_t)(c == 0u ? s->prs_ticks : s->prs_ticks + 1u);
  }
  s->prs_phase = 0; /* the first loop tick is phase 1: sensor 0 read at phase 0, 1 and 2 at 1 */
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    uint8_t f = select(s, imu_channel[i]);
    if (f) return f;
    sensor_status_t st = mpu6050_configure(&s->imu[i], &imu_config);
    if (st != SENSOR_OK) return fail(s, st, FAULT_DEVICE_IMU(i));
  }
  s->verify_all = false;
  return FAULT_NONE;
}

/* The queued selects cannot fail: every channel is one the mux has. */
#define SENSORS_CHANNEL_OK(c) ((uint8_t)(c) < 8u)
_Static_assert(SENSORS_CHANNEL_OK(EXO_SENSORS_IMU_MUX_CHANNEL_0) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_IMU_MUX_CHANNEL_1) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_IMU_MUX_CHANNEL_2) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_IMU_MUX_CHANNEL_3) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_PRS_MUX_CHANNEL_0) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_PRS_MUX_CHANNEL_1) &&
                   SENSORS_CHANNEL_OK(EXO_SENSORS_PRS_MUX_CHANNEL_2),
               "params [sensors] mux channels must be 0..7");

/* Whether MPRLS c is read this tick: its ticks are up, and its time (the list that triggered
 * it started at least the conversion time before this one). */
static bool pressure_due(sensors_t *s, uint8_t c, uint32_t now_us) {
  if (s->prs_wait[c] > 1) {
    s->prs_wait[c]--;
    return false;
  }
  return (uint32_t)(now_us - s->prs_trigger_us[c]) >= EXO_SENSORS_MPRLS_CONVERSION_US;
}

/* Ticks from a read (and the next trigger) to the next read of MPRLS c: the cycle, and as many
 * more as bring it back to its slot of the cycle (phase 0 for sensor 0, 1 for the others, as
 * sensors_configure staggered them). A late tick or a conversion found busy can move a read
 * off its slot; without this all three then stayed on one tick for good (0, 3, 0, 3 reads a
 * tick on the AVR image after late ticks: its heaviest ticks). */
static uint8_t ticks_to_slot(const sensors_t *s, uint8_t c) {
  const uint8_t slot = (c != 0u && s->prs_ticks > 1u) ? 1u : 0u;
  uint8_t ahead = (uint8_t)(slot + s->prs_ticks - s->prs_phase); /* slot - phase, mod the cycle */
  if (ahead >= s->prs_ticks) ahead = (uint8_t)(ahead - s->prs_ticks);
  return (uint8_t)(s->prs_ticks + ahead);
}

/* The select of device d (FAULT_DEVICE_*) at the end of the list. The loop reads back one
 * device's select a tick, in turn (each every 7 ticks): a read-back costs as much bus time as
 * a gyro read. */
static void queue_select(sensors_t *s, tca9548a_t *ahead, uint8_t d, uint8_t channel) {
  sensors_queue_t *q = &s->queue;
  tca9548a_plan_select(ahead, channel, d == s->verify_device, &q->select[d], &q->txn[q->txns]);
  q->txns = (uint8_t)(q->txns + q->select[d].txns);
}

uint8_t sensors_start(sensors_t *s, uint8_t accel_mask) {
  sensors_queue_t *q = &s->queue;
  if (++s->verify_device >= SENSORS_DEVICES) s->verify_device = 0;
  if (++s->prs_phase >= s->prs_ticks) s->prs_phase = 0;
  tca9548a_t ahead = s->mux;
  q->t_us = hal_micros();
  q->txns = 0;
  q->full_mask = accel_mask;
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i) {
    queue_select(s, &ahead, FAULT_DEVICE_IMU(i), imu_channel[i]);
    mpu6050_read_txn(&s->imu[i], (accel_mask & (1u << i)) != 0, q->raw[i], &q->txn[q->txns++]);
  }
  q->imu_txns = q->txns;
  q->prs_mask = 0;
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    if (!pressure_due(s, c, q->t_us)) continue;
    q->prs_mask |= (uint8_t)(1u << c);
    queue_select(s, &ahead, FAULT_DEVICE_PRS(c), prs_channel[c]);
    mprls_read_txn(&s->prs[c], q->prs_raw[c], &q->txn[q->txns++]);
    mprls_trigger_txn(&s->prs[c], &q->txn[q->txns++]);
  }
  q->pending = hal_i2c_submit(q->txn, q->txns);
  return FAULT_NONE;
}

/* A fault found in the list, which may still run: it ends first (the bus is free for the next
 * call). The mux routes the last select it acknowledged: a list goes on past a device whose
 * transactions were fine and its data bad. */
static uint8_t list_fault(sensors_t *s, uint8_t fault) {
  sensors_queue_t *q = &s->queue;
  hal_i2c_wait();
  q->pending = false;
  for (uint8_t k = 0; k < q->txns; ++k) {
    const hal_i2c_txn_t *x = &q->txn[k];
    if (x->addr == s->mux.addr && x->wlen == 1u && x->status == HAL_I2C_OK)
      s->mux.written = x->wbuf[0];
  }
  return fault;
}

/* Device d's select in the list at *x; moves *x past it. */
static sensor_status_t select_done(sensors_t *s, uint8_t d, const hal_i2c_txn_t **x) {
  const tca9548a_plan_t *plan = &s->queue.select[d];
  sensor_status_t st = tca9548a_select_done(&s->mux, plan, *x);
  *x += plan->txns;
  return st;
}

/* Each IMU is checked and scaled as soon as its read is done, while the bus reads the next. */
uint8_t sensors_finish_imus(sensors_t *s) {
  sensors_queue_t *q = &s->queue;
  if (!q->pending) return select_failed(s, SENSOR_BUS_ERROR); /* nothing went on the bus */
  const hal_i2c_txn_t *x = q->txn;
  for (uint8_t i = 0; i < SENSORS_IMUS; ++i, ++x) {
    hal_i2c_wait_first((uint8_t)(x - q->txn + q->select[i].txns + 1u));
    sensor_status_t st = select_done(s, FAULT_DEVICE_IMU(i), &x);
    if (st != SENSOR_OK) return list_fault(s, select_failed(s, st));
    st = (sensor_status_t)x->status;
    if (st == SENSOR_OK)
      st = mpu6050_read_done(&s->imu[i], (q->full_mask & (1u << i)) != 0, q->raw[i],
                             &s->imu_sample[i]);
    if (st != SENSOR_OK) return list_fault(s, fail(s, st, FAULT_DEVICE_IMU(i)));
  }
  return FAULT_NONE;
}

/* MPRLS c's read and trigger (x: the read): busy (the bus skipped the trigger) keeps the last
 * value, to be read again next tick, up to the busy limit. */
static uint8_t pressure_done(sensors_t *s, uint8_t c, const hal_i2c_txn_t *x) {
  const uint8_t d = FAULT_DEVICE_PRS(c);
  sensor_status_t st = (sensor_status_t)x[0].status;
  int32_t p;
  if (st == SENSOR_OK) st = mprls_read_done(&s->prs[c], s->queue.prs_raw[c], &p);
  if (st == SENSOR_BUSY && ++s->prs_busy[c] < EXO_SENSORS_MPRLS_BUSY_LIMIT) return FAULT_NONE;
  if (st != SENSOR_OK) return fail(s, st, d);
  s->p_q9[c] = p;
  s->p_pa[c] = float_of_fixed(p, 9);
  s->p_valid[c] = true;
  st = (sensor_status_t)x[1].status; /* the next conversion's trigger */
  if (st != SENSOR_OK) return fail(s, st, d);
  s->prs_trigger_us[c] = s->queue.t_us;
  s->prs_wait[c] = ticks_to_slot(s, c);
  s->prs_busy[c] = 0;
  return FAULT_NONE;
}

uint8_t sensors_finish_pressures(sensors_t *s) {
  sensors_queue_t *q = &s->queue;
  if (!q->pending) return FAULT_NONE; /* sensors_finish_imus faulted and ended the list */
  hal_i2c_wait();
  q->pending = false;
  const hal_i2c_txn_t *x = q->txn + q->imu_txns;
  for (uint8_t c = 0; c < SENSORS_PRS; ++c) {
    if (!(q->prs_mask & (1u << c))) continue;
    sensor_status_t st = select_done(s, FAULT_DEVICE_PRS(c), &x);
    uint8_t f = st != SENSOR_OK ? select_failed(s, st) : pressure_done(s, c, x);
    if (f) return list_fault(s, f);
    x += 2;
  }
  return FAULT_NONE;
}

uint8_t sensors_finish(sensors_t *s) {
  uint8_t f = sensors_finish_imus(s);
  return f ? f : sensors_finish_pressures(s);
}

uint8_t sensors_poll(sensors_t *s, uint8_t accel_mask) {
  uint8_t f = sensors_start(s, accel_mask);
  return f ? f : sensors_finish(s);
}
