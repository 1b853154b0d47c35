/*
 * test_xport.c -- the transports over real kernel objects: a pty, a TCP
 * socket on 127.0.0.1, a unix socket, pipes to a spawned child, and the
 * machine's stdio; bytes both ways (all 256 values), a host going away
 * (EOF) and coming back, error messages; and a whole frame through the
 * protocol over each.
 */
/* test-objs: link/xport link/xport_serve link/xport_attach link/xport_fd link/xport_spec link/xport_stdio link/xport_pty link/xport_tty link/xport_tcp link/xport_unix link/xport_usb link/proto_crc link/proto_frame link/proto_msg link/proto_line link/proto_rx link/proto_tx */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "proto.h"
#include "xport.h"

static uint64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

/* Read exactly n bytes within 5 s. */
static void read_exact(struct xport *x, uint8_t *buf, size_t n)
{
    size_t got = 0;
    uint64_t end = now_ms() + 5000;
    while (got < n && now_ms() < end) {
        long r = xp_read(x, buf + got, n - got, 100);
        assert_true(r >= 0);
        got += (size_t)r;
    }
    assert_int_equal(got, n);
}

static void all_bytes(uint8_t *b, size_t n, int salt)
{
    for (size_t i = 0; i < n; i++)
        b[i] = (uint8_t)(i + (size_t)salt);
}

/* Both directions, every byte value, 8 KB each way. */
static void exchange(struct xport *a, struct xport *b)
{
    static uint8_t out[8192], in[8192];
    all_bytes(out, sizeof out, 3);
    assert_int_equal(xp_write(a, out, sizeof out, 5000), (long)sizeof out);
    read_exact(b, in, sizeof in);
    assert_memory_equal(in, out, sizeof out);
    all_bytes(out, sizeof out, 77);
    assert_int_equal(xp_write(b, out, sizeof out, 5000), (long)sizeof out);
    read_exact(a, in, sizeof in);
    assert_memory_equal(in, out, sizeof out);
}

/* Wait for XP_EOF on x within 3 s (after the peer closed). */
static void expect_eof(struct xport *x)
{
    uint8_t b[256];
    uint64_t end = now_ms() + 3000;
    long r = 0;
    while (now_ms() < end && (r = xp_read(x, b, sizeof b, 50)) >= 0)
        ;
    assert_int_equal(r, XP_EOF);
}

/* A smooth frame sent through proto_tx on the serving end and received by
 * proto_rx on the attaching end, in this one thread. */
struct pump { struct xport *host; int ok, halted; uint8_t *fb; };

static void pump_out(void *ctx, const uint8_t *b, size_t n)
{
    struct pump *p = ctx;
    assert_int_equal(xp_write(p->host, b, n, 2000), (long)n);
}

static void pump_ev(void *ctx, const struct proto_event *e)
{
    struct pump *p = ctx;
    if (e->type == PROTO_EV_FRAME_END && e->ok)
        p->ok++;
    if (e->type == PROTO_EV_HALT)
        p->halted = 1;
    assert_int_not_equal(e->type, PROTO_EV_ERROR);
}

static void pump_line(void *ctx, int y, uint8_t *rgb)
{
    struct pump *p = ctx;
    memcpy(rgb, p->fb + (size_t)y * PROTO_LINE_BYTES, PROTO_LINE_BYTES);
}

static void frame_over(struct xport *machine, struct xport *host)
{
    struct pump p = { host, 0, 0, malloc(PROTO_FRAME_BYTES) };
    for (size_t i = 0; i < PROTO_FRAME_BYTES; i++)
        p.fb[i] = (uint8_t)((i / 3) % 512 / 2 + (i / PROTO_LINE_BYTES) / 4 + (i % 3) * 20);
    struct proto_tx_cfg tc = { pump_line, &p, 0, 0, 0, 0, 0, 0 };
    struct proto_rx_cfg rc = { pump_out, pump_ev, &p, 0, 0, 0, 0, 0 };
    struct proto_tx *tx = proto_tx_new(&tc);
    struct proto_rx *rx = proto_rx_new(&rc);
    proto_tx_frame_begin(tx, 1);
    proto_tx_touch_all(tx);
    proto_tx_frame_end(tx, 1);
    proto_tx_halt(tx, 0);
    proto_rx_start(rx, now_ms());
    uint8_t buf[4096];
    uint64_t end = now_ms() + 20000;
    while ((!p.ok || !p.halted) && now_ms() < end) {
        uint64_t t = now_ms();
        size_t n = proto_tx_poll(tx, t, buf, 1024);
        if (n)
            assert_int_equal(xp_write(machine, buf, n, 2000), (long)n);
        long r = xp_read(host, buf, sizeof buf, 1);
        assert_true(r >= 0);
        if (r > 0)
            proto_rx_feed(rx, buf, (size_t)r, now_ms());
        proto_rx_tick(rx, now_ms());
        r = xp_read(machine, buf, sizeof buf, 0);
        assert_true(r >= 0);
        if (r > 0)
            proto_tx_feed(tx, buf, (size_t)r, now_ms());
    }
    assert_int_equal(p.ok, 1);
    assert_int_equal(p.halted, 1);
    assert_memory_equal(proto_rx_fb(rx), p.fb, PROTO_FRAME_BYTES);
    proto_tx_free(tx);
    proto_rx_free(rx);
    free(p.fb);
}

