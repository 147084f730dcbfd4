/*
 * Smoke test of the AVR image on simavr (make firmware-smoke): boots build/avr/exo.elf on a
 * simulated ATmega2560 with nothing on the I2C bus, sends '?' on USART0 after 0.5 s and checks:
 * the image answers with a status line (timers, tick sleep, UART ISRs and the link run), it
 * reports a fault on the TCA9548A (a dead bus ends in FAULT, not in a hang or a watchdog
 * reset), and the valve pins are in the safe state (inflate D5/D2/D3 low, exhaust D6/D7/D8 high).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_io.h"
#include "sim_irq.h"

#define F_CPU_HZ 16000000ull
#define REG_DDRE 0x2Du
#define REG_PORTE 0x2Eu
#define REG_DDRH 0x101u
#define REG_PORTH 0x102u
#define INFLATE_E_PINS 0x38u /* PE3..PE5 */
#define EXHAUST_H_PINS 0x38u /* PH3..PH5 */

static char out[2048];
static size_t out_len;

static void on_uart_byte(struct avr_irq_t *irq, uint32_t value, void *param) {
  (void)irq;
  (void)param;
  if (out_len < sizeof out - 1) out[out_len++] = (char)value;
}

static int fail(const char *why) {
  fprintf(stderr, "firmware-smoke: FAIL: %s\nUART output: %s\n", why, out);
  return 1;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s exo.elf\n", argv[0]);
    return 2;
  }
  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(argv[1], &fw) != 0) {
    fprintf(stderr, "firmware-smoke: cannot read %s\n", argv[1]);
    return 2;
  }
  avr_t *avr = avr_make_mcu_by_name("atmega2560");
  if (!avr) return fail("no atmega2560 in simavr");
  avr_init(avr);
  avr->frequency = (uint32_t)F_CPU_HZ;
  avr_load_firmware(avr, &fw);
  uint32_t flags = 0;
  avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
  avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          on_uart_byte, NULL);
  avr_irq_t *uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);

  int sent = 0, state = cpu_Running;
  while (avr->cycle < F_CPU_HZ * 8 / 10) {
    state = avr_run(avr);
    if (state == cpu_Done || state == cpu_Crashed) break;
    if (!sent && avr->cycle > F_CPU_HZ / 2) {
      avr_raise_irq(uart_in, '?');
      sent = 1;
    }
  }
  out[out_len] = 0;
  if (state == cpu_Crashed) return fail("the CPU crashed");
  if (!strstr(out, "FAULT fault=0x")) return fail("no FAULT status line");
  const char *code = strstr(out, "fault=0x") + 8;
  if (code[1] != '7') return fail("the fault does not name the TCA9548A (device 7)");
  uint8_t porte = avr->data[REG_PORTE], ddre = avr->data[REG_DDRE];
  uint8_t porth = avr->data[REG_PORTH], ddrh = avr->data[REG_DDRH];
  if ((ddre & INFLATE_E_PINS) != INFLATE_E_PINS || (porte & INFLATE_E_PINS) != 0) {
    return fail("an inflate valve pin is not driven low");
  }
  if ((ddrh & EXHAUST_H_PINS) != EXHAUST_H_PINS || (porth & EXHAUST_H_PINS) != EXHAUST_H_PINS) {
    return fail("an exhaust valve pin is not driven high");
  }
  printf("firmware-smoke: simavr boots the image: %.*s", (int)strcspn(out, "\n") + 1, out);
  return 0;
}
