/* The harness side of the TWI: simavr IRQ messages <-> avrh_i2c_bus_t (see avrh_twi.h). */
#include "avrh_twi.h"

#include <stddef.h>

#include <avr_twi.h>
#include <sim_cycle_timers.h>
#include <sim_io.h>

/* ATmega2560 data-space addresses and bits of the TWI registers (datasheet 24.9). */
#define TWBR_ADDR 0xB8
#define TWSR_ADDR 0xB9
#define TWCR_ADDR 0xBC
#define TWINT_BIT 0x80
#define TWEN_BIT 0x04
#define TWSTA_BIT 0x20
#define TWSTO_BIT 0x10
#define TWPS_MASK 0x03
#define START_BITS 1 /* a START (or repeated START) condition: about one SCL period */
#define BYTE_BITS 9  /* eight data bits and the acknowledge */
#define STOP_BITS 1  /* a STOP condition and the bus free time before the next START */
#define TWS_MASK 0xF8
#define TW_MT_SLA_ACK 0x18
#define TW_MT_SLA_NACK 0x20
#define TW_MT_DATA_ACK 0x28
#define TW_MT_DATA_NACK 0x30

static void reply(avrh_twi_t *t, uint8_t msg, uint8_t addr, uint8_t data) {
  avr_raise_irq(t->irq_in, avr_twi_irq_msg(msg, addr, data));
}

static void on_address(avrh_twi_t *t, uint8_t addr) {
  bool read = addr & 1;
  avrh_i2c_answer_t answer = t->bus.start(t->bus.ctx, addr >> 1, read);
  bool ack = answer == AVRH_I2C_ACK;
  t->stuck = answer == AVRH_I2C_STUCK;
  t->stats.starts++;
  if (!ack)
    t->stats.addr_nacks++;
  t->started = true;
  t->in_transfer = ack;
  t->addr_write_phase = !read;
  reply(t, TWI_COND_ACK, addr, ack);
}

static void on_twi_output(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  avrh_twi_t *t = param;
  avr_twi_msg_irq_t m = {.u.v = value};
  uint8_t msg = m.u.twi.msg, addr = m.u.twi.addr;
  if (msg & TWI_COND_STOP) {
    if (t->started) {
      t->bus.stop(t->bus.ctx);
      t->stats.stops++;
    }
    t->started = t->in_transfer = t->addr_write_phase = t->stuck = false;
    return;
  }
  if (msg & TWI_COND_START) {
    on_address(t, addr);
    return;
  }
  if (msg & TWI_COND_WRITE) {
    t->addr_write_phase = false;
    bool ack = t->in_transfer && t->bus.write(t->bus.ctx, m.u.twi.data);
    t->stats.bytes_written++;
    reply(t, TWI_COND_ACK, addr, ack);
  } else if (msg & TWI_COND_READ) {
    uint8_t byte = t->in_transfer ? t->bus.read(t->bus.ctx, (msg & TWI_COND_ACK) != 0) : 0xFF;
    t->stats.bytes_read++;
    reply(t, TWI_COND_READ, addr, byte);
  }
}

/* Workaround 1: the address-phase status codes. */
static uint8_t on_twsr_read(avr_t *avr, avr_io_addr_t addr, void *param) {
  avrh_twi_t *t = param;
  uint8_t v = avr->data[addr];
  if (t->addr_write_phase) {
    uint8_t status = v & TWS_MASK;
    uint8_t fixed = status == TW_MT_DATA_ACK ? TW_MT_SLA_ACK
                    : status == TW_MT_DATA_NACK ? TW_MT_SLA_NACK : status;
    if (fixed != status) {
      t->stats.twsr_fixups++;
      v = (uint8_t)((v & ~TWS_MASK) | fixed);
    }
  }
  return v;
}

uint32_t avrh_twi_bit_cycles(const avr_t *avr) {
  uint32_t prescale = 1u << (2u * (avr->data[TWSR_ADDR] & TWPS_MASK));
  return 16u + 2u * avr->data[TWBR_ADDR] * prescale;
}

