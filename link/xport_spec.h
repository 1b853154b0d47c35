/*
 * xport_spec.h -- the one parser of link SPECs (docs/protocol.md section 8),
 * for both ends of a link.  senko-emu (the serving side) and senko-host (the
 * attaching side) call it while they read their command lines, so that a
 * malformed SPEC is a usage error (exit 1) at once, before anything is
 * opened; xp_serve and xp_attach (xport_serve.c, xport_attach.c) take its
 * result, and usb_parse_spec (xport_usb.c) is a wrapper of it.
 *
 * Self-contained: no I/O, no sockets, no libusb; it only checks syntax and
 * ranges.  What only the system can tell (a host name that does not
 * resolve, a port in use, a device that is absent) is left to the
 * transport, and is a link failure (exit 4).
 *
 *   SPEC               serve (machine)            attach (host)
 *   stdio              fds 0/1                    -- (senko-host ... -- COMMAND)
 *   pty                create a pty               --
 *   pty:PATH           --                         open the slave PATH
 *   tcp:ADDR:PORT      listen; ADDR may be empty  connect; ADDR required
 *                      (any); PORT 0..65535       PORT 1..65535
 *                      (0: any free port)
 *   unix:PATH          listen                     connect   (PATH < 108 bytes)
 *   tty:PATH[@BAUD]    open, raw 8N1              the same  (BAUD a standard rate,
 *                                                           default 115200)
 *   usb[:VID:PID[:SERIAL]]  --                    libusb (VID, PID 1-4 hex digits,
 *                                                           default 1209:0001)
 * ADDR is a name, an IPv4 address, or an IPv6 address (in brackets, or bare:
 * the last ':' separates the port).
 */
#ifndef SENKO_XPORT_SPEC_H
#define SENKO_XPORT_SPEC_H

#include <stddef.h>
#include <stdint.h>

enum xps_kind { XPS_STDIO = 1, XPS_PTY, XPS_TCP, XPS_UNIX, XPS_TTY, XPS_USB };
enum xps_side { XPS_SERVE = 0, XPS_ATTACH = 1 };

#define XPS_TEXT_MAX 256        /* an address or path, NUL included */
#define XPS_UNIX_PATH_MAX 107   /* sockaddr_un.sun_path less its NUL */
#define XPS_SERIAL_MAX 63       /* a USB serial number */
#define XPS_BAUD_DEFAULT 115200
#define XPS_USB_VID 0x1209      /* pid.codes' test VID:PID (docs/usb.md) */
#define XPS_USB_PID 0x0001

struct xps {
    int kind;                   /* enum xps_kind */
    char addr[XPS_TEXT_MAX];    /* tcp: ADDR, brackets removed ("" = any) */
    unsigned port;              /* tcp */
    char path[XPS_TEXT_MAX];    /* unix, tty, pty (attach) */
    long baud;                  /* tty */
    uint16_t vid, pid;          /* usb */
    char serial[XPS_SERIAL_MAX + 1]; /* usb: "" = any */
};

/* Parse SPEC for one side (enum xps_side).  0 with *s filled, or -1 with
 * one sentence in err that names SPEC and the accepted forms. */
int xps_parse(const char *spec, int side, struct xps *s, char *err, size_t errlen);

/* 1 when baud is one of the standard rates tty: accepts. */
int xps_baud_ok(long baud);

/* The forms one side accepts, for messages and --help. */
const char *xps_forms(int side);

#endif
