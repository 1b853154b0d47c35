/*
 * test_usb.c -- the USB transport (link/xport_usb.c) against a mocked
 * libusb.  These machines have no USB bus, so libusb is replaced at its seam
 * by -Wl,--wrap: the mocks return libusb's own codes (LIBUSB_ERROR_*), the
 * call sequence is scripted with will_return, and a small fake bus supplies
 * device and configuration descriptors.
 */
/* test-objs: link/xport_usb link/xport_spec link/xport link/xport_fd link/xport_attach link/xport_tcp link/xport_unix link/xport_tty */
/* test-ldflags: -Wl,--wrap=libusb_init,--wrap=libusb_exit,--wrap=libusb_get_device_list,--wrap=libusb_free_device_list,--wrap=libusb_get_device_descriptor,--wrap=libusb_open,--wrap=libusb_close,--wrap=libusb_get_string_descriptor_ascii,--wrap=libusb_get_active_config_descriptor,--wrap=libusb_free_config_descriptor,--wrap=libusb_set_auto_detach_kernel_driver,--wrap=libusb_claim_interface,--wrap=libusb_release_interface,--wrap=libusb_bulk_transfer,--wrap=libusb_clear_halt */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>
#include <libusb.h>

#include "usb.h"
#include "xport.h"

/* ---- the fake bus ---------------------------------------------------------- */

struct fake_dev {
    uint16_t vid, pid;
    const char *serial;
    int cdc_first;            /* a CDC interface with bulk endpoints before ours */
};

static struct fake_dev fk_devs[4];
static int fk_ndev;
static int fk_open_handles, fk_claimed, fk_released, fk_inits, fk_exits, fk_halts;
static int fk_no_bulk;                     /* config without any bulk pair */
static unsigned fk_last_timeout;
static unsigned char fk_last_ep;
static unsigned char fk_out[1 << 17];
static size_t fk_out_len;
static int fk_ctx_token, fk_handle_token[4];

static int fake_setup(void **state)
{
    (void)state;
    memset(fk_devs, 0, sizeof fk_devs);
    fk_ndev = 0;
    fk_open_handles = fk_claimed = fk_released = fk_inits = fk_exits = fk_halts = 0;
    fk_no_bulk = 0;
    fk_last_timeout = 0;
    fk_last_ep = 0;
    fk_out_len = 0;
    return 0;
}

static void add_dev(uint16_t vid, uint16_t pid, const char *serial)
{
    fk_devs[fk_ndev].vid = vid;
    fk_devs[fk_ndev].pid = pid;
    fk_devs[fk_ndev].serial = serial;
    fk_ndev++;
}

static int dev_index(libusb_device *d)
{
    return (int)((struct fake_dev *)(void *)d - fk_devs);
}

int __wrap_libusb_init(libusb_context **ctx);
int __wrap_libusb_init(libusb_context **ctx)
{
    int rc = mock_type(int);
    if (rc == 0) {
        *ctx = (libusb_context *)(void *)&fk_ctx_token;
        fk_inits++;
    }
    return rc;
}

void __wrap_libusb_exit(libusb_context *ctx);
void __wrap_libusb_exit(libusb_context *ctx)
{
    assert_ptr_equal(ctx, &fk_ctx_token);
    fk_exits++;
}

ssize_t __wrap_libusb_get_device_list(libusb_context *ctx, libusb_device ***list);
ssize_t __wrap_libusb_get_device_list(libusb_context *ctx, libusb_device ***list)
{
    assert_ptr_equal(ctx, &fk_ctx_token);
    ssize_t rc = mock_type(ssize_t);
    if (rc < 0)
        return rc;
    libusb_device **l = calloc((size_t)fk_ndev + 1, sizeof *l);
    assert_non_null(l);
    for (int i = 0; i < fk_ndev; i++)
        l[i] = (libusb_device *)(void *)&fk_devs[i];
    *list = l;
    return fk_ndev;
}

void __wrap_libusb_free_device_list(libusb_device **list, int unref);
void __wrap_libusb_free_device_list(libusb_device **list, int unref)
{
    assert_int_equal(unref, 1);
    free(list);
}

