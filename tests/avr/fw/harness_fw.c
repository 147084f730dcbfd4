/*
 * A small ATmega2560 program that exercises every part of the simavr harness the way the
 * real firmware will: a 200 Hz tick with sleep, a polled TWI master that checks every status
 * code (then, from tick 200, the same read interrupt-driven), Timer3/Timer4 fast PWM on the valve pins, USART0 with an RX interrupt, soft-float work
 * and a deep stack frame. Its function names follow the firmware's module prefixes so the
 * phase map can attribute them.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <math.h>
#include <stdint.h>

#define BAUD_UBRR_500K 3      /* U2X: 16 MHz / (8 * (3 + 1)) = 500 kbaud */
#define PWM_TOP_50HZ 39999u   /* prescaler 8: 2 MHz / 40000 = 50 Hz */
#define TICK_OCR_200HZ 1249u  /* prescaler 64: 250 kHz / 1250 = 200 Hz */
#define TWI_SPINS 2000u
#define SENSOR_ADDR 0x68
#define ABSENT_ADDR 0x50

static volatile uint8_t tick_flag;
static volatile uint8_t rx_byte, rx_have;
uint8_t sensor_bytes[6];
uint8_t sensor_error;   /* first unexpected TWI status, 0 = none */
uint8_t absent_status;  /* status seen when addressing ABSENT_ADDR */
volatile float control_out;
uint16_t step_count;

ISR(TIMER1_COMPA_vect) { tick_flag = 1; }

/* Interrupt-driven register read (from tick IRQ_FROM_STEP on): the same transaction as
 * sensor_read, one TWI state per interrupt, as an ISR-based HAL would do it. */
#define IRQ_FROM_STEP 200
#define TWCR_IRQ (_BV(TWINT) | _BV(TWEN) | _BV(TWIE))
static volatile uint8_t irq_bytes[6], irq_index, irq_error, irq_busy;
static volatile uint16_t irq_t0, irq_counts; /* Timer1 counts (4 us) from START to the STOP */
ISR(TWI_vect) {
  uint8_t st = TWSR & 0xF8;
  switch (st) {
    case 0x08: TWDR = SENSOR_ADDR << 1; TWCR = TWCR_IRQ; break;
    case 0x18: TWDR = 0x3B; TWCR = TWCR_IRQ; break;
    case 0x28: TWCR = TWCR_IRQ | _BV(TWSTA); break;
    case 0x10: TWDR = (SENSOR_ADDR << 1) | 1; TWCR = TWCR_IRQ; break;
    case 0x40: TWCR = TWCR_IRQ | _BV(TWEA); break;
    case 0x50:
      irq_bytes[irq_index++] = TWDR;
      TWCR = irq_index < sizeof irq_bytes - 1 ? TWCR_IRQ | _BV(TWEA) : TWCR_IRQ;
      break;
    case 0x58:
      irq_bytes[irq_index++] = TWDR;
      TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
      irq_counts = TCNT1 - irq_t0;
      irq_busy = 0;
      break;
    default:
      irq_error = st;
      TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO);
      irq_busy = 0;
  }
}

__attribute__((noinline)) void sensor_read_irq_start(void) {
  if (irq_busy)
    return;
  irq_index = 0;
  irq_busy = 1;
  irq_t0 = TCNT1;
  TWCR = TWCR_IRQ | _BV(TWSTA);
}
ISR(USART0_RX_vect) {
  rx_byte = UDR0;
  rx_have = 1;
}

static void uart_putc(uint8_t c) {
  while (!(UCSR0A & _BV(UDRE0)))
    ;
  UDR0 = c;
}

static void uart_hex(uint8_t v) {
  static const char digits[] = "0123456789abcdef";
  uart_putc((uint8_t)digits[v >> 4]);
  uart_putc((uint8_t)digits[v & 15]);
}

/* Waits for TWINT (bounded) and returns the status, 0xFF on timeout. */
static uint8_t twi_wait(void) {
  for (uint16_t i = 0; i < TWI_SPINS; i++)
    if (TWCR & _BV(TWINT))
      return TWSR & 0xF8;
  return 0xFF;
}

static uint8_t twi_cmd(uint8_t bits) {
  TWCR = (uint8_t)(_BV(TWINT) | _BV(TWEN) | bits);
  return twi_wait();
}

static void twi_stop(void) { TWCR = _BV(TWINT) | _BV(TWEN) | _BV(TWSTO); }

static uint8_t twi_expect(uint8_t got, uint8_t want) {
  if (got != want && !sensor_error)
    sensor_error = got;
  return got == want;
}

