/*
 * What the harness needs from the firmware ELF besides the image simavr loads: the function
 * symbols (for PC-range profiling), the end of static RAM (for stack painting) and the section
 * sizes (static RAM, flash). Read with libelf; the ELF is never modified.
 */
#ifndef AVRH_ELF_H
#define AVRH_ELF_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AVRH_NAME_MAX 48

typedef struct {
  char name[AVRH_NAME_MAX];
  uint32_t addr; /* byte address in flash */
  uint32_t size; /* bytes, 0 when the symbol has no size */
} avrh_func_t;

typedef struct {
  avrh_func_t *funcs; /* sorted by addr */
  uint32_t func_count;
  uint32_t flash_bytes;      /* .text + .data initialisers (what avrdude writes) */
  uint32_t static_ram_bytes; /* .data + .bss + .noinit */
  uint16_t ram_static_end;   /* first SRAM address above .data/.bss/.noinit */
} avrh_elf_t;

/* false with a message in err (never NULL-terminated beyond errlen) on failure. */
bool avrh_elf_load(const char *path, avrh_elf_t *out, char *err, unsigned errlen);
void avrh_elf_free(avrh_elf_t *elf);
/* The function with this exact name, or NULL. */
const avrh_func_t *avrh_elf_find(const avrh_elf_t *elf, const char *name);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_ELF_H */
