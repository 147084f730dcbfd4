/*
 * placeholder until the serial-link issue lands
 *
 * Non-blocking: reads the bytes waiting on the UART (a bounded number a tick) and acts on
 * single-character commands: '!' stop (vent), '~' resume, 'r' run, 'i' idle, 'c' clear a
 * fault, '?' one status line:
 *   <state> fault=0x.. q_mdeg=a,b,c p_pa=a,b,c loop_us=n max_us=n overruns=n
 */
#include "link/link.h"

#include <stdint.h>

#include "core/app.h"
#include "hal/hal.h"

#define LINK_BYTES_PER_POLL 32u
#define RAD_TO_MDEG 57295.78f

static uint8_t line[112];
static uint8_t len;

static void put(const char *s) {
  while (*s && len < sizeof line) line[len++] = (uint8_t)*s++;
}

static void put_int(int32_t v) {
  char digits[12];
  uint8_t n = 0;
  uint32_t u = v < 0 ? (uint32_t)(-(v + 1)) + 1u : (uint32_t)v;
  if (v < 0) put("-");
  do {
    digits[n++] = (char)('0' + u % 10u);
    u /= 10u;
  } while (u && n < sizeof digits);
  while (n && len < sizeof line) line[len++] = (uint8_t)digits[--n];
}

static void put_hex8(uint8_t v) {
  static const char hex[] = "0123456789abcdef";
  char s[5] = {'0', 'x', hex[v >> 4], hex[v & 15u], 0};
  put(s);
}

static int32_t to_int(float x) {
  if (!(x > -2e9f)) return INT32_MIN + 1;
  if (x > 2e9f) return INT32_MAX;
  return (int32_t)x;
}

static void put_list(const char *name, const float v[3], float scale) {
  put(name);
  for (uint8_t i = 0; i < 3; ++i) {
    if (i) put(",");
    put_int(to_int(v[i] * scale));
  }
}

static void send_status(void) {
  static const char *const names[] = {"BOOT", "IDLE", "RUN", "FAULT"};
  app_status_t st;
  app_get_status(&st);
  len = 0;
  put(st.state < 4 ? names[st.state] : "?");
  put(" fault=");
  put_hex8(st.fault);
  put_list(" q_mdeg=", st.q, RAD_TO_MDEG);
  put_list(" p_pa=", st.p_pa, 1.0f);
  put(" loop_us=");
  put_int((int32_t)st.loop_us);
  put(" max_us=");
  put_int((int32_t)st.loop_us_max);
  put(" overruns=");
  put_int(st.overruns);
  put("\r\n");
  hal_uart_write(line, len);
}

void link_init(void) { len = 0; }

void link_poll(void) {
  uint8_t c;
  for (uint8_t n = 0; n < LINK_BYTES_PER_POLL && hal_uart_getc(&c); ++n) {
    switch (c) {
      case '!': app_command(APP_CMD_STOP); break;
      case '~': app_command(APP_CMD_RESUME); break;
      case 'r': app_command(APP_CMD_RUN); break;
      case 'i': app_command(APP_CMD_IDLE); break;
      case 'c': app_command(APP_CMD_CLEAR); break;
      case '?': send_status(); break;
      default: break;
    }
  }
}
