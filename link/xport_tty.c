/*
 * xport_tty.c -- a serial device (tty:PATH[@BAUD]) or the slave of the
 * machine's pty (pty:PATH): opened non-blocking, termios raw, 8N1, no
 * parity, no flow control (neither RTS/CTS nor XON/XOFF), modem lines
 * ignored (CLOCAL), VMIN 0 / VTIME 0.  BAUD defaults to 115200 and must be
 * one termios knows.  A tty is always "attached": the protocol's handshake
 * and keepalives tell whether anyone is at the other end.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "xport_impl.h"

static speed_t tty_speed(long baud)
{
    static const struct { long b; speed_t s; } tab[] = {
        { 1200, B1200 }, { 2400, B2400 }, { 4800, B4800 }, { 9600, B9600 },
        { 19200, B19200 }, { 38400, B38400 }, { 57600, B57600 }, { 115200, B115200 },
        { 230400, B230400 }, { 460800, B460800 }, { 921600, B921600 },
        { 1000000, B1000000 }, { 2000000, B2000000 }, { 3000000, B3000000 },
    };
    for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++)
        if (tab[i].b == baud)
            return tab[i].s;
    return (speed_t)-1;
}

static void tty_drop(struct xport *x)
{
    (void)x; /* the line stays open: a host may come back on it */
}

static void tty_close(struct xport *x)
{
    if (x->fd >= 0)
        close(x->fd);
    free(x);
}

static const struct xport_ops tty_ops = {
    .name = "tty", .read = xpi_fd_read, .write = xpi_fd_write, .drop = tty_drop,
    .close = tty_close,
};

struct xport *xpi_tty_open(const char *path, long baud, char *err, size_t errlen)
{
    speed_t sp = tty_speed(baud);
    if (sp == (speed_t)-1) { /* xport_spec.c lets only the rates below through */
        snprintf(err, errlen, "tty:%s: %ld baud is not a standard rate", path, baud);
        return NULL;
    }
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return NULL;
    }
    struct termios t;
    if (tcgetattr(fd, &t) < 0) {
        snprintf(err, errlen, "%s: not a terminal: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    cfmakeraw(&t);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB | CSTOPB | CRTSCTS);
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_iflag &= ~(tcflag_t)(IXON | IXOFF | IXANY);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, sp);
    cfsetospeed(&t, sp);
    if (tcsetattr(fd, TCSANOW, &t) < 0) {
        snprintf(err, errlen, "%s: cannot set raw %ld-baud 8N1: %s", path, baud, strerror(errno));
        close(fd);
        return NULL;
    }
    tcflush(fd, TCIOFLUSH);
    struct xport *x = xpi_new(&tty_ops);
    if (!x) {
        close(fd);
        snprintf(err, errlen, "tty: out of memory");
        return NULL;
    }
    x->fd = x->wfd = fd;
    snprintf(x->path, sizeof x->path, "%s", path);
    return x;
}
