/*
 * The name hal/sim looks for (a weak reference in hal_sim.c, pulled into every user of
 * exo_hal_sim with -u by host_sim/bench and host_sim/sim): the socket backend of the
 * host-in-the-loop issue, firmware/hal/sim/backend_socket.c.
 */
#include "hal/sim/backend_socket.h"

const sim_backend_t *hal_sim_socket_backend(const char *path) { return sim_socket_backend(path); }
