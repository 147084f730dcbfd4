/*
 * Constant tables and texts in program memory on the AVR (8 KiB of SRAM would otherwise hold
 * every string: avr-gcc copies .rodata to RAM). avr-gcc's named address space __flash is part of
 * the compiler's GNU C, not of an AVR header, so the portable core may use it; elsewhere
 * LINK_ROM is empty and a ROM pointer is a plain const pointer.
 */
#ifndef EXO_LINK_ROM_H
#define EXO_LINK_ROM_H

#if defined(__AVR__) && defined(__FLASH)
#define LINK_ROM __flash
#else
#define LINK_ROM
#endif

typedef const LINK_ROM char rom_char_t;

#endif /* EXO_LINK_ROM_H */