static void test_xport_tcp_both_ways_eof_and_reattach(void **state)
{
    (void)state;
    char err[256];
    struct xport *m = xp_serve("tcp:127.0.0.1:0", err, sizeof err);
    assert_non_null(m);
    assert_int_equal(xp_connected(m), 0);
    assert_int_equal(xp_accept(m, 10), 0);
    char spec[300];
    snprintf(spec, sizeof spec, "tcp:%s", xp_path(m));
    assert_non_null(strstr(spec, "127.0.0.1:"));
    char said[320];
    snprintf(said, sizeof said, "listening on %s", spec);
    assert_string_equal(xp_serving(m), said);
    for (int round = 0; round < 2; round++) {
        struct xport *h = xp_attach(spec, 2000, err, sizeof err);
        assert_non_null(h);
        assert_null(xp_serving(h)); /* the attaching side announces nothing */
        assert_int_equal(xp_accept(m, 2000), 1);
        assert_int_equal(xp_connected(m), 1);
        exchange(m, h);
        if (round == 1)
            frame_over(m, h);
        xp_close(h); /* the host goes away */
        expect_eof(m);
        xp_drop(m);
        assert_int_equal(xp_connected(m), 0);
    }
    /* writing to a host that vanished is XP_EOF, not SIGPIPE */
    struct xport *h = xp_attach(spec, 2000, err, sizeof err);
    assert_int_equal(xp_accept(m, 2000), 1);
    xp_close(h);
    uint8_t b[4096] = { 0 };
    long r = 0;
    for (int i = 0; i < 100 && r >= 0; i++)
        r = xp_write(m, b, sizeof b, 100);
    assert_int_equal(r, XP_EOF);
    xp_close(m);
    /* nobody listening: a clear message */
    assert_null(xp_attach(spec, 1000, err, sizeof err));
    assert_non_null(strstr(err, "cannot connect"));
    assert_null(xp_serve("tcp:nonsense", err, sizeof err));
    assert_non_null(strstr(err, "tcp:ADDR:PORT"));
}

static void test_xport_unix_both_ways_eof_and_reattach(void **state)
{
    (void)state;
    char err[256], path[64], spec[80];
    snprintf(path, sizeof path, "/tmp/senko-test-%d.sock", (int)getpid());
    snprintf(spec, sizeof spec, "unix:%s", path);
    struct xport *m = xp_serve(spec, err, sizeof err);
    assert_non_null(m);
    for (int round = 0; round < 2; round++) {
        struct xport *h = xp_attach(spec, 2000, err, sizeof err);
        assert_non_null(h);
        assert_int_equal(xp_accept(m, 2000), 1);
        exchange(m, h);
        if (round == 0)
            frame_over(m, h);
        xp_close(h);
        expect_eof(m);
        xp_drop(m);
    }
    xp_close(m);
    struct stat st;
    assert_int_equal(stat(path, &st), -1); /* removed */
    /* a stale socket file is replaced; a regular file is not */
    m = xp_serve(spec, err, sizeof err);
    assert_non_null(m);
    xp_close(m);
    FILE *f = fopen(path, "w");
    fclose(f);
    assert_null(xp_serve(spec, err, sizeof err));
    assert_non_null(strstr(err, "not a socket"));
    unlink(path);
    assert_null(xp_attach(spec, 1000, err, sizeof err));
}

