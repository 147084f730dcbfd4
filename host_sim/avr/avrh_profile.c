/* PC-range cycle attribution with a shadow call stack (see avrh_profile.h). */
#include "avrh_profile.h"

#include "avrh_err.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define AVRH_INHERIT 0x0Fu /* word of an unmapped function: counts for the caller's phase */
#define AVRH_ENTRY 0x80u   /* first word of a mapped function: opens a frame */
#define AVRH_PHASE_MASK 0x0Fu
#define MAP_LINE_MAX 512
#define MAP_RULES_MAX 64

static const char *const phase_names[AVRH_PHASE_COUNT] = {
    "sensor_io", "fusion", "control", "valves", "serial", "other"};

const char *avrh_phase_name(avrh_phase_t phase) {
  return phase < AVRH_PHASE_COUNT ? phase_names[phase] : "?";
}

/* A phase's name, or `caller`: functions that count for the phase of whoever calls them
 * (helpers that two phases share), as the functions the map does not name. */
static int phase_by_name(const char *name) {
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    if (strcmp(name, phase_names[i]) == 0)
      return i;
  if (strcmp(name, "caller") == 0)
    return AVRH_INHERIT;
  return -1;
}

typedef struct {
  char prefix[AVRH_NAME_MAX];
  uint8_t phase;
} map_rule_t;

static bool load_rules(const char *path, map_rule_t *rules, unsigned *count, char *err,
                       unsigned errlen) {
  FILE *f = fopen(path, "r");
  if (!f)
    return avrh_fail(err, errlen, "cannot open phase map %s", path);
  char line[MAP_LINE_MAX];
  unsigned lineno = 0;
  *count = 0;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    char *hash = strchr(line, '#');
    if (hash)
      *hash = '\0';
    char *tok = strtok(line, " \t\r\n");
    if (!tok)
      continue;
    int phase = phase_by_name(tok);
    if (phase < 0) {
      fclose(f);
      return avrh_fail(err, errlen, "%s:%u: unknown phase '%s'", path, lineno, tok);
    }
    while ((tok = strtok(NULL, " \t\r\n")) != NULL) {
      if (*count == MAP_RULES_MAX || strlen(tok) >= AVRH_NAME_MAX) {
        fclose(f);
        return avrh_fail(err, errlen, "%s:%u: too many or too long prefixes", path, lineno);
      }
      snprintf(rules[*count].prefix, AVRH_NAME_MAX, "%s", tok);
      rules[(*count)++].phase = (uint8_t)phase;
    }
  }
  fclose(f);
  return true;
}

static uint8_t phase_of(const char *name, const map_rule_t *rules, unsigned count) {
  for (unsigned i = 0; i < count; i++)
    if (strncmp(name, rules[i].prefix, strlen(rules[i].prefix)) == 0)
      return rules[i].phase;
  return AVRH_INHERIT;
}

/* A function's extent: its size, or up to the next symbol when the size is missing. */
static uint32_t func_end(const avrh_elf_t *elf, uint32_t i, uint32_t flash_bytes) {
  const avrh_func_t *f = &elf->funcs[i];
  if (f->size)
    return f->addr + f->size;
  return i + 1 < elf->func_count ? elf->funcs[i + 1].addr : flash_bytes;
}

bool avrh_profile_init(avrh_profile_t *p, const avrh_elf_t *elf, uint32_t flash_bytes,
                       const char *map_path, const char *step_symbol, uint16_t ramend,
                       char *err, unsigned errlen) {
  memset(p, 0, sizeof *p);
  map_rule_t rules[MAP_RULES_MAX];
  unsigned nrules = 0;
  if (!load_rules(map_path, rules, &nrules, err, errlen))
    return false;
  const avrh_func_t *step = avrh_elf_find(elf, step_symbol);
  if (!step)
    return avrh_fail(err, errlen, "step function '%s' not in the ELF", step_symbol);
  p->words = flash_bytes / 2 + 1;
  p->word_info = malloc(p->words);
  p->word_cycles = calloc(p->words, sizeof *p->word_cycles);
  p->owner_cycles = calloc(p->words, sizeof *p->owner_cycles);
  if (!p->word_info || !p->word_cycles || !p->owner_cycles) {
    avrh_profile_free(p);
    return avrh_fail(err, errlen, "out of memory");
  }
  memset(p->word_info, AVRH_INHERIT, p->words);
  for (uint32_t i = 0; i < elf->func_count; i++) {
    uint8_t phase = phase_of(elf->funcs[i].name, rules, nrules);
    if (phase == AVRH_INHERIT)
      continue;
    uint32_t first = elf->funcs[i].addr / 2, end = func_end(elf, i, flash_bytes) / 2;
    for (uint32_t w = first; w < end && w < p->words; w++)
      p->word_info[w] = phase;
    if (first < p->words)
      p->word_info[first] = phase | AVRH_ENTRY;
    p->mapped_funcs++;
  }
  p->step_word = step->addr / 2;
  p->frames[0].sp = 0xFFFF; /* the bottom frame (reset, main) never closes */
  p->frames[0].phase = AVRH_PHASE_OTHER;
  p->depth = 1;
  p->min_sp = ramend;
  p->count_only_with = -1;
  return true;
}

