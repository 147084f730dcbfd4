/* The harness's one way to fail: a message in the caller's buffer, false returned. */
#ifndef AVRH_ERR_H
#define AVRH_ERR_H

#include <stdbool.h>

#ifdef __cplusplus
extern "C" {
#endif

bool avrh_fail(char *err, unsigned errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#ifdef __cplusplus
}
#endif

#endif /* AVRH_ERR_H */
