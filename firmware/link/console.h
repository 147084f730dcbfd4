/*
 * The human console (docs/protocol.md, section 1): line assembly with a bounded buffer,
 * the `$` commands, and the long replies ($$, $save) that run as jobs over several ticks.
 * Real-time bytes (! ~ ?) are handled by the caller (link.c) before a byte reaches here.
 */
#ifndef EXO_CONSOLE_H
#define EXO_CONSOLE_H

#include <stdbool.h>
#include <stdint.h>

#include "link/rom_text.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CONSOLE_LINE_MAX 80u   /* characters of a command line */
#define CONSOLE_FIFO_SIZE 128u /* console bytes received but not yet processed */
#define CONSOLE_REPLY_MAX 160u /* longest line the console writes */

typedef enum {
  ERR_UNKNOWN_COMMAND = 1,
  ERR_BAD_NUMBER = 2,
  ERR_UNKNOWN_SETTING = 3,
  ERR_OUT_OF_RANGE = 4,
  ERR_LINE_TOO_LONG = 5,
  ERR_REFUSED = 6,
  ERR_BUSY = 7,
  ERR_EEPROM = 8,
  ERR_INVALID = 9,
} console_error_t;

void console_init(void);
/* Takes one console byte (0x00..0x7F, not a real-time byte). False when the FIFO is full:
 * the caller keeps the byte and offers it again next tick. */
bool console_accept(uint8_t byte);
/* Runs the pending job or the complete lines, as far as the output queue has room. */
void console_poll(void);
/* Queues "[MSG:text]" now if there is room (unasked messages; dropped when the queue is full). */
void console_message(const ROM char *text);
/* One line of text as it is (the banner), when the output queue has room for it. */
void console_line(const ROM char *text);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CONSOLE_H */
