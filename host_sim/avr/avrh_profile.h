/*
 * Cycle attribution by program counter. Every function of the firmware ELF is given a phase
 * (sensor I/O, fusion, control law, valves, serial, other) from a prefix map (phases.map);
 * functions the map does not name (libgcc soft float, libm, memcpy...) count for the phase of
 * the mapped function that called them. The caller is known from a shadow stack of frames:
 * a frame opens when the PC reaches the first instruction of a mapped function (its SP
 * recorded) and closes when SP rises above that value (the function returned), so interrupt
 * handlers nest correctly. Cycles spent asleep are idle.
 *
 * A control step runs from one entry of the step function (app_step, called once per tick by
 * main on both targets) to the next, so each step holds one app_step plus the sleep before
 * the next tick.
 */
#ifndef AVRH_PROFILE_H
#define AVRH_PROFILE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "avrh_elf.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  AVRH_PHASE_SENSOR = 0,
  AVRH_PHASE_FUSION,
  AVRH_PHASE_CONTROL,
  AVRH_PHASE_VALVES,
  AVRH_PHASE_SERIAL,
  AVRH_PHASE_OTHER,
  AVRH_PHASE_COUNT
} avrh_phase_t;

#define AVRH_FRAMES_MAX 64
#define AVRH_MARKS_MAX 7 /* functions whose calls each step counts (the CSV's columns) */

typedef struct {
  uint64_t cycles[AVRH_PHASE_COUNT];
  uint64_t idle;
} avrh_phase_cycles_t;

typedef struct {
  uint64_t steps;               /* completed steps counted in the totals */
  avrh_phase_cycles_t sum;      /* over those steps */
  uint64_t worst_busy;          /* most non-idle cycles in one step */
  uint64_t worst_step;          /* its index since the profile started */
  avrh_phase_cycles_t worst;    /* that step, by phase */
  avrh_phase_cycles_t max;      /* each phase's own largest step */
} avrh_profile_totals_t;

typedef struct {
  uint8_t *word_info;           /* per flash word: phase | AVRH_ENTRY, or AVRH_INHERIT */
  uint64_t *word_cycles;        /* per flash word: awake cycles with the PC there (self) */
  uint64_t *owner_cycles;       /* per entry word of a mapped function: awake cycles while it
                                   is the innermost mapped frame (itself + unmapped callees) */
  uint32_t words;
  uint32_t step_word;           /* first word of the step function */
  struct { uint16_t sp; uint8_t phase; uint32_t entry_word; } frames[AVRH_FRAMES_MAX];
  uint8_t depth;
  uint32_t frame_overflows;
  uint64_t step_index;          /* steps started so far */
  avrh_phase_cycles_t current;  /* the step in progress */
  avrh_profile_totals_t totals;
  uint16_t min_sp;              /* lowest SP seen (cross-check of the painted stack) */
  /* The image, when set: frames close only on a RET or RETI. An epilogue that restores SP
   * writes SPH before SPL, and across a 256-byte boundary SP reads far too high for one
   * instruction, which closed every frame below (the rest of the step counted as other). */
  const uint8_t *flash;
  uint32_t flash_size;
  FILE *steps_csv;              /* when set: one row per completed step */
  int count_only_with;          /* a phase: only steps in which it ran count; -1: all steps */
  uint64_t steps_left_out;      /* completed steps that did not count */
  uint64_t step_start_cycle;
  uint64_t work_end_cycle;      /* when the step function of the step in progress returned */
  uint8_t step_depth;           /* frames open while that step function runs; 0: it returned */
  uint32_t mapped_funcs;
  /* call counts per step of a few functions, for the CSV (what ran in a step) */
  uint8_t marks;
  char mark_name[AVRH_MARKS_MAX][AVRH_NAME_MAX];
  uint32_t mark_word[AVRH_MARKS_MAX];
  uint16_t mark_calls[AVRH_MARKS_MAX];
} avrh_profile_t;

const char *avrh_phase_name(avrh_phase_t phase);

/* Builds the PC map from the ELF functions and the phase map file (lines: `phase prefix...`,
 * first matching line wins, `#` comments). step_symbol names the per-tick function. */
bool avrh_profile_init(avrh_profile_t *p, const avrh_elf_t *elf, uint32_t flash_bytes,
                       const char *map_path, const char *step_symbol, uint16_t ramend,
                       char *err, unsigned errlen);
void avrh_profile_free(avrh_profile_t *p);
/* Gives each interrupt vector's JMP (in the image, p->flash) the phase of the handler it jumps
 * to: taken from the interrupted function, its cycles counted for that function's phase. */
void avrh_profile_map_vectors(avrh_profile_t *p, uint32_t vectors, uint32_t vector_bytes);
/* The phase the instruction at pc (byte address) counts for; -1: its caller's (unmapped). */
int avrh_profile_phase_at(const avrh_profile_t *p, uint32_t pc);

/* One simulator step: `cycles` elapsed with the PC at pc_before (byte address), asleep or
 * not; then the core is at pc_after with stack pointer sp_after. */
void avrh_profile_account(avrh_profile_t *p, uint32_t pc_before, bool asleep, uint64_t cycles,
                          uint32_t pc_after, uint16_t sp_after, uint64_t now_cycle);
/* The functions (comma-separated names, at most AVRH_MARKS_MAX) whose calls each step counts;
 * before avrh_profile_log_steps. false (with a message) for a name the ELF does not hold. */
bool avrh_profile_set_marks(avrh_profile_t *p, const avrh_elf_t *elf, const char *names,
                            char *err, unsigned errlen);
/* Writes every completed step to f as CSV (header now): start time, cycles by phase, idle,
 * the step's wall cycles (entry to next entry), its work cycles (entry to the return of the
 * step function, interrupts and bus waits included: more than a period is an overrun) and the
 * calls of each marked function. */
void avrh_profile_log_steps(avrh_profile_t *p, FILE *f);
/* Drops the totals so far (boot and warm-up), keeps the step in progress. */
void avrh_profile_clear_totals(avrh_profile_t *p);
/* Self cycles (PC inside the function) of a function since the last clear. */
uint64_t avrh_profile_self_cycles(const avrh_profile_t *p, const avrh_func_t *f);
/* Cycles of a mapped function with the unmapped code it called (0 for unmapped ones). */
uint64_t avrh_profile_owner_cycles(const avrh_profile_t *p, const avrh_func_t *f);
uint64_t avrh_phase_busy(const avrh_phase_cycles_t *c);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_PROFILE_H */
