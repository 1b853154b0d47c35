/*
 * xport_fd.c -- the helpers the transports share (xport_impl.h): a new
 * transport, its error message, the clock, the read/write/poll loop on fds,
 * and the socket accept/drop/connect of tcp and unix.  It names no
 * transport.  Invariants: no call blocks past its timeout (fds are polled
 * before every read and write, and written in chunks the kernel takes at
 * once); SIGPIPE is ignored, so a vanished peer is XP_EOF, never a signal.
 */
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "xport_impl.h"

void xpi_seterr(struct xport *x, const char *fmt, ...)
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
        xpi_seterr(x, "poll: %s", strerror(errno));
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
        xpi_seterr(x, "read: %s", strerror(errno));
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
            xpi_seterr(x, "poll: %s", strerror(errno));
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
        xpi_seterr(x, "write: %s", k < 0 ? strerror(errno) : "wrote nothing");
        return XP_ERR;
    }
    return (long)done;
}

int xpi_set_nonblock(int fd)
{
    int fl = fcntl(fd, F_GETFL);
    return fl < 0 ? -1 : fcntl(fd, F_SETFL, fl | O_NONBLOCK);
}

/* ---- listening sockets (tcp, unix) ---------------------------------------- */

int xpi_sock_accept(struct xport *x, int timeout_ms)
{
    if (x->fd >= 0)
        return 1;
    short rev;
    int r = xpi_poll1(x->lfd, POLLIN, timeout_ms, &rev);
    if (r < 0) {
        xpi_seterr(x, "poll: %s", strerror(errno));
        return XP_ERR;
    }
    if (r == 0)
        return 0;
    int fd = accept4(x->lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
        if (errno == EAGAIN || errno == EINTR || errno == ECONNABORTED)
            return 0;
        xpi_seterr(x, "accept: %s", strerror(errno));
        return XP_ERR;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one); /* fails quietly on unix */
    x->fd = x->wfd = fd;
    return 1;
}

void xpi_sock_drop(struct xport *x)
{
    if (x->fd >= 0)
        close(x->fd);
    x->fd = x->wfd = -1;
}

int xpi_connect(int fd, const void *sa, unsigned salen, int timeout_ms)
{
    if (connect(fd, sa, (socklen_t)salen) == 0)
        return 0;
    if (errno != EINPROGRESS && errno != EAGAIN)
        return -1;
    short rev;
    int r = xpi_poll1(fd, POLLOUT, timeout_ms < 0 ? 30000 : timeout_ms, &rev);
    if (r <= 0) {
        errno = r == 0 ? ETIMEDOUT : errno;
        return -1;
    }
    int e = 0;
    socklen_t el = sizeof e;
    getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &el);
    if (e) {
        errno = e;
        return -1;
    }
    return 0;
}
