/*
 * xport_impl.h -- private to link/xport_*.c: what a transport is (struct
 * xport, its operations), the helpers every fd-based transport shares
 * (xport_fd.c), and each kind's constructor, which the two dispatchers
 * (xport_serve.c, xport_attach.c) call.  Nothing outside link/ includes it.
 */
#ifndef SENKO_XPORT_IMPL_H
#define SENKO_XPORT_IMPL_H

#include <stdint.h>
#include <sys/types.h>

#include "xport.h"
#include "xport_spec.h"

/* A transport's implementation (one table per kind).  Every member may be
 * NULL except name, read, write and close. */
struct xport_ops {
    const char *name;                                     /* "tcp", "usb"... */
    long (*read)(struct xport *x, void *buf, size_t n, int timeout_ms);
    long (*write)(struct xport *x, const void *buf, size_t n, int timeout_ms);
    int (*accept)(struct xport *x, int timeout_ms);       /* serving side; NULL: a
                                                             kind attached while connected */
    int (*connected)(const struct xport *x);              /* NULL: while it has a data fd */
    void (*drop)(struct xport *x);                        /* forget the peer */
    void (*close)(struct xport *x);                       /* free everything */
};

/* The common part of every transport; the kind's own state hangs on priv. */
struct xport {
    const struct xport_ops *ops;
    int fd;            /* data fd (-1: no peer yet / none, e.g. usb) */
    int wfd;           /* fd written (== fd except stdio / spawn) */
    int lfd;           /* listening fd, -1 if not a listening kind */
    int listening;     /* 1: tcp/unix/pty serving side (peers come and go) */
    pid_t child;       /* xp_spawn: the child's pid, else 0 */
    int child_status;  /* its wait status once reaped, else -1 */
    void *priv;        /* implementation's own state */
    char path[256];    /* pty slave path, "ADDR:PORT" listened on, socket path */
    char err[256];     /* last error message */
    char serving[320]; /* what the serving side announces (xp_serving), "" none */
};

/* ---- xport_fd.c: the shared helpers --------------------------------------- */

/* A new transport of kind ops, no fds, SIGPIPE ignored from now on. */
struct xport *xpi_new(const struct xport_ops *ops);
/* printf into x->err */
void xpi_seterr(struct xport *x, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
uint64_t xpi_now_ms(void);
void xpi_sleep_ms(int ms);
int xpi_poll1(int fd, short ev, int timeout_ms, short *rev);
long xpi_fd_read(struct xport *x, void *buf, size_t n, int timeout_ms);
long xpi_fd_write(struct xport *x, const void *buf, size_t n, int timeout_ms);
int xpi_set_nonblock(int fd);
/* listening sockets (tcp, unix): accept one peer, drop it */
int xpi_sock_accept(struct xport *x, int timeout_ms);
void xpi_sock_drop(struct xport *x);
/* connect fd (nonblocking) within timeout_ms; 0 or -1 with errno */
int xpi_connect(int fd, const void *sa, unsigned salen, int timeout_ms);

/* ---- each kind's constructors (the dispatchers call them) --------------------- */

struct xport *xpi_stdio_serve(char *err, size_t errlen);
struct xport *xpi_pty_serve(char *err, size_t errlen);
struct xport *xpi_tcp_serve(const struct xps *s, char *err, size_t errlen);
struct xport *xpi_tcp_attach(const struct xps *s, int timeout_ms, char *err, size_t errlen);
struct xport *xpi_unix_serve(const char *path, char *err, size_t errlen);
struct xport *xpi_unix_attach(const char *path, int timeout_ms, char *err, size_t errlen);
struct xport *xpi_tty_open(const char *path, long baud, char *err, size_t errlen);
struct xport *xpi_usb_attach(const struct xps *s, int timeout_ms, char *err, size_t errlen);

#endif
