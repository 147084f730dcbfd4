/*
 * hal/avr, TWI master (polled). Every wait on TWINT is bounded by HAL_I2C_TIMEOUT_US for the
 * whole transaction; each failure has its own code; a stuck bus is freed with nine SCL pulses
 * and a STOP bit-banged on PD0 (SCL) / PD1 (SDA), then the TWI is re-initialised.
 * The wait spins on TWCR against a Timer5 deadline (a 16-bit compare, no call): the next
 * action starts within a few cycles of TWINT, so the bus, not the CPU, sets the pace.
 */
#include <avr/io.h>
#include <util/delay.h>
#include <util/twi.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

static uint32_t twi_hz = 400000u;

void hal_i2c_init(uint32_t bus_hz) {
  twi_hz = bus_hz >= 400000u ? 400000u : 100000u;
  PORTD |= _BV(PD0) | _BV(PD1); /* internal pull-ups as a fallback to the board's */
  TWSR = 0;                     /* prescaler 1 */
  TWBR = (uint8_t)((F_CPU / twi_hz - 16u) / 2u); /* 12 at 400 kHz, 72 at 100 kHz */
  TWCR = _BV(TWEN);
}

#define TIMEOUT_COUNTS ((uint16_t)(HAL_I2C_TIMEOUT_US * HAL_AVR_COUNTS_PER_US))

static inline bool expired(uint16_t t0) {
  return (uint16_t)(hal_avr_clock_counts() - t0) >= TIMEOUT_COUNTS;
}

static void send_stop(uint16_t t0) {
  TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
  while ((TWCR & _BV(TWSTO)) && !expired(t0)) {
  }
}

/* Issues an action (TWCR bits) and returns the resulting status, or 0xFF on timeout. */
static inline __attribute__((always_inline)) uint8_t step(uint8_t twcr, uint16_t t0) {
  TWCR = (uint8_t)(twcr | _BV(TWINT) | _BV(TWEN));
  while (!(TWCR & _BV(TWINT))) {
    if (expired(t0)) return 0xFF;
  }
  return TW_STATUS;
}

static hal_i2c_status_t status_error(uint8_t tw) {
  switch (tw) {
    case 0xFF: return HAL_I2C_TIMEOUT;
    case TW_MT_SLA_NACK:
    case TW_MR_SLA_NACK: return HAL_I2C_ADDR_NACK;
    case TW_MT_DATA_NACK: return HAL_I2C_DATA_NACK;
    default: return HAL_I2C_BUS_ERROR; /* arbitration lost, bus error, unexpected state */
  }
}

static hal_i2c_status_t start(uint8_t sla, uint8_t expect, uint16_t t0) {
  uint8_t tw = step(_BV(TWSTA), t0);
  if (tw != TW_START && tw != TW_REP_START) return status_error(tw);
  TWDR = sla;
  tw = step(0, t0);
  return tw == expect ? HAL_I2C_OK : status_error(tw);
}

static hal_i2c_status_t write_bytes(const uint8_t *buf, uint8_t len, uint16_t t0) {
  for (uint8_t i = 0; i < len; ++i) {
    TWDR = buf[i];
    uint8_t tw = step(0, t0);
    if (tw != TW_MT_DATA_ACK) return status_error(tw);
  }
  return HAL_I2C_OK;
}

static hal_i2c_status_t read_bytes(uint8_t *buf, uint8_t len, uint16_t t0) {
  for (uint8_t i = 0; i < len; ++i) {
    bool last = (uint8_t)(i + 1u) == len;
    uint8_t tw = step(last ? 0 : _BV(TWEA), t0);
    if (tw != (last ? TW_MR_DATA_NACK : TW_MR_DATA_ACK)) return status_error(tw);
    buf[i] = TWDR;
  }
  return HAL_I2C_OK;
}

hal_i2c_status_t hal_i2c_transfer(uint8_t addr, const uint8_t *wbuf, uint8_t wlen, uint8_t *rbuf,
                                  uint8_t rlen) {
  if (addr > 0x7Fu || (wlen == 0 && rlen == 0)) return HAL_I2C_BUS_ERROR;
  uint16_t t0 = hal_avr_clock_counts();
  hal_i2c_status_t st = HAL_I2C_OK;
  if (wlen > 0 || rlen == 0) {
    st = start((uint8_t)(addr << 1) | TW_WRITE, TW_MT_SLA_ACK, t0);
    if (st == HAL_I2C_OK) st = write_bytes(wbuf, wlen, t0);
  }
  if (st == HAL_I2C_OK && rlen > 0) {
    st = start((uint8_t)(addr << 1) | TW_READ, TW_MR_SLA_ACK, t0);
    if (st == HAL_I2C_OK) st = read_bytes(rbuf, rlen, t0);
  }
  if (st == HAL_I2C_TIMEOUT) {
    TWCR = 0; /* the peripheral is wedged: release it; the caller recovers the bus */
    TWCR = _BV(TWEN);
  } else {
    send_stop(t0);
  }
  return st;
}

void hal_i2c_recover(void) {
  TWCR = 0; /* TWI off: PD0/PD1 back to port control */
  DDRD &= (uint8_t)~_BV(PD1); /* SDA released (pull-up) */
  PORTD |= _BV(PD1);
  for (uint8_t i = 0; i < 9; ++i) { /* clock out whatever byte a slave is stuck in */
    DDRD |= _BV(PD0);
    PORTD &= (uint8_t)~_BV(PD0);
    _delay_us(5);
    DDRD &= (uint8_t)~_BV(PD0);
    PORTD |= _BV(PD0);
    _delay_us(5);
  }
  /* STOP: SDA low -> high while SCL is high. */
  DDRD |= _BV(PD1);
  PORTD &= (uint8_t)~_BV(PD1);
  _delay_us(5);
  DDRD &= (uint8_t)~_BV(PD1);
  PORTD |= _BV(PD1);
  _delay_us(5);
  hal_i2c_init(twi_hz);
}
