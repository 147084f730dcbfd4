/*
 * The serial link, once per control tick (docs/protocol.md): sorts the received bytes (bit 7
 * set: frames, else console), acts on real-time bytes at once, takes reference knots with
 * sequence checks, and sends FLOW and TELEMETRY frames when the UART has room for them whole.
 * Nothing here waits: what does not fit now is done next tick.
 */
#include "link/link.h"

#include <string.h>

#include "core/app.h"
#include "hal/hal.h"
#include "link/console.h"
#include "link/frame.h"
#include "link/link_info.h"
#include "link/messages.h"
#include "link/out.h"
#include "link/ref_sink.h"
#include "link/settings_store.h"
#include "link/text.h"

#define LINK_RX_PER_POLL 256u   /* bytes read per tick at most: bounds the tick's work */
/* Reference frames decoded per tick at most (the prefetched one included): twice what the loop
 * consumes, so the buffer refills after a burst, yet a tick never decodes a whole ring. The rest
 * waits in the UART's buffer for the next tick. */
#define LINK_FRAMES_PER_TICK 2u
/* Reads of the UART's buffer per call: its contiguous run, then the wrapped rest. Each read
 * takes what is there at that moment: the tick never waits on bytes still on the wire (at
 * 500000 baud one arrives every 320 cycles, as fast as the decoder takes them). */
#define LINK_RX_READS 2u
/* FLOW at most every 3 ticks, unless answering REF_RESET: while streaming it changes every tick,
 * and each costs about 3,500 cycles on the AVR with its interrupts (every 2 ticks: 29.8 % idle at
 * 200 Hz, every 3: 30.6 %, make hil-avr) */
#define LINK_FLOW_MIN_TICKS 3u
#define STATUS_ROOM 176u

static struct {
  frame_decoder_t rx;
  bool status_due;       /* '?' waiting for room in the output queue */
  /* references */
  uint16_t next_seq;
  uint16_t gaps, duplicates, overflows, rejected;
  msg_flow_t flow_sent;
  bool flow_due;
  uint16_t ticks_since_flow;
  /* telemetry */
  uint16_t tick;
  uint16_t seq_telemetry, seq_flow;
  /* link_prefetch */
  bool frame_waiting;  /* lk.rx holds a whole frame link_poll has not acted on yet */
  uint16_t prefetched; /* bytes taken this tick before link_poll */
} lk;

static uint16_t sat_add(uint16_t a, uint16_t b) {
  const uint32_t s = (uint32_t)a + b;
  return s > 0xFFFFu ? 0xFFFFu : (uint16_t)s;
}

static uint16_t frame_errors(void) {
  const frame_counters_t *c = &lk.rx.count;
  const uint32_t n = (uint32_t)c->crc + c->length + c->truncated + lk.rejected;
  return n > 0xFFFFu ? 0xFFFFu : (uint16_t)n;
}

static void flow_now(msg_flow_t *f) {
  f->free_slots = link_ref_free();
  f->next_seq = lk.next_seq;
  f->gaps = lk.gaps;
  f->duplicates = lk.duplicates;
  f->overflows = lk.overflows;
  f->frame_errors = frame_errors();
  f->underruns = link_ref_underruns();
}

/* Writes a frame only when the UART takes it whole: frames are never split. */
static bool send_frame(uint8_t type, uint16_t seq, const uint8_t *payload, uint8_t len) {
  uint8_t wire[FRAME_MAX_WIRE];
  const uint16_t n = frame_encode(type, seq, payload, len, wire, sizeof wire);
  if (n == 0u || hal_uart_tx_free() < n) return false;
  return hal_uart_write(wire, n) == n;
}

/* ---- received frames ------------------------------------------------------------------ */

static bool unpack_ref(const uint8_t *payload, uint8_t len, reference_knot_t *k) {
  return len == MSG_REF_SIZE && msg_ref_unpack(payload, k);
}

static void accept_ref(uint16_t seq, bool valid, const reference_knot_t *k) {
  if (!valid) {
    lk.rejected = sat_add(lk.rejected, 1);
    return;
  }
  const uint16_t ahead = (uint16_t)(seq - lk.next_seq);
  if (ahead >= 0x8000u) { /* behind what was taken: already seen */
    lk.duplicates = sat_add(lk.duplicates, 1);
    return;
  }
  if (!link_ref_push(k)) { /* the host ignored the credit: the knot is lost, counted */
    lk.overflows = sat_add(lk.overflows, 1);
    return;
  }
  lk.gaps = sat_add(lk.gaps, ahead);
  lk.next_seq = (uint16_t)(seq + 1u);
}

