/*
 * Console output queue: text waits here until the UART's TX ring takes it, so a long reply is
 * sent over several ticks instead of blocking or overflowing. All-or-nothing writes: a line is
 * queued whole or not at all (callers check out_room() first).
 */
#ifndef EXO_LINK_OUT_H
#define EXO_LINK_OUT_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define OUT_RING_SIZE 256u

void out_init(void);
uint16_t out_room(void);
bool out_write(const char *s, uint16_t n);
/* Hands what the UART's TX ring can take to it. */
void out_flush(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_LINK_OUT_H */
