/* USART0 <-> pseudo-terminal (see avrh_pty.h). */
#define _XOPEN_SOURCE 600
#define _DEFAULT_SOURCE
#include "avrh_pty.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#define PUMP_CHUNK 256

static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

bool avrh_pty_open(avrh_pty_t *p, char *err, unsigned errlen) {
  memset(p, 0, sizeof *p);
  p->fd = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (p->fd < 0 || grantpt(p->fd) != 0 || unlockpt(p->fd) != 0 || !ptsname(p->fd)) {
    snprintf(err, errlen, "cannot create a pseudo-terminal: %s", strerror(errno));
    if (p->fd >= 0)
      close(p->fd);
    p->fd = -1;
    return false;
  }
  snprintf(p->path, sizeof p->path, "%s", ptsname(p->fd));
  struct termios tio; /* raw bytes: the link is binary frames and console lines */
  if (tcgetattr(p->fd, &tio) == 0) {
    cfmakeraw(&tio);
    tcsetattr(p->fd, TCSANOW, &tio);
  }
  p->wall_start_s = -1.0;
  return true;
}

void avrh_pty_close(avrh_pty_t *p) {
  if (p->fd >= 0)
    close(p->fd);
  p->fd = -1;
}

void avrh_pty_pump(avrh_pty_t *p, avrh_uart_t *u, double sim_time_s) {
  if (p->fd < 0)
    return;
  uint8_t buf[PUMP_CHUNK];
  ssize_t n = read(p->fd, buf, sizeof buf); /* EIO while no one has the slave open */
  if (n > 0)
    avrh_uart_send(u, buf, (uint32_t)n);
  uint32_t out;
  while ((out = avrh_uart_take(u, buf, sizeof buf)) > 0)
    if (write(p->fd, buf, out) < 0)
      break; /* nobody listening: the bytes are dropped, as on an unplugged cable */
  if (p->wall_start_s < 0) {
    p->wall_start_s = wall_s();
    p->sim_start_s = sim_time_s;
  }
  double ahead = (sim_time_s - p->sim_start_s) - (wall_s() - p->wall_start_s);
  if (ahead > 0.001)
    usleep((useconds_t)(ahead * 1e6));
}