static void reset_refs(void) {
  link_ref_clear();
  lk.next_seq = 0;
  lk.gaps = lk.duplicates = lk.overflows = lk.rejected = 0;
  lk.rx.count.crc = lk.rx.count.length = lk.rx.count.truncated = 0;
  lk.flow_due = true;
}

static bool device_frame(void) { return lk.rx.type == MSG_REF || lk.rx.type == MSG_REF_RESET; }

static void frame_in(void) {
  reference_knot_t k;
  if (lk.rx.type == MSG_REF)
    accept_ref(lk.rx.seq, unpack_ref(lk.rx.payload, lk.rx.len, &k), &k);
  else if (lk.rx.type == MSG_REF_RESET)
    reset_refs();
  /* other types are not for the device: ignored */
}

/* ---- real-time bytes and status -------------------------------------------------------- */

static void put(char *buf, uint8_t *n, const char *s) {
  while (*s != '\0' && *n < STATUS_ROOM - 3u) buf[(*n)++] = *s++;
}

static void put_rom(char *buf, uint8_t *n, const ROM char *s) {
  while (*s != '\0' && *n < STATUS_ROOM - 3u) buf[(*n)++] = *s++;
}

#define PUT(buf, n, lit) put_rom((buf), (n), ROM_LIT(lit))

static void put_f(char *buf, uint8_t *n, float v, uint8_t dec) {
  char num[TEXT_NUM_MAX];
  text_float(num, v, dec);
  put(buf, n, num);
}

static void put_u(char *buf, uint8_t *n, uint32_t v) {
  char num[TEXT_NUM_MAX];
  text_uint(num, v);
  put(buf, n, num);
}

static void put_triple(char *buf, uint8_t *n, const ROM char *label, const float v[3], float scale) {
  put_rom(buf, n, label);
  for (uint8_t i = 0; i < 3u; ++i) {
    if (i > 0u) PUT(buf, n, ",");
    put_f(buf, n, v[i] * scale, 1);
  }
}

static const ROM char *const ROM state_names[] = {ROM_STR("Boot"), ROM_STR("Idle"),
                                                   ROM_STR("Run"), ROM_STR("Fault")};

static void send_status(void) {
  app_status_t st;
  app_get_status(&st);
  char buf[STATUS_ROOM];
  uint8_t n = 0;
  PUT(buf, &n, "<");
  put_rom(buf, &n, st.state < 4u ? state_names[st.state] : ROM_LIT("?"));
  PUT(buf, &n, "|t:");
  put_f(buf, &n, (float)st.t_us * 1.0e-6f, 3);
  put_triple(buf, &n, ROM_LIT("|q_deg:"), st.q, 57.29578f);
  put_triple(buf, &n, ROM_LIT("|q_d_deg:"), st.q_d, 57.29578f);
  put_triple(buf, &n, ROM_LIT("|p_kpa:"), st.p_pa, 1.0e-3f);
  PUT(buf, &n, "|fault:");
  put_u(buf, &n, st.fault);
  PUT(buf, &n, "|ref:");
  put_u(buf, &n, link_ref_free());
  PUT(buf, &n, ",");
  put_u(buf, &n, lk.gaps);
  PUT(buf, &n, ",");
  put_u(buf, &n, link_ref_underruns());
  PUT(buf, &n, "|loop_us:");
  put_u(buf, &n, st.loop_us);
  PUT(buf, &n, ">\r\n");
  out_write(buf, n);
}

static bool realtime(uint8_t b) {
  switch (b) {
    case '!': app_command(APP_CMD_STOP); return true;
    case '~': app_command(APP_CMD_RESUME); return true;
    case '?': lk.status_due = true; return true;
    default: return false;
  }
}

/* ---- the tick ----------------------------------------------------------------------------- */

/* Frame bytes only, from the head of the buffer, up to one whole frame for the device, which
 * stays in the decoder for link_poll: a console byte ends it too (console and real-time bytes act
 * in link_poll, in their order). */
void link_prefetch(void) {
  for (uint8_t reads = 0; reads < LINK_RX_READS; ++reads) {
    if (lk.frame_waiting || lk.prefetched >= LINK_RX_PER_POLL) return;
    const uint8_t *data;
    uint16_t n = hal_uart_rx_peek(&data);
    if (n == 0u || !frame_byte(data[0])) return;
    if (n > (uint16_t)(LINK_RX_PER_POLL - lk.prefetched))
      n = (uint16_t)(LINK_RX_PER_POLL - lk.prefetched);
    frame_result_t r;
    const uint16_t used = frame_decoder_feed(&lk.rx, data, n, &r);
    hal_uart_rx_consume(used);
    lk.prefetched = (uint16_t)(lk.prefetched + used);
    lk.frame_waiting = r == FRAME_OK && device_frame();
  }
}