int __wrap_libusb_get_device_descriptor(libusb_device *dev, struct libusb_device_descriptor *d);
int __wrap_libusb_get_device_descriptor(libusb_device *dev, struct libusb_device_descriptor *d)
{
    struct fake_dev *f = (struct fake_dev *)(void *)dev;
    memset(d, 0, sizeof *d);
    d->bLength = LIBUSB_DT_DEVICE_SIZE;
    d->bDescriptorType = LIBUSB_DT_DEVICE;
    d->idVendor = f->vid;
    d->idProduct = f->pid;
    d->iSerialNumber = f->serial ? 3 : 0;
    d->bNumConfigurations = 1;
    return 0;
}

int __wrap_libusb_open(libusb_device *dev, libusb_device_handle **h);
int __wrap_libusb_open(libusb_device *dev, libusb_device_handle **h)
{
    int rc = mock_type(int);
    if (rc == 0) {
        *h = (libusb_device_handle *)(void *)&fk_handle_token[dev_index(dev)];
        fk_open_handles++;
    }
    return rc;
}

void __wrap_libusb_close(libusb_device_handle *h);
void __wrap_libusb_close(libusb_device_handle *h)
{
    assert_non_null(h);
    fk_open_handles--;
}

int __wrap_libusb_get_string_descriptor_ascii(libusb_device_handle *h, uint8_t idx,
                                              unsigned char *data, int length);
int __wrap_libusb_get_string_descriptor_ascii(libusb_device_handle *h, uint8_t idx,
                                              unsigned char *data, int length)
{
    int i = (int)((int *)(void *)h - fk_handle_token);
    assert_int_equal(idx, 3);
    const char *s = fk_devs[i].serial;
    int n = (int)strlen(s);
    if (n > length - 1)
        n = length - 1;
    memcpy(data, s, (size_t)n);
    data[n] = 0;
    return n;
}

/* Interface 0: CDC data (class 0x0a) with bulk 0x82/0x02; interface 1: vendor
 * (0xff) with bulk 0x81/0x01 plus an interrupt endpoint.  The transport must
 * pick the vendor one. */
static struct libusb_endpoint_descriptor fk_ep_cdc[2], fk_ep_vendor[3];
static struct libusb_interface_descriptor fk_alt[2];
static struct libusb_interface fk_itf[2];
static struct libusb_config_descriptor fk_cfg;

int __wrap_libusb_get_active_config_descriptor(libusb_device *dev,
                                               struct libusb_config_descriptor **cfg);
int __wrap_libusb_get_active_config_descriptor(libusb_device *dev,
                                               struct libusb_config_descriptor **cfg)
{
    (void)dev;
    memset(fk_ep_cdc, 0, sizeof fk_ep_cdc);
    memset(fk_ep_vendor, 0, sizeof fk_ep_vendor);
    memset(fk_alt, 0, sizeof fk_alt);
    memset(fk_itf, 0, sizeof fk_itf);
    memset(&fk_cfg, 0, sizeof fk_cfg);
    uint8_t bulk = fk_no_bulk ? LIBUSB_TRANSFER_TYPE_INTERRUPT : LIBUSB_TRANSFER_TYPE_BULK;
    fk_ep_cdc[0].bEndpointAddress = 0x82; fk_ep_cdc[0].bmAttributes = bulk;
    fk_ep_cdc[1].bEndpointAddress = 0x02; fk_ep_cdc[1].bmAttributes = bulk;
    fk_ep_vendor[0].bEndpointAddress = 0x83; fk_ep_vendor[0].bmAttributes = LIBUSB_TRANSFER_TYPE_INTERRUPT;
    fk_ep_vendor[1].bEndpointAddress = 0x81; fk_ep_vendor[1].bmAttributes = bulk;
    fk_ep_vendor[2].bEndpointAddress = 0x01; fk_ep_vendor[2].bmAttributes = bulk;
    fk_alt[0].bInterfaceNumber = 0; fk_alt[0].bInterfaceClass = LIBUSB_CLASS_DATA;
    fk_alt[0].bNumEndpoints = 2; fk_alt[0].endpoint = fk_ep_cdc;
    fk_alt[1].bInterfaceNumber = 1; fk_alt[1].bInterfaceClass = LIBUSB_CLASS_VENDOR_SPEC;
    fk_alt[1].bNumEndpoints = 3; fk_alt[1].endpoint = fk_ep_vendor;
    fk_itf[0].altsetting = &fk_alt[0]; fk_itf[0].num_altsetting = 1;
    fk_itf[1].altsetting = &fk_alt[1]; fk_itf[1].num_altsetting = 1;
    fk_cfg.bNumInterfaces = 2;
    fk_cfg.interface = fk_itf;
    *cfg = &fk_cfg;
    return mock_type(int);
}

