/*
 * xport_usb.c -- the link over USB bulk endpoints, through libusb-1.0.
 *
 * Invariants:
 *  - Every libusb call that can block has an explicit timeout (the link's,
 *    USB_TIMEOUT_MS unless set); nothing waits forever.
 *  - Every libusb error becomes exactly one sentence (usb_explain) naming
 *    what we were doing, the device, and what the user can do about it.
 *  - IN transfers always ask for USB_BUF_BYTES (a multiple of every max
 *    packet size), so the device can never overflow us; bytes beyond what
 *    the caller asked for wait in u->in[] for the next usb_read.
 *  - LIBUSB_ERROR_NO_DEVICE (unplugged) is sticky: every later call fails
 *    the same way without touching libusb again.
 *  - libusb is reached only through the functions below, which the tests
 *    wrap (-Wl,--wrap=libusb_...).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libusb.h>

#include "usb.h"
#include "xport_impl.h"

struct usb_link {
    libusb_context *ctx;
    libusb_device_handle *h;
    struct usb_id id;
    int iface;
    unsigned char ep_in, ep_out;
    int timeout_ms;
    int gone;                       /* sticky LIBUSB_ERROR_NO_DEVICE */
    size_t in_pos, in_len;
    unsigned char in[USB_BUF_BYTES];
    char msg[USB_MSG_BYTES];
};

/* ---- messages ------------------------------------------------------------ */

void usb_explain(int rc, const char *what, const struct usb_id *id, char *buf, size_t n)
{
    char dev[96];
    if (id)
        snprintf(dev, sizeof dev, "USB device %04x:%04x%s%s", id->vid, id->pid,
                 id->serial[0] ? " serial " : "", id->serial);
    else
        snprintf(dev, sizeof dev, "USB");
    const char *why;
    switch (rc) {
    case LIBUSB_ERROR_ACCESS:
        why = "permission denied: install the udev rule from docs/usb.md "
              "(/etc/udev/rules.d/70-senko.rules), replug the device, or run as root";
        break;
    case LIBUSB_ERROR_NO_DEVICE:
        why = "the device is gone (unplugged or reset); plug it back in and run again";
        break;
    case LIBUSB_ERROR_NOT_FOUND:
        why = "not found: check the cable and VID:PID (lsusb), or the serial number";
        break;
    case LIBUSB_ERROR_BUSY:
        why = "the interface is held by another program or a kernel driver that could "
              "not be detached; close the other program (fuser /dev/bus/usb/*/*)";
        break;
    case LIBUSB_ERROR_TIMEOUT:
        why = "timed out: the device is not answering";
        break;
    case LIBUSB_ERROR_PIPE:
        why = "the endpoint stalled (device-side error) and clearing the halt did not help";
        break;
    case LIBUSB_ERROR_OVERFLOW:
        why = "the device sent more data than was asked for";
        break;
    case LIBUSB_ERROR_IO:
        why = "input/output error on the bus (cable, hub or power)";
        break;
    case LIBUSB_ERROR_INVALID_PARAM:
        why = "invalid parameter (a bug in senko-host)";
        break;
    case LIBUSB_ERROR_INTERRUPTED:
        why = "interrupted by a signal";
        break;
    case LIBUSB_ERROR_NO_MEM:
        why = "out of memory";
        break;
    case LIBUSB_ERROR_NOT_SUPPORTED:
        why = "not supported by this platform's USB stack (is usbfs mounted? in a "
              "container, pass /dev/bus/usb through)";
        break;
    default:
        why = "unexpected libusb error";
        break;
    }
    snprintf(buf, n, "%s: %s: %s (%s)", dev, what, why, libusb_error_name(rc));
}

static int fail(struct usb_link *u, int rc, const char *what)
{
    usb_explain(rc, what, &u->id, u->msg, sizeof u->msg);
    if (rc == LIBUSB_ERROR_NO_DEVICE)
        u->gone = 1;
    return rc;
}

/* ---- spec (xport_spec.c parses it) -------------------------------------------- */

