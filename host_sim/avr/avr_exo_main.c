/*
 * avr_exo: the AVR image in simavr as a drop-in for build/native/exo: `build/host/hil
 * --firmware build/host/avr_exo` runs the real binary in the simulator's closed loop. It
 * speaks the world's lock-step protocol (avrh_lockstep.h) and keeps the world's clock on the
 * core's: one exchange at the start of every control step of the binary (entry of app_step),
 * more when a step overran, one every period while no step comes (boot). The world then
 * advances one control period per exchange, as for the native firmware.
 *
 * Started by the world with no arguments; configured by the environment:
 *   EXO_SIM_SOCKET       the world's socket (required)
 *   EXO_AVR_ELF          the image (default build/avr/exo.elf)
 *   EXO_AVR_MAP          the phase map (default host_sim/avr/phases.map of the source tree)
 *   EXO_AVR_WARMUP_S     seconds left out of the cycle budget (default 0)
 *   EXO_AVR_UNTIL_S      the budget covers the steps up to this time (default: the whole run)
 *   EXO_AVR_CYCLES_JSON  where the cycle budget goes as JSON (default: nowhere)
 *   EXO_AVR_STEPS_CSV    where every step's cycles by phase go as CSV (default: nowhere), with
 *                        its wall and work cycles and the calls of the marked functions
 *   EXO_AVR_MARKS        the functions whose calls each CSV row counts (comma-separated; default
 *                        msg_telemetry_pack,msg_flow_pack,mprls_read_done,frame_in)
 *   EXO_AVR_COUNT        "control" (default): the budget counts the steps in which the control
 *                        law ran (RUN); "all": every step (boot, IDLE and FAULT too)
 * The cycle budget table goes to stderr (the world's firmware.log) at the end of the run.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avrh_lockstep.h"
#include "avrh_report.h"
#include "exo_params.h"

#define DEFAULT_WARMUP_S 0.0 /* the boot has no control steps: they need no warm-up */

typedef struct {
  const char *elf, *map, *json, *steps_csv, *marks;
  bool control_steps_only;
  double warmup_s, until_s; /* until_s < 0: the end of the run */
} options_t;

static const char *env_or(const char *name, const char *fallback) {
  const char *v = getenv(name);
  return v && *v ? v : fallback;
}

/* A time in seconds from the environment; false (with a message) when it is not one. */
static bool env_seconds(const char *name, double *out, char *err, unsigned errlen) {
  const char *v = env_or(name, NULL);
  if (!v)
    return true;
  char *end = NULL;
  double s = strtod(v, &end);
  if (!end || *end || !(s >= 0.0)) {
    snprintf(err, errlen, "%s must be a number of seconds >= 0, got '%s'", name, v);
    return false;
  }
  *out = s;
  return true;
}

static bool options(options_t *o, char *err, unsigned errlen) {
  o->elf = env_or("EXO_AVR_ELF", "build/avr/exo.elf");
  o->map = env_or("EXO_AVR_MAP", EXO_AVR_PHASE_MAP);
  o->json = env_or("EXO_AVR_CYCLES_JSON", NULL);
  o->steps_csv = env_or("EXO_AVR_STEPS_CSV", NULL);
  o->marks = env_or("EXO_AVR_MARKS",
                    "msg_telemetry_pack,msg_flow_pack,mprls_read_done,frame_in");
  o->warmup_s = DEFAULT_WARMUP_S;
  o->until_s = -1.0;
  const char *count = env_or("EXO_AVR_COUNT", "control");
  o->control_steps_only = strcmp(count, "control") == 0;
  if (!o->control_steps_only && strcmp(count, "all") != 0) {
    snprintf(err, errlen, "EXO_AVR_COUNT must be 'control' or 'all', got '%s'", count);
    return false;
  }
  return env_seconds("EXO_AVR_WARMUP_S", &o->warmup_s, err, errlen) &&
         env_seconds("EXO_AVR_UNTIL_S", &o->until_s, err, errlen);
}

