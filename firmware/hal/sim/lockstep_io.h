/*
 * Byte order and message framing of the lock-step wire (lockstep_wire.h), shared by its C
 * clients: hal/sim's socket backend and the AVR harness (host_sim/avr). POSIX sockets.
 */
#ifndef EXO_LOCKSTEP_IO_H
#define EXO_LOCKSTEP_IO_H

#include <errno.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <sys/types.h>

static inline void lockstep_put_u16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)v;
  p[1] = (uint8_t)(v >> 8);
}
static inline void lockstep_put_u32(uint8_t *p, uint32_t v) {
  lockstep_put_u16(p, (uint16_t)v);
  lockstep_put_u16(p + 2, (uint16_t)(v >> 16));
}
static inline uint16_t lockstep_get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline uint32_t lockstep_get_u32(const uint8_t *p) {
  return lockstep_get_u16(p) | ((uint32_t)lockstep_get_u16(p + 2) << 16);
}
static inline uint64_t lockstep_get_u64(const uint8_t *p) {
  return lockstep_get_u32(p) | ((uint64_t)lockstep_get_u32(p + 4) << 32);
}

/* Sends or receives exactly len bytes; false when the peer has gone. */
static inline bool lockstep_io_all(int fd, uint8_t *buf, size_t len, bool sending) {
  for (size_t done = 0; done < len;) {
    const ssize_t n = sending ? send(fd, buf + done, len - done, MSG_NOSIGNAL)
                              : recv(fd, buf + done, len - done, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += (size_t)n;
  }
  return true;
}

/* One message: u32 payload length | u8 type | payload. */
static inline bool lockstep_send_msg(int fd, uint8_t type, const uint8_t *payload, uint32_t len) {
  uint8_t head[5];
  lockstep_put_u32(head, len);
  head[4] = type;
  return lockstep_io_all(fd, head, sizeof head, true) &&
         lockstep_io_all(fd, (uint8_t *)payload, len, true);
}

/* The header of the next message; false when the peer has gone. */
static inline bool lockstep_recv_head(int fd, uint8_t *type, uint32_t *len) {
  uint8_t head[5];
  if (!lockstep_io_all(fd, head, sizeof head, false)) return false;
  *len = lockstep_get_u32(head);
  *type = head[4];
  return true;
}

#endif /* EXO_LOCKSTEP_IO_H */
