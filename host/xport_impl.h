/*
 * xport_impl.h -- private to host/xport_*.c: the fd helpers and each kind's
 * constructor.
 */
#ifndef SENKO_XPORT_IMPL_H
#define SENKO_XPORT_IMPL_H

#include <stdint.h>
#include "xport.h"
#include "xport_spec.h"

uint64_t xpi_now_ms(void);
void xpi_sleep_ms(int ms);
struct xport *xpi_new(const struct xport_ops *ops);
int xpi_poll1(int fd, short ev, int timeout_ms, short *rev);
long xpi_fd_read(struct xport *x, void *buf, size_t n, int timeout_ms);
long xpi_fd_write(struct xport *x, const void *buf, size_t n, int timeout_ms);
int xpi_set_nonblock(int fd);

struct xport *xpi_stdio_serve(char *err, size_t errlen);
struct xport *xpi_pty_serve(char *err, size_t errlen);
int xpi_pty_accept(struct xport *x, int timeout_ms);
struct xport *xpi_tcp_serve(const struct xps *s, char *err, size_t errlen);
struct xport *xpi_tcp_attach(const struct xps *s, int timeout_ms, char *err, size_t errlen);
struct xport *xpi_unix_serve(const char *arg, char *err, size_t errlen);
struct xport *xpi_unix_attach(const char *arg, int timeout_ms, char *err, size_t errlen);
struct xport *xpi_tty_open(const char *path, long baud, char *err, size_t errlen);

/* listening sockets (tcp, unix): accept one peer, drop it */
int xpi_sock_accept(struct xport *x, int timeout_ms);
void xpi_sock_drop(struct xport *x);
/* connect fd (nonblocking) within timeout_ms; 0 or -1 with errno */
int xpi_connect(int fd, const void *sa, unsigned salen, int timeout_ms);

#endif
