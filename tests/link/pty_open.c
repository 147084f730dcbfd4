#define _GNU_SOURCE
#include "pty_open.h"

#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

int pty_open(const char *link_path, int *master, int *slave) {
  *master = posix_openpt(O_RDWR | O_NOCTTY);
  if (*master < 0 || grantpt(*master) != 0 || unlockpt(*master) != 0) return -1;
  const char *name = ptsname(*master);
  *slave = open(name, O_RDWR | O_NOCTTY);
  if (*slave < 0) return -1;
  struct termios tio;
  tcgetattr(*slave, &tio);
  cfmakeraw(&tio);
  tcsetattr(*slave, TCSANOW, &tio);
  fcntl(*master, F_SETFL, fcntl(*master, F_GETFL) | O_NONBLOCK);
  unlink(link_path);
  return symlink(name, link_path);
}
