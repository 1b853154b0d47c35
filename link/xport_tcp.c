/*
 * xport_tcp.c -- tcp:ADDR:PORT (parsed and range-checked by xport_spec.c).  Serving: listen on ADDR:PORT (PORT 0 picks
 * one; xp_path says which), one host at a time, the next accepted when the
 * current one is dropped.  Attaching: connect within the timeout.  ADDR may
 * be a name, an IPv4 address or an IPv6 one in brackets.  TCP_NODELAY on
 * both ends (packets are small and latency drives the ARQ).
 */
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "xport_impl.h"

static void sock_close(struct xport *x)
{
    xpi_sock_drop(x);
    if (x->lfd >= 0)
        close(x->lfd);
    free(x);
}

static const struct xport_ops tcp_serve_ops = {
    .name = "tcp", .read = xpi_fd_read, .write = xpi_fd_write, .accept = xpi_sock_accept,
    .drop = xpi_sock_drop, .close = sock_close,
};
static const struct xport_ops tcp_attach_ops = {
    .name = "tcp", .read = xpi_fd_read, .write = xpi_fd_write, .drop = xpi_sock_drop,
    .close = sock_close,
};

/* The addresses of s (passive: for listening, an empty ADDR meaning every
 * interface), or NULL with the resolver's message in err; *name gets
 * "ADDR:PORT" as given, for messages (IPv6 in brackets). */
static struct addrinfo *tcp_lookup(const struct xps *s, int passive, char *name, size_t n,
                                   char *err, size_t errlen)
{
    char port[8];
    snprintf(name, n, strchr(s->addr, ':') ? "[%s]:%u" : "%s:%u", s->addr, s->port);
    snprintf(port, sizeof port, "%u", s->port);
    struct addrinfo hints, *ai = NULL;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = passive ? AI_PASSIVE | AI_NUMERICSERV : AI_NUMERICSERV;
    int g = getaddrinfo(passive && !s->addr[0] ? NULL : s->addr, port, &hints, &ai);
    if (g) {
        snprintf(err, errlen, "tcp:%s: %s", name, gai_strerror(g));
        return NULL;
    }
    return ai;
}

struct xport *xpi_tcp_serve(const struct xps *s, char *err, size_t errlen)
{
    char arg[XPS_TEXT_MAX + 16];
    struct addrinfo *ai = tcp_lookup(s, 1, arg, sizeof arg, err, errlen);
    if (!ai)
        return NULL;
    int fd = -1, e = 0;
    for (struct addrinfo *a = ai; a; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            e = errno;
            continue;
        }
        int one = 1;
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (bind(fd, a->ai_addr, a->ai_addrlen) == 0 && listen(fd, 4) == 0)
            break;
        e = errno;
        close(fd);
        fd = -1;
    }
    freeaddrinfo(ai);
    if (fd < 0) {
        snprintf(err, errlen, "tcp:%s: cannot listen: %s", arg, strerror(e));
        return NULL;
    }
    struct xport *x = xpi_new(&tcp_serve_ops);
    if (!x) {
        close(fd);
        snprintf(err, errlen, "tcp: out of memory");
        return NULL;
    }
    x->lfd = fd;
    x->listening = 1;
    struct sockaddr_storage ss;
    socklen_t sl = sizeof ss;
    char hb[NI_MAXHOST] = "?", pb[NI_MAXSERV] = "?";
    if (getsockname(fd, (struct sockaddr *)&ss, &sl) == 0)
        getnameinfo((struct sockaddr *)&ss, sl, hb, sizeof hb, pb, sizeof pb, NI_NUMERICHOST | NI_NUMERICSERV);
    snprintf(x->path, sizeof x->path, "%s:%s", hb, pb);
    snprintf(x->serving, sizeof x->serving, "listening on tcp:%s", x->path);
    return x;
}

struct xport *xpi_tcp_attach(const struct xps *s, int timeout_ms, char *err, size_t errlen)
{
    char arg[XPS_TEXT_MAX + 16];
    struct addrinfo *ai = tcp_lookup(s, 0, arg, sizeof arg, err, errlen);
    if (!ai)
        return NULL;
    int fd = -1, e = 0;
    for (struct addrinfo *a = ai; a; a = a->ai_next) {
        fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            e = errno;
            continue;
        }
        if (xpi_connect(fd, a->ai_addr, a->ai_addrlen, timeout_ms) == 0)
            break;
        e = errno;
        close(fd);
        fd = -1;
    }
    freeaddrinfo(ai);
    if (fd < 0) {
        snprintf(err, errlen, "tcp:%s: cannot connect: %s", arg, strerror(e));
        return NULL;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    struct xport *x = xpi_new(&tcp_attach_ops);
    if (!x) {
        close(fd);
        snprintf(err, errlen, "tcp: out of memory");
        return NULL;
    }
    x->fd = x->wfd = fd;
    snprintf(x->path, sizeof x->path, "%.250s", arg);
    return x;
}