void __wrap_libusb_free_config_descriptor(struct libusb_config_descriptor *cfg);
void __wrap_libusb_free_config_descriptor(struct libusb_config_descriptor *cfg)
{
    assert_ptr_equal(cfg, &fk_cfg);
}

int __wrap_libusb_set_auto_detach_kernel_driver(libusb_device_handle *h, int enable);
int __wrap_libusb_set_auto_detach_kernel_driver(libusb_device_handle *h, int enable)
{
    (void)h;
    assert_int_equal(enable, 1);
    return mock_type(int);
}

int __wrap_libusb_claim_interface(libusb_device_handle *h, int iface);
int __wrap_libusb_claim_interface(libusb_device_handle *h, int iface)
{
    (void)h;
    check_expected(iface);
    int rc = mock_type(int);
    if (rc == 0)
        fk_claimed++;
    return rc;
}

int __wrap_libusb_release_interface(libusb_device_handle *h, int iface);
int __wrap_libusb_release_interface(libusb_device_handle *h, int iface)
{
    (void)h;
    (void)iface;
    fk_released++;
    return 0;
}

int __wrap_libusb_clear_halt(libusb_device_handle *h, unsigned char ep);
int __wrap_libusb_clear_halt(libusb_device_handle *h, unsigned char ep)
{
    (void)h;
    (void)ep;
    fk_halts++;
    return mock_type(int);
}

/* Scripted: each call takes (rc, byte count, data pointer) from the queue.
 * IN: copies the bytes to the caller.  OUT: accepts that many bytes. */
int __wrap_libusb_bulk_transfer(libusb_device_handle *h, unsigned char ep,
                                unsigned char *data, int length, int *transferred,
                                unsigned int timeout);
int __wrap_libusb_bulk_transfer(libusb_device_handle *h, unsigned char ep,
                                unsigned char *data, int length, int *transferred,
                                unsigned int timeout)
{
    (void)h;
    int rc = mock_type(int);
    int n = mock_type(int);
    const unsigned char *src = mock_ptr_type(const unsigned char *);
    fk_last_timeout = timeout;
    fk_last_ep = ep;
    assert_true(timeout > 0);                  /* never an unbounded wait */
    if (n > length)
        n = length;
    if (ep & LIBUSB_ENDPOINT_IN) {
        assert_int_equal(length % 512, 0);     /* never an overflow */
        if (n > 0)
            memcpy(data, src, (size_t)n);
    } else {
        if (n < 0)
            n = length;                        /* -1: take everything */
        memcpy(fk_out + fk_out_len, data, (size_t)n);
        fk_out_len += (size_t)n;
    }
    *transferred = n;
    return rc;
}

static void queue_bulk(int rc, int n, const void *data)
{
    will_return(__wrap_libusb_bulk_transfer, rc);
    will_return(__wrap_libusb_bulk_transfer, n);
    will_return(__wrap_libusb_bulk_transfer, data);
}

/* The libusb calls of a successful open of a one-device bus. */
static void queue_open_ok(void)
{
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return(__wrap_libusb_open, 0);
    will_return(__wrap_libusb_get_active_config_descriptor, 0);
    will_return(__wrap_libusb_set_auto_detach_kernel_driver, 0);
    expect_value(__wrap_libusb_claim_interface, iface, 1);
    will_return(__wrap_libusb_claim_interface, 0);
}

static struct usb_link *open_default(void)
{
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(0x1d6b, 0x0002, NULL);             /* a root hub, not ours */
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, "S1");
    assert_int_equal(usb_parse_spec("usb", &id, err, sizeof err), 0);
    queue_open_ok();
    assert_int_equal(usb_open(&u, &id, 250, err, sizeof err), 0);
    assert_non_null(u);
    return u;
}

