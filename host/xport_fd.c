/*
 * xport_fd.c -- what every fd-based transport shares: SPEC dispatch
 * (xp_serve, xp_attach; the SPEC parsed by xport_spec.c), the read/write/poll loop, and the common entry
 * points.  Invariants: no call blocks past its timeout (fds are polled
 * before every read and write, and written in chunks the kernel takes at
 * once); SIGPIPE is ignored, so a vanished peer is XP_EOF, never a signal.
 */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "xport.h"
#include "xport_impl.h"

void xp_seterr(struct xport *x, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(x->err, sizeof x->err, fmt, ap);
    va_end(ap);
}

uint64_t xpi_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

void xpi_sleep_ms(int ms)
{
    struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };
    while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
        ;
}

struct xport *xpi_new(const struct xport_ops *ops)
{
    static int sigpipe_ignored;
    if (!sigpipe_ignored) {
        signal(SIGPIPE, SIG_IGN);
        sigpipe_ignored = 1;
    }
    struct xport *x = calloc(1, sizeof *x);
    if (!x)
        return NULL;
    x->ops = ops;
    x->fd = x->wfd = x->lfd = -1;
    x->child_status = -1;
    return x;
}

/* Remaining time of a deadline; -1 stays -1 (forever). */
static int left_ms(uint64_t end, int timeout_ms)
{
    if (timeout_ms < 0)
        return -1;
    uint64_t now = xpi_now_ms();
    return now >= end ? 0 : (int)(end - now);
}

int xpi_poll1(int fd, short ev, int timeout_ms, short *rev)
{
    struct pollfd p = { fd, ev, 0 };
    uint64_t end = xpi_now_ms() + (uint64_t)(timeout_ms < 0 ? 0 : timeout_ms);
    for (;;) {
        int r = poll(&p, 1, left_ms(end, timeout_ms));
        if (r < 0 && errno == EINTR)
            continue;
        if (rev)
            *rev = r > 0 ? p.revents : 0;
        return r;
    }
}

long xpi_fd_read(struct xport *x, void *buf, size_t n, int timeout_ms)
{
    if (x->fd < 0)
        return XP_EOF;
    short rev;
    int r = xpi_poll1(x->fd, POLLIN, timeout_ms, &rev);
    if (r < 0) {
        xp_seterr(x, "poll: %s", strerror(errno));
        return XP_ERR;
    }
    if (r == 0)
        return 0;
    if (!(rev & POLLIN) && (rev & (POLLHUP | POLLERR)))
        return XP_EOF;
    for (;;) {
        ssize_t k = read(x->fd, buf, n);
        if (k > 0)
            return (long)k;
        if (k == 0)
            return XP_EOF;
        if (errno == EINTR)
            continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK)
            return 0;
        if (errno == EIO || errno == ECONNRESET || errno == EPIPE || errno == ENOTCONN)
            return XP_EOF;
        xp_seterr(x, "read: %s", strerror(errno));
        return XP_ERR;
    }
}

long xpi_fd_write(struct xport *x, const void *buf, size_t n, int timeout_ms)
{
    if (x->wfd < 0)
        return XP_EOF;
    const uint8_t *p = buf;
    size_t done = 0;
    uint64_t end = xpi_now_ms() + (uint64_t)(timeout_ms < 0 ? 0 : timeout_ms);
    while (done < n) {
        short rev;
        int r = xpi_poll1(x->wfd, POLLOUT, left_ms(end, timeout_ms), &rev);
        if (r < 0) {
            xp_seterr(x, "poll: %s", strerror(errno));
            return XP_ERR;
        }
        if (r == 0)
            break;
        if (!(rev & POLLOUT) && (rev & (POLLHUP | POLLERR)))
            return done ? (long)done : XP_EOF;
        size_t chunk = n - done > 512 ? 512 : n - done; /* a pipe takes it at once */
        ssize_t k = write(x->wfd, p + done, chunk);
        if (k > 0) {
            done += (size_t)k;
            continue;
        }
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (left_ms(end, timeout_ms) == 0)
                break;
            xpi_sleep_ms(1);
            continue;
        }
        if (k < 0 && (errno == EPIPE || errno == ECONNRESET || errno == EIO || errno == ENOTCONN))
            return done ? (long)done : XP_EOF;
        xp_seterr(x, "write: %s", k < 0 ? strerror(errno) : "wrote nothing");
        return XP_ERR;
    }
    return (long)done;
}

/* ---- the public entry points ------------------------------------------- */

struct xport *xp_serve(const char *spec, char *err, size_t errlen)
{
    struct xps s;
    if (xps_parse(spec, XPS_SERVE, &s, err, errlen) < 0)
        return NULL;
    switch (s.kind) {
    case XPS_STDIO: return xpi_stdio_serve(err, errlen);
    case XPS_PTY: return xpi_pty_serve(err, errlen);
    case XPS_TCP: return xpi_tcp_serve(&s, err, errlen);
    case XPS_UNIX: return xpi_unix_serve(s.path, err, errlen);
    default: return xpi_tty_open(s.path, s.baud, err, errlen);
    }
}

struct xport *xp_attach(const char *spec, int timeout_ms, char *err, size_t errlen)
{
    struct xps s;
    if (xps_parse(spec, XPS_ATTACH, &s, err, errlen) < 0)
        return NULL;
    switch (s.kind) {
    case XPS_TCP: return xpi_tcp_attach(&s, timeout_ms, err, errlen);
    case XPS_UNIX: return xpi_unix_attach(s.path, timeout_ms, err, errlen);
    case XPS_USB:
        if (xp_usb_attach)
            return xp_usb_attach(spec, timeout_ms, err, errlen);
        if (err && errlen)
            snprintf(err, errlen, "%s: this build has no USB transport", spec);
        return NULL;
    case XPS_PTY: return xpi_tty_open(s.path, XPS_BAUD_DEFAULT, err, errlen);
    default: return xpi_tty_open(s.path, s.baud, err, errlen);
    }
}

/* Kinds without fds (usb) are attached until they fail. */
static int fd_based(const struct xport *x)
{
    return !x->ops->name || strcmp(x->ops->name, "usb") != 0;
}

int xp_accept(struct xport *x, int timeout_ms)
{
    if (!x->ops->accept)
        return x->fd >= 0 || !fd_based(x) ? 1 : XP_ERR;
    return x->ops->accept(x, timeout_ms);
}

int xp_connected(const struct xport *x)
{
    if (!fd_based(x))
        return 1;
    if (x->fd < 0)
        return 0;
    if (x->ops->accept == xpi_pty_accept) {
        /* no slave: gone -- but not while its last bytes (an ACK, BYE) wait
         * to be read: they say whether it left holding the final frame */
        short rev;
        if (xpi_poll1(x->fd, POLLIN, 0, &rev) > 0 && (rev & POLLHUP) && !(rev & POLLIN))
            return 0;
    }
    return 1;
}

long xp_read(struct xport *x, void *buf, size_t n, int timeout_ms)
{
    return x->ops->read(x, buf, n, timeout_ms);
}

long xp_write(struct xport *x, const void *buf, size_t n, int timeout_ms)
{
    return x->ops->write(x, buf, n, timeout_ms);
}

void xp_drop(struct xport *x)
{
    if (x->ops->drop)
        x->ops->drop(x);
}

void xp_close(struct xport *x)
{
    if (x)
        x->ops->close(x);
}

int xp_fd(const struct xport *x)
{
    return fd_based(x) ? x->fd : -1;
}

const char *xp_path(const struct xport *x)
{
    return x->path;
}

const char *xp_error(const struct xport *x)
{
    return x->err;
}
