/*
 * The AVR image on simavr (make firmware-smoke): build/avr/exo.elf runs on a simulated
 * ATmega2560 whose TWI is wired, byte by byte, to the bench device models (host_sim/bench), so
 * hal/avr (TWI, USART ISRs, timers, tick sleep, PWM pins) runs for real against the same
 * registers the native tests use.
 *
 *   avr_harness exo.elf none          nothing on the bus: FAULT 0x17 (mux address NACK)
 *   avr_harness exo.elf imu2-absent   FAULT 0x12
 *   avr_harness exo.elf rig           the default wiring: IDLE, no fault; $run -> RUN;
 *                                     '!' -> IDLE with the valves vented
 *
 * Each run sends bytes on USART0 at set times, checks the last status line ('?') and, where
 * the state must be safe, the valve pins (inflate D5/D2/D3 low, exhaust D6/D7/D8 high).
 *
 * Two simavr 1.6 TWI bugs are handled here, not in the firmware (REFERENCE.md): writing TWINT
 * does not clear it on the ATmega2560 (an extra TWCR write handler clears it), and after SLA+W
 * the status reads 0x28/0x30 instead of 0x18/0x20 (a TWSR read handler corrects it).
 */
#include <stdbool.h>
#define _GNU_SOURCE /* memmem */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_twi.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_io.h"
#include "sim_irq.h"

#include "bench_rig.h"

#define F_CPU_HZ 16000000ull
#define REG_DDRE 0x2Du
#define REG_PORTE 0x2Eu
#define REG_DDRH 0x101u
#define REG_PORTH 0x102u
#define REG_TWSR 0xB9u
#define REG_TWCR 0xBCu
#define VALVE_PINS 0x38u /* PE3..PE5 inflate, PH3..PH5 exhaust */

static struct {
  avr_t *avr;
  avr_irq_t *twi_in;
  bool with_rig;
  bench_rig_t rig;
  uint8_t addr;          /* 7-bit address of the current transaction */
  bool writing;          /* SLA+W acknowledged: bytes collect in wbuf */
  uint8_t wbuf[32];
  uint8_t wlen;
  uint8_t rbuf[32];
  uint8_t rpos;
  bool after_sla_w;      /* for the TWSR fix-up */
  uint32_t noise;
  char out[2048];
  size_t out_len;
} h;

static uint64_t now_us(void) { return h.avr->cycle / (F_CPU_HZ / 1000000u); }

static void reply(uint8_t msg, uint8_t addr8, uint8_t data) {
  avr_raise_irq(h.twi_in, avr_twi_irq_msg(msg, addr8, data));
}

/* A write transaction ends at STOP or a repeated START: the model sees it whole. */
static void flush_write(void) {
  if (h.writing) bench_bus_transfer(&h.rig.bus, h.addr, h.wbuf, h.wlen, NULL, 0, now_us());
  h.writing = false;
  h.wlen = 0;
}

static void on_twi_output(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  avr_twi_msg_irq_t m;
  m.u.v = value;
  uint8_t msg = m.u.twi.msg, addr8 = m.u.twi.addr, data = m.u.twi.data;
  if (getenv("EXO_TWI_TRACE")) fprintf(stderr, "twi %02x %02x %02x\n", msg, addr8, data);
  if (msg & TWI_COND_STOP) {
    flush_write();
    h.after_sla_w = false;
    return;
  }
  if (msg & TWI_COND_START) { /* the address byte */
    flush_write();
    h.addr = addr8 >> 1;
    bool read = addr8 & 1;
    bool ack = h.with_rig && bench_bus_probe(&h.rig.bus, h.addr) == HAL_I2C_OK;
    if (ack && read) {
      memset(h.rbuf, 0xFF, sizeof h.rbuf);
      bench_bus_transfer(&h.rig.bus, h.addr, NULL, 0, h.rbuf, sizeof h.rbuf, now_us());
      h.rpos = 0;
    }
    h.writing = ack && !read;
    h.after_sla_w = !read;
    reply(TWI_COND_ACK, addr8, ack);
    return;
  }
  h.after_sla_w = false;
  if (msg & TWI_COND_WRITE) {
    bool ack = h.with_rig && bench_bus_data_ack(&h.rig.bus, h.addr);
    if (ack && h.wlen < sizeof h.wbuf) h.wbuf[h.wlen++] = data;
    reply(TWI_COND_ACK, addr8, ack);
  } else if (msg & TWI_COND_READ) {
    reply(TWI_COND_READ, addr8, h.rbuf[h.rpos++ % sizeof h.rbuf]);
  }
}