static void assert_cleaned_up(void)
{
    assert_int_equal(fk_open_handles, 0);
    assert_int_equal(fk_exits, fk_inits);
}

/* ---- spec ---------------------------------------------------------------- */

static void test_usb_spec_default_and_explicit(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    assert_int_equal(usb_parse_spec("usb", &id, err, sizeof err), 0);
    assert_int_equal(id.vid, USB_DEFAULT_VID);
    assert_int_equal(id.pid, USB_DEFAULT_PID);
    assert_string_equal(id.serial, "");
    assert_int_equal(usb_parse_spec("usb:0403:6001", &id, err, sizeof err), 0);
    assert_int_equal(id.vid, 0x0403);
    assert_int_equal(id.pid, 0x6001);
    assert_int_equal(usb_parse_spec("usb:1209:BEEF:A1b2", &id, err, sizeof err), 0);
    assert_int_equal(id.pid, 0xbeef);
    assert_string_equal(id.serial, "A1b2");
}

static void test_usb_spec_rejects_garbage(void **state)
{
    (void)state;
    static const char *bad[] = { "usbx", "usb:", "usb:1209", "usb:12345:1", "usb:xyz:0001",
                                 "usb:1209:", "usb:1209:0001:", "usb::0001", "tcp:1:2" };
    struct usb_id id;
    char err[USB_MSG_BYTES];
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = 0;
        assert_int_equal(usb_parse_spec(bad[i], &id, err, sizeof err), -1);
        assert_non_null(strstr(err, "usb:VID:PID"));
    }
}

/* ---- open ------------------------------------------------------------------ */

static void test_usb_open_claims_vendor_interface(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    assert_int_equal(fk_claimed, 1);
    /* the endpoints are the vendor interface's, with the link's timeout */
    static const unsigned char hello[] = "hi";
    queue_bulk(0, -1, NULL);
    assert_int_equal(usb_write(u, hello, 2, -1), 2);
    assert_int_equal(fk_last_ep, 0x01);
    assert_int_equal(fk_last_timeout, 250);
    unsigned char buf[8];
    queue_bulk(0, 3, "abc");
    assert_int_equal(usb_read(u, buf, sizeof buf, 40), 3);
    assert_int_equal(fk_last_ep, 0x81);
    assert_int_equal(fk_last_timeout, 40);
    usb_close(u);
    assert_int_equal(fk_released, 1);
    assert_cleaned_up();
}

static void test_usb_open_no_device_is_not_found(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(0x1d6b, 0x0003, NULL);
    assert_int_equal(usb_parse_spec("usb:1209:0001", &id, err, sizeof err), 0);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_NOT_FOUND);
    assert_null(u);
    assert_non_null(strstr(err, "1209:0001"));
    assert_non_null(strstr(err, "lsusb"));
    assert_cleaned_up();
}

static void test_usb_open_access_names_udev_rule(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, NULL);
    usb_parse_spec("usb", &id, err, sizeof err);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return(__wrap_libusb_open, LIBUSB_ERROR_ACCESS);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_ACCESS);
    assert_non_null(strstr(err, "permission denied"));
    assert_non_null(strstr(err, "udev"));
    assert_non_null(strstr(err, "docs/usb.md"));
    assert_non_null(strstr(err, "LIBUSB_ERROR_ACCESS"));
    assert_cleaned_up();
}

static void test_usb_open_busy_interface(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, NULL);
    usb_parse_spec("usb", &id, err, sizeof err);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return(__wrap_libusb_open, 0);
    will_return(__wrap_libusb_get_active_config_descriptor, 0);
    will_return(__wrap_libusb_set_auto_detach_kernel_driver, LIBUSB_ERROR_NOT_SUPPORTED);
    expect_value(__wrap_libusb_claim_interface, iface, 1);
    will_return(__wrap_libusb_claim_interface, LIBUSB_ERROR_BUSY);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_BUSY);
    assert_non_null(strstr(err, "claiming interface 1"));
    assert_non_null(strstr(err, "another program"));
    assert_int_equal(fk_released, 0);          /* never claimed, never released */
    assert_cleaned_up();
}

