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
/* Optional, before link_poll in the same tick (the loop calls it while the sensor bus runs):
 * decodes the frame bytes waiting at the head of the UART buffer, up to one whole reference
 * frame, which link_poll then applies in its place. Nothing the application sees changes here,
 * so link_poll behaves exactly as without it. */
void link_prefetch(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_LINK_H */