/* The cycle budget to stderr and, when asked, to JSON; false when the JSON cannot be written. */
static uint64_t world_origin(const avrh_machine_t *m);

static bool report(const avrh_machine_t *m, const options_t *o) {
  fprintf(stderr, "PWM timers restarted %llu times, last at cycle %llu; the world's t = 0 at core"
          " cycle %llu\n", (unsigned long long)m->pwm.restarts,
          (unsigned long long)m->pwm.restart_cycle, (unsigned long long)world_origin(m));
  avrh_report_t r;
  avrh_report_make(m, &r);
  avrh_report_print(&r, stderr);
  avrh_report_print_hot(m, 40, stderr);
  if (o->json && !avrh_report_write_json(&r, o->json)) {
    fprintf(stderr, "avr_exo: cannot write %s\n", o->json);
    return false;
  }
  return true;
}

/* The valve PWM frequency as Timer3 runs it (the firmware's setting while it is stopped).
 * Only a period within hal_pwm_init's 10..100 Hz counts. */
static uint16_t pwm_freq_hz(const avrh_machine_t *m) {
  uint64_t cycles = avrh_pwm_period_cycles(&m->pwm);
  double f = cycles ? (double)AVRH_F_CPU / (double)cycles : 0.0;
  return f >= 9.5 && f <= 100.5 ? (uint16_t)(f + 0.5) : (uint16_t)EXO_VALVES_PWM_FREQ_HZ;
}

/* Where the world's clock starts in the core's: the simulator's plant counts PWM periods from
 * its t = 0, the image's timers from their last restart (the tick's start, hal/avr), so the
 * world's t = 0 is put at a core cycle a whole number of PWM periods before that restart. */
static uint64_t world_origin(const avrh_machine_t *m) {
  uint64_t period = (uint64_t)AVRH_F_CPU / pwm_freq_hz(m);
  return m->pwm.restarts ? m->pwm.restart_cycle % period : 0;
}

/* One TICK for one WORLD; false when the run is over (quit, or the world has gone). */
static bool exchange(avrh_machine_t *m, avrh_lockstep_t *ls, uint16_t rate_hz, bool with_data) {
  static uint8_t tx[LOCKSTEP_MAX_UART], rx[LOCKSTEP_MAX_UART];
  avrh_ls_tick_t tick = {.pwm_freq_hz = pwm_freq_hz(m), .tick_rate_hz = rate_hz, .uart_tx = tx};
  for (unsigned ch = 0; ch < AVRH_PWM_CHANNELS; ch++)
    tick.duty[ch] = avrh_pwm_compare_duty(&m->pwm, ch);
  if (with_data)
    tick.uart_tx_len = (uint16_t)avrh_uart_take(&m->uart, tx, sizeof tx);
  const avrh_byte_queue_t *q = &m->uart.to_avr;
  uint32_t room = AVRH_UART_QUEUE - (q->head - q->tail);
  tick.uart_rx_cap = (uint16_t)(room < sizeof rx ? room : sizeof rx);
  avrh_ls_world_t world = {.uart_rx = rx, .uart_rx_cap = tick.uart_rx_cap};
  char err[128];
  if (!avrh_lockstep_exchange(ls, &tick, &world, err, sizeof err)) {
    fprintf(stderr, "avr_exo: %s\n", err);
    return false;
  }
  avrh_uart_send(&m->uart, rx, world.uart_rx_len);
  return !world.quit;
}

/* Runs the core in step with the world until the world ends the run; reports the budget at
 * until_s or at the end. false when the report could not be written. */