static void test_usb_open_selects_serial_number(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, "AAA");
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, NULL);   /* no serial at all */
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, "BBB");
    assert_int_equal(usb_parse_spec("usb:1209:0001:BBB", &id, err, sizeof err), 0);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return_count(__wrap_libusb_open, 0, 3);
    will_return(__wrap_libusb_get_active_config_descriptor, 0);
    will_return(__wrap_libusb_set_auto_detach_kernel_driver, 0);
    expect_value(__wrap_libusb_claim_interface, iface, 1);
    will_return(__wrap_libusb_claim_interface, 0);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), 0);
    assert_int_equal(fk_open_handles, 1);      /* the two others were closed */
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_open_serial_mismatch_is_not_found(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, "AAA");
    usb_parse_spec("usb:1209:0001:ZZZ", &id, err, sizeof err);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return(__wrap_libusb_open, 0);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_NOT_FOUND);
    assert_non_null(strstr(err, "serial ZZZ"));
    assert_cleaned_up();
}

static void test_usb_open_init_and_list_failures(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    usb_parse_spec("usb", &id, err, sizeof err);
    will_return(__wrap_libusb_init, LIBUSB_ERROR_NOT_SUPPORTED);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_NOT_SUPPORTED);
    assert_non_null(strstr(err, "starting libusb"));
    assert_non_null(strstr(err, "usbfs"));
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, (ssize_t)LIBUSB_ERROR_NO_MEM);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_NO_MEM);
    assert_non_null(strstr(err, "listing"));
    assert_null(u);
    assert_cleaned_up();
}

static void test_usb_open_without_bulk_pair(void **state)
{
    (void)state;
    struct usb_id id;
    char err[USB_MSG_BYTES];
    struct usb_link *u = NULL;
    fk_no_bulk = 1;
    add_dev(USB_DEFAULT_VID, USB_DEFAULT_PID, NULL);
    usb_parse_spec("usb", &id, err, sizeof err);
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    will_return(__wrap_libusb_open, 0);
    will_return(__wrap_libusb_get_active_config_descriptor, 0);
    assert_int_equal(usb_open(&u, &id, 0, err, sizeof err), LIBUSB_ERROR_NOT_FOUND);
    assert_non_null(strstr(err, "bulk IN and a bulk OUT"));
    assert_cleaned_up();
}

/* ---- transfers ------------------------------------------------------------- */

static void test_usb_read_timeout_is_no_data(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    unsigned char buf[16];
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, 5), 0);
    assert_int_equal(fk_last_timeout, 5);
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, -1), 0);
    assert_int_equal(fk_last_timeout, 250);    /* the link's own */
    /* a timeout that still carried data delivers the data */
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 2, "ok");
    assert_int_equal(usb_read(u, buf, sizeof buf, 5), 2);
    assert_memory_equal(buf, "ok", 2);
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_read_keeps_extra_bytes(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    unsigned char buf[4];
    queue_bulk(0, 10, "0123456789");
    assert_int_equal(usb_read(u, buf, 4, 10), 4);
    assert_memory_equal(buf, "0123", 4);
    assert_int_equal(usb_read(u, buf, 4, 10), 4);  /* no transfer queued: buffered */
    assert_memory_equal(buf, "4567", 4);
    assert_int_equal(usb_read(u, buf, 4, 10), 2);
    assert_memory_equal(buf, "89", 2);
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_read_unplug_mid_frame_is_sticky(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    unsigned char buf[64];
    queue_bulk(0, 5, "frame");
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), 5);
    queue_bulk(LIBUSB_ERROR_NO_DEVICE, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), LIBUSB_ERROR_NO_DEVICE);
    assert_non_null(strstr(usb_message(u), "unplugged"));
    /* nothing queued: a second call must not reach libusb */
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), LIBUSB_ERROR_NO_DEVICE);
    assert_int_equal(usb_write(u, buf, 3, -1), LIBUSB_ERROR_NO_DEVICE);
    usb_close(u);
    assert_int_equal(fk_released, 0);          /* a gone device is only closed */
    assert_cleaned_up();
}

