/*
 * libFuzzer target: the frame decoder takes any byte stream without crashing or reading out
 * of bounds; every frame it accepts re-encodes to a frame that decodes to the same content;
 * a REF payload it accepts is finite. Build and run: make fuzz.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "link/frame.h"
#include "link/messages.h"

static void check_roundtrip(const frame_decoder_t *d) {
  uint8_t wire[FRAME_MAX_WIRE];
  const uint16_t n = frame_encode(d->type, d->seq, d->payload, d->len, wire, sizeof wire);
  if (n != FRAME_WIRE_SIZE(d->len)) abort();
  frame_decoder_t again;
  frame_decoder_init(&again);
  int ok = 0;
  for (uint16_t i = 0; i < n; ++i) ok += frame_decoder_push(&again, wire[i]) == FRAME_OK;
  if (ok != 1 || again.type != d->type || again.seq != d->seq || again.len != d->len ||
      memcmp(again.payload, d->payload, d->len) != 0)
    abort();
  if (d->type == MSG_REF && d->len == MSG_REF_SIZE) {
    reference_knot_t k;
    if (msg_ref_unpack(d->payload, &k)) {
      const float *f = &k.t_s;
      for (int i = 0; i < 13; ++i)
        if (!(f[i] == f[i]) || f[i] - f[i] != 0.0f) abort(); /* NaN or inf got through */
    }
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  frame_decoder_t d;
  frame_decoder_init(&d);
  uint32_t results = 0;
  for (size_t i = 0; i < size; ++i) {
    const frame_result_t r = frame_decoder_push(&d, data[i]);
    if (r != FRAME_PENDING) ++results;
    if (r == FRAME_OK) check_roundtrip(&d);
  }
  const frame_counters_t *c = &d.count;
  if (c->ok + c->crc + c->length + c->truncated + c->stray > results + c->bad_byte) abort();
  /* the encoder side: the input as a payload, any type and sequence */
  if (size >= 3) {
    const uint8_t len = (uint8_t)((size - 3) > FRAME_MAX_PAYLOAD ? FRAME_MAX_PAYLOAD : size - 3);
    uint8_t wire[FRAME_MAX_WIRE];
    const uint16_t n = frame_encode(data[0], (uint16_t)(data[1] | (data[2] << 8)), data + 3, len, wire, sizeof wire);
    frame_decoder_init(&d);
    int ok = 0;
    for (uint16_t i = 0; i < n; ++i) {
      if (i > 0 && (wire[i] < 0x80 || wire[i] > 0xBF)) abort();
      ok += frame_decoder_push(&d, wire[i]) == FRAME_OK;
    }
    if (ok != 1 || d.len != len || memcmp(d.payload, data + 3, len) != 0) abort();
  }
  return 0;
}
