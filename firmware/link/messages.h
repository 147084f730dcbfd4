/*
 * Payloads of the link's frames (docs/protocol.md, "Types"): packing to and from the
 * little-endian wire layout. Pure C, no hardware, usable from C++ (the simulator's streamer).
 */
#ifndef EXO_MESSAGES_H
#define EXO_MESSAGES_H

#include <stdbool.h>
#include <stdint.h>

#include "control/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LINK_PROTOCOL_VERSION 1

enum {
  MSG_REF = 0x01,       /* host -> device: one reference knot */
  MSG_REF_RESET = 0x02, /* host -> device: empty the reference buffer, sequence restarts at 0 */
  MSG_TELEMETRY = 0x11, /* device -> host */
  MSG_FLOW = 0x12,      /* device -> host: reference buffer state */
};

#define MSG_REF_SIZE 52u
#define MSG_TELEMETRY_SIZE 60u
#define MSG_FLOW_SIZE 14u

typedef struct {
  uint32_t t_us;
  uint8_t state;
  uint8_t fault;
  float q[3];
  float q_d[3];
  float p_pa[3];
  uint16_t duty[6];
  uint16_t loop_us;
  uint16_t ref_free;
  uint16_t ref_gaps;
} msg_telemetry_t;

typedef struct {
  uint16_t free_slots;
  uint16_t next_seq;
  uint16_t gaps;
  uint16_t duplicates;
  uint16_t overflows;
  uint16_t frame_errors;
  uint16_t underruns;
} msg_flow_t;

void msg_ref_pack(const reference_knot_t *k, uint8_t out[MSG_REF_SIZE]);
/* False (and *k untouched) when a field is not finite. */
bool msg_ref_unpack(const uint8_t in[MSG_REF_SIZE], reference_knot_t *k);

void msg_telemetry_pack(const msg_telemetry_t *t, uint8_t out[MSG_TELEMETRY_SIZE]);
void msg_telemetry_unpack(const uint8_t in[MSG_TELEMETRY_SIZE], msg_telemetry_t *t);

void msg_flow_pack(const msg_flow_t *f, uint8_t out[MSG_FLOW_SIZE]);
void msg_flow_unpack(const uint8_t in[MSG_FLOW_SIZE], msg_flow_t *f);

#ifdef __cplusplus
}
#endif

#endif /* EXO_MESSAGES_H */
