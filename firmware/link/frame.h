/*
 * Binary frames of the serial link (docs/protocol.md, section 2): encoder and incremental
 * decoder. Pure C, no hardware, usable from C++ (the simulator's reference streamer).
 *
 * Wire: a start byte 0xC0, then the raw frame  type | seq u16 LE | len | payload | CRC-16 LE
 * packed six bits per byte as 0x80 | bits, most significant bit first. Every frame byte has bit 7
 * set, every console byte has it clear, so a receiver sorts bytes without state.
 */
#ifndef EXO_FRAME_H
#define EXO_FRAME_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FRAME_SOF 0xC0u
#define FRAME_MAX_PAYLOAD 64u
#define FRAME_HEADER_SIZE 4u /* type, seq (2), len */
#define FRAME_RAW_OVERHEAD 6u /* header + CRC */
/* Wire bytes of a frame with `len` payload bytes: the start byte + ceil(8 raw / 6). */
#define FRAME_WIRE_SIZE(len) (1u + (8u * ((len) + FRAME_RAW_OVERHEAD) + 5u) / 6u)
#define FRAME_MAX_WIRE FRAME_WIRE_SIZE(FRAME_MAX_PAYLOAD)

/* True for bytes that belong to frames (bit 7 set); the others are console text. */
static inline bool frame_byte(uint8_t b) { return (b & 0x80u) != 0u; }

/* Encodes one frame into out (cap bytes). Returns the number of wire bytes, 0 when len exceeds
 * FRAME_MAX_PAYLOAD or the frame does not fit in cap. */
uint16_t frame_encode(uint8_t type, uint16_t seq, const uint8_t *payload, uint8_t len, uint8_t *out,
                      uint16_t cap);

typedef enum {
  FRAME_PENDING = 0,   /* nothing complete yet */
  FRAME_OK,            /* a frame is ready: frame_decoder_t.type/seq/len/payload */
  FRAME_ERR_CRC,       /* a complete frame with a CRC mismatch, dropped */
  FRAME_ERR_LENGTH,    /* the length byte exceeds FRAME_MAX_PAYLOAD, dropped */
  FRAME_ERR_TRUNCATED, /* a start byte arrived in the middle of a frame: the old one dropped */
  FRAME_ERR_STRAY,     /* a data byte outside any frame, dropped */
  FRAME_ERR_BYTE,      /* a byte 0xC1..0xFF (never sent): the frame in progress dropped */
} frame_result_t;

/* Saturating at 65535 (a link with that many errors needs a human, not an exact count). */
typedef struct {
  uint16_t ok, crc, length, truncated, stray, bad_byte;
} frame_counters_t;

typedef struct {
  uint8_t raw[FRAME_MAX_PAYLOAD + FRAME_RAW_OVERHEAD];
  uint8_t nraw;   /* raw bytes assembled so far */
  uint8_t need;   /* raw bytes of the frame in progress, 0 until its header is in */
  uint16_t acc;   /* bits not yet assembled into a byte (low nbits bits) */
  uint8_t nbits;
  bool active;    /* inside a frame */
  /* The last frame decoded (valid after FRAME_OK until the next push). */
  uint8_t type;
  uint16_t seq;
  uint8_t len;
  const uint8_t *payload;
  frame_counters_t count;
} frame_decoder_t;

void frame_decoder_init(frame_decoder_t *d);
/* Feeds one byte. Bytes 0x00..0x7F are console text: ignored here, FRAME_PENDING. */
frame_result_t frame_decoder_push(frame_decoder_t *d, uint8_t byte);
/* Feeds the frame bytes (bit 7 set) at the start of data[0..n): stops after the byte that
 * gives an outcome other than FRAME_PENDING (stored in *result), at the first console byte, or
 * at the end. Returns how many bytes it took. The same outcomes as pushing them one by one. */
uint16_t frame_decoder_feed(frame_decoder_t *d, const uint8_t *data, uint16_t n,
                            frame_result_t *result);

#ifdef __cplusplus
}
#endif

#endif /* EXO_FRAME_H */
