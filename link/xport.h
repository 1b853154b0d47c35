/*
 * xport.h -- byte-stream transports for the senko link (link/xport_*.c).
 *
 * A transport moves bytes, nothing else: no framing, no protocol (that is
 * proto.h).  Both ends use the same object, which is opaque: its state is
 * the transport's own (link/xport_impl.h), reached through these calls.
 *
 *   machine (serving side, emu/dev_serial.c):
 *       x = xp_serve("tcp:127.0.0.1:5000", err, sizeof err);
 *       loop: if (!xp_connected(x)) xp_accept(x, 100);
 *             n = xp_read(x, buf, sizeof buf, 10); ... xp_write(x, p, n, 1000);
 *             on XP_EOF: xp_drop(x) (listening kinds keep listening)
 *       xp_close(x);
 *
 *   host (attaching side, host/senko-host.c):
 *       x = xp_attach("tcp:127.0.0.1:5000", 5000, err, sizeof err);
 *       or x = xp_spawn(argv, err, sizeof err);   (the machine on our pipes)
 *       xp_read / xp_write as above; xp_close(x) (waits for a spawned child,
 *       see xp_child_status).
 *
 * SPECs (docs/protocol.md, SPEC.md; parsed by xport_spec.h, the one parser):
 *   stdio            serve: fds 0/1.  attach: not valid (use xp_spawn).
 *   pty              serve: create a pty; xp_path() is the slave path to
 *                    give the host (the caller prints it).
 *   pty:PATH         attach: open the slave PATH, raw mode.
 *   tcp:ADDR:PORT    serve: listen (port 0 = any; xp_path() says which).
 *                    attach: connect.
 *   unix:PATH        serve: listen on a unix stream socket (an existing
 *                    socket file is replaced).  attach: connect.
 *   tty:PATH[@BAUD]  both: open a serial device, termios raw 8N1, no flow
 *                    control, BAUD (default 115200) set on the line.
 *   usb[:VID:PID]    attach only: link/xport_usb.c (libusb; usb.h).
 *
 * Return conventions: xp_read/xp_write return bytes moved (> 0), 0 when the
 * timeout passed with nothing moved, XP_EOF when the peer went away (EOF,
 * EPIPE, ECONNRESET, pty hang-up), XP_ERR on another failure (message in
 * xp_error()).  timeout_ms: 0 = do not wait, -1 = wait forever.
 * None of these functions raise SIGPIPE (it is ignored on first use).
 * An xport is used by one thread at a time.
 */
#ifndef SENKO_XPORT_H
#define SENKO_XPORT_H

#include <stddef.h>

#define XP_EOF (-1)
#define XP_ERR (-2)

struct xport;

/* Serving side (the machine): open SPEC (xport_serve.c).  NULL on failure,
 * with a message in err (e.g. "tcp:1.2.3.4:99: bind: Address in use"). */
struct xport *xp_serve(const char *spec, char *err, size_t errlen);

/* Attaching side (the host): open SPEC, connecting within timeout_ms (-1:
 * the OS default) (xport_attach.c).  NULL on failure, with a message in err. */
struct xport *xp_attach(const char *spec, int timeout_ms, char *err, size_t errlen);

/* Attaching side: start argv[0] with argv (PATH searched) with its stdin and
 * stdout on our pipes; its stderr is ours.  The link is its stdio. */
struct xport *xp_spawn(char *const argv[], char *err, size_t errlen);

/* Serving side: wait up to timeout_ms for a host.  1 attached (or already
 * attached, or a kind that is always attached: stdio, tty), 0 timeout,
 * XP_ERR failure.  pty: 1 once the slave side has been opened. */
int xp_accept(struct xport *x, int timeout_ms);

/* 1 when a peer is attached (bytes can flow), else 0. */
int xp_connected(const struct xport *x);

/* 1 for a serving kind whose peers come and go (tcp, unix, pty): after a
 * peer leaves, xp_accept waits for the next.  0 for a line that is over
 * when its peer goes (stdio, tty, an attaching side). */
int xp_listening(const struct xport *x);

long xp_read(struct xport *x, void *buf, size_t n, int timeout_ms);

/* Writes all n bytes unless the timeout passes first or the peer goes
 * away; returns bytes written (possibly < n on timeout), XP_EOF, XP_ERR. */
long xp_write(struct xport *x, const void *buf, size_t n, int timeout_ms);

/* Forget the current peer (after XP_EOF or a protocol goodbye).  Listening
 * kinds go back to listening; stdio/tty/spawn become permanently closed. */
void xp_drop(struct xport *x);

/* Close and free (NULL is fine).  A spawned child: its stdin is closed and
 * it is waited for (up to 5 s, then killed); see xp_child_status. */
void xp_close(struct xport *x);

/* For a spawned machine: wait up to timeout_ms for it to exit and return
 * its exit code (0..255), 128+signal if killed, or -1 if still running
 * (or not a spawned machine). */
int xp_child_status(struct xport *x, int timeout_ms);

/* For a spawned machine still running: send it signal sig.  0, or -1 when
 * there is no such child (not spawned, or already reaped). */
int xp_child_signal(struct xport *x, int sig);

/* The fd to poll() for readability, or -1 (usb, or no peer). */
int xp_fd(const struct xport *x);

/* The transport's kind, as SPECs name it: "stdio", "pty", "tcp", "unix",
 * "tty", "usb". */
const char *xp_kind(const struct xport *x);

/* pty: slave path; tcp: "ADDR:PORT" actually bound; unix: socket path. */
const char *xp_path(const struct xport *x);

const char *xp_error(const struct xport *x);

/* Serving side: the line to tell the user where the machine can be
 * reached ("serving on pty /dev/pts/3", "listening on tcp:127.0.0.1:5000",
 * "listening on unix:PATH"), NULL for a kind with nothing to say (stdio,
 * tty) and on the attaching side. */
const char *xp_serving(const struct xport *x);

#endif
