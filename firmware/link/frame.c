#include "link/frame.h"

#include "link/crc16.h"

#define FRAME_DATA_MASK 0x3Fu
#define FRAME_DATA_TAG 0x80u /* 0x80..0xBF carry six bits */

/* Packs raw bytes six bits per wire byte, MSB first, zero-padded; returns the wire bytes
 * written. Three raw bytes make four wire bytes exactly, so every shift is a constant (a
 * variable shift is a loop on the AVR). */
static uint16_t pack6(const uint8_t *raw, uint16_t n, uint8_t *out) {
  uint8_t *const start = out;
  for (; n >= 3u; n = (uint16_t)(n - 3u), raw += 3) {
    *out++ = (uint8_t)(FRAME_DATA_TAG | (raw[0] >> 2));
    *out++ = (uint8_t)(FRAME_DATA_TAG | ((raw[0] << 4) & 0x30u) | (raw[1] >> 4));
    *out++ = (uint8_t)(FRAME_DATA_TAG | ((raw[1] << 2) & 0x3Cu) | (raw[2] >> 6));
    *out++ = (uint8_t)(FRAME_DATA_TAG | (raw[2] & FRAME_DATA_MASK));
  }
  if (n > 0u) {
    const uint8_t b1 = n > 1u ? raw[1] : 0u;
    *out++ = (uint8_t)(FRAME_DATA_TAG | (raw[0] >> 2));
    *out++ = (uint8_t)(FRAME_DATA_TAG | ((raw[0] << 4) & 0x30u) | (b1 >> 4));
    if (n > 1u) *out++ = (uint8_t)(FRAME_DATA_TAG | ((b1 << 2) & 0x3Cu));
  }
  return (uint16_t)(out - start);
}

uint16_t frame_encode(uint8_t type, uint16_t seq, const uint8_t *payload, uint8_t len, uint8_t *out,
                      uint16_t cap) {
  if (len > FRAME_MAX_PAYLOAD || cap < FRAME_WIRE_SIZE(len)) return 0;
  uint8_t raw[FRAME_MAX_PAYLOAD + FRAME_RAW_OVERHEAD];
  raw[0] = type;
  raw[1] = (uint8_t)(seq & 0xFFu);
  raw[2] = (uint8_t)(seq >> 8);
  raw[3] = len;
  for (uint8_t i = 0; i < len; ++i) raw[FRAME_HEADER_SIZE + i] = payload[i];
  const uint16_t body = (uint16_t)(FRAME_HEADER_SIZE + len);
  const uint16_t crc = crc16(raw, body);
  raw[body] = (uint8_t)(crc & 0xFFu);
  raw[body + 1u] = (uint8_t)(crc >> 8);
  out[0] = FRAME_SOF;
  return (uint16_t)(1u + pack6(raw, (uint16_t)(body + 2u), out + 1));
}

static __attribute__((noinline)) void count_up(uint16_t *c) {
  if (*c != 0xFFFFu) ++*c;
}

static void restart(frame_decoder_t *d, bool active) {
  d->active = active;
  d->nraw = 0;
  d->need = 0;
  d->acc = 0;
  d->nbits = 0;
}

void frame_decoder_init(frame_decoder_t *d) {
  restart(d, false);
  d->type = 0;
  d->seq = 0;
  d->len = 0;
  d->payload = d->raw + FRAME_HEADER_SIZE;
  d->count = (frame_counters_t){0, 0, 0, 0, 0, 0};
}

/* The rare paths out of line: with -mcall-prologues a function that needs many registers
 * pays a shared prologue on every call, and frame_decoder_push runs once per received byte. */
static __attribute__((noinline)) frame_result_t length_error(frame_decoder_t *d) {
  restart(d, false);
  count_up(&d->count.length);
  return FRAME_ERR_LENGTH;
}

/* The whole frame is in: checks padding and CRC, publishes type/seq/len. */
static __attribute__((noinline)) frame_result_t complete(frame_decoder_t *d) {
  const uint8_t body = (uint8_t)(d->need - 2u);
  const uint16_t got = (uint16_t)(d->raw[body] | ((uint16_t)d->raw[body + 1u] << 8));
  const bool padding_clear = d->acc == 0u; /* the encoder pads with zeros: catch flips there too */
  restart(d, false);
  if (!padding_clear || crc16(d->raw, body) != got) {
    count_up(&d->count.crc);
    return FRAME_ERR_CRC;
  }
  d->type = d->raw[0];
  d->seq = (uint16_t)(d->raw[1] | ((uint16_t)d->raw[2] << 8));
  d->len = d->raw[3];
  count_up(&d->count.ok);
  return FRAME_OK;
}

