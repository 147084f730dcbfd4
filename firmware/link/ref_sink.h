/*
 * Where the link puts the reference knots it receives: the application's reference buffer
 * (core/refbuf), seen through the four calls the link needs.
 */
#ifndef EXO_REF_SINK_H
#define EXO_REF_SINK_H

#include <stdbool.h>
#include <stdint.h>

#include "control/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

bool link_ref_push(const reference_knot_t *k); /* false when full */
uint16_t link_ref_free(void);
uint16_t link_ref_capacity(void);
void link_ref_clear(void);
/* Control ticks that found the buffer empty while running (the application counts them). */
uint16_t link_ref_underruns(void);

#ifdef __cplusplus
}
#endif

#endif /* EXO_REF_SINK_H */
