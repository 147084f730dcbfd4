/* The simulated MCU and the harness around it (see avrh_machine.h). */
#include "avrh_machine.h"

#include "avrh_tifr.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define MCU_NAME "atmega2560"
#define SLEEP_CYCLES 1 /* the SLEEP instruction itself */

/* simavr's raw-mode sleep callback usleep()s to keep real time: the harness runs flat out. */
static void sleep_not(avr_t *avr, avr_cycle_count_t how_long) {
  (void)avr;
  (void)how_long;
}

/* simavr's messages go to stderr (errors and warnings only): stdout may carry the UART. */
static void log_to_stderr(avr_t *avr, const int level, const char *format, va_list ap) {
  (void)avr;
  if (level <= LOG_WARNING)
    vfprintf(stderr, format, ap);
}

static uint16_t stack_pointer(const avr_t *avr) {
  return (uint16_t)(avr->data[R_SPL] | (avr->data[R_SPH] << 8));
}

static void paint_stack(avrh_machine_t *m) {
  uint16_t from = m->elf.ram_static_end, ramend = m->avr->ramend;
  if (from <= ramend)
    memset(&m->avr->data[from], AVRH_PAINT, (size_t)(ramend - from) + 1);
}

bool avrh_machine_open(avrh_machine_t *m, const avrh_config_t *cfg, char *err, unsigned errlen) {
  memset(m, 0, sizeof *m);
  avr_global_logger_set(log_to_stderr);
  if (!avrh_elf_load(cfg->elf_path, &m->elf, err, errlen))
    return false;
  if (elf_read_firmware(cfg->elf_path, &m->fw) != 0) {
    snprintf(err, errlen, "simavr cannot read %s", cfg->elf_path);
    avrh_elf_free(&m->elf);
    return false;
  }
  snprintf(m->fw.mmcu, sizeof m->fw.mmcu, "%s", MCU_NAME); /* whatever the ELF says */
  m->fw.frequency = AVRH_F_CPU;
  m->avr = avr_make_mcu_by_name(MCU_NAME);
  if (!m->avr || avr_init(m->avr) != 0) {
    snprintf(err, errlen, "simavr has no %s core", MCU_NAME);
    avrh_elf_free(&m->elf);
    return false;
  }
  avr_load_firmware(m->avr, &m->fw);
  m->avr->frequency = AVRH_F_CPU;
  m->avr->sleep = sleep_not;
  m->avr->log = 0;
  const char *step = cfg->step_symbol ? cfg->step_symbol : "app_step";
  if (!avrh_profile_init(&m->prof, &m->elf, m->elf.flash_bytes, cfg->phase_map_path, step,
                         m->avr->ramend, err, errlen)) {
    avrh_machine_close(m);
    return false;
  }
  m->prof.flash = m->avr->flash;
  m->prof.flash_size = m->avr->flashend + 1u;
  avrh_profile_map_vectors(&m->prof, AVRH_VECTORS, AVRH_VECTOR_BYTES);
  avrh_twi_attach(&m->twi, m->avr, &cfg->bus, !cfg->stock_twi);
  avrh_uart_attach(&m->uart, m->avr, '0');
  avrh_tifr_attach(m->avr);
  avrh_pwm_attach(&m->pwm, m->avr, cfg->pwm_hold_cycles ? cfg->pwm_hold_cycles : AVRH_F_CPU / 10);
  paint_stack(m);
  return true;
}

void avrh_machine_close(avrh_machine_t *m) {
  if (m->avr)
    avr_terminate(m->avr);
  m->avr = NULL;
  avrh_profile_free(&m->prof);
  avrh_elf_free(&m->elf);
}

static bool running(const avr_t *avr) {
  return avr->state == cpu_Running || avr->state == cpu_Sleeping;
}

/* One simulator step with its cycles attributed. */
static void step_once(avrh_machine_t *m) {
  avr_t *avr = m->avr;
  uint32_t pc = avr->pc;
  bool asleep = avr->state == cpu_Sleeping;
  uint64_t before = avr->cycle;
  avr->run(avr);
  uint64_t cycles = avr->cycle - before;
  if (!asleep && avr->state == cpu_Sleeping && cycles > SLEEP_CYCLES) {
    /* simavr adds the first stretch of sleep to the SLEEP instruction's own step */
    avrh_profile_account(&m->prof, pc, false, SLEEP_CYCLES, pc, stack_pointer(avr),
                         before + SLEEP_CYCLES);
    cycles -= SLEEP_CYCLES;
    asleep = true;
  }
  avrh_profile_account(&m->prof, pc, asleep, cycles, avr->pc, stack_pointer(avr), avr->cycle);
}

bool avrh_machine_run_until(avrh_machine_t *m, uint64_t cycle) {
  while (m->avr->cycle < cycle && running(m->avr))
    step_once(m);
  return running(m->avr);
}

bool avrh_machine_run_to_step(avrh_machine_t *m, uint64_t max_cycle) {
  uint64_t steps = m->prof.step_index;
  while (m->avr->cycle < max_cycle && running(m->avr) && m->prof.step_index == steps)
    step_once(m);
  return m->prof.step_index != steps;
}

uint64_t avrh_machine_cycle(const avrh_machine_t *m) { return m->avr->cycle; }

double avrh_machine_time_s(const avrh_machine_t *m) {
  return (double)m->avr->cycle / (double)AVRH_F_CPU;
}

uint32_t avrh_machine_peak_stack(const avrh_machine_t *m) {
  uint16_t a = m->elf.ram_static_end, ramend = m->avr->ramend;
  while (a <= ramend && m->avr->data[a] == AVRH_PAINT)
    a++;
  return a > ramend ? 0u : (uint32_t)(ramend - a) + 1u;
}

int avrh_machine_state(const avrh_machine_t *m) { return m->avr->state; }