/* Called when a raw byte is complete; returns the frame's outcome once it is whole. */
static inline frame_result_t raw_byte(frame_decoder_t *d, uint8_t b) {
  d->raw[d->nraw++] = b;
  if (d->nraw == FRAME_HEADER_SIZE) {
    if (d->raw[3] > FRAME_MAX_PAYLOAD) return length_error(d);
    d->need = (uint8_t)(FRAME_RAW_OVERHEAD + d->raw[3]);
  }
  if (d->need == 0u || d->nraw < d->need) return FRAME_PENDING;
  return complete(d);
}

/* A start byte or a byte 0xC1..0xFF: ends the frame in progress. */
static __attribute__((noinline)) frame_result_t control_byte(frame_decoder_t *d, uint8_t byte) {
  const bool was_active = d->active;
  if (byte == FRAME_SOF) {
    restart(d, true);
    if (!was_active) return FRAME_PENDING;
    count_up(&d->count.truncated);
    return FRAME_ERR_TRUNCATED;
  }
  restart(d, false);
  count_up(&d->count.bad_byte);
  return was_active ? FRAME_ERR_BYTE : FRAME_PENDING;
}

static __attribute__((noinline)) frame_result_t stray(frame_decoder_t *d) {
  count_up(&d->count.stray);
  return FRAME_ERR_STRAY;
}

/* Four data bytes 0x80..0xBF in a row. */
static inline bool data_group(const uint8_t *w) {
  return ((w[0] & 0xC0u) == FRAME_DATA_TAG) && ((w[1] & 0xC0u) == FRAME_DATA_TAG) &&
         ((w[2] & 0xC0u) == FRAME_DATA_TAG) && ((w[3] & 0xC0u) == FRAME_DATA_TAG);
}

/* Four wire bytes at a time: on a group boundary, with at least one raw byte left after the
 * group before the length byte (header not yet in) or the frame's end (so the group neither
 * completes the header nor the frame), the three raw bytes are only stored. */
static uint16_t feed_groups(frame_decoder_t *d, const uint8_t *w, uint16_t n) {
  uint16_t used = 0;
  uint8_t nraw = d->nraw;
  /* before the header is in, the group may not reach its length byte */
  const uint8_t need = d->need ? d->need : FRAME_HEADER_SIZE;
  if (!d->active || d->nbits != 0u) return 0;
  while ((uint16_t)(n - used) >= 4u && (uint8_t)(nraw + 3u) < need && data_group(w)) {
    d->raw[nraw] = (uint8_t)((w[0] << 2) | ((w[1] & FRAME_DATA_MASK) >> 4));
    d->raw[nraw + 1u] = (uint8_t)((w[1] << 4) | ((w[2] & FRAME_DATA_MASK) >> 2));
    d->raw[nraw + 2u] = (uint8_t)((w[2] << 6) | (w[3] & FRAME_DATA_MASK));
    nraw = (uint8_t)(nraw + 3u);
    w += 4;
    used = (uint16_t)(used + 4u);
  }
  d->nraw = nraw;
  return used;
}

uint16_t frame_decoder_feed(frame_decoder_t *d, const uint8_t *data, uint16_t n,
                            frame_result_t *result) {
  uint16_t i = 0;
  *result = FRAME_PENDING;
  while (i < n && frame_byte(data[i])) {
    i = (uint16_t)(i + feed_groups(d, data + i, (uint16_t)(n - i)));
    if (i == n || !frame_byte(data[i])) break;
    const frame_result_t r = frame_decoder_push(d, data[i++]);
    if (r != FRAME_PENDING) {
      *result = r;
      break;
    }
  }
  return i;
}

frame_result_t frame_decoder_push(frame_decoder_t *d, uint8_t byte) {
  if (!frame_byte(byte)) return FRAME_PENDING;
  if (byte > (FRAME_DATA_TAG | FRAME_DATA_MASK)) return control_byte(d, byte);
  if (!d->active) return stray(d);
  /* nbits is what the previous wire bytes left over: 0, 6, 4 or 2 bits (four wire bytes carry
   * three raw bytes), so each case has constant shifts */
  const uint8_t s = (uint8_t)(byte & FRAME_DATA_MASK);
  uint8_t b;
  switch (d->nbits) {
    case 0u:
      d->acc = s;
      d->nbits = 6u;
      return FRAME_PENDING;
    case 6u:
      b = (uint8_t)((d->acc << 2) | (s >> 4));
      d->acc = (uint8_t)(s & 0x0Fu);
      d->nbits = 4u;
      break;
    case 4u:
      b = (uint8_t)((d->acc << 4) | (s >> 2));
      d->acc = (uint8_t)(s & 0x03u);
      d->nbits = 2u;
      break;
    default: /* 2 */
      b = (uint8_t)((d->acc << 6) | s);
      d->acc = 0u;
      d->nbits = 0u;
      break;
  }
  return raw_byte(d, b);
}
