/* A raw pseudo-terminal for the link's test hosts (pty_device.c, bench_pty.c). */
#ifndef EXO_LINK_PTY_OPEN_H
#define EXO_LINK_PTY_OPEN_H

/* Opens a pty pair, makes the slave raw (no echo, no line editing: the device sees bytes as
 * sent) and keeps it open (no EIO on the master while no client is there), makes the master
 * non-blocking and symlinks link_path to the slave. Returns 0, or -1 with errno set. */
int pty_open(const char *link_path, int *master, int *slave);

#endif /* EXO_LINK_PTY_OPEN_H */
