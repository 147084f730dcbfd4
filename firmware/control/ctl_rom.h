/*
 * Where the control tables live. On the AVR they must be in flash (20 KB would not fit the
 * 8 KB of SRAM): the gnu11 named address space __flash does that without an AVR header.
 * Their entries are constant expressions in double (__builtin_sin, ...) that GCC folds (in
 * avr-gcc 5.4 double is 32-bit: the image's entries differ from the host's in the last bits);
 * a compiler that cannot (clang) fills them once at run time instead (host builds only).
 */
#ifndef EXO_CTL_ROM_H
#define EXO_CTL_ROM_H

#if defined(__AVR__)
#if !defined(__FLASH) || defined(__STRICT_ANSI__)
#error "firmware/control needs avr-gcc with -std=gnu11 (the __flash address space) on the AVR"
#endif
#define CTL_ROM __flash
#else
#define CTL_ROM
#endif

#if defined(__GNUC__) && !defined(__clang__)
#define CTL_TABLES_FOLDED 1
#else
#define CTL_TABLES_FOLDED 0
#endif

#endif /* EXO_CTL_ROM_H */