static void test_usb_read_stall_clears_halt_once(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    unsigned char buf[8];
    queue_bulk(LIBUSB_ERROR_PIPE, 0, NULL);
    will_return(__wrap_libusb_clear_halt, 0);
    queue_bulk(0, 2, "up");
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), 2);
    assert_int_equal(fk_halts, 1);
    /* stalled again after the clear: an error, said once */
    queue_bulk(LIBUSB_ERROR_PIPE, 0, NULL);
    will_return(__wrap_libusb_clear_halt, 0);
    queue_bulk(LIBUSB_ERROR_PIPE, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), LIBUSB_ERROR_PIPE);
    assert_non_null(strstr(usb_message(u), "stalled"));
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_read_io_error(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    unsigned char buf[8];
    queue_bulk(LIBUSB_ERROR_IO, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), LIBUSB_ERROR_IO);
    assert_non_null(strstr(usb_message(u), "bulk IN"));
    assert_non_null(strstr(usb_message(u), "LIBUSB_ERROR_IO"));
    queue_bulk(LIBUSB_ERROR_OVERFLOW, 0, NULL);
    assert_int_equal(usb_read(u, buf, sizeof buf, 10), LIBUSB_ERROR_OVERFLOW);
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_write_timeout_says_bytes_sent(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    static unsigned char big[40000];
    for (size_t i = 0; i < sizeof big; i++)
        big[i] = (unsigned char)(i * 7);
    queue_bulk(0, USB_BUF_BYTES, NULL);
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 100, NULL);
    assert_int_equal(usb_write(u, big, sizeof big, -1), LIBUSB_ERROR_TIMEOUT);
    assert_non_null(strstr(usb_message(u), "16484 of 40000 bytes"));
    assert_non_null(strstr(usb_message(u), "not answering"));
    assert_int_equal(fk_out_len, USB_BUF_BYTES + 100);
    assert_memory_equal(fk_out, big, fk_out_len);
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_write_chunks_and_resumes(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    static unsigned char big[40000];
    for (size_t i = 0; i < sizeof big; i++)
        big[i] = (unsigned char)(i * 13 + 1);
    queue_bulk(0, -1, NULL);                   /* 16384 */
    queue_bulk(LIBUSB_ERROR_INTERRUPTED, 1000, NULL);
    queue_bulk(0, -1, NULL);                   /* rest of the 2nd chunk */
    queue_bulk(0, -1, NULL);                   /* the tail */
    assert_int_equal(usb_write(u, big, sizeof big, -1), (long)sizeof big);
    assert_int_equal(fk_out_len, sizeof big);
    assert_memory_equal(fk_out, big, sizeof big);
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_write_unplugged(void **state)
{
    (void)state;
    struct usb_link *u = open_default();
    queue_bulk(LIBUSB_ERROR_NO_DEVICE, 0, NULL);
    assert_int_equal(usb_write(u, "x", 1, -1), LIBUSB_ERROR_NO_DEVICE);
    assert_non_null(strstr(usb_message(u), "gone"));
    usb_close(u);
    assert_cleaned_up();
}

static void test_usb_explain_one_sentence_per_code(void **state)
{
    (void)state;
    static const int codes[] = { LIBUSB_ERROR_IO, LIBUSB_ERROR_INVALID_PARAM, LIBUSB_ERROR_ACCESS,
                                 LIBUSB_ERROR_NO_DEVICE, LIBUSB_ERROR_NOT_FOUND, LIBUSB_ERROR_BUSY,
                                 LIBUSB_ERROR_TIMEOUT, LIBUSB_ERROR_OVERFLOW, LIBUSB_ERROR_PIPE,
                                 LIBUSB_ERROR_INTERRUPTED, LIBUSB_ERROR_NO_MEM,
                                 LIBUSB_ERROR_NOT_SUPPORTED, LIBUSB_ERROR_OTHER };
    enum { N = sizeof codes / sizeof codes[0] };
    char msg[N][USB_MSG_BYTES];
    struct usb_id id = { 0x1209, 0x0001, "" };
    for (int i = 0; i < N; i++) {
        usb_explain(codes[i], "doing x", &id, msg[i], sizeof msg[i]);
        assert_non_null(strstr(msg[i], "USB device 1209:0001: doing x: "));
        assert_non_null(strstr(msg[i], libusb_error_name(codes[i])));
        assert_null(strchr(msg[i], '\n'));
        for (int j = 0; j < i; j++)
            assert_string_not_equal(msg[i], msg[j]);
    }
}

/* ---- through the xport table ------------------------------------------------ */

static void test_usb_xport_attach_read_write_unplug(void **state)
{
    (void)state;
    add_dev(0x0403, 0x6001, NULL);
    queue_open_ok();
    char err[256];
    struct xport *x = xp_attach("usb:0403:6001", 300, err, sizeof err);
    assert_non_null(x);
    assert_string_equal(xp_kind(x), "usb");
    assert_int_equal(xp_fd(x), -1);            /* nothing to poll: reads time out */
    assert_int_equal(xp_connected(x), 1);      /* until it fails */
    assert_int_equal(xp_accept(x, 0), 1);
    assert_string_equal(xp_path(x), "0403:6001");
    unsigned char buf[8];
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 0, NULL);
    assert_int_equal(xp_read(x, buf, sizeof buf, 0), 0);
    assert_int_equal(fk_last_timeout, 1);      /* "don't wait" is not libusb's 0 = forever */
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 0, NULL);
    queue_bulk(LIBUSB_ERROR_TIMEOUT, 0, NULL);
    queue_bulk(0, 4, "SNKO");
    assert_int_equal(xp_read(x, buf, sizeof buf, -1), 4);   /* -1: until data */
    queue_bulk(0, -1, NULL);
    assert_int_equal(xp_write(x, "ack", 3, 100), 3);
    assert_int_equal(fk_last_timeout, 100);
    queue_bulk(LIBUSB_ERROR_NO_DEVICE, 0, NULL);
    assert_int_equal(xp_read(x, buf, sizeof buf, 10), XP_EOF);
    assert_non_null(strstr(xp_error(x), "unplugged"));
    xp_close(x);
    assert_cleaned_up();
    (void)err;
}