void avrh_profile_free(avrh_profile_t *p) {
  free(p->word_info);
  free(p->word_cycles);
  free(p->owner_cycles);
  p->word_info = NULL;
  p->word_cycles = p->owner_cycles = NULL;
}

uint64_t avrh_phase_busy(const avrh_phase_cycles_t *c) {
  uint64_t sum = 0;
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    sum += c->cycles[i];
  return sum;
}

bool avrh_profile_set_marks(avrh_profile_t *p, const avrh_elf_t *elf, const char *names,
                            char *err, unsigned errlen) {
  char list[AVRH_MARKS_MAX * AVRH_NAME_MAX];
  snprintf(list, sizeof list, "%s", names);
  p->marks = 0;
  for (char *tok = strtok(list, ", "); tok; tok = strtok(NULL, ", ")) {
    const avrh_func_t *f = avrh_elf_find(elf, tok);
    if (!f)
      return avrh_fail(err, errlen, "marked function '%s' not in the ELF", tok);
    if (p->marks == AVRH_MARKS_MAX)
      return avrh_fail(err, errlen, "more than %d marked functions", AVRH_MARKS_MAX);
    snprintf(p->mark_name[p->marks], AVRH_NAME_MAX, "%s", tok);
    p->mark_word[p->marks++] = f->addr / 2;
  }
  return true;
}

static void log_step(const avrh_profile_t *p, uint64_t now_cycle) {
  fprintf(p->steps_csv, "%.6f", (double)p->step_start_cycle / 16e6);
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(p->steps_csv, ",%llu", (unsigned long long)p->current.cycles[i]);
  uint64_t work_end = p->step_depth ? now_cycle : p->work_end_cycle;
  fprintf(p->steps_csv, ",%llu,%llu,%llu", (unsigned long long)p->current.idle,
          (unsigned long long)(now_cycle - p->step_start_cycle),
          (unsigned long long)(work_end - p->step_start_cycle));
  for (unsigned i = 0; i < p->marks; i++)
    fprintf(p->steps_csv, ",%u", p->mark_calls[i]);
  fputc('\n', p->steps_csv);
}

void avrh_profile_log_steps(avrh_profile_t *p, FILE *f) {
  p->steps_csv = f;
  fprintf(f, "t_s");
  for (int i = 0; i < AVRH_PHASE_COUNT; i++)
    fprintf(f, ",%s", phase_names[i]);
  fprintf(f, ",idle,wall,work");
  for (unsigned i = 0; i < p->marks; i++)
    fprintf(f, ",%s", p->mark_name[i]);
  fputc('\n', f);
}

/* A call of a marked function: the PC at its first word, coming from elsewhere. */
static void count_marks(avrh_profile_t *p, uint32_t pc_before, uint32_t pc_after) {
  for (unsigned i = 0; i < p->marks; i++)
    if (pc_after / 2 == p->mark_word[i] && pc_before / 2 != p->mark_word[i] &&
        p->mark_calls[i] < UINT16_MAX)
      p->mark_calls[i]++;
}

static void close_step(avrh_profile_t *p, uint64_t now_cycle) {
  avrh_profile_totals_t *t = &p->totals;
  if (p->steps_csv)
    log_step(p, now_cycle);
  memset(p->mark_calls, 0, sizeof p->mark_calls);
  if (p->count_only_with >= 0 && p->current.cycles[p->count_only_with] == 0) {
    p->steps_left_out++;
    memset(&p->current, 0, sizeof p->current);
    return;
  }
  uint64_t busy = avrh_phase_busy(&p->current);
  for (int i = 0; i < AVRH_PHASE_COUNT; i++) {
    t->sum.cycles[i] += p->current.cycles[i];
    if (p->current.cycles[i] > t->max.cycles[i])
      t->max.cycles[i] = p->current.cycles[i];
  }
  t->sum.idle += p->current.idle;
  if (busy > t->worst_busy) {
    t->worst_busy = busy;
    t->worst_step = p->step_index;
    t->worst = p->current;
  }
  t->steps++;
  memset(&p->current, 0, sizeof p->current);
}

