/* Pin-edge duty capture (see avrh_pwm.h). */
#include "avrh_pwm.h"

#include <avr_ioport.h>
#include <sim_io.h>

/* Each pin with its PORT register and the timer control register and COMnx1 bit that connect
 * it to its output compare unit (ATmega2560 data-space addresses: PORTE 0x2E, PORTH 0x102,
 * TCCR3A 0x90, TCCR4A 0xA0; COMnA1/B1/C1 = bits 7/5/3). */
static const struct {
  char port;
  uint8_t bit;
  uint16_t port_reg, tccra, ocr;
  uint8_t com1;
} valve_pins[AVRH_PWM_CHANNELS] = {
    {'E', 3, 0x2E, 0x90, 0x98, 7},  {'E', 4, 0x2E, 0x90, 0x9A, 5},  {'E', 5, 0x2E, 0x90, 0x9C, 3},
    {'H', 3, 0x102, 0xA0, 0xA8, 7}, {'H', 4, 0x102, 0xA0, 0xAA, 5}, {'H', 5, 0x102, 0xA0, 0xAC, 3}};
/* Timer3 (Timer4 is set up the same): TCCR3B (clock select in bits 0..2), TCNT3L, ICR3. */
#define TCCR3B_ADDR 0x91u
#define TCNT3L_ADDR 0x94u
#define ICR3_ADDR 0x96u

/* A pin its timer does not drive is a port pin: held at its PORT bit from that instant. (The
 * bit, not the last edge seen: a PORT bit already set while the timer drove the pin low makes
 * no edge when the timer lets go.) */
static int left_the_timer(const avrh_pwm_pin_t *pin, unsigned ch) {
  return !(pin->avr->data[valve_pins[ch].tccra] & (1u << valve_pins[ch].com1));
}

static int port_bit(const avrh_pwm_pin_t *pin, unsigned ch) {
  return (pin->avr->data[valve_pins[ch].port_reg] >> valve_pins[ch].bit) & 1u;
}

static void on_pin(avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  avrh_pwm_pin_t *pin = param;
  uint8_t level = value ? 1 : 0;
  if (level == pin->level)
    return;
  uint64_t now = pin->avr->cycle;
  if (level) {
    if (pin->last_rise && pin->last_fall > pin->last_rise) {
      pin->period = now - pin->last_rise;
      pin->high = pin->last_fall - pin->last_rise;
    }
    pin->last_rise = now;
  } else {
    pin->last_fall = now;
  }
  pin->level = level;
  pin->last_edge = now;
  pin->edges++;
}

static void on_tcnt3_write(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param) {
  (void)addr;
  (void)v;
  avrh_pwm_t *p = param;
  p->restart_cycle = avr->cycle;
  p->restarts++;
}

void avrh_pwm_attach(avrh_pwm_t *p, avr_t *avr, uint64_t hold_cycles) {
  p->hold_cycles = hold_cycles;
  p->avr = avr;
  p->restart_cycle = 0;
  p->restarts = 0;
  avr_register_io_write(avr, TCNT3L_ADDR, on_tcnt3_write, p);
  for (unsigned ch = 0; ch < AVRH_PWM_CHANNELS; ch++) {
    avrh_pwm_pin_t *pin = &p->pins[ch];
    *pin = (avrh_pwm_pin_t){.owner = p, .avr = avr};
    avr_irq_t *irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(valve_pins[ch].port),
                                   valve_pins[ch].bit);
    avr_irq_register_notify(irq, on_pin, pin);
  }
}

static int held(const avrh_pwm_t *p, const avrh_pwm_pin_t *pin, uint64_t now) {
  uint64_t quiet = pin->period > p->hold_cycles ? 2 * pin->period : p->hold_cycles;
  return pin->period == 0 || now - pin->last_edge > quiet;
}

uint16_t avrh_pwm_duty(const avrh_pwm_t *p, unsigned ch, uint64_t now) {
  ch %= AVRH_PWM_CHANNELS;
  const avrh_pwm_pin_t *pin = &p->pins[ch];
  /* 0 % and 100 % take the pin off the timer at once (hal_avr_pwm.c): without this the last
   * period's duty would be reported for two more periods, and the plant would see an inflate
   * valve open after the firmware closed it. */
  if (left_the_timer(pin, ch))
    return port_bit(pin, ch) ? AVRH_PWM_FULL : 0;
  if (held(p, pin, now))
    return pin->level ? AVRH_PWM_FULL : 0;
  return (uint16_t)((pin->high * AVRH_PWM_FULL + pin->period / 2) / pin->period);
}

double avrh_pwm_freq_hz(const avrh_pwm_t *p, unsigned ch, uint64_t now, uint32_t f_cpu) {
  const avrh_pwm_pin_t *pin = &p->pins[ch % AVRH_PWM_CHANNELS];
  return held(p, pin, now) ? 0.0 : (double)f_cpu / (double)pin->period;
}

static uint16_t reg16(const avr_t *avr, uint16_t addr) {
  return (uint16_t)(avr->data[addr] | (avr->data[addr + 1] << 8));
}

uint16_t avrh_pwm_compare_duty(const avrh_pwm_t *p, unsigned ch) {
  ch %= AVRH_PWM_CHANNELS;
  const avrh_pwm_pin_t *pin = &p->pins[ch];
  if (left_the_timer(pin, ch))
    return port_bit(pin, ch) ? AVRH_PWM_FULL : 0;
  uint32_t counts = (uint32_t)reg16(p->avr, ICR3_ADDR) + 1u;
  uint32_t duty = ((uint32_t)reg16(p->avr, valve_pins[ch].ocr) * AVRH_PWM_FULL + counts / 2) / counts;
  return (uint16_t)(duty < AVRH_PWM_FULL ? duty : AVRH_PWM_FULL);
}

uint64_t avrh_pwm_period_cycles(const avrh_pwm_t *p) {
  static const uint16_t prescaler[8] = {0, 1, 8, 64, 256, 1024, 0, 0};
  uint16_t div = prescaler[p->avr->data[TCCR3B_ADDR] & 7u];
  return (uint64_t)div * ((uint64_t)reg16(p->avr, ICR3_ADDR) + 1u);
}
