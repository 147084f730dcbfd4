/*
 * The cycle budget of a run: per-phase cycles per control step, worst step, idle fraction,
 * peak stack, static RAM and flash; as a table for people and as JSON for make bench.
 */
#ifndef AVRH_REPORT_H
#define AVRH_REPORT_H

#include <stdbool.h>
#include <stdio.h>

#include "avrh_machine.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  double rate_hz;                                /* measured: steps per second of CPU time */
  uint64_t steps;
  uint64_t steps_left_out;                       /* steps without the required phase */
  const char *steps_counted;                     /* "all" or "with <phase>" */
  double cycles_per_step[AVRH_PHASE_COUNT];      /* mean over the steps */
  double busy_per_step;                          /* sum of the above */
  double idle_per_step;
  uint64_t worst_cycles;                         /* busiest step, all phases */
  uint64_t worst_by_phase[AVRH_PHASE_COUNT];     /* that step, by phase */
  uint64_t max_by_phase[AVRH_PHASE_COUNT];       /* each phase's own largest step */
  double idle_fraction;                          /* idle / all cycles of the counted steps */
  uint32_t peak_stack_bytes;
  uint32_t static_ram_bytes;
  uint32_t flash_bytes;
  uint32_t ram_bytes;                            /* the MCU's SRAM */
} avrh_report_t;

void avrh_report_make(const avrh_machine_t *m, avrh_report_t *r);
void avrh_report_print(const avrh_report_t *r, FILE *out);
/* The n functions with the most self cycles, per step, for finding where a phase goes. */
void avrh_report_print_hot(const avrh_machine_t *m, unsigned n, FILE *out);
/* false (and errno set) when the file cannot be written. */
bool avrh_report_write_json(const avrh_report_t *r, const char *path);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_REPORT_H */
