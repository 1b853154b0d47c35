/* test-objs: link/xport_spec */
/*
 * test_xport_spec.c -- the one link SPEC parser (link/xport_spec.c): every
 * form on each side, the TCP port bounds (nothing wraps), path and baud
 * limits, and that every refusal names the SPEC and the accepted form.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "xport_spec.h"

static struct xps S;
static char E[400];

static int parse(const char *spec, int side)
{
    E[0] = 0;
    return xps_parse(spec, side, &S, E, sizeof E);
}

/* SPEC must be refused on that side, with a message naming it and
 * containing `want`. */
static void refused(const char *spec, int side, const char *want)
{
    char name[300];
    snprintf(name, sizeof name, strlen(spec) > 200 ? "--link %.200s" : "--link %s: ", spec);
    if (parse(spec, side) != -1 || strncmp(E, name, strlen(name)) != 0 || !strstr(E, want)) {
        fprintf(stderr, "spec '%s' side %d: got '%s', wanted '%s...%s'\n", spec, side, E, name, want);
        fail();
    }
}

static void test_xport_spec_every_form_serving(void **state)
{
    (void)state;
    assert_int_equal(parse("stdio", XPS_SERVE), 0);
    assert_int_equal(S.kind, XPS_STDIO);
    assert_int_equal(parse("pty", XPS_SERVE), 0);
    assert_int_equal(S.kind, XPS_PTY);
    assert_int_equal(parse("tcp:127.0.0.1:5000", XPS_SERVE), 0);
    assert_int_equal(S.kind, XPS_TCP);
    assert_string_equal(S.addr, "127.0.0.1");
    assert_int_equal(S.port, 5000);
    assert_int_equal(parse("tcp::0", XPS_SERVE), 0); /* any address, any port */
    assert_string_equal(S.addr, "");
    assert_int_equal(S.port, 0);
    assert_int_equal(parse("tcp:[::1]:65535", XPS_SERVE), 0);
    assert_string_equal(S.addr, "::1");
    assert_int_equal(S.port, 65535);
    assert_int_equal(parse("tcp:::1:7", XPS_SERVE), 0); /* the last ':' is the port's */
    assert_string_equal(S.addr, "::1");
    assert_int_equal(S.port, 7);
    assert_int_equal(parse("unix:/tmp/s.sock", XPS_SERVE), 0);
    assert_int_equal(S.kind, XPS_UNIX);
    assert_string_equal(S.path, "/tmp/s.sock");
    assert_int_equal(parse("tty:/dev/ttyS0", XPS_SERVE), 0);
    assert_int_equal(S.kind, XPS_TTY);
    assert_string_equal(S.path, "/dev/ttyS0");
    assert_int_equal(S.baud, 115200);
    assert_int_equal(parse("tty:/dev/ttyUSB0@9600", XPS_SERVE), 0);
    assert_string_equal(S.path, "/dev/ttyUSB0");
    assert_int_equal(S.baud, 9600);
}

static void test_xport_spec_every_form_attaching(void **state)
{
    (void)state;
    assert_int_equal(parse("pty:/dev/pts/3", XPS_ATTACH), 0);
    assert_int_equal(S.kind, XPS_PTY);
    assert_string_equal(S.path, "/dev/pts/3");
    assert_int_equal(parse("tcp:localhost:1", XPS_ATTACH), 0);
    assert_string_equal(S.addr, "localhost");
    assert_int_equal(S.port, 1);
    assert_int_equal(parse("unix:s", XPS_ATTACH), 0);
    assert_int_equal(parse("tty:/dev/ttyS1@3000000", XPS_ATTACH), 0);
    assert_int_equal(S.baud, 3000000);
    assert_int_equal(parse("usb", XPS_ATTACH), 0);
    assert_int_equal(S.kind, XPS_USB);
    assert_int_equal(S.vid, 0x1209);
    assert_int_equal(S.pid, 0x0001);
    assert_string_equal(S.serial, "");
    assert_int_equal(parse("usb:0403:6001", XPS_ATTACH), 0);
    assert_int_equal(S.vid, 0x0403);
    assert_int_equal(S.pid, 0x6001);
    assert_int_equal(parse("usb:1209:beef:A1b2", XPS_ATTACH), 0);
    assert_int_equal(S.pid, 0xbeef);
    assert_string_equal(S.serial, "A1b2");
}

static void test_xport_spec_tcp_ports_are_bounded_not_wrapped(void **state)
{
    (void)state;
    static const char *big[] = { "tcp:127.0.0.1:65536", "tcp:127.0.0.1:99999",
                                 "tcp:127.0.0.1:4294967297", "tcp:127.0.0.1:18446744073709551617",
                                 "tcp:127.0.0.1:000000000000000000000065536" };
    for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
        refused(big[i], XPS_SERVE, "PORT out of range (PORT 0 to 65535");
        refused(big[i], XPS_ATTACH, "PORT out of range (PORT 1 to 65535)");
    }
    assert_int_equal(parse("tcp:127.0.0.1:00080", XPS_ATTACH), 0);
    assert_int_equal(S.port, 80);
    refused("tcp:127.0.0.1:0", XPS_ATTACH, "PORT out of range");
    refused("tcp:127.0.0.1:abc", XPS_ATTACH, "PORT is not a number; expected tcp:ADDR:PORT");
    refused("tcp:127.0.0.1:-1", XPS_SERVE, "PORT is not a number");
    refused("tcp:127.0.0.1:+80", XPS_SERVE, "PORT is not a number");
    refused("tcp:127.0.0.1: 80", XPS_SERVE, "PORT is not a number");
    refused("tcp:127.0.0.1:", XPS_SERVE, "no PORT; expected tcp:ADDR:PORT");
    refused("tcp:5000", XPS_ATTACH, "expected tcp:ADDR:PORT (PORT 1 to 65535)");
    refused("tcp::5000", XPS_ATTACH, "which machine?");
}

