/*
 * xport_pty.c -- the machine serves on a pseudo-terminal it creates; the
 * host opens the slave (pty:PATH, by xport_tty.c).  The pty is raw 8-bit.
 * A host is attached while the slave is open: with no slave the master
 * polls POLLHUP (and reads EIO), which is how attach and detach are seen.
 * Invariant: the master stays open (and its path valid) until xp_close.
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "xport_impl.h"

static int pty_live(struct xport *x)
{
    short rev;
    int r = xpi_poll1(x->lfd, POLLIN, 0, &rev);
    return !(r > 0 && (rev & POLLHUP)); /* HUP: no slave (pending bytes are lost) */
}

static int pty_accept(struct xport *x, int timeout_ms)
{
    uint64_t end = xpi_now_ms() + (uint64_t)(timeout_ms < 0 ? 0 : timeout_ms);
    for (;;) {
        if (pty_live(x)) {
            x->fd = x->wfd = x->lfd;
            return 1;
        }
        x->fd = x->wfd = -1;
        if (timeout_ms >= 0 && xpi_now_ms() >= end)
            return 0;
        xpi_sleep_ms(10);
    }
}

/* No slave: gone -- but not while its last bytes (an ACK, BYE) wait to be
 * read: they say whether it left holding the final frame. */
static int pty_connected(const struct xport *x)
{
    short rev;
    if (x->fd < 0)
        return 0;
    return !(xpi_poll1(x->fd, POLLIN, 0, &rev) > 0 && (rev & POLLHUP) && !(rev & POLLIN));
}

static long pty_read(struct xport *x, void *buf, size_t n, int timeout_ms)
{
    long r = xpi_fd_read(x, buf, n, timeout_ms);
    if (r == XP_EOF)
        x->fd = x->wfd = -1;
    return r;
}

static void pty_drop(struct xport *x)
{
    x->fd = x->wfd = -1; /* the master stays; accept waits for a slave */
}

static void pty_close(struct xport *x)
{
    if (x->lfd >= 0)
        close(x->lfd);
    free(x);
}

static const struct xport_ops pty_ops = {
    .name = "pty", .read = pty_read, .write = xpi_fd_write, .accept = pty_accept,
    .connected = pty_connected, .drop = pty_drop, .close = pty_close,
};

struct xport *xpi_pty_serve(char *err, size_t errlen)
{
    int m = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (m < 0 || grantpt(m) < 0 || unlockpt(m) < 0) {
        snprintf(err, errlen, "pty: cannot create a pseudo-terminal: %s", strerror(errno));
        if (m >= 0)
            close(m);
        return NULL;
    }
    struct termios t;
    if (tcgetattr(m, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(m, TCSANOW, &t);
    }
    xpi_set_nonblock(m);
    struct xport *x = xpi_new(&pty_ops);
    if (!x) {
        close(m);
        snprintf(err, errlen, "pty: out of memory");
        return NULL;
    }
    x->lfd = m;
    x->listening = 1;
    const char *name = ptsname(m);
    snprintf(x->path, sizeof x->path, "%s", name ? name : "?");
    snprintf(x->serving, sizeof x->serving, "serving on pty %s", x->path);
    /* open and close the slave once: from then on "no slave" polls as
     * POLLHUP (a fresh pty would look attached) */
    int s = name ? open(name, O_RDWR | O_NOCTTY | O_CLOEXEC) : -1;
    if (s >= 0)
        close(s);
    return x;
}
