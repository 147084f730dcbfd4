#include "link/messages.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* Little-endian helpers: byte order fixed on the wire whatever the target's. */
static uint8_t *put_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
  return p + 2;
}

static uint8_t *put_u32(uint8_t *p, uint32_t v) {
  p = put_u16(p, (uint16_t)(v & 0xFFFFu));
  return put_u16(p, (uint16_t)(v >> 16));
}

static uint8_t *put_f32(uint8_t *p, float f) {
  uint32_t v;
  memcpy(&v, &f, sizeof v);
  return put_u32(p, v);
}

/* On a little-endian target (the AVR, x86) the wire order is the memory order: one copy. */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define WIRE_IS_MEMORY_ORDER 1
#else
#define WIRE_IS_MEMORY_ORDER 0
#endif

static uint8_t *put_f32s(uint8_t *p, const float *f, uint8_t n) {
  if (WIRE_IS_MEMORY_ORDER) {
    memcpy(p, f, 4u * n);
    return p + 4u * n;
  }
  for (uint8_t i = 0; i < n; ++i) p = put_f32(p, f[i]);
  return p;
}

static const uint8_t *get_u16(const uint8_t *p, uint16_t *v) {
  *v = (uint16_t)(p[0] | ((uint16_t)p[1] << 8));
  return p + 2;
}

static const uint8_t *get_u32(const uint8_t *p, uint32_t *v) {
  uint16_t lo, hi;
  p = get_u16(p, &lo);
  p = get_u16(p, &hi);
  *v = (uint32_t)lo | ((uint32_t)hi << 16);
  return p;
}

static const uint8_t *get_f32s(const uint8_t *p, float *f, uint8_t n) {
  if (WIRE_IS_MEMORY_ORDER) {
    memcpy(f, p, 4u * n);
    return p + 4u * n;
  }
  for (uint8_t i = 0; i < n; ++i) {
    uint32_t v;
    p = get_u32(p, &v);
    memcpy(&f[i], &v, sizeof v);
  }
  return p;
}

static const uint8_t *get_u16s(const uint8_t *p, uint16_t *v, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i) p = get_u16(p, &v[i]);
  return p;
}

void msg_ref_pack(const reference_knot_t *k, uint8_t out[MSG_REF_SIZE]) {
  uint8_t *p = put_f32(out, k->t_s);
  p = put_f32s(p, k->q_d, 3);
  p = put_f32s(p, k->qd_d, 3);
  p = put_f32s(p, k->qdd_d, 3);
  put_f32s(p, k->tau_ff, 3);
}

/* A little-endian IEEE-754 single is NaN or infinite when its eight exponent bits (bits 30..23:
 * the low seven of byte 3 and the top one of byte 2) are all set: checked on the wire bytes,
 * without a soft-float call per number. */
static bool wire_f32_finite(const uint8_t *p) { return (p[3] & 0x7Fu) != 0x7Fu || !(p[2] & 0x80u); }

/* The knot is thirteen floats in the wire's order (t, q_d, qd_d, qdd_d, tau_ff): on a
 * little-endian target the payload is its memory image, one copy (about 400 cycles a frame
 * less on the AVR than a copy through a float array). */
_Static_assert(sizeof(reference_knot_t) == MSG_REF_SIZE && offsetof(reference_knot_t, q_d) == 4u &&
                   offsetof(reference_knot_t, qd_d) == 16u && offsetof(reference_knot_t, qdd_d) == 28u &&
                   offsetof(reference_knot_t, tau_ff) == 40u,
               "reference_knot_t must match the REF payload's layout");

bool msg_ref_unpack(const uint8_t in[MSG_REF_SIZE], reference_knot_t *k) {
  for (uint8_t i = 0; i < 13u; ++i) {
    if (!wire_f32_finite(in + 4u * i)) return false;
  }
  if (WIRE_IS_MEMORY_ORDER) {
    memcpy(k, in, MSG_REF_SIZE);
    return true;
  }
  float f[13];
  get_f32s(in, f, 13);
  k->t_s = f[0];
  for (uint8_t j = 0; j < 3u; ++j) {
    k->q_d[j] = f[1 + j];
    k->qd_d[j] = f[4 + j];
    k->qdd_d[j] = f[7 + j];
    k->tau_ff[j] = f[10 + j];
  }
  return true;
}

void msg_telemetry_pack(const msg_telemetry_t *t, uint8_t out[MSG_TELEMETRY_SIZE]) {
  uint8_t *p = put_u32(out, t->t_us);
  *p++ = t->state;
  *p++ = t->fault;
  p = put_f32s(p, t->q, 3);
  p = put_f32s(p, t->q_d, 3);
  p = put_f32s(p, t->p_pa, 3);
  for (uint8_t i = 0; i < 6u; ++i) p = put_u16(p, t->duty[i]);
  p = put_u16(p, t->loop_us);
  p = put_u16(p, t->ref_free);
  put_u16(p, t->ref_gaps);
}

void msg_telemetry_unpack(const uint8_t in[MSG_TELEMETRY_SIZE], msg_telemetry_t *t) {
  const uint8_t *p = get_u32(in, &t->t_us);
  t->state = *p++;
  t->fault = *p++;
  p = get_f32s(p, t->q, 3);
  p = get_f32s(p, t->q_d, 3);
  p = get_f32s(p, t->p_pa, 3);
  p = get_u16s(p, t->duty, 6);
  p = get_u16(p, &t->loop_us);
  p = get_u16(p, &t->ref_free);
  get_u16(p, &t->ref_gaps);
}

void msg_flow_pack(const msg_flow_t *f, uint8_t out[MSG_FLOW_SIZE]) {
  uint8_t *p = put_u16(out, f->free_slots);
  p = put_u16(p, f->next_seq);
  p = put_u16(p, f->gaps);
  p = put_u16(p, f->duplicates);
  p = put_u16(p, f->overflows);
  p = put_u16(p, f->frame_errors);
  put_u16(p, f->underruns);
}

void msg_flow_unpack(const uint8_t in[MSG_FLOW_SIZE], msg_flow_t *f) {
  uint16_t v[7];
  get_u16s(in, v, 7);
  f->free_slots = v[0];
  f->next_seq = v[1];
  f->gaps = v[2];
  f->duplicates = v[3];
  f->overflows = v[4];
  f->frame_errors = v[5];
  f->underruns = v[6];
}
