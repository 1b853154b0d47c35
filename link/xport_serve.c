/*
 * xport_serve.c -- the serving side's dispatcher (the machine's): a SPEC,
 * parsed by the one parser (xport_spec.c), to the constructor of its kind.
 * USB is an attaching kind only, so the machine never links libusb.
 */
#include <stdio.h>

#include "xport_impl.h"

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
    case XPS_TTY: return xpi_tty_open(s.path, s.baud, err, errlen);
    default:
        snprintf(err, errlen, "%s: not a serving link", spec);
        return NULL;
    }
}
