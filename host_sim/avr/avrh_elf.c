/* libelf reader for the firmware symbols and section sizes (see avrh_elf.h). */
#include "avrh_elf.h"

#include "avrh_err.h"

#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define AVR_DATA_SPACE 0x800000u /* avr-ld places SRAM addresses at 0x800000 + address */

static int by_addr(const void *a, const void *b) {
  const avrh_func_t *fa = a, *fb = b;
  return (fa->addr > fb->addr) - (fa->addr < fb->addr);
}

static void add_section_size(const char *name, const GElf_Shdr *sh, avrh_elf_t *out) {
  bool is_data = strcmp(name, ".data") == 0;
  bool is_ram = is_data || strcmp(name, ".bss") == 0 || strcmp(name, ".noinit") == 0;
  if (strcmp(name, ".text") == 0 || is_data)
    out->flash_bytes += (uint32_t)sh->sh_size;
  if (is_ram) {
    out->static_ram_bytes += (uint32_t)sh->sh_size;
    uint32_t end = (uint32_t)(sh->sh_addr + sh->sh_size - AVR_DATA_SPACE);
    if (end > out->ram_static_end)
      out->ram_static_end = (uint16_t)end;
  }
}

static bool read_functions(Elf *e, Elf_Scn *scn, const GElf_Shdr *sh, avrh_elf_t *out) {
  Elf_Data *data = elf_getdata(scn, NULL);
  size_t n = sh->sh_entsize ? sh->sh_size / sh->sh_entsize : 0;
  out->funcs = calloc(n ? n : 1, sizeof *out->funcs);
  if (!data || !out->funcs)
    return false;
  for (size_t i = 0; i < n; i++) {
    GElf_Sym sym;
    if (!gelf_getsym(data, (int)i, &sym) || GELF_ST_TYPE(sym.st_info) != STT_FUNC)
      continue;
    const char *name = elf_strptr(e, sh->sh_link, sym.st_name);
    if (!name || sym.st_value >= AVR_DATA_SPACE)
      continue;
    avrh_func_t *f = &out->funcs[out->func_count++];
    snprintf(f->name, sizeof f->name, "%s", name);
    f->addr = (uint32_t)sym.st_value;
    f->size = (uint32_t)sym.st_size;
  }
  qsort(out->funcs, out->func_count, sizeof *out->funcs, by_addr);
  return true;
}

bool avrh_elf_load(const char *path, avrh_elf_t *out, char *err, unsigned errlen) {
  memset(out, 0, sizeof *out);
  if (elf_version(EV_CURRENT) == EV_NONE)
    return avrh_fail(err, errlen, "libelf: %s", elf_errmsg(-1));
  int fd = open(path, O_RDONLY);
  if (fd < 0)
    return avrh_fail(err, errlen, "cannot open %s", path);
  Elf *e = elf_begin(fd, ELF_C_READ, NULL);
  size_t shstrndx = 0;
  bool ok = e && elf_kind(e) == ELF_K_ELF && elf_getshdrstrndx(e, &shstrndx) == 0;
  bool have_symtab = false;
  for (Elf_Scn *scn = NULL; ok && (scn = elf_nextscn(e, scn)) != NULL;) {
    GElf_Shdr sh;
    if (!gelf_getshdr(scn, &sh))
      continue;
    const char *name = elf_strptr(e, shstrndx, sh.sh_name);
    if (name)
      add_section_size(name, &sh, out);
    if (sh.sh_type == SHT_SYMTAB && !have_symtab)
      ok = have_symtab = read_functions(e, scn, &sh, out);
  }
  if (e)
    elf_end(e);
  close(fd);
  if (!ok || !have_symtab) {
    avrh_elf_free(out);
    return avrh_fail(err, errlen, "%s: not an AVR ELF with a symbol table", path);
  }
  return true;
}

void avrh_elf_free(avrh_elf_t *elf) {
  free(elf->funcs);
  elf->funcs = NULL;
  elf->func_count = 0;
}

const avrh_func_t *avrh_elf_find(const avrh_elf_t *elf, const char *name) {
  for (uint32_t i = 0; i < elf->func_count; i++)
    if (strcmp(elf->funcs[i].name, name) == 0)
      return &elf->funcs[i];
  return NULL;
}
