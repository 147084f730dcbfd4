/*
 * One simulated ATmega2560 at 16 MHz running a firmware ELF, with the harness attached:
 * TWI bridged to an I2C bus, the six valve PWM pins captured, USART0 queued, cycles
 * attributed to phases, and SRAM painted between the end of static RAM and RAMEND so the
 * peak stack can be read back at any time.
 */
#ifndef AVRH_MACHINE_H
#define AVRH_MACHINE_H

#include <stdbool.h>
#include <stdint.h>

#include <sim_avr.h>
#include <sim_elf.h>

#include "avrh_elf.h"
#include "avrh_profile.h"
#include "avrh_pwm.h"
#include "avrh_twi.h"
#include "avrh_uart.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_F_CPU 16000000u
#define AVRH_VECTORS 57u       /* ATmega2560: reset and 56 interrupts */
#define AVRH_VECTOR_BYTES 4u   /* each a JMP */
#define AVRH_PAINT 0xC5u /* stack paint; any byte still equal to it was never written */

typedef struct {
  const char *elf_path;
  const char *phase_map_path; /* phases.map */
  const char *step_symbol;    /* NULL: "app_step" */
  avrh_i2c_bus_t bus;
  uint64_t pwm_hold_cycles;   /* 0: 1/10 Hz (the slowest valve PWM allowed) */
  bool stock_twi;             /* true: without the simavr 1.6 TWI workarounds (tests only) */
} avrh_config_t;

typedef struct {
  avr_t *avr;
  elf_firmware_t fw;
  avrh_elf_t elf;
  avrh_profile_t prof;
  avrh_twi_t twi;
  avrh_uart_t uart;
  avrh_pwm_t pwm;
} avrh_machine_t;

bool avrh_machine_open(avrh_machine_t *m, const avrh_config_t *cfg, char *err, unsigned errlen);
void avrh_machine_close(avrh_machine_t *m);
/* Runs until the cycle counter reaches `cycle` (or the core stops). false when the core has
 * stopped (sleep with interrupts off, crash). */
bool avrh_machine_run_until(avrh_machine_t *m, uint64_t cycle);
/* Runs until the core enters the step function again (the start of a control step, before
 * its first instruction) or the cycle counter reaches max_cycle. true when a step began. */
bool avrh_machine_run_to_step(avrh_machine_t *m, uint64_t max_cycle);
uint64_t avrh_machine_cycle(const avrh_machine_t *m);
double avrh_machine_time_s(const avrh_machine_t *m);
/* Deepest stack seen, bytes, from the paint (RAMEND down to the lowest overwritten byte). */
uint32_t avrh_machine_peak_stack(const avrh_machine_t *m);
int avrh_machine_state(const avrh_machine_t *m); /* simavr cpu_* */

#ifdef __cplusplus
}
#endif

#endif /* AVRH_MACHINE_H */
