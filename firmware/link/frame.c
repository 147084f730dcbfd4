#include "link/frame.h"

#include "link/crc16.h"

#define FRAME_DATA_MASK 0x3Fu
#define FRAME_DATA_TAG 0x80u /* 0x80..0xBF carry six bits */

/* Packs raw bytes six bits per wire byte, MSB first; returns the wire bytes written. */
static uint16_t pack6(const uint8_t *raw, uint16_t n, uint8_t *out) {
  uint16_t w = 0;
  uint16_t acc = 0; /* at most 13 live bits: fits 16-bit int arithmetic on the AVR */
  uint8_t nbits = 0;
  for (uint16_t i = 0; i < n; ++i) {
    acc = (uint16_t)((acc << 8) | raw[i]);
    nbits = (uint8_t)(nbits + 8u);
    while (nbits >= 6u) {
      nbits = (uint8_t)(nbits - 6u);
      out[w++] = (uint8_t)(FRAME_DATA_TAG | ((acc >> nbits) & FRAME_DATA_MASK));
    }
    acc &= (uint16_t)((1u << nbits) - 1u);
  }
  if (nbits > 0u) out[w++] = (uint8_t)(FRAME_DATA_TAG | ((acc << (6u - nbits)) & FRAME_DATA_MASK));
  return w;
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

/* Called when a raw byte is complete; returns the frame's outcome once it is whole. */
static frame_result_t raw_byte(frame_decoder_t *d, uint8_t b) {
  d->raw[d->nraw++] = b;
  if (d->nraw == FRAME_HEADER_SIZE) {
    if (d->raw[3] > FRAME_MAX_PAYLOAD) {
      restart(d, false);
      d->count.length++;
      return FRAME_ERR_LENGTH;
    }
    d->need = (uint8_t)(FRAME_RAW_OVERHEAD + d->raw[3]);
  }
  if (d->need == 0u || d->nraw < d->need) return FRAME_PENDING;
  const uint8_t body = (uint8_t)(d->need - 2u);
  const uint16_t got = (uint16_t)(d->raw[body] | ((uint16_t)d->raw[body + 1u] << 8));
  const bool padding_clear = d->acc == 0u; /* the encoder pads with zeros: catch flips there too */
  restart(d, false);
  if (!padding_clear || crc16(d->raw, body) != got) {
    d->count.crc++;
    return FRAME_ERR_CRC;
  }
  d->type = d->raw[0];
  d->seq = (uint16_t)(d->raw[1] | ((uint16_t)d->raw[2] << 8));
  d->len = d->raw[3];
  d->count.ok++;
  return FRAME_OK;
}

frame_result_t frame_decoder_push(frame_decoder_t *d, uint8_t byte) {
  if (!frame_byte(byte)) return FRAME_PENDING;
  if (byte == FRAME_SOF) {
    const bool was_active = d->active;
    restart(d, true);
    if (was_active) {
      d->count.truncated++;
      return FRAME_ERR_TRUNCATED;
    }
    return FRAME_PENDING;
  }
  if (byte > (FRAME_DATA_TAG | FRAME_DATA_MASK)) {
    const bool was_active = d->active;
    restart(d, false);
    d->count.bad_byte++;
    return was_active ? FRAME_ERR_BYTE : FRAME_PENDING;
  }
  if (!d->active) {
    d->count.stray++;
    return FRAME_ERR_STRAY;
  }
  d->acc = (uint16_t)((d->acc << 6) | (byte & FRAME_DATA_MASK)); /* at most 12 live bits */
  d->nbits = (uint8_t)(d->nbits + 6u);
  if (d->nbits < 8u) return FRAME_PENDING;
  d->nbits = (uint8_t)(d->nbits - 8u);
  const uint8_t b = (uint8_t)(d->acc >> d->nbits);
  d->acc = (uint16_t)(d->acc & ((1u << d->nbits) - 1u));
  return raw_byte(d, b);
}
