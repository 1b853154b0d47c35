/*
 * usb.h -- the link over USB: a vendor-specific interface with one bulk IN
 * and one bulk OUT endpoint (docs/usb.md), driven through libusb-1.0.
 * Implemented in link/xport_usb.c; it is the transport of the
 * `usb[:VID:PID[:SERIAL]]` link SPEC (xp_attach), and tests/test_usb.c
 * drives it through -Wl,--wrap mocks of libusb (the only seam).
 *
 * Every call that can fail returns 0 (or a byte count) or a negative libusb
 * error code (LIBUSB_ERROR_*), and writes one sentence saying what went wrong
 * and what to do into the link's message buffer (usb_message) or, for
 * usb_open, into the caller's buffer.  Nothing here prints.
 */
#ifndef SENKO_USB_H
#define SENKO_USB_H

#include <stddef.h>
#include <stdint.h>

/* The default device: pid.codes' shared test VID:PID.  The 1982 machine had
 * no USB; a USB-serial bridge for it is a reconstruction (docs/usb.md). */
#define USB_DEFAULT_VID 0x1209
#define USB_DEFAULT_PID 0x0001

#define USB_TIMEOUT_MS 1000      /* default per-transfer timeout */
#define USB_BUF_BYTES 16384      /* IN buffer: a multiple of any max packet size */
#define USB_MSG_BYTES 320

struct usb_id {
    uint16_t vid, pid;
    char serial[64];             /* "" = any serial number */
};

struct usb_link;

/* Parse a link SPEC "usb", "usb:VID:PID" or "usb:VID:PID:SERIAL" (VID, PID
 * in hex, 1 to 4 digits).  Returns 0, or -1 with a message in err. */
int usb_parse_spec(const char *spec, struct usb_id *id, char *err, size_t errlen);

/* Find the device, open it, find the bulk endpoint pair, detach a kernel
 * driver if one holds the interface, and claim it.  timeout_ms bounds every
 * later transfer (0 = USB_TIMEOUT_MS).  Returns 0 with *out set, or a
 * negative libusb code with a message in err (LIBUSB_ERROR_NOT_FOUND when no
 * device matches, LIBUSB_ERROR_ACCESS names the udev rule...). */
int usb_open(struct usb_link **out, const struct usb_id *id, int timeout_ms,
             char *err, size_t errlen);

/* Read up to n bytes, waiting at most timeout_ms (<0: the link's timeout).
 * Returns the byte count (>0), 0 when nothing came in time, or a negative
 * libusb code (LIBUSB_ERROR_NO_DEVICE: unplugged). */
long usb_read(struct usb_link *u, void *buf, size_t n, int timeout_ms);

/* Write all n bytes, each transfer bounded by timeout_ms (<0: the link's
 * timeout).  Returns n or a negative libusb code (LIBUSB_ERROR_TIMEOUT: the
 * device stopped reading; the message says how many bytes did go out). */
long usb_write(struct usb_link *u, const void *buf, size_t n, int timeout_ms);

/* The last error's sentence ("" if none). */
const char *usb_message(const struct usb_link *u);

/* Release the interface, close and free (NULL is fine). */
void usb_close(struct usb_link *u);

/* One sentence for a libusb code in the context `what` (e.g. "claiming
 * interface 0"); exposed for the tests. */
void usb_explain(int rc, const char *what, const struct usb_id *id,
                 char *buf, size_t n);

#endif
