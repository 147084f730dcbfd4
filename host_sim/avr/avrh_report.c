/* Cycle budget table and JSON (see avrh_report.h). */
#include "avrh_report.h"

#define AVR_SRAM_START 0x200 /* ATmega2560: SRAM after the 512 bytes of registers and I/O */

void avrh_report_make(const avrh_machine_t *m, avrh_report_t *r) {
  const avrh_profile_totals_t *t = &m->prof.totals;
  *r = (avrh_report_t){0};
  r->steps = t->steps;
  double n = t->steps ? (double)t->steps : 1.0;
  for (int i = 0; i < AVRH_PHASE_COUNT; i++) {
    r->cycles_per_step[i] = (double)t->sum.cycles[i] / n;
    r->busy_per_step += r->cycles_per_step[i];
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
  fprintf(out, "AVR cycle budget (ATmega2560 @ 16 MHz, %llu steps at %.1f Hz)\n",
          (unsigned long long)r->steps, r->rate_hz);
  fprintf(out, "| phase | cycles/step | us/step | share of period |\n|---|---|---|---|\n");
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(out, "| %s | %.0f | %.1f | %.1f %% |\n", avrh_phase_name((avrh_phase_t)i),
            r->cycles_per_step[i], r->cycles_per_step[i] * 1e6 / AVRH_F_CPU,
            period > 0 ? 100.0 * r->cycles_per_step[i] / period : 0.0);
  fprintf(out, "| busy | %.0f | %.1f | %.1f %% |\n", r->busy_per_step,
          r->busy_per_step * 1e6 / AVRH_F_CPU,
          period > 0 ? 100.0 * r->busy_per_step / period : 0.0);
  fprintf(out, "| idle (sleep) | %.0f | %.1f | %.1f %% |\n", r->idle_per_step,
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
  fprintf(f, "{\n  \"rate_hz\": %.3f,\n  \"steps\": %llu,\n  \"cycles_per_step\": {", r->rate_hz,
          (unsigned long long)r->steps);
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(f, "%s\"%s\": %.1f", i ? ", " : "", avrh_phase_name((avrh_phase_t)i),
            r->cycles_per_step[i]);
  fprintf(f, ", \"busy\": %.1f, \"idle\": %.1f},\n", r->busy_per_step, r->idle_per_step);
  fprintf(f, "  \"worst_cycles\": %llu,\n  \"idle_fraction\": %.4f,\n",
          (unsigned long long)r->worst_cycles, r->idle_fraction);
  fprintf(f, "  \"peak_stack_bytes\": %u,\n  \"static_ram_bytes\": %u,\n  \"flash_bytes\": %u,\n",
          r->peak_stack_bytes, r->static_ram_bytes, r->flash_bytes);
  fprintf(f, "  \"f_cpu_hz\": %u\n}\n", AVRH_F_CPU);
  return fclose(f) == 0;
}
