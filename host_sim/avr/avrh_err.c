#include "avrh_err.h"

#include <stdarg.h>
#include <stdio.h>

bool avrh_fail(char *err, unsigned errlen, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
  return false;
}
