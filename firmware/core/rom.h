/*
 * Constant tables and strings that the AVR keeps in flash instead of copying them into its
 * 8 KiB of SRAM at start-up. avr-gcc's named address space __flash makes every read an LPM, so
 * code reads ROM data like any other const data; elsewhere ROM is plain const memory.
 * A pointer to ROM data is its own type on the AVR: declare it `const ROM T *`.
 */
#ifndef EXO_ROM_H
#define EXO_ROM_H

#if defined(__AVR__) && defined(__FLASH)
#define ROM __flash
#else
#define ROM
#endif

/* A string literal in ROM, usable in initialisers of ROM tables. */
#define ROM_STR(s) ((const ROM char[]){s})

#endif /* EXO_ROM_H */
