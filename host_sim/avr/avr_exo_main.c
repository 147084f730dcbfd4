/*
 * avr_exo: the AVR image in simavr as a drop-in for build/native/exo. It speaks the same
 * lock-step protocol to the simulator's world (hal/sim's socket backend, reused as is): at
 * the start of every control step of the real binary (entry of app_step) it sends the valve
 * duties read from the six PWM pins and the bytes USART0 transmitted, and receives the world's
 * next state: UART bytes (reference stream, console), device register images and faults.
 * Every I2C transaction the firmware makes in a tick is answered from those images.
 *
 *   EXO_SIM_SOCKET=/path/to/world.sock avr_exo [ELF] [--map FILE] [--warmup S]
 *                                              [--cycles-json FILE]
 *
 * ELF defaults to $EXO_AVR_ELF, else build/avr/exo.elf. At the end of the run (the world's
 * quit) the cycle budget of the steps after the warm-up (default 2 s: boot and gyro
 * calibration) goes to stderr, and to FILE (or $EXO_AVR_CYCLES_JSON) as JSON.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avrh_report.h"
#include "avrh_txn.h"
#include "exo_params.h"
#include "hal/sim/backend_socket.h"
#include "hal/sim/lockstep_wire.h"

#define READ_AHEAD 32            /* bytes: more than any read of the firmware (14) */
#define STALL_PERIODS 20         /* no step for this many periods: exchange anyway */
#define DEFAULT_WARMUP_S 2.0

typedef struct {
  const char *elf, *map, *json;
  double warmup_s;
} options_t;

static int usage(void) {
  fprintf(stderr, "usage: EXO_SIM_SOCKET=PATH avr_exo [ELF] [--map FILE] [--warmup S]"
                  " [--cycles-json FILE]\n");
  return 2;
}

static bool parse(int argc, char **argv, options_t *o) {
  const char *env_elf = getenv("EXO_AVR_ELF");
  *o = (options_t){env_elf ? env_elf : "build/avr/exo.elf", EXO_AVR_PHASE_MAP,
                   getenv("EXO_AVR_CYCLES_JSON"), DEFAULT_WARMUP_S};
  for (int i = 1; i < argc; i++) {
    bool more = i + 1 < argc;
    if (strcmp(argv[i], "--map") == 0 && more) {
      o->map = argv[++i];
    } else if (strcmp(argv[i], "--cycles-json") == 0 && more) {
      o->json = argv[++i];
    } else if (strcmp(argv[i], "--warmup") == 0 && more) {
      char *end = NULL;
      o->warmup_s = strtod(argv[++i], &end);
      if (!end || *end || !(o->warmup_s >= 0.0))
        return false;
    } else if (argv[i][0] != '-') {
      o->elf = argv[i];
    } else {
      return false;
    }
  }
  return true;
}

/* The valve PWM frequency as the pins show it (the firmware's setting when none switches). */
static uint16_t pwm_freq_hz(const avrh_machine_t *m) {
  uint64_t now = avrh_machine_cycle(m);
  for (unsigned ch = 0; ch < AVRH_PWM_CHANNELS; ch++) {
    double f = avrh_pwm_freq_hz(&m->pwm, ch, now, AVRH_F_CPU);
    if (f > 0.0)
      return (uint16_t)(f + 0.5);
  }
  return (uint16_t)EXO_VALVES_PWM_FREQ_HZ;
}

/* One lock-step exchange; false when the world has ended the run. */
static bool exchange(avrh_machine_t *m, const sim_backend_t *world, uint16_t rate_hz) {
  static uint8_t tx[LOCKSTEP_MAX_UART], rx[LOCKSTEP_MAX_UART];
  sim_tick_io_t io;
  memset(&io, 0, sizeof io);
  uint64_t now = avrh_machine_cycle(m);
  for (unsigned ch = 0; ch < AVRH_PWM_CHANNELS; ch++)
    io.pwm_duty[ch] = avrh_pwm_duty(&m->pwm, ch, now);
  io.pwm_freq_hz = pwm_freq_hz(m);
  io.tick_rate_hz = rate_hz;
  io.uart_tx = tx;
  io.uart_tx_len = (uint16_t)avrh_uart_take(&m->uart, tx, sizeof tx);
  const avrh_byte_queue_t *q = &m->uart.to_avr;
  uint32_t room = AVRH_UART_QUEUE - (q->head - q->tail);
  io.uart_rx = rx;
  io.uart_rx_cap = (uint16_t)(room < sizeof rx ? room : sizeof rx);
  world->tick(world->ctx, &io);
  avrh_uart_send(&m->uart, rx, io.uart_rx_len);
  return !io.quit;
}

int main(int argc, char **argv) {
  options_t o;
  if (!parse(argc, argv, &o))
    return usage();
  const char *sock = getenv("EXO_SIM_SOCKET");
  if (!sock || !*sock) {
    fprintf(stderr, "avr_exo: EXO_SIM_SOCKET does not name the world's socket\n");
    return 2;
  }
  const sim_backend_t *world = sim_socket_backend(sock);
  if (!world)
    return 1; /* the backend said why */
  static avrh_txn_t txn;
  avrh_txn_target_t target = {world->ctx, world->i2c_transfer, NULL, READ_AHEAD};
  avrh_config_t cfg = {.elf_path = o.elf, .phase_map_path = o.map,
                       .bus = avrh_txn_bus(&txn, &target)};
  static avrh_machine_t m;
  char err[256];
  if (!avrh_machine_open(&m, &cfg, err, sizeof err)) {
    fprintf(stderr, "avr_exo: %s\n", err);
    return 1;
  }
  const uint16_t rate_hz = (uint16_t)EXO_LOOP_RATE_HZ;
  const uint64_t period = AVRH_F_CPU / rate_hz;
  const uint64_t warm_end = (uint64_t)(o.warmup_s * AVRH_F_CPU);
  bool warm = warm_end == 0, alive = true;
  while (alive) {
    avrh_machine_run_to_step(&m, avrh_machine_cycle(&m) + STALL_PERIODS * period);
    if (!warm && avrh_machine_cycle(&m) >= warm_end) {
      avrh_profile_clear_totals(&m.prof);
      warm = true;
    }
    int state = avrh_machine_state(&m);
    if (state != cpu_Running && state != cpu_Sleeping) {
      fprintf(stderr, "avr_exo: the core stopped at %.6f s (simavr state %d)\n",
              avrh_machine_time_s(&m), state);
      break;
    }
    alive = exchange(&m, world, rate_hz);
  }
  avrh_report_t r;
  avrh_report_make(&m, &r);
  avrh_report_print(&r, stderr);
  int rc = 0;
  if (o.json && !avrh_report_write_json(&r, o.json)) {
    fprintf(stderr, "avr_exo: cannot write %s\n", o.json);
    rc = 1;
  }
  avrh_machine_close(&m);
  return rc;
}