static bool run(avrh_machine_t *m, avrh_lockstep_t *ls, const options_t *o) {
  const uint16_t rate_hz = (uint16_t)EXO_LOOP_RATE_HZ;
  const uint64_t period = AVRH_F_CPU / rate_hz, slack = period / 4;
  const uint64_t warm_end = (uint64_t)(o->warmup_s * AVRH_F_CPU);
  uint64_t world_cycle = 0; /* the world's clock, in core cycles from world_origin() */
  bool warm = warm_end == 0, alive = true, reported = false, ok = true;
  while (alive) {
    if (!reported && o->until_s >= 0.0 && avrh_machine_time_s(m) >= o->until_s) {
      ok = report(m, o);
      reported = true;
    }
    uint64_t origin = world_origin(m);
    bool stepped = avrh_machine_run_to_step(m, origin + world_cycle + period + slack);
    int state = avrh_machine_state(m);
    if (state != cpu_Running && state != cpu_Sleeping) {
      fprintf(stderr, "avr_exo: the core stopped at %.6f s (simavr state %d)\n",
              avrh_machine_time_s(m), state);
      break;
    }
    if (!warm && avrh_machine_cycle(m) >= warm_end) {
      avrh_profile_clear_totals(&m->prof);
      warm = true;
    }
    /* A step exchanges once per period passed: once when it kept up, more after an overrun,
     * none only while the origin has just moved (the timers' restart, before the first step
     * reads a sensor). */
    int64_t behind = (int64_t)(avrh_machine_cycle(m) - world_origin(m)) - (int64_t)world_cycle;
    uint64_t periods = !stepped ? 1 : behind > 0 ? ((uint64_t)behind + period / 2) / period : 0;
    for (uint64_t k = 0; alive && k < periods; k++) {
      alive = exchange(m, ls, rate_hz, k == 0);
      world_cycle += period;
    }
  }
  return reported ? ok : report(m, o);
}

int main(void) {
  options_t o;
  char err[256];
  if (!options(&o, err, sizeof err)) {
    fprintf(stderr, "avr_exo: %s\n", err);
    return 2;
  }
  const char *sock = env_or("EXO_SIM_SOCKET", NULL);
  if (!sock) {
    fprintf(stderr, "avr_exo: EXO_SIM_SOCKET does not name the world's socket\n");
    return 2;
  }
  static avrh_lockstep_t ls;
  if (!avrh_lockstep_connect(&ls, sock, err, sizeof err)) {
    fprintf(stderr, "avr_exo: %s\n", err);
    return 1;
  }
  static const uint64_t no_cycles = 0;
  avrh_config_t cfg = {.elf_path = o.elf, .phase_map_path = o.map,
                       .bus = avrh_lockstep_bus(&ls, &no_cycles, AVRH_F_CPU)};
  static avrh_machine_t m;
  if (!avrh_machine_open(&m, &cfg, err, sizeof err)) {
    fprintf(stderr, "avr_exo: %s\n", err);
    avrh_lockstep_close(&ls);
    return 1;
  }
  ls.cycle = &m.avr->cycle; /* the bridge's clock is the core's from now on */
  if (o.control_steps_only)
    m.prof.count_only_with = AVRH_PHASE_CONTROL;
  FILE *steps = o.steps_csv ? fopen(o.steps_csv, "w") : NULL;
  if (o.steps_csv && !steps)
    fprintf(stderr, "avr_exo: cannot write %s (steps not logged)\n", o.steps_csv);
  if (steps && !avrh_profile_set_marks(&m.prof, &m.elf, o.marks, err, sizeof err)) {
    fprintf(stderr, "avr_exo: EXO_AVR_MARKS: %s\n", err);
    fclose(steps);
    avrh_machine_close(&m);
    avrh_lockstep_close(&ls);
    return 2;
  }
  if (steps)
    avrh_profile_log_steps(&m.prof, steps);
  int rc = run(&m, &ls, &o) ? 0 : 1;
  if (steps)
    fclose(steps);
  avrh_machine_close(&m);
  avrh_lockstep_close(&ls);
  return rc;
}