static void twcr_clear_twint(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param) {
  (void)param;
  if (getenv("EXO_TWI_TRACE")) fprintf(stderr, "twcr <- %02x (now %02x) twsr %02x\n", v, avr->data[addr], avr->data[REG_TWSR]);
  if (v & 0x80u) avr->data[addr] &= (uint8_t)~0x80u;
}

static uint8_t twsr_fixed(avr_t *avr, avr_io_addr_t addr, void *param) {
  (void)param;
  uint8_t v = avr->data[addr];
  if (h.after_sla_w && (v & 0xF8u) == 0x28u) v = (uint8_t)((v & 7u) | 0x18u);
  if (h.after_sla_w && (v & 0xF8u) == 0x30u) v = (uint8_t)((v & 7u) | 0x20u);
  if (getenv("EXO_TWI_TRACE")) fprintf(stderr, "twsr -> %02x\n", v);
  return v;
}

static void on_uart_byte(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  /* console text only: every byte of a binary frame has bit 7 set (docs/protocol.md) */
  if (value < 0x80u && h.out_len < sizeof h.out - 1) h.out[h.out_len++] = (char)value;
}

/* The world: the finger held extended and level, datasheet-size noise (so data never freezes). */
static double noise(double sigma) {
  h.noise = h.noise * 1664525u + 1013904223u;
  return sigma * ((double)(h.noise >> 8) / 8388608.0 - 1.0);
}

static void world_step(void) {
  for (int i = 0; i < BENCH_IMUS; ++i) {
    mpu6050_model_t *m = &h.rig.imu[i];
    for (int k = 0; k < 3; ++k) m->gyro_rad_s[k] = noise(0.0015);
    m->accel_m_s2[0] = noise(0.07);
    m->accel_m_s2[1] = -9.80665 + noise(0.07);
    m->accel_m_s2[2] = noise(0.07);
  }
  for (int c = 0; c < BENCH_PRS; ++c) h.rig.prs[c].pressure_pa = 1500.0 + noise(40.0);
}

static int fail(const char *scenario, const char *why) {
  fprintf(stderr, "firmware-smoke %s: FAIL: %s\nUART output: %s\n", scenario, why, h.out);
  return 1;
}

static int check_valves_safe(const char *scenario) {
  const uint8_t *d = h.avr->data;
  if ((d[REG_DDRE] & VALVE_PINS) != VALVE_PINS || (d[REG_PORTE] & VALVE_PINS) != 0) {
    return fail(scenario, "an inflate valve pin is not driven low");
  }
  if ((d[REG_DDRH] & VALVE_PINS) != VALVE_PINS || (d[REG_PORTH] & VALVE_PINS) != VALVE_PINS) {
    return fail(scenario, "an exhaust valve pin is not driven high");
  }
  return 0;
}

/* A scenario: the bus, then console input sent on USART0 at given times; each '?' answers one
 * status report (docs/protocol.md: <State|...|fault:CODE|...>), and report i must start with
 * expect[i].state and carry expect[i].fault; the valve pins must be safe at the end. */
typedef struct {
  const char *name;
  bool with_rig;
  int absent_imu; /* -1: none */
  struct {
    double t_s;
    const char *text;
  } send[6];
  struct {
    const char *state;
    const char *fault;
  } expect[3];
} scenario_t;

static const scenario_t scenarios[] = {
    {"none", false, -1, {{0.5, "?"}}, {{"<Fault|", "|fault:23|"}}},        /* 0x17: the mux */
    {"imu2-absent", true, 2, {{0.5, "?"}}, {{"<Fault|", "|fault:18|"}}},  /* 0x12: IMU 2 */
    {"rig", true, -1,
     {{1.5, "?"}, {1.55, "$run\n"}, {1.7, "?"}, {1.75, "!"}, {1.8, "?"}},
     {{"<Idle|", "|fault:0|"}, {"<Run|", "|fault:0|"}, {"<Idle|", "|fault:0|"}}},
};