static void test_xport_pty_raw_bytes_eof_and_reattach(void **state)
{
    (void)state;
    char err[256], spec[300];
    struct xport *m = xp_serve("pty", err, sizeof err);
    assert_non_null(m);
    assert_non_null(strstr(xp_path(m), "/dev/pts/"));
    char said[320];
    snprintf(said, sizeof said, "serving on pty %s", xp_path(m));
    assert_string_equal(xp_serving(m), said);
    assert_int_equal(xp_connected(m), 0);
    assert_int_equal(xp_accept(m, 50), 0); /* no slave open yet */
    snprintf(spec, sizeof spec, "pty:%s", xp_path(m));
    for (int round = 0; round < 2; round++) {
        struct xport *h = xp_attach(spec, 2000, err, sizeof err);
        assert_non_null(h);
        assert_int_equal(xp_accept(m, 2000), 1);
        exchange(m, h); /* raw: ^C, ^S, ^Q, CR, LF, 0x7F pass untouched */
        if (round == 1)
            frame_over(m, h);
        xp_close(h);
        expect_eof(m);
        xp_drop(m);
        assert_int_equal(xp_connected(m), 0);
        assert_int_equal(xp_accept(m, 50), 0);
        assert_int_equal(xp_connected(m), 0);
    }
    xp_close(m);
    /* tty: over a pty slave, with a baud rate; and bad specs */
    m = xp_serve("pty", err, sizeof err);
    snprintf(spec, sizeof spec, "tty:%s@9600", xp_path(m));
    struct xport *t = xp_attach(spec, 1000, err, sizeof err);
    assert_non_null(t);
    assert_int_equal(xp_accept(m, 2000), 1);
    exchange(m, t);
    xp_close(t);
    xp_close(m);
    assert_null(xp_attach("tty:/dev/null@9600", 100, err, sizeof err));
    assert_non_null(strstr(err, "not a terminal"));
    assert_null(xp_attach("tty:/dev/ttyS0@12345", 100, err, sizeof err));
    assert_non_null(strstr(err, "not a standard rate"));
    assert_null(xp_attach("tty:/nonexistent/tty", 100, err, sizeof err));
    assert_null(xp_attach("pty", 100, err, sizeof err));
    assert_non_null(strstr(err, "pty:/dev/pts/N"));
    assert_null(xp_serve("bogus", err, sizeof err));
    assert_non_null(strstr(err, "unknown link"));
}

static void test_xport_spawn_pipes_and_exit_status(void **state)
{
    (void)state;
    char err[256];
    char *argv[] = { "cat", NULL };
    struct xport *h = xp_spawn(argv, err, sizeof err);
    assert_non_null(h);
    uint8_t out[5000], in[5000];
    all_bytes(out, sizeof out, 1);
    assert_int_equal(xp_write(h, out, sizeof out, 2000), (long)sizeof out);
    read_exact(h, in, sizeof in);
    assert_memory_equal(in, out, sizeof out);
    assert_int_equal(xp_child_status(h, 0), -1); /* still running */
    xp_drop(h);                                  /* cat sees EOF */
    assert_int_equal(xp_child_status(h, 3000), 0);
    xp_close(h);
    char *bad[] = { "/nonexistent/senko-emu", NULL };
    assert_null(xp_spawn(bad, err, sizeof err));
    assert_non_null(strstr(err, "cannot start"));
    char *fail[] = { "sh", "-c", "exit 4", NULL };
    h = xp_spawn(fail, err, sizeof err);
    assert_non_null(h);
    expect_eof(h);
    assert_int_equal(xp_child_status(h, 3000), 4);
    xp_close(h);
}

/* The machine's side of stdio: a child serving on its fds 0/1 (through
 * xp_serve("stdio")) echoes what it reads until EOF, then exits 0. */
static void test_xport_stdio_serve_echo_and_eof(void **state)
{
    (void)state;
    char err[256];
    fflush(NULL);
    int in[2], out[2];
    assert_int_equal(pipe(in), 0);
    assert_int_equal(pipe(out), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        dup2(in[0], 0);
        dup2(out[1], 1);
        close(in[1]);
        close(out[0]);
        struct xport *x = xp_serve("stdio", err, sizeof err);
        if (!x || xp_accept(x, 0) != 1)
            _exit(9);
        uint8_t b[1000];
        for (;;) {
            long r = xp_read(x, b, sizeof b, 1000);
            if (r == XP_EOF)
                _exit(0);
            if (r < 0 || (r > 0 && xp_write(x, b, (size_t)r, 1000) != r))
                _exit(8);
        }
    }
    close(in[0]);
    close(out[1]);
    uint8_t msg[3000], back[3000];
    all_bytes(msg, sizeof msg, 9);
    size_t got = 0;
    assert_int_equal(write(in[1], msg, sizeof msg), (ssize_t)sizeof msg);
    while (got < sizeof back) {
        ssize_t k = read(out[0], back + got, sizeof back - got);
        assert_true(k > 0);
        got += (size_t)k;
    }
    assert_memory_equal(back, msg, sizeof msg);
    close(in[1]);
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    assert_int_equal(WEXITSTATUS(st), 0);
    close(out[0]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xport_tcp_both_ways_eof_and_reattach),
        cmocka_unit_test(test_xport_unix_both_ways_eof_and_reattach),
        cmocka_unit_test(test_xport_pty_raw_bytes_eof_and_reattach),
        cmocka_unit_test(test_xport_spawn_pipes_and_exit_status),
        cmocka_unit_test(test_xport_stdio_serve_echo_and_eof),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
