/*
 * hal/avr, TWI master (interrupt-driven). The TWI vector runs the byte state machine of a list
 * of transactions (START, SLA+W, data, repeated START, SLA+R, reads with ACK / NACK on the
 * last byte, STOP, and STOP + START into the next transaction); the caller sleeps in idle mode
 * while the bus works, so bus time is not CPU time.
 *
 * Every transaction is bounded by HAL_I2C_TIMEOUT_US from its own START: the vector notes the
 * Timer5 count when it starts one and sets Timer5's compare B to the deadline, whose (empty)
 * interrupt wakes a sleeping caller on a dead bus. The list stops at the first failure (the mux
 * state is then unknown); a timeout releases the peripheral and the caller recovers the bus
 * with nine SCL pulses and a STOP bit-banged on PD0 (SCL) / PD1 (SDA).
 *
 * Timer5's 16-bit registers are shared with the clock (TEMP register): outside this vector
 * they are only read with interrupts off (hal_micros, the waits here).
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/delay.h>
#include <util/twi.h>

#include "hal/avr/hal_avr.h"
#include "hal/hal.h"

static uint32_t twi_hz = 400000u;

#define TIMEOUT_COUNTS ((uint16_t)(HAL_I2C_TIMEOUT_US * HAL_AVR_COUNTS_PER_US))
#define GO (_BV(TWINT) | _BV(TWEN) | _BV(TWIE))

static struct {
  hal_i2c_txn_t *cur;    /* transaction on the bus */
  hal_i2c_txn_t *last;   /* the list's last one */
  uint8_t *p;            /* next byte to send or to store */
  uint8_t left;          /* bytes of the current phase still to go */
  bool reading;          /* in its read phase */
  uint16_t t0;           /* Timer5 count at its START */
  volatile bool busy;    /* the vector owns the list */
  volatile bool expired; /* the transaction on the bus reached its deadline */
  hal_i2c_txn_t *list;   /* as submitted, for hal_i2c_wait's count */
  uint8_t count;
} tw;

void hal_i2c_init(uint32_t bus_hz) {
  twi_hz = bus_hz >= 400000u ? 400000u : 100000u;
  PORTD |= _BV(PD0) | _BV(PD1); /* internal pull-ups as a fallback to the board's */
  TWSR = 0;                     /* prescaler 1 */
  TWBR = (uint8_t)((F_CPU / twi_hz - 16u) / 2u); /* 12 at 400 kHz, 72 at 100 kHz */
  TWCR = _BV(TWEN);
}

static inline __attribute__((always_inline)) hal_i2c_status_t status_error(uint8_t tw_status) {
  switch (tw_status) {
    case TW_MT_SLA_NACK:
    case TW_MR_SLA_NACK: return HAL_I2C_ADDR_NACK;
    case TW_MT_DATA_NACK: return HAL_I2C_DATA_NACK;
    default: return HAL_I2C_BUS_ERROR; /* arbitration lost, bus error, unexpected state */
  }
}

/* The deadline of the transaction that starts now (called with interrupts off). */
static inline __attribute__((always_inline)) void arm_deadline(void) {
  tw.t0 = TCNT5;
  OCR5B = (uint16_t)(tw.t0 + TIMEOUT_COUNTS);
  TIFR5 = _BV(OCF5B);
  tw.expired = false;
}

static inline __attribute__((always_inline)) void begin_txn(void) {
  hal_i2c_txn_t *x = tw.cur;
  tw.reading = x->wlen == 0;
  tw.p = tw.reading ? x->rbuf : (uint8_t *)(uintptr_t)x->wbuf; /* only read from, never written */
  tw.left = tw.reading ? x->rlen : x->wlen;
  arm_deadline();
}

static inline __attribute__((always_inline)) void list_done(void) {
  TIMSK5 &= (uint8_t)~_BV(OCIE5B);
  tw.busy = false;
}

/* The transaction on the bus ended with `st`: STOP, then the next one (STOP + START) or the
 * end of the list; a failure ends the list. */
static inline __attribute__((always_inline)) void finish(hal_i2c_status_t st) {
  tw.cur->status = (uint8_t)st;
  while (st == HAL_I2C_OK && tw.cur != tw.last) {
    const hal_i2c_txn_t *prev = tw.cur++;
    const uint8_t skip = tw.cur->skip_mask;
    if (!skip || !(prev->rbuf[0] & skip)) {
      begin_txn();
      TWCR = GO | _BV(TWSTO) | _BV(TWSTA);
      return;
    }
    tw.cur->status = HAL_I2C_SKIPPED; /* its reader has no skip_mask: the next one runs */
  }
  TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
  list_done();
}

