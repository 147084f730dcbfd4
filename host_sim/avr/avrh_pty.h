/*
 * USART0 on a pseudo-terminal, for pc_bridge or a terminal program (`--pty-link`): the
 * harness creates the pty, prints its path, and moves bytes both ways without blocking.
 * Simulated time is paced to the wall clock while a pty is attached, so a person at the
 * console sees the firmware at its real speed (simavr alone runs faster while it sleeps).
 */
#ifndef AVRH_PTY_H
#define AVRH_PTY_H

#include <stdbool.h>
#include <stdint.h>

#include "avrh_uart.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  int fd;               /* master side, -1 when closed */
  char path[64];        /* slave side, for the other program */
  double wall_start_s;  /* wall clock at the first pump */
  double sim_start_s;
} avrh_pty_t;

bool avrh_pty_open(avrh_pty_t *p, char *err, unsigned errlen);
void avrh_pty_close(avrh_pty_t *p);
/* Moves waiting bytes pty <-> UART queues; then sleeps until the wall clock has caught up
 * with sim_time_s (measured from the first call). */
void avrh_pty_pump(avrh_pty_t *p, avrh_uart_t *u, double sim_time_s);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_PTY_H */
