#include "link/console.h"

#include <string.h>

#include "core/app.h"
#include "exo_params.h"
#include "link/link_info.h"
#include "link/ref_sink.h"
#include "link/out.h"
#include "link/settings_store.h"
#include "link/settings_table.h"
#include "link/text.h"

#define LINES_PER_POLL 4u
/* room a command may need for its reply: one full line and an "ok" */
#define REPLY_ROOM (CONSOLE_REPLY_MAX + 8u)

typedef enum { JOB_NONE = 0, JOB_LIST, JOB_SAVE } job_t;

static struct {
  uint8_t fifo[CONSOLE_FIFO_SIZE];
  uint8_t fifo_head, fifo_used;
  char line[CONSOLE_LINE_MAX];
  uint8_t len;
  bool overflow; /* the current line went past CONSOLE_LINE_MAX: discard up to its end */
  job_t job;
  uint8_t job_index;
} con;

/* ---- a line being formatted ------------------------------------------------------------- */

typedef struct {
  char s[CONSOLE_REPLY_MAX + 2];
  uint8_t n;
} reply_t;

static void put_str(reply_t *r, const char *s) {
  while (*s != '\0' && r->n < CONSOLE_REPLY_MAX) r->s[r->n++] = *s++;
}

static void put_rom_str(reply_t *r, const ROM char *s) {
  while (*s != '\0' && r->n < CONSOLE_REPLY_MAX) r->s[r->n++] = *s++;
}

/* A literal kept in flash on the AVR (not copied into SRAM): put into a reply. */
#define PUT(r, lit) put_rom_str((r), ROM_LIT(lit))

static void put_float(reply_t *r, float v, uint8_t decimals) {
  char num[TEXT_NUM_MAX];
  text_float(num, v, decimals);
  put_str(r, num);
}

static void put_uint(reply_t *r, uint32_t v) {
  char num[TEXT_NUM_MAX];
  text_uint(num, v);
  put_str(r, num);
}

static void send(reply_t *r) {
  r->s[r->n++] = '\r';
  r->s[r->n++] = '\n';
  out_write(r->s, r->n); /* callers made sure of the room (REPLY_ROOM) */
}

static void send_text(const ROM char *s) {
  reply_t r = {{0}, 0};
  put_rom_str(&r, s);
  send(&r);
}

static void reply_ok(void) { send_text(ROM_LIT("ok")); }

static const ROM char *const ROM error_text[] = {
    ROM_STR(""),           ROM_STR("unknown command"), ROM_STR("bad number"),
    ROM_STR("unknown setting"), ROM_STR("out of range"), ROM_STR("line too long"),
    ROM_STR("refused"),    ROM_STR("busy"),            ROM_STR("eeprom"),
    ROM_STR("invalid")};

static void reply_error(console_error_t code) {
  reply_t r = {{0}, 0};
  PUT(&r, "error:");
  put_uint(&r, (uint32_t)code);
  PUT(&r, " ");
  put_rom_str(&r, error_text[code]);
  send(&r);
}

/* before + text + after as one line, when the output queue has room for it */
static void line_between(const ROM char *before, const ROM char *text, const ROM char *after) {
  reply_t r = {{0}, 0};
  put_rom_str(&r, before);
  put_rom_str(&r, text);
  put_rom_str(&r, after);
  if (out_room() >= r.n + 2u) send(&r);
}

void console_line(const ROM char *text) { line_between(ROM_LIT(""), text, ROM_LIT("")); }

void console_message(const ROM char *text) { line_between(ROM_LIT("[MSG:"), text, ROM_LIT("]")); }

/* ---- settings ----------------------------------------------------------------------------- */