/* simavr's pending "next TWI state" cycle timer (the one that sets TWSR and raises the TWI
 * interrupt) is found by its parameter, the TWI module, and moved to the end of the action at
 * the TWBR bit rate, or dropped on a stuck bus: an interrupt-driven master is then woken when
 * the board would wake it. The callback is simavr's own, read from the timer slot. */
static void retime_state_timer(avrh_twi_t *t, avr_t *avr) {
  if (!t->module)
    return;
  for (avr_cycle_timer_slot_p s = avr->cycle_timers.timer; s; s = s->next) {
    if (s->param != t->module)
      continue;
    avr_cycle_timer_t fn = s->timer;
    avr_cycle_timer_cancel(avr, fn, t->module);
    if (t->stuck)
      return;
    uint64_t delay = t->busy_until > avr->cycle ? t->busy_until - avr->cycle : 1;
    avr_cycle_timer_register(avr, delay, fn, t->module);
    t->stats.retimed++;
    return;
  }
}

/* Workaround 2: writing 1 to TWINT clears it (runs after simavr's own TWCR handler). Also
 * starts the bit-rate timing of the action the write begins. */
static void on_twcr_write(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param) {
  avrh_twi_t *t = param;
  if ((v & TWINT_BIT) && (avr->data[addr] & TWINT_BIT)) {
    avr->data[addr] &= (uint8_t)~TWINT_BIT;
    t->stats.twint_clears++;
  }
  if (v & TWINT_BIT)
    t->twint_owed = false; /* the firmware moved on: simavr has the new action */
  if (!(v & TWEN_BIT))
    t->twint_owed = false;
  if ((v & TWINT_BIT) && (v & TWEN_BIT) && (!(v & TWSTO_BIT) || (v & TWSTA_BIT))) {
    /* START, STOP followed by START, or a byte with its acknowledge */
    uint32_t bits = (v & TWSTA_BIT) ? START_BITS + ((v & TWSTO_BIT) ? STOP_BITS : 0) : BYTE_BITS;
    t->busy_until = avr->cycle + (uint64_t)bits * avrh_twi_bit_cycles(avr);
    retime_state_timer(t, avr);
  }
  if (!(v & TWEN_BIT))
    t->stuck = false; /* the firmware released the bus pins to recover it */
}

/* TWINT reads 0 while the action is still on the wire at the TWBR bit rate, and for ever on
 * a stuck bus. simavr stores what a read handler returns into the register, so a TWINT
 * hidden from an early read is owed, and given back by the first read after the action's end.
 */
static uint8_t on_twcr_read(avr_t *avr, avr_io_addr_t addr, void *param) {
  avrh_twi_t *t = param;
  uint8_t v = avr->data[addr];
  if (t->stuck) {
    t->stats.stuck_reads++;
    v &= (uint8_t)~TWINT_BIT;
  } else if (avr->cycle < t->busy_until) {
    t->twint_owed |= (v & TWINT_BIT) != 0;
    v &= (uint8_t)~TWINT_BIT;
  } else if (t->twint_owed) {
    t->twint_owed = false;
    v |= TWINT_BIT;
  }
  return v;
}

void avrh_twi_attach(avrh_twi_t *t, avr_t *avr, const avrh_i2c_bus_t *bus, bool workarounds) {
  t->avr = avr;
  t->bus = *bus;
  t->irq_in = avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT);
  t->irq_out = avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT);
  avr_irq_register_notify(t->irq_out, on_twi_output, t);
  /* The TWI module is the avr_io_t whose IRQ array holds irq_in (its first member). */
  t->module = NULL;
  for (avr_io_t *io = avr->io_port; io; io = io->next)
    if (io->irq == t->irq_in - TWI_IRQ_INPUT)
      t->module = io;
  if (!workarounds)
    return;
  avr_register_io_read(avr, TWSR_ADDR, on_twsr_read, t);
  avr_register_io_write(avr, TWCR_ADDR, on_twcr_write, t);
  avr_register_io_read(avr, TWCR_ADDR, on_twcr_read, t);
}
