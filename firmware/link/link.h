/*
 * The serial link as the main loop sees it: called once per tick, never blocks. It reads the
 * UART, runs console commands and real-time bytes, accepts reference frames into the
 * reference buffer and sends telemetry. Implemented in firmware/link/ (see docs/protocol.md).
 */
#ifndef EXO_LINK_H
#define EXO_LINK_H

#ifdef __cplusplus
extern "C" {
#endif

void link_init(void);
void link_poll(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_LINK_H */
