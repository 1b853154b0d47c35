/*
 * xport_attach.c -- the attaching side's dispatcher (the host's): a SPEC,
 * parsed by the one parser (xport_spec.c), to the constructor of its kind.
 * (xp_spawn, the machine on our pipes, is xport_stdio.c's.)
 */
#include <stdio.h>

#include "xport_impl.h"

struct xport *xp_attach(const char *spec, int timeout_ms, char *err, size_t errlen)
{
    struct xps s;
    if (xps_parse(spec, XPS_ATTACH, &s, err, errlen) < 0)
        return NULL;
    switch (s.kind) {
    case XPS_TCP: return xpi_tcp_attach(&s, timeout_ms, err, errlen);
    case XPS_UNIX: return xpi_unix_attach(s.path, timeout_ms, err, errlen);
    case XPS_USB: return xpi_usb_attach(&s, timeout_ms, err, errlen);
    case XPS_PTY: return xpi_tty_open(s.path, XPS_BAUD_DEFAULT, err, errlen);
    case XPS_TTY: return xpi_tty_open(s.path, s.baud, err, errlen);
    default:
        snprintf(err, errlen, "%s: not an attaching link", spec);
        return NULL;
    }
}