static void send_setting(const ROM setting_entry_t *e) {
  settings_t defaults;
  settings_defaults(&defaults);
  reply_t r = {{0}, 0};
  PUT(&r, "$");
  put_rom_str(&r, e->name);
  PUT(&r, "=");
  put_float(&r, settings_table_get_si(e, app_settings()) * e->scale, 6);
  if (e->unit[0] != '\0') {
    PUT(&r, " ");
    put_rom_str(&r, e->unit);
  }
  PUT(&r, " [");
  put_float(&r, e->min_si * e->scale, 6);
  PUT(&r, "..");
  put_float(&r, e->max_si * e->scale, 6);
  PUT(&r, "] (default ");
  put_float(&r, settings_table_get_si(e, &defaults) * e->scale, 6);
  PUT(&r, ") ");
  put_rom_str(&r, e->help);
  if (e->flags & SETTING_IDLE_ONLY) PUT(&r, "; idle only");
  if (e->flags & SETTING_AT_BOOT) PUT(&r, "; at boot");
  send(&r);
}

static bool running(void) {
  app_status_t st;
  app_get_status(&st);
  return st.state == APP_RUN;
}

static void set_setting(const ROM setting_entry_t *e, const char *value, uint8_t len) {
  float v;
  if (!text_parse_float(value, len, &v)) {
    reply_error(ERR_BAD_NUMBER);
    return;
  }
  if ((e->flags & SETTING_IDLE_ONLY) && running()) {
    reply_error(ERR_BUSY);
    return;
  }
  switch (settings_table_set_console(e, app_settings(), v)) {
    case SETTING_OK:
      app_settings_written();
      reply_ok();
      break;
    case SETTING_INCONSISTENT: reply_error(ERR_INVALID); break;
    default: reply_error(ERR_OUT_OF_RANGE); break;
  }
}

/* ---- commands ------------------------------------------------------------------------------ */

static void send_info(void) {
  send_text(ROM_LIT("[VER:" LINK_FW_VERSION " link " LINK_PROTOCOL_STRING "]"));
  send_text(ROM_LIT("[BUILD:" LINK_BUILD "]"));
  send_text(ROM_LIT("[PARAMS:" EXO_PARAMS_HASH "]"));
  reply_t r = {{0}, 0};
  PUT(&r, "[REFBUF:");
  put_uint(&r, link_ref_capacity());
  PUT(&r, "]");
  send(&r);
  reply_ok();
}

static void app_request(app_cmd_t cmd) {
  if (app_command(cmd))
    reply_ok();
  else
    reply_error(ERR_REFUSED);
}

static bool word_is(const char *w, uint8_t len, const ROM char *name) {
  uint8_t k = 0;
  while (k < len && name[k] != '\0' && text_lower(w[k]) == name[k]) ++k;
  return k == len && name[k] == '\0';
}

static const ROM struct {
  const ROM char *name;
  app_cmd_t cmd;
} app_cmds[] = {{ROM_STR("run"), APP_CMD_RUN},     {ROM_STR("idle"), APP_CMD_IDLE},
                {ROM_STR("clear"), APP_CMD_CLEAR}, {ROM_STR("zero"), APP_CMD_ZERO},
                {ROM_STR("cal"), APP_CMD_CALIBRATE}, {ROM_STR("acal"), APP_CMD_ACCEL_CAL},
                {ROM_STR("acal_end"), APP_CMD_ACCEL_CAL_END}};

static void run_dollar(const char *w, uint8_t len) {
  for (uint8_t i = 0; i < sizeof app_cmds / sizeof app_cmds[0]; ++i) {
    if (word_is(w, len, app_cmds[i].name)) {
      app_request(app_cmds[i].cmd);
      return;
    }
  }
  if (len == 0u) {
    send_text(ROM_LIT("[HLP:$$ $name $name=value $save $defaults $run $idle $clear $zero $cal $acal $acal_end $info ? ! ~]"));
    reply_ok();
  } else if (len == 1u && w[0] == '$') {
    con.job = JOB_LIST;
    con.job_index = 0;
  } else if (word_is(w, len, ROM_LIT("info"))) {
    send_info();
  } else if (word_is(w, len, ROM_LIT("save"))) {
    if (running()) {
      reply_error(ERR_BUSY);
    } else {
      settings_store_begin(app_settings());
      con.job = JOB_SAVE;
    }
  } else if (word_is(w, len, ROM_LIT("defaults"))) {
    if (running()) {
      reply_error(ERR_BUSY);
    } else {
      settings_defaults(app_settings());
      reply_ok();
    }
  } else {
    uint8_t eq = 0;
    while (eq < len && w[eq] != '=') ++eq;
    const ROM setting_entry_t *e = settings_table_find(w, eq);
    if (e == NULL)
      reply_error(eq < len ? ERR_UNKNOWN_SETTING : ERR_UNKNOWN_COMMAND);
    else if (eq == len) {
      send_setting(e);
      reply_ok();
    } else
      set_setting(e, w + eq + 1, (uint8_t)(len - eq - 1u));
  }
}