static void test_xport_spec_tcp_without_address_says_the_form(void **state)
{
    (void)state;
    refused("tcp", XPS_SERVE, "expected tcp:ADDR:PORT");
    refused("tcp", XPS_ATTACH, "expected tcp:ADDR:PORT");
    refused("tcp:", XPS_ATTACH, "expected tcp:ADDR:PORT");
    refused("tcp:host", XPS_ATTACH, "expected tcp:ADDR:PORT");
    refused("tcp:[::1:5", XPS_ATTACH, "tcp:[ADDR]:PORT");
    refused("tcp:a b:5", XPS_ATTACH, "blank or control character");
}

static void test_xport_spec_paths_and_rates(void **state)
{
    (void)state;
    char spec[400];
    memset(spec, 0, sizeof spec);
    memcpy(spec, "unix:", 5);
    memset(spec + 5, 'p', XPS_UNIX_PATH_MAX);
    assert_int_equal(parse(spec, XPS_SERVE), 0); /* the longest sun_path takes */
    assert_int_equal(strlen(S.path), XPS_UNIX_PATH_MAX);
    spec[5 + XPS_UNIX_PATH_MAX] = 'p';
    refused(spec, XPS_SERVE, "PATH is too long; expected unix:PATH");
    refused("unix:", XPS_SERVE, "no PATH; expected unix:PATH");
    refused("unix", XPS_ATTACH, "no PATH; expected unix:PATH");
    refused("tty:", XPS_SERVE, "no PATH; expected tty:PATH[@BAUD]");
    refused("tty:@9600", XPS_SERVE, "no PATH");
    refused("tty:/dev/ttyS0@12345", XPS_SERVE, "BAUD is not a standard rate");
    refused("tty:/dev/ttyS0@", XPS_ATTACH, "BAUD is not a standard rate");
    refused("tty:/dev/ttyS0@fast", XPS_ATTACH, "BAUD is not a standard rate");
    refused("tty:/dev/ttyS0@4294967296", XPS_ATTACH, "BAUD is not a standard rate");
    assert_true(xps_baud_ok(115200));
    assert_false(xps_baud_ok(115201));
    assert_false(xps_baud_ok(0));
    assert_false(xps_baud_ok(-9600));
    memset(spec, 0, sizeof spec);
    memcpy(spec, "pty:", 4);
    memset(spec + 4, 'q', XPS_TEXT_MAX);
    refused(spec, XPS_ATTACH, "PATH is too long");
}

static void test_xport_spec_each_side_its_own_forms(void **state)
{
    (void)state;
    refused("stdio", XPS_ATTACH, "senko-host ... -- senko-emu SCENE --link stdio");
    refused("pty", XPS_ATTACH, "pty:/dev/pts/N");
    refused("pty:/dev/pts/3", XPS_SERVE, "--link pty");
    refused("usb", XPS_SERVE, "cannot serve USB");
    refused("usb:1209:0001", XPS_SERVE, "cannot serve USB");
    static const char *usb[] = { "usb:", "usb:1209", "usb:12345:1", "usb:xyz:0001", "usb:zzzz:1",
                                 "usb:1209:", "usb:1209:0001:", "usb::0001" };
    for (size_t i = 0; i < sizeof usb / sizeof usb[0]; i++)
        refused(usb[i], XPS_ATTACH, "expected usb, usb:VID:PID or usb:VID:PID:SERIAL");
    char spec[100];
    snprintf(spec, sizeof spec, "usb:1209:0001:%064d", 0);
    refused(spec, XPS_ATTACH, "SERIAL at most 63 characters");
}

static void test_xport_spec_unknown_kinds_list_the_forms(void **state)
{
    (void)state;
    static const char *bad[] = { "garbage", "", "TCP:1:2", "tcpx:1:2", "stdio:x", "usbx", ":", "tcp1" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        refused(bad[i], XPS_SERVE, "unknown link; expected stdio, pty, tcp:ADDR:PORT, unix:PATH or "
                                   "tty:PATH[@BAUD]");
        refused(bad[i], XPS_ATTACH, "unknown link; expected pty:PATH, tcp:ADDR:PORT");
    }
    assert_int_equal(xps_parse(NULL, XPS_SERVE, &S, E, sizeof E), -1);
    assert_int_equal(xps_parse("garbage", XPS_SERVE, &S, NULL, 0), -1); /* no buffer: no write */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xport_spec_every_form_serving),
        cmocka_unit_test(test_xport_spec_every_form_attaching),
        cmocka_unit_test(test_xport_spec_tcp_ports_are_bounded_not_wrapped),
        cmocka_unit_test(test_xport_spec_tcp_without_address_says_the_form),
        cmocka_unit_test(test_xport_spec_paths_and_rates),
        cmocka_unit_test(test_xport_spec_each_side_its_own_forms),
        cmocka_unit_test(test_xport_spec_unknown_kinds_list_the_forms),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