/* The states of a transaction that come once: the end of its write phase (a repeated START
 * into the read phase, or the end), its last byte read (NACKed), and every error. Reached by a
 * jump from the TWI vector below, which handles the once-per-byte states itself, as if the
 * vector pointed here (`used`: only that jump refers to it). */
ISR(__vector_twi_slow, __attribute__((used))) {
  const uint8_t st = TW_STATUS;
  hal_i2c_status_t result = HAL_I2C_OK;
  switch (st) {
    case TW_MT_SLA_ACK:
    case TW_MT_DATA_ACK: /* nothing left to write: the vector sends the bytes */
      if (tw.cur->rlen > 0) {
        tw.reading = true;
        tw.p = tw.cur->rbuf;
        tw.left = tw.cur->rlen;
        TWCR = GO | _BV(TWSTA);
        return;
      }
      break;
    case TW_MR_DATA_NACK: *tw.p = TWDR; break;
    default: result = status_error(st); break;
  }
  finish(result);
}

/* The TWI vector, written out for the states that come once per byte (about 70 a tick): START
 * and repeated START (send SLA+R/W), a write ACKed with bytes left (send the next), SLA+R
 * ACKed, a byte read with more to come (store it, ACK or NACK the next). It saves SREG and four
 * registers; a C handler's prologue saves twelve. Every other state (the end of a write
 * phase, the last byte read, errors) restores them and jumps to __vector_twi_slow. */
ISR(TWI_vect, ISR_NAKED) {
  __asm__ __volatile__(
      HAL_AVR_ISR_SAVE
      "lds r24, %[twsr]\n\t"
      "andi r24, 0xF8\n\t"
      "cpi r24, %[mr_data_ack]\n\t"
      "breq 4f\n\t"
      "cpi r24, %[mt_data_ack]\n\t"
      "breq 2f\n\t"
      "cpi r24, %[mt_sla_ack]\n\t"
      "breq 2f\n\t"
      "cpi r24, %[start]\n\t"
      "breq 1f\n\t"
      "cpi r24, %[rep_start]\n\t"
      "breq 1f\n\t"
      "cpi r24, %[mr_sla_ack]\n\t"
      "breq 3f\n\t"
      "0:\n\t" /* not a byte-by-byte state: the C handler */
      HAL_AVR_ISR_RESTORE
      "jmp __vector_twi_slow\n\t"
      "1:\n\t" /* START: TWDR = cur->addr << 1 | reading */
      "lds r30, %[cur]\n\t"
      "lds r31, %[cur]+1\n\t"
      "ld r24, Z\n\t"
      "lsl r24\n\t"
      "lds r25, %[reading]\n\t"
      "or r24, r25\n\t"
      "sts %[twdr], r24\n\t"
      "ldi r24, %[go]\n\t"
      "rjmp 6f\n\t"
      "2:\n\t" /* write ACKed: the next byte, if any left */
      "lds r25, %[left]\n\t"
      "tst r25\n\t"
      "breq 0b\n\t"
      "dec r25\n\t"
      "sts %[left], r25\n\t"
      "lds r30, %[p]\n\t"
      "lds r31, %[p]+1\n\t"
      "ld r24, Z+\n\t"
      "sts %[p], r30\n\t"
      "sts %[p]+1, r31\n\t"
      "sts %[twdr], r24\n\t"
      "ldi r24, %[go]\n\t"
      "rjmp 6f\n\t"
      "3:\n\t" /* SLA+R ACKed: ACK the first byte unless it is the last */
      "lds r25, %[left]\n\t"
      "rjmp 5f\n\t"
      "4:\n\t" /* a byte read, more to come: store it */
      "lds r30, %[p]\n\t"
      "lds r31, %[p]+1\n\t"
      "lds r24, %[twdr]\n\t"
      "st Z+, r24\n\t"
      "sts %[p], r30\n\t"
      "sts %[p]+1, r31\n\t"
      "lds r25, %[left]\n\t"
      "dec r25\n\t"
      "sts %[left], r25\n\t"
      "5:\n\t" /* TWCR = left > 1 ? GO | TWEA : GO */
      "ldi r24, %[go]\n\t"
      "cpi r25, 2\n\t"
      "brlo 6f\n\t"
      "ldi r24, %[go_ack]\n\t"
      "6:\n\t"
      "sts %[twcr], r24\n\t"
      HAL_AVR_ISR_RESTORE
      "reti\n\t"
      :
      : [twsr] "n"(_SFR_MEM_ADDR(TWSR)), [twdr] "n"(_SFR_MEM_ADDR(TWDR)),
        [twcr] "n"(_SFR_MEM_ADDR(TWCR)), [start] "M"(TW_START), [rep_start] "M"(TW_REP_START),
        [mt_sla_ack] "M"(TW_MT_SLA_ACK), [mt_data_ack] "M"(TW_MT_DATA_ACK),
        [mr_sla_ack] "M"(TW_MR_SLA_ACK), [mr_data_ack] "M"(TW_MR_DATA_ACK), [go] "M"(GO),
        [go_ack] "M"(GO | _BV(TWEA)), [cur] "i"(&tw.cur), [p] "i"(&tw.p), [left] "i"(&tw.left),
        [reading] "i"(&tw.reading));
}

