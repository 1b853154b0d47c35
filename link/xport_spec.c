/*
 * xport_spec.c -- the link SPEC parser (see xport_spec.h).
 *
 * Invariants: every accepted SPEC has every field in range (a port that
 * fits 16 bits, a path that fits its buffer and, for unix:, sun_path; a
 * baud rate from the standard table; VID and PID of 1-4 hex digits); every
 * refused one gets exactly one sentence naming the SPEC, what is wrong and
 * the accepted form.  Numbers are read digit by digit with an explicit
 * bound, so nothing wraps (99999 or 4294967297 is "out of range", never a
 * port modulo 2^16).
 */
#include <stdio.h>
#include <string.h>

#include "xport_spec.h"

static const long xps_bauds[] = {
    1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200,
    230400, 460800, 921600, 1000000, 2000000, 3000000,
};

int xps_baud_ok(long baud)
{
    for (size_t i = 0; i < sizeof xps_bauds / sizeof xps_bauds[0]; i++)
        if (xps_bauds[i] == baud)
            return 1;
    return 0;
}

const char *xps_forms(int side)
{
    return side == XPS_SERVE ? "stdio, pty, tcp:ADDR:PORT, unix:PATH or tty:PATH[@BAUD]"
                             : "pty:PATH, tcp:ADDR:PORT, unix:PATH, tty:PATH[@BAUD] or "
                               "usb[:VID:PID[:SERIAL]]";
}

static int xps_fail(char *err, size_t errlen, const char *spec, const char *fmt, const char *a)
{
    char what[200];
    snprintf(what, sizeof what, fmt, a);
    if (err && errlen)
        snprintf(err, errlen, "--link %.200s: %s", spec, what);
    return -1;
}

/* Decimal digits s[0..n) as a value <= hi.  0, or -1 (no digits, another
 * character, or above hi -- detected before it could wrap). */
static int xps_dec(const char *s, size_t n, unsigned long hi, unsigned long *v)
{
    unsigned long x = 0;
    if (n == 0)
        return -1;
    for (size_t i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9')
            return -1;
        unsigned d = (unsigned)(s[i] - '0');
        if (x > (hi - d) / 10)
            return -2;
        x = x * 10 + d;
    }
    *v = x;
    return 0;
}

static int xps_hex16(const char *s, size_t n, uint16_t *v)
{
    unsigned x = 0;
    if (n < 1 || n > 4)
        return -1;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
              : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
        if (d < 0)
            return -1;
        x = x * 16 + (unsigned)d;
    }
    *v = (uint16_t)x;
    return 0;
}

static int xps_tcp(const char *spec, const char *a, int side, struct xps *s, char *err, size_t errlen)
{
    static const char form[] = "expected tcp:ADDR:PORT%s";
    const char *range = side == XPS_SERVE ? " (PORT 0 to 65535; 0: any free port)"
                                          : " (PORT 1 to 65535)";
    const char *c = strrchr(a, ':');
    if (!c)
        return xps_fail(err, errlen, spec, form, range);
    size_t n = (size_t)(c - a);
    const char *h = a;
    if (n >= 2 && a[0] == '[' && a[n - 1] == ']') {
        h++;
        n -= 2;
    } else if (memchr(a, '[', n) || memchr(a, ']', n)) {
        return xps_fail(err, errlen, spec, "an IPv6 ADDR goes in brackets: tcp:[ADDR]:PORT%s", range);
    }
    if (n >= sizeof s->addr)
        return xps_fail(err, errlen, spec, "ADDR is too long%s", "");
    if (n == 0 && side == XPS_ATTACH)
        return xps_fail(err, errlen, spec, "which machine? expected tcp:ADDR:PORT%s", range);
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)h[i] <= ' ' || h[i] == 0x7F)
            return xps_fail(err, errlen, spec, "ADDR contains a blank or control character; %s",
                            "expected tcp:ADDR:PORT");
    unsigned long port;
    int r = xps_dec(c + 1, strlen(c + 1), 65535, &port);
    if (r == -1)
        return xps_fail(err, errlen, spec, c[1] ? "PORT is not a number; expected tcp:ADDR:PORT%s"
                                                : "no PORT; expected tcp:ADDR:PORT%s", range);
    if (r < 0 || (port == 0 && side == XPS_ATTACH))
        return xps_fail(err, errlen, spec, "PORT out of range%s", range);
    memcpy(s->addr, h, n);
    s->addr[n] = 0;
    s->port = (unsigned)port;
    return 0;
}

static int xps_path(const char *spec, const char *p, size_t max, struct xps *s, const char *form,
                    char *err, size_t errlen)
{
    size_t n = strlen(p);
    if (n == 0)
        return xps_fail(err, errlen, spec, "no PATH; expected %s", form);
    if (n > max)
        return xps_fail(err, errlen, spec, "PATH is too long; expected %s", form);
    memcpy(s->path, p, n + 1);
    return 0;
}

