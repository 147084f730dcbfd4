/* Cycle budget table and JSON (see avrh_report.h). */
#include "avrh_report.h"

#include <stdlib.h>

#define AVR_SRAM_START 0x200 /* ATmega2560: SRAM after the 512 bytes of registers and I/O */

void avrh_report_make(const avrh_machine_t *m, avrh_report_t *r) {
  const avrh_profile_totals_t *t = &m->prof.totals;
  *r = (avrh_report_t){0};
  r->steps = t->steps;
  r->steps_left_out = m->prof.steps_left_out;
  r->steps_counted = m->prof.count_only_with == AVRH_PHASE_CONTROL ? "with control" : "all";
  double n = t->steps ? (double)t->steps : 1.0;
  for (int i = 0; i < AVRH_PHASE_COUNT; i++) {
    r->cycles_per_step[i] = (double)t->sum.cycles[i] / n;
    r->busy_per_step += r->cycles_per_step[i];
    r->worst_by_phase[i] = t->worst.cycles[i];
    r->max_by_phase[i] = t->max.cycles[i];
  }
  r->idle_per_step = (double)t->sum.idle / n;
  double all = r->busy_per_step + r->idle_per_step;
  r->rate_hz = all > 0 ? AVRH_F_CPU / all : 0.0;
  r->idle_fraction = all > 0 ? r->idle_per_step / all : 0.0;
  r->worst_cycles = t->worst_busy;
  r->peak_stack_bytes = avrh_machine_peak_stack(m);
  r->static_ram_bytes = m->elf.static_ram_bytes;
  r->flash_bytes = m->elf.flash_bytes;
  r->ram_bytes = (uint32_t)m->avr->ramend + 1u - AVR_SRAM_START;
}

void avrh_report_print(const avrh_report_t *r, FILE *out) {
  double period = r->busy_per_step + r->idle_per_step;
  fprintf(out, "AVR cycle budget (ATmega2560 @ 16 MHz, %llu steps (%s; %llu others left out)"
               " at %.1f Hz)\n",
          (unsigned long long)r->steps, r->steps_counted,
          (unsigned long long)r->steps_left_out, r->rate_hz);
  fprintf(out, "| phase | mean cycles/step | us/step | share of period | max in a step |"
               " in the worst step |\n|---|---|---|---|---|---|\n");
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(out, "| %s | %.0f | %.1f | %.1f %% | %llu | %llu |\n",
            avrh_phase_name((avrh_phase_t)i), r->cycles_per_step[i],
            r->cycles_per_step[i] * 1e6 / AVRH_F_CPU,
            period > 0 ? 100.0 * r->cycles_per_step[i] / period : 0.0,
            (unsigned long long)r->max_by_phase[i], (unsigned long long)r->worst_by_phase[i]);
  fprintf(out, "| busy | %.0f | %.1f | %.1f %% | %llu | %llu |\n", r->busy_per_step,
          r->busy_per_step * 1e6 / AVRH_F_CPU,
          period > 0 ? 100.0 * r->busy_per_step / period : 0.0,
          (unsigned long long)r->worst_cycles, (unsigned long long)r->worst_cycles);
  fprintf(out, "| idle (sleep) | %.0f | %.1f | %.1f %% | | |\n", r->idle_per_step,
          r->idle_per_step * 1e6 / AVRH_F_CPU, 100.0 * r->idle_fraction);
  fprintf(out, "worst step: %llu cycles (%.1f us); CPU load %.1f %%\n",
          (unsigned long long)r->worst_cycles, (double)r->worst_cycles * 1e6 / AVRH_F_CPU,
          100.0 * (1.0 - r->idle_fraction));
  fprintf(out, "static RAM %u B + peak stack %u B = %u B of %u B SRAM; flash %u B\n",
          r->static_ram_bytes, r->peak_stack_bytes, r->static_ram_bytes + r->peak_stack_bytes,
          r->ram_bytes, r->flash_bytes);
}

bool avrh_report_write_json(const avrh_report_t *r, const char *path) {
  FILE *f = fopen(path, "w");
  if (!f)
    return false;
  fprintf(f, "{\n  \"rate_hz\": %.3f,\n  \"steps\": %llu,\n  \"steps_counted\": \"%s\",\n"
             "  \"steps_left_out\": %llu,\n  \"cycles_per_step\": {",
          r->rate_hz, (unsigned long long)r->steps, r->steps_counted,
          (unsigned long long)r->steps_left_out);
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(f, "%s\"%s\": %.1f", i ? ", " : "", avrh_phase_name((avrh_phase_t)i),
            r->cycles_per_step[i]);
  fprintf(f, ", \"busy\": %.1f, \"idle\": %.1f},\n", r->busy_per_step, r->idle_per_step);
  fprintf(f, "  \"worst_cycles\": %llu,\n  \"worst_step_cycles\": {",
          (unsigned long long)r->worst_cycles);
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(f, "%s\"%s\": %llu", i ? ", " : "", avrh_phase_name((avrh_phase_t)i),
            (unsigned long long)r->worst_by_phase[i]);
  fprintf(f, "},\n  \"max_cycles_per_phase\": {");
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(f, "%s\"%s\": %llu", i ? ", " : "", avrh_phase_name((avrh_phase_t)i),
            (unsigned long long)r->max_by_phase[i]);
  fprintf(f, "},\n  \"idle_fraction\": %.4f,\n  \"cpu_load\": %.4f,\n", r->idle_fraction,
          1.0 - r->idle_fraction);
  fprintf(f, "  \"peak_stack_bytes\": %u,\n  \"static_ram_bytes\": %u,\n  \"flash_bytes\": %u,\n",
          r->peak_stack_bytes, r->static_ram_bytes, r->flash_bytes);
  fprintf(f, "  \"f_cpu_hz\": %u\n}\n", AVRH_F_CPU);
  return fclose(f) == 0;
}

typedef struct {
  const avrh_func_t *f;
  uint64_t cycles;
} hot_t;

static int by_cycles_desc(const void *a, const void *b) {
  const hot_t *ha = a, *hb = b;
  return (ha->cycles < hb->cycles) - (ha->cycles > hb->cycles);
}

static void print_hot(const avrh_machine_t *m, unsigned n, bool owner, FILE *out) {
  uint32_t count = m->elf.func_count;
  hot_t *hot = calloc(count ? count : 1, sizeof *hot);
  if (!hot)
    return;
  for (uint32_t i = 0; i < count; i++) {
    const avrh_func_t *f = &m->elf.funcs[i];
    hot[i] = (hot_t){f, owner ? avrh_profile_owner_cycles(&m->prof, f)
                              : avrh_profile_self_cycles(&m->prof, f)};
  }
  qsort(hot, count, sizeof *hot, by_cycles_desc);
  double steps = m->prof.totals.steps ? (double)m->prof.totals.steps : 1.0;
  fprintf(out, owner ? "mapped functions with their unmapped callees, cycles per step:"
                     : "hottest functions, self cycles per step:");
  for (uint32_t i = 0; i < count && i < n && hot[i].cycles; i++)
    fprintf(out, "%s %s %.0f", i ? "," : "", hot[i].f->name, (double)hot[i].cycles / steps);
  fprintf(out, "\n");
  free(hot);
}

void avrh_report_print_hot(const avrh_machine_t *m, unsigned n, FILE *out) {
  print_hot(m, n, false, out);
  print_hot(m, n, true, out);
}