/* The n-th status report (0-based) in the UART output, or NULL. */
static const char *nth_report(int n) {
  const char *p = strchr(h.out, '<');
  for (int i = 0; i < n && p; ++i) p = strchr(p + 1, '<');
  return p;
}

static int run(const char *elf, const scenario_t *sc);

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s exo.elf none|imu2-absent|rig\n", argv[0]);
    return 2;
  }
  int ran = 0;
  for (size_t i = 0; i < sizeof scenarios / sizeof scenarios[0]; ++i) {
    if (strcmp(scenarios[i].name, argv[2]) != 0) continue;
    if (run(argv[1], &scenarios[i])) return 1;
    ran++;
  }
  if (!ran) fprintf(stderr, "firmware-smoke: unknown scenario %s\n", argv[2]);
  return ran ? 0 : 2;
}

static int run(const char *elf, const scenario_t *sc) {
  const char *scenario = sc->name;
  if (h.avr) avr_terminate(h.avr);
  memset(&h, 0, sizeof h);
  bench_rig_init(&h.rig);
  h.with_rig = sc->with_rig;
  if (sc->absent_imu >= 0) h.rig.imu[sc->absent_imu].faults.absent = true;
  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(elf, &fw) != 0) {
    fprintf(stderr, "firmware-smoke: cannot read %s\n", elf);
    return 2;
  }
  h.avr = avr_make_mcu_by_name("atmega2560");
  if (!h.avr) return fail(scenario, "no atmega2560 in simavr");
  avr_init(h.avr);
  h.avr->frequency = (uint32_t)F_CPU_HZ;
  avr_load_firmware(h.avr, &fw);

  uint32_t flags = 0;
  avr_ioctl(h.avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
  avr_ioctl(h.avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(h.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          on_uart_byte, NULL);
  avr_irq_t *uart_in = avr_io_getirq(h.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  h.twi_in = avr_io_getirq(h.avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(h.avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
                          on_twi_output, NULL);
  avr_register_io_write(h.avr, REG_TWCR, twcr_clear_twint, NULL);
  avr_register_io_read(h.avr, REG_TWSR, twsr_fixed, NULL);

  int n_send = 0;
  while (n_send < 6 && sc->send[n_send].text) n_send++;
  uint64_t end = (uint64_t)(sc->send[n_send - 1].t_s * (double)F_CPU_HZ) + F_CPU_HZ / 10u;
  uint64_t next_world = 0;
  int sent = 0;
  int state = cpu_Running;
  while (h.avr->cycle < end) {
    state = avr_run(h.avr);
    if (state == cpu_Done || state == cpu_Crashed) break;
    if (h.avr->cycle >= next_world) {
      world_step();
      next_world = h.avr->cycle + F_CPU_HZ / 200u;
    }
    if (sent < n_send && h.avr->cycle >= (uint64_t)(sc->send[sent].t_s * (double)F_CPU_HZ)) {
      for (const char *c = sc->send[sent].text; *c; ++c) avr_raise_irq(uart_in, (uint8_t)*c);
      sent++;
    }
  }
  h.out[h.out_len] = 0;
  if (state == cpu_Crashed) return fail(scenario, "the CPU crashed");
  for (int i = 0; i < 3 && sc->expect[i].state; ++i) {
    const char *report = nth_report(i);
    const size_t len = report ? strcspn(report, "\r\n") : 0;
    if (!report || strncmp(report, sc->expect[i].state, strlen(sc->expect[i].state)) != 0 ||
        !memmem(report, len, sc->expect[i].fault, strlen(sc->expect[i].fault))) {
      return fail(scenario, sc->expect[i].state);
    }
    printf("firmware-smoke %s: %.*s\n", scenario, (int)len, report);
  }
  if (check_valves_safe(scenario)) return 1;
  return 0;
}