/* Sorts the bytes of data[0..n) in order; returns how many were taken: all of them, up to a
 * console byte the console cannot take yet (it stays first in the UART's buffer), or up to the
 * end of the tick's last device frame. */
static uint16_t take_bytes(const uint8_t *data, uint16_t n, uint8_t *frames_left) {
  uint16_t i = 0;
  while (i < n) {
    const uint8_t b = data[i];
    if (frame_byte(b)) {
      frame_result_t r;
      i = (uint16_t)(i + frame_decoder_feed(&lk.rx, data + i, (uint16_t)(n - i), &r));
      if (r == FRAME_OK && device_frame()) {
        frame_in();
        if (--*frames_left == 0u) break;
      }
    } else if (realtime(b) || console_accept(b)) {
      i++;
    } else {
      break; /* the console is behind: this byte and the rest wait in the UART's buffer */
    }
  }
  return i;
}

/* The received bytes where the UART keeps them (no copy), in at most LINK_RX_READS runs. */
static void read_input(void) {
  uint8_t frames_left = LINK_FRAMES_PER_TICK;
  if (lk.frame_waiting) { /* it came first in the byte stream */
    frame_in();
    frames_left--;
  }
  lk.frame_waiting = false;
  uint16_t budget = (uint16_t)(LINK_RX_PER_POLL - lk.prefetched);
  lk.prefetched = 0;
  for (uint8_t reads = 0; reads < LINK_RX_READS && budget > 0u && frames_left > 0u; ++reads) {
    const uint8_t *data;
    uint16_t n = hal_uart_rx_peek(&data);
    if (n == 0u) return;
    if (n > budget) n = budget;
    const uint16_t taken = take_bytes(data, n, &frames_left);
    hal_uart_rx_consume(taken);
    if (taken < n) return;
    budget = (uint16_t)(budget - taken);
  }
}

static void send_flow(void) {
  msg_flow_t f;
  flow_now(&f);
  if (++lk.ticks_since_flow < LINK_FLOW_MIN_TICKS && !lk.flow_due) return;
  if (!lk.flow_due && memcmp(&f, &lk.flow_sent, sizeof f) == 0) return;
  uint8_t payload[MSG_FLOW_SIZE];
  msg_flow_pack(&f, payload);
  if (!send_frame(MSG_FLOW, lk.seq_flow, payload, MSG_FLOW_SIZE)) return; /* next tick */
  lk.seq_flow++;
  lk.flow_sent = f;
  lk.flow_due = false;
  lk.ticks_since_flow = 0;
}

static void send_telemetry(void) {
  const uint16_t div = app_settings()->telemetry_div;
  if (div == 0u || ++lk.tick < div) return;
  lk.tick = 0;
  app_status_t st;
  app_get_status(&st);
  msg_telemetry_t t;
  t.t_us = st.t_us;
  t.state = st.state;
  t.fault = st.fault;
  memcpy(t.q, st.q, sizeof t.q);
  memcpy(t.q_d, st.q_d, sizeof t.q_d);
  memcpy(t.p_pa, st.p_pa, sizeof t.p_pa);
  memcpy(t.duty, st.duty, sizeof t.duty);
  t.loop_us = st.loop_us > 0xFFFFu ? 0xFFFFu : (uint16_t)st.loop_us;
  t.ref_free = link_ref_free();
  t.ref_gaps = lk.gaps;
  uint8_t payload[MSG_TELEMETRY_SIZE];
  msg_telemetry_pack(&t, payload);
  /* no room: this one is skipped, the sequence number still counts it so the host sees it */
  send_frame(MSG_TELEMETRY, lk.seq_telemetry++, payload, MSG_TELEMETRY_SIZE);
}

static const ROM char *const ROM load_note[] = {
    ROM_STR("settings loaded from EEPROM"), ROM_STR("EEPROM empty, defaults"),
    ROM_STR("EEPROM old layout, defaults"), ROM_STR("EEPROM corrupt, defaults")};

static void announce(store_load_t loaded) {
  console_line(ROM_LIT(LINK_BANNER));
  console_message(load_note[loaded]);
}

void link_init(void) {
  memset(&lk, 0, sizeof lk);
  frame_decoder_init(&lk.rx);
  out_init();
  console_init();
  const store_load_t loaded = settings_store_load(app_settings());
  hal_uart_init(app_settings()->baud);
  reset_refs();
  announce(loaded);
}

void link_poll(void) {
  out_flush();
  read_input();
  if (lk.status_due && out_room() >= STATUS_ROOM) {
    send_status();
    lk.status_due = false;
  }
  console_poll();
  send_flow();
  send_telemetry();
  out_flush();
}
