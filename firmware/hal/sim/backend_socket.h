/*
 * The socket backend of hal/sim: connects the native firmware to host_sim, which owns virtual
 * time and the simulated world (lock-step, one exchange per control tick; see lockstep_wire.h).
 * hal/sim attaches it when $EXO_SIM_SOCKET names the world's socket.
 */
#ifndef EXO_BACKEND_SOCKET_H
#define EXO_BACKEND_SOCKET_H

#include "hal/sim/sim_backend.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Connects to the Unix socket at path and receives the world's first state. NULL (with a
 * message on stderr) when the world cannot be reached or speaks another protocol. */
const sim_backend_t *sim_socket_backend(const char *path);

#ifdef __cplusplus
}
#endif

#endif /* EXO_BACKEND_SOCKET_H */