static void test_usb_xport_attach_failure_message(void **state)
{
    (void)state;
    char err[256] = "";
    assert_null(xp_attach("usb:zz", 300, err, sizeof err));
    assert_non_null(strstr(err, "usb:zz"));              /* the one parser's sentence */
    will_return(__wrap_libusb_init, 0);
    will_return(__wrap_libusb_get_device_list, 0);
    assert_null(xp_attach("usb", 300, err, sizeof err));
    assert_non_null(strstr(err, "1209:0001"));
    assert_non_null(strstr(err, "not found"));
    assert_cleaned_up();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_usb_spec_default_and_explicit, fake_setup),
        cmocka_unit_test_setup(test_usb_spec_rejects_garbage, fake_setup),
        cmocka_unit_test_setup(test_usb_open_claims_vendor_interface, fake_setup),
        cmocka_unit_test_setup(test_usb_open_no_device_is_not_found, fake_setup),
        cmocka_unit_test_setup(test_usb_open_access_names_udev_rule, fake_setup),
        cmocka_unit_test_setup(test_usb_open_busy_interface, fake_setup),
        cmocka_unit_test_setup(test_usb_open_selects_serial_number, fake_setup),
        cmocka_unit_test_setup(test_usb_open_serial_mismatch_is_not_found, fake_setup),
        cmocka_unit_test_setup(test_usb_open_init_and_list_failures, fake_setup),
        cmocka_unit_test_setup(test_usb_open_without_bulk_pair, fake_setup),
        cmocka_unit_test_setup(test_usb_read_timeout_is_no_data, fake_setup),
        cmocka_unit_test_setup(test_usb_read_keeps_extra_bytes, fake_setup),
        cmocka_unit_test_setup(test_usb_read_unplug_mid_frame_is_sticky, fake_setup),
        cmocka_unit_test_setup(test_usb_read_stall_clears_halt_once, fake_setup),
        cmocka_unit_test_setup(test_usb_read_io_error, fake_setup),
        cmocka_unit_test_setup(test_usb_write_timeout_says_bytes_sent, fake_setup),
        cmocka_unit_test_setup(test_usb_write_chunks_and_resumes, fake_setup),
        cmocka_unit_test_setup(test_usb_write_unplugged, fake_setup),
        cmocka_unit_test_setup(test_usb_explain_one_sentence_per_code, fake_setup),
        cmocka_unit_test_setup(test_usb_xport_attach_read_write_unplug, fake_setup),
        cmocka_unit_test_setup(test_usb_xport_attach_failure_message, fake_setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
