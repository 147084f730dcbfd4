/*
 * Self cycles by program counter inside one function of an AVR program (simavr): every
 * instruction executed while a call of the function is open (from the PC reaching its entry
 * until a RET leaves the stack pointer above its value there) adds its cycles to its own
 * address. Only a RET closes the call: an epilogue that writes SPH before SPL passes through a
 * stack pointer above the entry's for one instruction.
 *   pc_profile ELF ENTRY_ADDRESS [SKIP] > hist.txt
 * ENTRY_ADDRESS: the function's byte address, as avr-nm gives it; SKIP: the first calls left out
 * (a warm-up); out: lines "byte_address cycles", the last "calls N" (the calls counted).
 * tools/control/profile_report.py maps the addresses to functions (make control-profile).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

#define FLASH_WORDS (1u << 17) /* the ATmega2560's 256 KiB */
#define CYCLES_MAX 400000000ull /* 25 s of a 16 MHz part: the bench's program ends far earlier */

static uint64_t self_cycles[FLASH_WORDS];

#define OPCODE_RET 0x9508u

static uint16_t stack_pointer(const avr_t *avr) { return (uint16_t)(avr->data[R_SPL] | (avr->data[R_SPH] << 8)); }
static uint16_t opcode_at(const avr_t *avr, uint32_t pc) { return (uint16_t)(avr->flash[pc] | (avr->flash[pc + 1] << 8)); }

int main(int argc, char **argv) {
  if (argc != 3 && argc != 4) {
    fprintf(stderr, "usage: pc_profile ELF ENTRY_ADDRESS [SKIP]\n");
    return 2;
  }
  elf_firmware_t fw = {0};
  if (elf_read_firmware(argv[1], &fw) != 0) {
    fprintf(stderr, "pc_profile: cannot read %s\n", argv[1]);
    return 1;
  }
  const uint32_t entry = (uint32_t)strtoul(argv[2], NULL, 0); /* avr->pc counts bytes too */
  const unsigned long skip = argc == 4 ? strtoul(argv[3], NULL, 0) : 0;
  avr_t *avr = avr_make_mcu_by_name("atmega2560");
  if (!avr) return 1;
  avr_init(avr);
  avr_load_firmware(avr, &fw);
  avr->log = 0;
  unsigned long calls = 0; /* entered, the skipped ones included */
  int open = 0;
  uint16_t sp_at_entry = 0;
  while (avr->cycle < CYCLES_MAX) {
    const uint32_t pc = avr->pc;
    if (!open && pc == entry) {
      open = 1;
      sp_at_entry = stack_pointer(avr);
      ++calls;
    }
    const avr_cycle_count_t before = avr->cycle;
    const int state = avr_run(avr);
    if (open && calls > skip) self_cycles[(pc >> 1) % FLASH_WORDS] += avr->cycle - before;
    if (open && opcode_at(avr, pc) == OPCODE_RET && stack_pointer(avr) > sp_at_entry) open = 0; /* returned */
    if (state == cpu_Done || state == cpu_Crashed || avr->state == cpu_Sleeping) break;
  }
  for (uint32_t w = 0; w < FLASH_WORDS; ++w)
    if (self_cycles[w]) printf("%lx %llu\n", (unsigned long)w * 2u, (unsigned long long)self_cycles[w]);
  const unsigned long counted = calls > skip ? calls - skip : 0;
  printf("calls %lu\n", counted);
  return counted ? 0 : 1;
}