static void run_line(void) {
  if (con.len == 0u) return; /* empty line: no reply */
  if (con.line[0] == '$')
    run_dollar(con.line + 1, (uint8_t)(con.len - 1u));
  else
    reply_error(ERR_UNKNOWN_COMMAND);
}

/* ---- jobs -------------------------------------------------------------------------------- */

static void step_job(void) {
  if (con.job == JOB_LIST) {
    /* one line a tick: a line's four soft-float formats are a large share of a tick on the AVR,
     * and the listing must not overrun the loop in RUN (docs/avr_hil.md) */
    if (con.job_index < settings_table_count() && out_room() >= REPLY_ROOM)
      send_setting(settings_table_entry(con.job_index++));
    if (con.job_index == settings_table_count() && out_room() >= REPLY_ROOM) {
      reply_ok();
      con.job = JOB_NONE;
    }
  } else if (con.job == JOB_SAVE) {
    if (out_room() < REPLY_ROOM) return;
    if (!settings_store_step()) {
      if (settings_store_verified())
        reply_ok();
      else
        reply_error(ERR_EEPROM);
      con.job = JOB_NONE;
    }
  }
}

/* ---- input ----------------------------------------------------------------------------- */

void console_init(void) {
  memset(&con, 0, sizeof con);
  con.job = JOB_NONE;
}

bool console_accept(uint8_t byte) {
  if (con.fifo_used == CONSOLE_FIFO_SIZE) return false;
  con.fifo[(uint8_t)(con.fifo_head + con.fifo_used) % CONSOLE_FIFO_SIZE] = byte;
  ++con.fifo_used;
  return true;
}

static uint8_t fifo_pop(void) {
  const uint8_t b = con.fifo[con.fifo_head];
  con.fifo_head = (uint8_t)((con.fifo_head + 1u) % CONSOLE_FIFO_SIZE);
  --con.fifo_used;
  return b;
}

/* One byte into the line; true when it ended a line (a reply may have been queued). */
static bool line_byte(uint8_t c) {
  if (c == '\n' || c == '\r') {
    if (con.overflow)
      reply_error(ERR_LINE_TOO_LONG);
    else
      run_line();
    con.len = 0;
    con.overflow = false;
    return true;
  }
  if (c == 0x08u || c == 0x7Fu) { /* backspace / delete from a terminal */
    if (con.len > 0u && !con.overflow) --con.len;
  } else if (c > 0x20u && c < 0x7Fu) { /* blanks are dropped, as grbl does: "$kv_x = 1" works */
    if (con.len < CONSOLE_LINE_MAX)
      con.line[con.len++] = (char)c;
    else
      con.overflow = true;
  } /* other control bytes (NUL included) are ignored */
  return false;
}

void console_poll(void) {
  uint8_t lines = 0;
  for (;;) {
    if (con.job != JOB_NONE) step_job();
    if (con.job != JOB_NONE || lines == LINES_PER_POLL) return;
    /* a line may need a whole reply's room: stop before taking its end */
    while (con.fifo_used > 0u && out_room() >= REPLY_ROOM) {
      if (line_byte(fifo_pop())) {
        ++lines;
        break;
      }
    }
    if (con.fifo_used == 0u || out_room() < REPLY_ROOM) return;
  }
}