static int xps_tty(const char *spec, const char *a, struct xps *s, char *err, size_t errlen)
{
    static const char form[] = "tty:PATH[@BAUD]";
    const char *at = strrchr(a, '@');
    size_t n = at ? (size_t)(at - a) : strlen(a);
    char path[XPS_TEXT_MAX];
    if (n >= sizeof path)
        return xps_fail(err, errlen, spec, "PATH is too long; expected %s", form);
    memcpy(path, a, n);
    path[n] = 0;
    if (xps_path(spec, path, sizeof s->path - 1, s, form, err, errlen) < 0)
        return -1;
    s->baud = XPS_BAUD_DEFAULT;
    if (at) {
        unsigned long b;
        if (xps_dec(at + 1, strlen(at + 1), 100000000ul, &b) != 0 || !xps_baud_ok((long)b))
            return xps_fail(err, errlen, spec,
                            "BAUD is not a standard rate (1200, 2400, 4800, 9600, 19200, 38400, "
                            "57600, 115200, 230400, 460800, 921600, 1000000, 2000000 or "
                            "3000000); expected %s", form);
        s->baud = (long)b;
    }
    return 0;
}

static int xps_usb(const char *spec, const char *a, struct xps *s, char *err, size_t errlen)
{
    static const char form[] = "expected usb, usb:VID:PID or usb:VID:PID:SERIAL "
                               "(VID, PID in hex, e.g. usb:1209:0001)%s";
    s->vid = XPS_USB_VID;
    s->pid = XPS_USB_PID;
    if (!a)
        return 0;
    const char *c1 = strchr(a, ':');
    if (!c1 || xps_hex16(a, (size_t)(c1 - a), &s->vid))
        return xps_fail(err, errlen, spec, form, "");
    const char *p = c1 + 1, *c2 = strchr(p, ':');
    if (xps_hex16(p, c2 ? (size_t)(c2 - p) : strlen(p), &s->pid))
        return xps_fail(err, errlen, spec, form, "");
    if (c2) {
        size_t n = strlen(c2 + 1);
        if (n == 0 || n > XPS_SERIAL_MAX)
            return xps_fail(err, errlen, spec, form, n ? "; SERIAL at most 63 characters" : "");
        memcpy(s->serial, c2 + 1, n + 1);
    }
    return 0;
}

int xps_parse(const char *spec, int side, struct xps *s, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (!spec)
        spec = "";
    const char *colon = strchr(spec, ':');
    size_t kl = colon ? (size_t)(colon - spec) : strlen(spec);
    const char *a = colon ? colon + 1 : NULL;   /* what follows KIND: */
#define KIND(k) (kl == sizeof(k) - 1 && memcmp(spec, k, kl) == 0)
    if (KIND("stdio") && !a) {
        if (side == XPS_ATTACH)
            return xps_fail(err, errlen, spec, "%s", "stdio is the machine's side; the host starts "
                            "the machine itself: senko-host ... -- senko-emu SCENE --link stdio");
        s->kind = XPS_STDIO;
        return 0;
    }
    if (KIND("pty")) {
        s->kind = XPS_PTY;
        if (side == XPS_SERVE) {
            if (a)
                return xps_fail(err, errlen, spec, "%s", "the machine creates its own pty and "
                                "prints its path: --link pty");
            return 0;
        }
        if (!a)
            return xps_fail(err, errlen, spec, "%s", "give the path the machine printed: "
                            "pty:/dev/pts/N");
        return xps_path(spec, a, sizeof s->path - 1, s, "pty:PATH", err, errlen);
    }
    if (KIND("tcp")) {
        s->kind = XPS_TCP;
        if (!a)
            return xps_fail(err, errlen, spec, "expected tcp:ADDR:PORT%s",
                            side == XPS_SERVE ? " (PORT 0 to 65535; 0: any free port)"
                                              : " (PORT 1 to 65535)");
        return xps_tcp(spec, a, side, s, err, errlen);
    }
    if (KIND("unix")) {
        s->kind = XPS_UNIX;
        return xps_path(spec, a ? a : "", XPS_UNIX_PATH_MAX, s, "unix:PATH", err, errlen);
    }
    if (KIND("tty")) {
        s->kind = XPS_TTY;
        return xps_tty(spec, a ? a : "", s, err, errlen);
    }
    if (KIND("usb")) {
        s->kind = XPS_USB;
        if (side == XPS_SERVE)
            return xps_fail(err, errlen, spec, "%s", "the machine cannot serve USB; USB is the "
                            "host's side (senko-host --link usb)");
        return xps_usb(spec, a, s, err, errlen);
    }
#undef KIND
    s->kind = 0;
    return xps_fail(err, errlen, spec, "unknown link; expected %s", xps_forms(side));
}