/* Register read: START, SLA+W, reg, repeated START, SLA+R, n bytes, STOP. */
__attribute__((noinline)) uint8_t sensor_read(uint8_t addr, uint8_t reg, uint8_t *out, uint8_t n) {
  uint8_t ok = twi_expect(twi_cmd(_BV(TWSTA)), 0x08);
  TWDR = (uint8_t)(addr << 1);
  ok = ok && twi_expect(twi_cmd(0), 0x18);
  TWDR = reg;
  ok = ok && twi_expect(twi_cmd(0), 0x28);
  ok = ok && twi_expect(twi_cmd(_BV(TWSTA)), 0x10);
  TWDR = (uint8_t)((addr << 1) | 1);
  ok = ok && twi_expect(twi_cmd(0), 0x40);
  for (uint8_t i = 0; ok && i < n; i++) {
    uint8_t last = i + 1 == n;
    ok = twi_expect(twi_cmd(last ? 0 : _BV(TWEA)), last ? 0x58 : 0x50);
    out[i] = TWDR;
  }
  twi_stop();
  return ok;
}

__attribute__((noinline)) uint8_t sensor_probe(uint8_t addr) {
  twi_cmd(_BV(TWSTA));
  TWDR = (uint8_t)(addr << 1);
  uint8_t status = twi_cmd(0);
  twi_stop();
  return status;
}

__attribute__((noinline)) void control_compute(void) {
  float x = (float)sensor_bytes[0] * 0.01f;
  control_out = sinf(x) * cosf(x) + atan2f(x, 1.5f);
}

/* A deliberately deep frame: the stack paint must see at least these bytes. */
__attribute__((noinline)) uint8_t control_deep_frame(void) {
  volatile uint8_t scratch[300];
  for (uint16_t i = 0; i < sizeof scratch; i++)
    scratch[i] = (uint8_t)i;
  return scratch[299];
}

static void valves_init(void) {
  DDRE |= _BV(PE3) | _BV(PE4) | _BV(PE5);
  DDRH |= _BV(PH3) | _BV(PH4) | _BV(PH5);
  ICR3 = PWM_TOP_50HZ;
  ICR4 = PWM_TOP_50HZ;
  OCR3A = 10000; /* 25 % */
  OCR3B = 30000; /* 75 % */
  OCR4A = 20000; /* 50 % */
  PORTE |= _BV(PE5); /* OC3C not connected: held high (100 %) */
  /* fast PWM, TOP = ICR (mode 14), non-inverting on A/B, prescaler 8 */
  TCCR3A = _BV(COM3A1) | _BV(COM3B1) | _BV(WGM31);
  TCCR3B = _BV(WGM33) | _BV(WGM32) | _BV(CS31);
  TCCR4A = _BV(COM4A1) | _BV(WGM41);
  TCCR4B = _BV(WGM43) | _BV(WGM42) | _BV(CS41);
}

__attribute__((noinline)) void valves_update(void) {
  if (step_count == 100)
    OCR3A = 20000; /* 50 % after half a second */
}

__attribute__((noinline)) void link_poll(void) {
  if (rx_have) {
    rx_have = 0;
    uart_putc((uint8_t)(rx_byte + 1));
  }
  if (step_count % 50 == 0) {
    uart_putc('T');
    uart_hex(sensor_error);
    uart_hex(absent_status);
    for (uint8_t i = 0; i < 6; i++)
      uart_hex(sensor_bytes[i]);
    uart_putc('\n');
  }
  if (step_count > IRQ_FROM_STEP && step_count % 50 == 25) {
    uart_putc('I');
    uart_hex(irq_error);
    for (uint8_t i = 0; i < 6; i++)
      uart_hex(irq_bytes[i]);
    uart_putc('\n');
    uart_putc('D');
    uart_hex((uint8_t)(irq_counts >> 8));
    uart_hex((uint8_t)irq_counts);
    uart_putc('\n');
  }
}

__attribute__((noinline)) void app_step(void) {
  if (step_count < IRQ_FROM_STEP)
    sensor_read(SENSOR_ADDR, 0x3B, sensor_bytes, sizeof sensor_bytes);
  else
    sensor_read_irq_start();
  control_compute();
  if (step_count == 10)
    control_deep_frame();
  valves_update();
  link_poll();
  step_count++;
}

int main(void) {
  UBRR0 = BAUD_UBRR_500K;
  UCSR0A = _BV(U2X0);
  UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  TWBR = 12; /* 400 kHz */
  TWCR = _BV(TWEN);
  valves_init();
  absent_status = sensor_probe(ABSENT_ADDR);
  OCR1A = TICK_OCR_200HZ;
  TCCR1B = _BV(WGM12) | _BV(CS11) | _BV(CS10);
  TIMSK1 = _BV(OCIE1A);
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();
  for (;;) {
    cli();
    while (!tick_flag) {
      sleep_enable();
      sei();
      sleep_cpu();
      sleep_disable();
      cli();
    }
    tick_flag = 0;
    sei();
    app_step();
  }
}