void avrh_profile_map_vectors(avrh_profile_t *p, uint32_t vectors, uint32_t vector_bytes) {
  if (!p->flash)
    return;
  for (uint32_t v = 0; v < vectors; v++) {
    const uint32_t at = v * vector_bytes;
    if (at + 3 >= p->flash_size)
      return;
    const uint16_t w1 = (uint16_t)(p->flash[at] | (p->flash[at + 1] << 8)),
                   w2 = (uint16_t)(p->flash[at + 2] | (p->flash[at + 3] << 8));
    if ((w1 & 0xFE0Eu) != 0x940Cu) /* not a JMP */
      continue;
    const uint32_t target = ((uint32_t)((w1 >> 4) & 0x1Fu) << 17) | ((uint32_t)(w1 & 1u) << 16) | w2;
    if (target >= p->words || at / 2 + 1 >= p->words)
      continue;
    const uint8_t phase = p->word_info[target] & AVRH_PHASE_MASK;
    if (phase == AVRH_INHERIT)
      continue;
    p->word_info[at / 2] = phase; /* the JMP's cycles, not an entry: the handler opens the frame */
    p->word_info[at / 2 + 1] = phase;
  }
}

int avrh_profile_phase_at(const avrh_profile_t *p, uint32_t pc) {
  const uint32_t w = pc / 2;
  const uint8_t phase = (w < p->words ? p->word_info[w] : AVRH_INHERIT) & AVRH_PHASE_MASK;
  return phase == AVRH_INHERIT ? -1 : phase;
}

/* Whether the instruction at pc (byte address) is RET or RETI; true without the image. */
static bool returns(const avrh_profile_t *p, uint32_t pc) {
  if (!p->flash || pc + 1 >= p->flash_size)
    return true;
  uint16_t op = (uint16_t)(p->flash[pc] | (p->flash[pc + 1] << 8));
  return op == 0x9508u || op == 0x9518u;
}

static void track_frames(avrh_profile_t *p, uint32_t pc_before, uint32_t pc, uint16_t sp) {
  if (returns(p, pc_before))
    while (p->depth > 1 && sp > p->frames[p->depth - 1].sp)
      p->depth--;
  uint32_t w = pc / 2;
  uint8_t info = w < p->words ? p->word_info[w] : AVRH_INHERIT;
  if (!(info & AVRH_ENTRY))
    return;
  uint8_t phase = info & AVRH_PHASE_MASK;
  if (p->frames[p->depth - 1].sp == sp) { /* tail call: same frame, new owner */
    p->frames[p->depth - 1].phase = phase;
    p->frames[p->depth - 1].entry_word = w;
  } else if (p->depth < AVRH_FRAMES_MAX) {
    p->frames[p->depth].sp = sp;
    p->frames[p->depth].phase = phase;
    p->frames[p->depth].entry_word = w;
    p->depth++;
  } else {
    p->frame_overflows++;
  }
}

void avrh_profile_account(avrh_profile_t *p, uint32_t pc_before, bool asleep, uint64_t cycles,
                          uint32_t pc_after, uint16_t sp_after, uint64_t now_cycle) {
  if (asleep) {
    p->current.idle += cycles;
  } else {
    uint32_t w = pc_before / 2;
    uint8_t info = w < p->words ? p->word_info[w] : AVRH_INHERIT;
    uint8_t phase = info & AVRH_PHASE_MASK;
    if (phase == AVRH_INHERIT)
      phase = p->frames[p->depth - 1].phase;
    p->current.cycles[phase] += cycles;
    if (w < p->words)
      p->word_cycles[w] += cycles;
    p->owner_cycles[p->frames[p->depth - 1].entry_word] += cycles;
  }
  if (sp_after < p->min_sp)
    p->min_sp = sp_after;
  if (p->marks)
    count_marks(p, pc_before, pc_after);
  bool step_entry = pc_after / 2 == p->step_word && pc_after != pc_before;
  if (step_entry) {
    if (p->step_index > 0)
      close_step(p, now_cycle);
    else
      memset(&p->current, 0, sizeof p->current); /* boot is not a step */
    p->step_index++;
    p->step_start_cycle = now_cycle;
  }
  track_frames(p, pc_before, pc_after, sp_after);
  if (step_entry) {
    p->step_depth = p->depth;
  } else if (p->step_depth && p->depth < p->step_depth) {
    p->step_depth = 0; /* the step function returned */
    p->work_end_cycle = now_cycle;
  }
}

void avrh_profile_clear_totals(avrh_profile_t *p) {
  memset(&p->totals, 0, sizeof p->totals);
  p->steps_left_out = 0;
  memset(p->word_cycles, 0, p->words * sizeof *p->word_cycles);
  memset(p->owner_cycles, 0, p->words * sizeof *p->owner_cycles);
}

uint64_t avrh_profile_owner_cycles(const avrh_profile_t *p, const avrh_func_t *f) {
  uint32_t w = f->addr / 2;
  return w < p->words ? p->owner_cycles[w] : 0;
}

uint64_t avrh_profile_self_cycles(const avrh_profile_t *p, const avrh_func_t *f) {
  uint64_t sum = 0;
  uint32_t end = (f->addr + (f->size ? f->size : 2)) / 2;
  for (uint32_t w = f->addr / 2; w < end && w < p->words; w++)
    sum += p->word_cycles[w];
  return sum;
}