/* A transaction's deadline: wakes the caller, whose wait loop then gives up. Enabled only while
 * a list runs; every START moves it. */
ISR(TIMER5_COMPB_vect) { tw.expired = true; }

static bool valid(const hal_i2c_txn_t *x, bool first) {
  return x->addr <= 0x7Fu && (x->wlen == 0 || x->wbuf) && (x->rlen == 0 || x->rbuf) &&
         (x->wlen > 0 || x->rlen > 0) &&
         (!x->skip_mask || (!first && x[-1].rlen > 0 && !x[-1].skip_mask));
}

bool hal_i2c_submit(hal_i2c_txn_t *list, uint8_t count) {
  if (tw.busy || count == 0) return false;
  for (uint8_t i = 0; i < count; ++i) {
    if (!valid(&list[i], i == 0)) return false;
    list[i].status = HAL_I2C_PENDING;
  }
  /* The STOP that ended the last list finishes within a bit time (interrupts stay on: a bus
   * held low could make it the whole timeout). */
  cli();
  uint16_t t0 = TCNT5;
  sei();
  while (TWCR & _BV(TWSTO)) {
    cli();
    uint16_t waited = (uint16_t)(TCNT5 - t0);
    sei();
    if (waited >= TIMEOUT_COUNTS) break;
  }
  cli();
  tw.list = tw.cur = list;
  tw.count = count;
  tw.last = list + (count - 1u);
  begin_txn();
  tw.busy = true;
  TIMSK5 |= _BV(OCIE5B);
  TWCR = GO | _BV(TWSTA);
  sei();
  return true;
}

bool hal_i2c_busy(void) { return tw.busy; }

/* The transaction on the bus ran past its deadline: the peripheral is released (the caller
 * recovers the bus) and the list ends. Interrupts are off. */
static void abandon(void) {
  TWCR = 0;
  TWCR = _BV(TWEN);
  tw.cur->status = HAL_I2C_TIMEOUT;
  list_done();
}

static uint8_t finished_ok(void) {
  uint8_t done = 0;
  while (done < tw.count &&
         (tw.list[done].status == HAL_I2C_OK || tw.list[done].status == HAL_I2C_SKIPPED))
    done++;
  return done;
}

/* Every TWI interrupt wakes the core, so the loop is kept short: three tests, then sleep
 * again. A list's statuses are set in order, so the n-th one is enough. */
uint8_t hal_i2c_wait_first(uint8_t n) {
  const hal_i2c_txn_t *nth = tw.list + (n ? n - 1u : 0u);
  set_sleep_mode(SLEEP_MODE_IDLE);
  sleep_enable();
  for (;;) {
    cli();
    if (!tw.busy || nth->status != HAL_I2C_PENDING) break;
    if (tw.expired) {
      abandon();
      break;
    }
    sei(); /* the instruction after sei runs before any interrupt: no lost wake-up */
    sleep_cpu();
  }
  sei();
  sleep_disable();
  return finished_ok();
}

uint8_t hal_i2c_wait(void) { return hal_i2c_wait_first(tw.count); }

hal_i2c_status_t hal_i2c_transfer(uint8_t addr, const uint8_t *wbuf, uint8_t wlen, uint8_t *rbuf,
                                  uint8_t rlen) {
  hal_i2c_txn_t x = {addr, wbuf, wlen, rbuf, rlen, HAL_I2C_PENDING, 0};
  if (!hal_i2c_submit(&x, 1)) return HAL_I2C_BUS_ERROR;
  hal_i2c_wait();
  return (hal_i2c_status_t)x.status;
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
