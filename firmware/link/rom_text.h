/* Text literals of the console and the status report kept in flash on the AVR: a string
 * literal is otherwise copied into SRAM at start-up (.data), and these are about 500 bytes. */
#ifndef EXO_ROM_TEXT_H
#define EXO_ROM_TEXT_H

#include "core/rom.h"

/* A string literal in ROM, usable where an expression is (ROM_STR is for file-scope tables). */
#define ROM_LIT(s) (__extension__({ static const ROM char rom_lit_[] = s; &rom_lit_[0]; }))

#endif /* EXO_ROM_TEXT_H */