int usb_parse_spec(const char *spec, struct usb_id *id, char *err, size_t errlen)
{
    struct xps s;
    memset(id, 0, sizeof *id);
    id->vid = USB_DEFAULT_VID;
    id->pid = USB_DEFAULT_PID;
    if (xps_parse(spec, XPS_ATTACH, &s, err, errlen) < 0 || s.kind != XPS_USB) {
        snprintf(err, errlen, "bad link SPEC '%.200s': expected usb, usb:VID:PID or "
                 "usb:VID:PID:SERIAL (VID, PID in hex, e.g. usb:1209:0001)", spec);
        return -1;
    }
    id->vid = s.vid;
    id->pid = s.pid;
    snprintf(id->serial, sizeof id->serial, "%s", s.serial);
    return 0;
}

/* ---- open ---------------------------------------------------------------- */

/* The first interface of the active configuration with a bulk IN and a bulk
 * OUT endpoint (vendor-specific class preferred).  Returns 0 or NOT_FOUND. */
static int find_endpoints(libusb_device *dev, struct usb_link *u)
{
    struct libusb_config_descriptor *cfg = NULL;
    int rc = libusb_get_active_config_descriptor(dev, &cfg);
    if (rc < 0)
        return rc;
    int best = -1, best_vendor = 0;
    unsigned char bin = 0, bout = 0;
    for (int i = 0; i < cfg->bNumInterfaces; i++) {
        const struct libusb_interface *itf = &cfg->interface[i];
        if (itf->num_altsetting < 1)
            continue;
        const struct libusb_interface_descriptor *alt = &itf->altsetting[0];
        unsigned char in = 0, out = 0;
        for (int e = 0; e < alt->bNumEndpoints; e++) {
            const struct libusb_endpoint_descriptor *ep = &alt->endpoint[e];
            if ((ep->bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK)
                continue;
            if (ep->bEndpointAddress & LIBUSB_ENDPOINT_IN) {
                if (!in) in = ep->bEndpointAddress;
            } else if (!out) {
                out = ep->bEndpointAddress;
            }
        }
        if (!in || !out)
            continue;
        int vendor = alt->bInterfaceClass == LIBUSB_CLASS_VENDOR_SPEC;
        if (best < 0 || (vendor && !best_vendor)) {
            best = alt->bInterfaceNumber;
            best_vendor = vendor;
            bin = in;
            bout = out;
        }
    }
    libusb_free_config_descriptor(cfg);
    if (best < 0)
        return LIBUSB_ERROR_NOT_FOUND;
    u->iface = best;
    u->ep_in = bin;
    u->ep_out = bout;
    return 0;
}

int usb_open(struct usb_link **out, const struct usb_id *id, int timeout_ms,
             char *err, size_t errlen)
{
    *out = NULL;
    struct usb_link *u = calloc(1, sizeof *u);
    if (!u) {
        usb_explain(LIBUSB_ERROR_NO_MEM, "opening", id, err, errlen);
        return LIBUSB_ERROR_NO_MEM;
    }
    u->id = *id;
    u->timeout_ms = timeout_ms > 0 ? timeout_ms : USB_TIMEOUT_MS;
    u->iface = -1;

    libusb_device **list = NULL;
    libusb_device *dev = NULL;
    int rc = libusb_init(&u->ctx);
    if (rc < 0) {
        u->ctx = NULL;
        usb_explain(rc, "starting libusb", id, err, errlen);
        goto out;
    }
    ssize_t n = libusb_get_device_list(u->ctx, &list);
    if (n < 0) {
        rc = (int)n;
        list = NULL;
        usb_explain(rc, "listing the USB devices", id, err, errlen);
        goto out;
    }
    /* Open every VID:PID match in turn until one has the serial we want;
     * remember the most telling failure (ACCESS beats NOT_FOUND). */
    int first_err = LIBUSB_ERROR_NOT_FOUND;
    const char *first_what = "looking for the device";
    for (ssize_t i = 0; i < n && !u->h; i++) {
        struct libusb_device_descriptor d;
        if (libusb_get_device_descriptor(list[i], &d) < 0)
            continue;
        if (d.idVendor != id->vid || d.idProduct != id->pid)
            continue;
        libusb_device_handle *h = NULL;
        int orc = libusb_open(list[i], &h);
        if (orc < 0) {
            if (first_err == LIBUSB_ERROR_NOT_FOUND) {
                first_err = orc;
                first_what = "opening the device";
            }
            continue;
        }
        if (id->serial[0]) {
            unsigned char s[sizeof id->serial + 1];
            int sl = d.iSerialNumber
                   ? libusb_get_string_descriptor_ascii(h, d.iSerialNumber, s, sizeof s)
                   : LIBUSB_ERROR_NOT_FOUND;
            if (sl < 0 || (size_t)sl != strlen(id->serial) || memcmp(s, id->serial, (size_t)sl)) {
                libusb_close(h);
                continue;
            }
        }
        u->h = h;
        dev = list[i];
    }
    if (!u->h) {
        rc = first_err;
        usb_explain(rc, first_what, id, err, errlen);
        goto out;
    }
    rc = find_endpoints(dev, u);
    if (rc < 0) {
        usb_explain(rc, rc == LIBUSB_ERROR_NOT_FOUND
                    ? "finding an interface with a bulk IN and a bulk OUT endpoint"
                    : "reading the configuration descriptor", id, err, errlen);
        goto out;
    }
    /* Linux: let libusb detach (and later re-attach) a kernel driver such as
     * cdc_acm.  Other platforms say NOT_SUPPORTED, which is fine. */
    rc = libusb_set_auto_detach_kernel_driver(u->h, 1);
    if (rc < 0 && rc != LIBUSB_ERROR_NOT_SUPPORTED) {
        usb_explain(rc, "detaching the kernel driver", id, err, errlen);
        goto out;
    }
    rc = libusb_claim_interface(u->h, u->iface);
    if (rc < 0) {
        char what[48];
        snprintf(what, sizeof what, "claiming interface %d", u->iface);
        usb_explain(rc, what, id, err, errlen);
        u->iface = -1;
        goto out;
    }
    rc = 0;
out:
    if (list)
        libusb_free_device_list(list, 1);
    if (rc < 0) {
        usb_close(u);
        return rc;
    }
    *out = u;
    return 0;
}

/* ---- transfers -------------------------------------------------------------- */

/* One bulk transfer; a stall is cleared once and the transfer retried. */
static int bulk(struct usb_link *u, unsigned char ep, unsigned char *buf, int len,
                int *done, int timeout_ms)
{
    *done = 0;
    int rc = libusb_bulk_transfer(u->h, ep, buf, len, done, (unsigned)timeout_ms);
    if (rc == LIBUSB_ERROR_PIPE) {
        int crc = libusb_clear_halt(u->h, ep);
        if (crc < 0)
            return crc == LIBUSB_ERROR_NO_DEVICE ? crc : LIBUSB_ERROR_PIPE;
        *done = 0;
        rc = libusb_bulk_transfer(u->h, ep, buf, len, done, (unsigned)timeout_ms);
    }
    return rc;
}

long usb_read(struct usb_link *u, void *buf, size_t n, int timeout_ms)
{
    if (u->gone)
        return LIBUSB_ERROR_NO_DEVICE;
    if (n == 0)
        return 0;
    if (u->in_pos == u->in_len) {
        int done = 0;
        u->in_pos = u->in_len = 0;
        /* libusb reads timeout 0 as "forever": the shortest wait is 1 ms */
        int rc = bulk(u, u->ep_in, u->in, (int)sizeof u->in, &done,
                      timeout_ms < 0 ? u->timeout_ms : timeout_ms == 0 ? 1 : timeout_ms);
        if (done > 0)
            u->in_len = (size_t)done;        /* data counts, even with a timeout */
        else if (rc == LIBUSB_ERROR_TIMEOUT || rc == LIBUSB_ERROR_INTERRUPTED || rc == 0)
            return 0;
        else
            return fail(u, rc, "reading from the bulk IN endpoint");
        if (rc < 0 && rc != LIBUSB_ERROR_TIMEOUT && rc != LIBUSB_ERROR_INTERRUPTED)
            fail(u, rc, "reading from the bulk IN endpoint");   /* reported next time */
    }
    size_t k = u->in_len - u->in_pos;
    if (k > n)
        k = n;
    memcpy(buf, u->in + u->in_pos, k);
    u->in_pos += k;
    return (long)k;
}

long usb_write(struct usb_link *u, const void *buf, size_t n, int timeout_ms)
{
    if (u->gone)
        return LIBUSB_ERROR_NO_DEVICE;
    const unsigned char *p = buf;
    size_t sent = 0;
    while (sent < n) {
        size_t chunk = n - sent > USB_BUF_BYTES ? USB_BUF_BYTES : n - sent;
        int done = 0;
        /* libusb takes a non-const buffer even for OUT transfers */
        int rc = bulk(u, u->ep_out, (unsigned char *)(uintptr_t)(p + sent), (int)chunk,
                      &done, timeout_ms <= 0 ? u->timeout_ms : timeout_ms);
        if (done > 0)
            sent += (size_t)done;
        if (rc == LIBUSB_ERROR_INTERRUPTED && done >= 0)
            continue;
        if (rc < 0) {
            char what[96];
            snprintf(what, sizeof what, "writing to the bulk OUT endpoint (%zu of %zu bytes sent)",
                     sent, n);
            return fail(u, rc, what);
        }
    }
    return (long)n;
}

const char *usb_message(const struct usb_link *u)
{
    return u->msg;
}

void usb_close(struct usb_link *u)
{
    if (!u)
        return;
    if (u->h) {
        if (u->iface >= 0 && !u->gone)
            libusb_release_interface(u->h, u->iface);
        libusb_close(u->h);
    }
    if (u->ctx)
        libusb_exit(u->ctx);
    free(u);
}

/* ---- the xport face (xport.h, xport_impl.h) ------------------------------------------------ */

/* XP_EOF for an unplugged device (the peer went away; x->err says so),
 * XP_ERR for the rest, with usb_explain's sentence in x->err. */
static long xpu_status(struct xport *x, long rc)
{
    struct usb_link *u = x->priv;
    const char *m = usb_message(u);
    size_t k = strlen(m);
    if (k >= sizeof x->err)
        k = sizeof x->err - 1;             /* the sentences fit; be safe anyway */
    memcpy(x->err, m, k);
    x->err[k] = 0;
    return rc == LIBUSB_ERROR_NO_DEVICE ? XP_EOF : XP_ERR;
}

static long xpu_read(struct xport *x, void *buf, size_t n, int timeout_ms)
{
    struct usb_link *u = x->priv;
    for (;;) {
        long r = usb_read(u, buf, n, timeout_ms < 0 ? u->timeout_ms : timeout_ms);
        if (r < 0)
            return xpu_status(x, r);
        if (r > 0 || timeout_ms >= 0)
            return r;
    }
}

static long xpu_write(struct xport *x, const void *buf, size_t n, int timeout_ms)
{
    struct usb_link *u = x->priv;
    long r;
    do
        r = usb_write(u, buf, n, timeout_ms);
    while (r == LIBUSB_ERROR_TIMEOUT && timeout_ms < 0);
    return r < 0 ? xpu_status(x, r) : r;
}

static void xpu_close(struct xport *x)
{
    usb_close(x->priv);
    free(x);
}

/* attached until it fails (the device has no fd to watch) */
static int xpu_connected(const struct xport *x)
{
    (void)x;
    return 1;
}

static const struct xport_ops xpu_ops = {
    .name = "usb", .read = xpu_read, .write = xpu_write, .connected = xpu_connected,
    .close = xpu_close,
};

struct xport *xpi_usb_attach(const struct xps *s, int timeout_ms, char *err, size_t errlen)
{
    struct usb_id id;
    memset(&id, 0, sizeof id);
    id.vid = s->vid;
    id.pid = s->pid;
    snprintf(id.serial, sizeof id.serial, "%s", s->serial);
    struct xport *x = xpi_new(&xpu_ops);
    if (!x) {
        snprintf(err, errlen, "usb: out of memory");
        return NULL;
    }
    struct usb_link *u = NULL;
    if (usb_open(&u, &id, timeout_ms > 0 ? timeout_ms : USB_TIMEOUT_MS, err, errlen) < 0) {
        free(x);
        return NULL;
    }
    x->priv = u;
    snprintf(x->path, sizeof x->path, "%04x:%04x", id.vid, id.pid);
    return x;
}
