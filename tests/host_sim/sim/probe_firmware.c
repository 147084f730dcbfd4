/*
 * A probe that stands in for the firmware in the lock-step tests: it drives hal/sim (and so
 * the socket backend) through a fixed script and reports every result on its UART, one line
 * per tick:  k <tick> sel <st> who <st>/<byte> gz <st>/<raw> prs <st>/<status>/<count>
 *            nomux <st>
 * and echoes what the world sent it as "rx <bytes>".
 */
#include <stdio.h>
#include <string.h>

#include "hal/hal.h"

static char text[256];

static void say(void) { hal_uart_write((const uint8_t *)text, (uint16_t)strlen(text)); }

int main(void) {
  hal_init();
  hal_tick_start(200);
  hal_pwm_init(25);
  uint8_t sel = 0x02; /* channel 1: the proximal IMU */
  hal_i2c_transfer(0x70, &sel, 1, NULL, 0);
  const uint8_t wake[2] = {0x6B, 0x00};
  hal_i2c_transfer(0x68, wake, 2, NULL, 0);
  for (uint16_t k = 0;; ++k) {
    hal_tick_wait();
    uint8_t rx[64];
    uint8_t n = 0;
    while (n < sizeof rx - 1 && hal_uart_getc(&rx[n])) n++;
    if (n > 0) {
      rx[n] = 0;
      snprintf(text, sizeof text, "rx %s\n", (const char *)rx);
      say();
    }
    sel = 0x02;
    const hal_i2c_status_t s_sel = hal_i2c_transfer(0x70, &sel, 1, NULL, 0);
    uint8_t reg = 0x75, who = 0;
    const hal_i2c_status_t s_who = hal_i2c_transfer(0x68, &reg, 1, &who, 1);
    uint8_t burst[14] = {0};
    reg = 0x3B;
    const hal_i2c_status_t s_gz = hal_i2c_transfer(0x68, &reg, 1, burst, 14);
    const int16_t gz = (int16_t)((burst[12] << 8) | burst[13]);
    sel = 0x10; /* channel 4: the MCP chamber's MPRLS */
    hal_i2c_transfer(0x70, &sel, 1, NULL, 0);
    uint8_t prs[4] = {0};
    const hal_i2c_status_t s_prs = hal_i2c_transfer(0x18, NULL, 0, prs, 4);
    const uint8_t start[3] = {0xAA, 0x00, 0x00};
    if (k % 2 == 0) hal_i2c_transfer(0x18, start, 3, NULL, 0);
    sel = 0x00;
    hal_i2c_transfer(0x70, &sel, 1, NULL, 0);
    reg = 0x75;
    uint8_t who2 = 0;
    const hal_i2c_status_t s_nomux = hal_i2c_transfer(0x68, &reg, 1, &who2, 1);
    hal_pwm_set(0, (uint16_t)(k * 10u));
    snprintf(text, sizeof text, "k %u sel %d who %d/%u gz %d/%d prs %d/%u/%lu nomux %d\n", k, s_sel,
             s_who, who, s_gz, gz, s_prs, prs[0],
             (unsigned long)(((uint32_t)prs[1] << 16) | ((uint32_t)prs[2] << 8) | prs[3]), s_nomux);
    say();
  }
}
