/*
 * Cycle counts of the loop's arithmetic on the ATmega2560, run in simavr (make bench-fw):
 * Timer1 at F_CPU counts the cycles of each call; results go out on USART0 (simavr prints
 * them). Not part of the firmware image.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdio.h>

#include "core/fusion.h"
#include "core/settings.h"
#include "drivers/valves.h"
#include "hal/hal.h"
#include "link/text.h"

static int uart_putc(char c, FILE *f) {
  (void)f;
  while (!(UCSR0A & _BV(UDRE0))) {
  }
  UDR0 = (uint8_t)c;
  return 0;
}
static FILE out = FDEV_SETUP_STREAM(uart_putc, NULL, _FDEV_SETUP_WRITE);

static volatile float sink;

static void timer_start(void) {
  TCCR1A = 0;
  TCCR1B = 0;
  TCNT1 = 0;
  TCCR1B = _BV(CS10); /* F_CPU, no prescaler */
}
static uint16_t timer_stop(void) {
  uint16_t t = TCNT1;
  TCCR1B = 0;
  return t;
}

static uint16_t overhead;

static void report(const char *name, uint32_t sum, uint16_t worst, uint16_t n) {
  fprintf(&out, "%-34s mean %6lu  worst %6u cycles\n", name, (unsigned long)(sum / n), worst);
}

static void bench_fusion(uint8_t accel_every, const char *name) {
  fusion_t f;
  fusion_imu_t in[FUSION_LINKS];
  fusion_init(&f, 0.005f, 0.5f, 20.0f, accel_every);
  for (uint8_t i = 0; i < FUSION_LINKS; ++i) {
    in[i].gyro_z = 0.01f * (float)i;
    in[i].accel_x = -3.0f + (float)i;
    in[i].accel_y = -9.0f;
  }
  fusion_update(&f, in);
  uint32_t sum = 0;
  uint16_t worst = 0;
  const uint16_t n = 64;
  for (uint16_t k = 0; k < n; ++k) {
    in[k & 3].accel_x += 0.001f;
    timer_start();
    fusion_update(&f, in);
    uint16_t t = (uint16_t)(timer_stop() - overhead);
    sum += t;
    if (t > worst) worst = t;
  }
  sink = fusion_link_angle(&f, 3);
  report(name, sum, worst, n);
}

static void bench_valves(void) {
  settings_t s;
  settings_defaults(&s);
  const float demand[3] = {0.4f, -0.7f, 0.0f};
  valves_shape_t shape = {s.valve_deadband, s.valve_duty_min, s.valve_duty_max};
  valves_init(s.pwm_freq_hz);
  timer_start();
  valves_apply(demand, &shape);
  uint16_t t = (uint16_t)(timer_stop() - overhead);
  report("valves_apply (3 chambers)", t, t, 1);
}

static void bench_scaling(void) {
  /* mpu6050_read's arithmetic: 7 int16 -> float conversions and multiplies. */
  volatile int16_t raw[7] = {1200, -16000, 300, -2100, 45, -33, 12000};
  float v[7];
  timer_start();
  for (uint8_t i = 0; i < 7; ++i) v[i] = (float)raw[i] * 0.00059855f;
  uint16_t t = (uint16_t)(timer_stop() - overhead);
  sink = v[6];
  report("one IMU burst scaled to SI", t, t, 1);
}

static void bench_text(void) {
  /* the console's numbers ($$ lists four a setting, 6 decimals asked) */
  static const float values[] = {250000.0f, 0.2f, 47.5f, 150.0f, 0.0001f, 1.0f};
  char num[TEXT_NUM_MAX];
  uint32_t sum = 0;
  uint16_t worst = 0;
  for (uint8_t i = 0; i < sizeof values / sizeof values[0]; ++i) {
    timer_start();
    text_float(num, values[i], 6);
    const uint16_t t = (uint16_t)(timer_stop() - overhead);
    sum += t;
    if (t > worst) worst = t;
  }
  sink = (float)num[0];
  report("text_float, 6 decimals", sum, worst, sizeof values / sizeof values[0]);
}

int main(void) {
  UCSR0A = _BV(U2X0);
  UBRR0 = 16;
  UCSR0B = _BV(TXEN0);
  hal_pwm_init(25);
  timer_start();
  overhead = timer_stop();
  fprintf(&out, "cycles at 16 MHz (simavr), timer overhead %u removed\n", overhead);
  bench_fusion(4, "fusion_update, accel every 4 ticks");
  bench_fusion(1, "fusion_update, accel every tick");
  bench_scaling();
  bench_valves();
  bench_text();
  cli();
  sleep_cpu();
  return 0;
}
