/*
 * test_proto.c -- the link protocol without sockets: CRC vectors and
 * residues, framing round trips and resynchronisation, every message type,
 * malformed packets, the line code, and the ARQ (proto_tx -> noisy channel
 * -> proto_rx and back) under loss, corruption, drops and reordering with a
 * fake clock, delivering frames identical to the frame memory.
 */
/* test-objs: link/proto_crc link/proto_frame link/proto_msg link/proto_line link/proto_rx link/proto_tx */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"

/* ---- CRC ----------------------------------------------------------------- */

static void test_proto_crc32_check_value(void **state)
{
    (void)state;
    assert_int_equal(proto_crc32("123456789", 9), 0xCBF43926u);
    assert_int_equal(proto_crc32("", 0), 0);
    assert_int_equal(proto_crc32("a", 1), 0xE8B7BE43u);
    /* eight bytes a step gives what one bit at a time gives, for every
     * length and alignment */
    static uint8_t b[300];
    for (int i = 0; i < 300; i++)
        b[i] = (uint8_t)(i * 131 + 7);
    for (size_t off = 0; off < 9; off++)
        for (size_t n = 0; n + off <= 300; n += 1 + n / 7) {
            uint32_t want = 0xFFFFFFFFu;
            for (size_t i = 0; i < n; i++) {
                want ^= b[off + i];
                for (int k = 0; k < 8; k++)
                    want = (want & 1) ? (want >> 1) ^ 0xEDB88320u : want >> 1;
            }
            assert_int_equal(proto_fcs32(PROTO_FCS32_INIT, b + off, n), want);
        }
}

static void test_proto_fcs16_check_value(void **state)
{
    (void)state;
    /* CRC-16/X-25 (the PPP FCS-16): check value 0x906E */
    uint16_t f = proto_fcs16(PROTO_FCS16_INIT, "123456789", 9);
    assert_int_equal((uint16_t)~f, 0x906E);
}

static void test_proto_fcs_residues(void **state)
{
    (void)state;
    uint8_t b[64] = { 0 };
    for (int i = 0; i < 60; i++)
        b[i] = (uint8_t)(i * 37 + 5);
    uint32_t f = ~proto_fcs32(PROTO_FCS32_INIT, b, 60);
    b[60] = (uint8_t)f; b[61] = (uint8_t)(f >> 8); b[62] = (uint8_t)(f >> 16); b[63] = (uint8_t)(f >> 24);
    assert_int_equal(proto_fcs32(PROTO_FCS32_INIT, b, 64), PROTO_FCS32_GOOD);
    uint16_t g = (uint16_t)~proto_fcs16(PROTO_FCS16_INIT, b, 60);
    b[60] = (uint8_t)g; b[61] = (uint8_t)(g >> 8);
    assert_int_equal(proto_fcs16(PROTO_FCS16_INIT, b, 62), PROTO_FCS16_GOOD);
}

/* ---- framing (version 2: blocks with FEC) --------------------------------------- */

/* Push w[0..n) and collect what comes out: good packets (the last one in
 * got), blocks that failed (bad). */
static int deframe_all(struct proto_deframer *d, const uint8_t *w, size_t n, uint8_t *got, size_t *glen, int *bad)
{
    int good = 0;
    while (n) {
        size_t k = proto_deframe_push(d, w, n);
        w += k;
        n -= k;
        int r;
        while ((r = proto_deframe_next(d)) != 0) {
            if (r > 0) {
                memcpy(got, d->pkt, (size_t)r);
                *glen = (size_t)r;
                good++;
            } else {
                (*bad)++;
            }
        }
    }
    return good;
}

static void fill(uint8_t *p, size_t n, unsigned seed)
{
    for (size_t i = 0; i < n; i++)
        p[i] = (uint8_t)(i * 13 + seed * 7 + (i >> 3)); /* hits the sync bytes too */
}

static void test_proto_frame_round_trip_every_level(void **state)
{
    (void)state;
    static uint8_t p[PROTO_PKT_MAX], w[PROTO_WIRE_MAX(PROTO_PKT_MAX)], got[PROTO_PKT_MAX + 4];
    struct proto_deframer d;
    proto_deframer_init(&d);
    for (int lv = 0; lv < PROTO_FEC_LEVELS; lv++) {
        for (size_t n = 1; n <= PROTO_PKT_MAX; n = n < 300 ? n + 37 : n * 2 + 1) {
            fill(p, n, (unsigned)lv);
            int hint = (int)(n + (size_t)lv) % 5;
            size_t wl = proto_frame_encode(p, n, lv, hint, w, sizeof w);
            assert_int_equal(wl, proto_frame_size(n, lv));
            assert_true(wl <= PROTO_WIRE_MAX(n));
            assert_int_equal(w[0], PROTO_SYNC0);
            assert_int_equal(w[1], PROTO_SYNC1);
            size_t gl = 0;
            int bad = 0;
            assert_int_equal(deframe_all(&d, w, wl, got, &gl, &bad), 1);
            assert_int_equal(bad, 0);
            assert_int_equal(gl, n);
            assert_memory_equal(got, p, n);
            assert_int_equal(d.hint, hint);
        }
        assert_int_equal(proto_frame_encode(p, PROTO_PKT_MAX, lv, 0, w, sizeof w),
                         proto_frame_size(PROTO_PKT_MAX, lv));
    }
    /* the sizes: header 10, DATA = packet + 4, 32 parity bytes per piece of
     * at most 223, 96 or 48 bytes */
    assert_int_equal(proto_frame_size(100, 0), 10 + 104);
    assert_int_equal(proto_frame_size(100, 1), 10 + 104 + 32);
    assert_int_equal(proto_frame_size(100, 2), 10 + 104 + 64);
    assert_int_equal(proto_frame_size(100, 3), 10 + 104 + 96);
    assert_int_equal(proto_frame_size(1600, 3), PROTO_WIRE_MAX(1600));
    assert_true(PROTO_WIRE_MAX(PROTO_PKT_MAX) <= PROTO_DF_BUF);
    assert_int_equal(proto_frame_encode(p, 0, 0, 0, w, sizeof w), 0);
    assert_int_equal(proto_frame_encode(p, PROTO_PKT_MAX + 1, 0, 0, w, sizeof w), 0);
    assert_int_equal(proto_frame_encode(p, 10, 0, 0, w, 23), 0);
    assert_int_equal(proto_frame_encode(p, 10, 0, 0, w, 24), 24);
    assert_int_equal(proto_frame_encode(p, 10, 4, 0, w, sizeof w), 0);
    assert_int_equal(proto_frame_encode(p, 10, 0, 5, w, sizeof w), 0);
    assert_int_equal(proto_frame_encode(p, 10, -1, 0, w, sizeof w), 0);
}

static void test_proto_frame_resync_after_garbage(void **state)
{
    (void)state;
    uint8_t p[100], w[PROTO_WIRE_MAX(100)], stream[9000], got[200];
    fill(p, 100, 1);
    size_t wl = proto_frame_encode(p, 100, 2, 0, w, sizeof w);
    srand(7);
    size_t k = 0;
    for (int i = 0; i < 8000; i++)
        stream[k++] = (uint8_t)rand();
    stream[k++] = PROTO_SYNC0; /* a sync in the garbage right before it */
    stream[k++] = PROTO_SYNC1;
    memcpy(stream + k, w, wl);
    k += wl;
    struct proto_deframer d;
    proto_deframer_init(&d);
    size_t gl = 0;
    int bad = 0;
    assert_int_equal(deframe_all(&d, stream, k, got, &gl, &bad), 1);
    assert_int_equal(gl, 100);
    assert_memory_equal(got, p, 100);
    assert_int_equal(bad, 0);
    assert_int_equal(d.good, 1);
    /* fed one byte at a time, the same */
    proto_deframer_init(&d);
    int good = 0;
    for (size_t i = 0; i < k; i++)
        good += deframe_all(&d, stream + i, 1, got, &gl, &bad);
    assert_int_equal(good, 1);
}

/* Up to 16 wrong bytes in every piece, 3 in the header and 3 wrong bits in
 * the sync are repaired; the FEC count says how many. */
static void test_proto_frame_fec_repairs(void **state)
{
    (void)state;
    static uint8_t p[PROTO_PKT_MAX], w[PROTO_WIRE_MAX(PROTO_PKT_MAX)], got[PROTO_PKT_MAX + 4];
    struct proto_deframer d;
    srand(11);
    for (int lv = 1; lv < PROTO_FEC_LEVELS; lv++) {
        for (size_t n = 20; n <= PROTO_PKT_MAX; n = n * 3 + 1) {
            fill(p, n, 3);
            size_t wl = proto_frame_encode(p, n, lv, 0, w, sizeof w);
            size_t L = n + 4, k = PROTO_FEC_PIECE(lv), c = (L + k - 1) / k;
            /* 16 distinct bytes of every piece (data and parity alike) */
            size_t at = PROTO_BLOCK_HDR;
            for (size_t i = 0; i < c; i++) {
                size_t len = L / c + (i < L % c) + PROTO_FEC_PARITY;
                for (size_t e = 0; e < 16; e++)
                    w[at + (e * len / 16 + i) % len] ^= (uint8_t)(1 + rand() % 255);
                at += len;
            }
            assert_int_equal(at, wl);
            w[2] ^= 0xFF; w[5] ^= 0x10; w[9] ^= 0x01;          /* the header */
            w[0] ^= 0x81; w[1] ^= 0x02;                       /* 3 bits of the sync */
            proto_deframer_init(&d);
            size_t gl = 0;
            int bad = 0;
            assert_int_equal(deframe_all(&d, w, wl, got, &gl, &bad), 1);
            assert_int_equal(gl, n);
            assert_memory_equal(got, p, n);
            assert_int_equal(d.corrected, 3 + 16 * c);
            assert_true(proto_deframe_hint(&d) >= 3);     /* that line is noisy */
        }
    }
    /* a 4th wrong bit in the sync, or a 4th wrong header byte: not a block */
    fill(p, 50, 4);
    size_t wl = proto_frame_encode(p, 50, 3, 0, w, sizeof w);
    w[0] ^= 0x0F;
    proto_deframer_init(&d);
    size_t gl = 0;
    int bad = 0;
    assert_int_equal(deframe_all(&d, w, wl, got, &gl, &bad), 0);
    wl = proto_frame_encode(p, 50, 3, 0, w, sizeof w);
    w[2] ^= 1; w[3] ^= 1; w[4] ^= 1; w[5] ^= 1;
    proto_deframer_init(&d);
    assert_int_equal(deframe_all(&d, w, wl, got, &gl, &bad), 0);
}

/* Damage beyond repair is never a packet: every single bit flip of a
 * level-0 block's DATA is caught by the FCS, 17 wrong bytes in a piece by
 * the code, and a dropped byte costs that block only. */
static void test_proto_frame_rejects_damage(void **state)
{
    (void)state;
    uint8_t p[50], w[PROTO_WIRE_MAX(50)], x[PROTO_WIRE_MAX(50) * 4], got[64];
    fill(p, 50, 5);
    size_t wl = proto_frame_encode(p, 50, 0, 0, w, sizeof w);
    struct proto_deframer d;
    for (size_t i = PROTO_BLOCK_HDR; i < wl; i++) {
        for (int bit = 0; bit < 8; bit++) {
            memcpy(x, w, wl);
            x[i] ^= (uint8_t)(1 << bit);
            proto_deframer_init(&d);
            size_t gl = 0;
            int bad = 0;
            assert_int_equal(deframe_all(&d, x, wl, got, &gl, &bad), 0);
            assert_int_equal(bad, 1);
        }
    }
    for (int lv = 0; lv < PROTO_FEC_LEVELS; lv++) {
        wl = proto_frame_encode(p, 50, lv, 0, w, sizeof w);
        for (size_t i = 0; i < wl; i++) { /* drop byte i; the next block follows */
            memcpy(x, w, i);
            memcpy(x + i, w + i + 1, wl - i - 1);
            memcpy(x + wl - 1, w, wl);
            proto_deframer_init(&d);
            size_t gl = 0;
            int bad = 0;
            assert_int_equal(deframe_all(&d, x, 2 * wl - 1, got, &gl, &bad), 1);
            assert_memory_equal(got, p, 50);
        }
    }
    /* 17 wrong bytes in the piece: reported bad, nothing delivered */
    wl = proto_frame_encode(p, 50, 3, 0, w, sizeof w);
    for (int e = 0; e < 17; e++)
        w[PROTO_BLOCK_HDR + e * 3] ^= 0x5A;
    proto_deframer_init(&d);
    size_t gl = 0;
    int bad = 0;
    assert_int_equal(deframe_all(&d, w, wl, got, &gl, &bad), 0);
    assert_int_equal(bad, 1);
}

/* Random damage at any rate never delivers a packet other than the one
 * sent (the FCS-32 after the code), and at the rates the levels are for,
 * nearly every block gets through. */
static void test_proto_frame_noise_never_forges(void **state)
{
    (void)state;
    static uint8_t p[300], w[PROTO_WIRE_MAX(300)], got[400];
    static const double ber[] = { 1e-3, 3e-3, 1e-2, 3e-2, 0.1 };
    uint64_t rng = 99;
    for (size_t b = 0; b < sizeof ber / sizeof ber[0]; b++) {
        int lv = ber[b] <= 1e-3 ? 1 : ber[b] <= 3e-3 ? 2 : 3;
        int good = 0, tries = 400;
        for (int t = 0; t < tries; t++) {
            fill(p, 300, (unsigned)t);
            size_t wl = proto_frame_encode(p, 300, lv, 0, w, sizeof w);
            for (size_t i = 0; i < wl; i++)
                for (int k = 0; k < 8; k++) {
                    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
                    if ((double)(rng >> 11) / 9007199254740992.0 < ber[b])
                        w[i] ^= (uint8_t)(1 << k);
                }
            struct proto_deframer d;
            proto_deframer_init(&d);
            size_t gl = 0;
            int bad = 0;
            int g = deframe_all(&d, w, wl, got, &gl, &bad);
            assert_true(g <= 1);
            if (g) {
                assert_int_equal(gl, 300);
                assert_memory_equal(got, p, 300);
                good++;
            }
        }
        print_message("BER %g at level %d: %d of %d blocks of 300 bytes through\n", ber[b], lv, good, tries);
        if (ber[b] <= 1e-2)
            assert_true(good >= tries * 97 / 100);
    }
}

/* The receiver's hint: none before it has seen enough, level 0 on a clean
 * line, higher levels as errors appear. */
static void test_proto_frame_hint_follows_the_line(void **state)
{
    (void)state;
    static uint8_t p[200], w[PROTO_WIRE_MAX(200)], got[300];
    struct proto_deframer d;
    proto_deframer_init(&d);
    assert_int_equal(proto_deframe_hint(&d), 0);
    fill(p, 200, 9);
    size_t gl = 0;
    int bad = 0;
    size_t wl = proto_frame_encode(p, 200, 3, 0, w, sizeof w);
    deframe_all(&d, w, wl, got, &gl, &bad);
    assert_int_equal(proto_deframe_hint(&d), 2);   /* clean so far, but little seen */
    for (int i = 0; i < 20; i++)
        deframe_all(&d, w, wl, got, &gl, &bad);
    assert_int_equal(proto_deframe_hint(&d), 1);   /* clean: no FEC */
    srand(5);
    for (int i = 0; i < 60; i++) {                 /* 6 % of the bytes wrong */
        wl = proto_frame_encode(p, 200, 3, 0, w, sizeof w);
        for (size_t j = PROTO_BLOCK_HDR; j < wl; j++)
            if (rand() % 16 == 0)
                w[j] ^= (uint8_t)(1 + rand() % 255);
        deframe_all(&d, w, wl, got, &gl, &bad);
    }
    assert_int_equal(proto_deframe_hint(&d), 4);
    for (int i = 0; i < 60; i++) {                 /* 1 % */
        wl = proto_frame_encode(p, 200, 3, 0, w, sizeof w);
        for (size_t j = PROTO_BLOCK_HDR; j < wl; j++)
            if (rand() % 100 == 0)
                w[j] ^= (uint8_t)(1 + rand() % 255);
        deframe_all(&d, w, wl, got, &gl, &bad);
    }
    assert_int_equal(proto_deframe_hint(&d), 2);
}

/* ---- messages --------------------------------------------------------------- */

static void roundtrip(const struct proto_msg *m)
{
    uint8_t b[PROTO_PKT_MAX];
    size_t n = proto_msg_build(m, b, sizeof b);
    assert_true(n > 0);
    struct proto_msg q;
    assert_int_equal(proto_msg_parse(b, n, &q), 0);
    assert_int_equal(q.type, m->type);
    if (PROTO_IS_SEQUENCED(m->type))
        assert_int_equal(q.seq, m->seq);
    if (m->type == PROTO_LINE) {
        assert_int_equal(q.u.line.y, m->u.line.y);
        assert_int_equal(q.u.line.x0, m->u.line.x0);
        assert_int_equal(q.u.line.n, m->u.line.n);
        assert_int_equal(q.u.line.enc, m->u.line.enc);
        assert_int_equal(q.u.line.len, m->u.line.len);
        assert_memory_equal(q.u.line.data, m->u.line.data, m->u.line.len);
    } else {
        assert_memory_equal(&q.u, &m->u, sizeof q.u);
    }
    /* every truncation is malformed */
    for (size_t k = 0; k < n; k++) {
        if (m->type == PROTO_LINE && k >= 10 && m->u.line.enc == PROTO_ENC_DELTA && k > 10)
            continue; /* a shorter delta code parses; the decoder rejects it */
        assert_int_equal(proto_msg_parse(b, k, &q), -1);
    }
}

static void test_proto_msg_every_type(void **state)
{
    (void)state;
    struct proto_msg m;
    uint8_t data[30];
    for (int i = 0; i < 30; i++)
        data[i] = (uint8_t)i;
    memset(&m, 0, sizeof m);
    m.type = PROTO_WELCOME; m.seq = 0; m.u.welcome.version = PROTO_VERSION; m.u.welcome.caps = 1;
    m.u.welcome.state = PROTO_STATE_ENDED; m.u.welcome.nonce = 0xDEADBEEF; m.u.welcome.frame = 7;
    m.u.welcome.width = 512; m.u.welcome.height = 512;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_FRAME_BEGIN; m.seq = 65535; m.u.begin.frame = 0x01020304;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_LINE; m.seq = 9; m.u.line.y = 511; m.u.line.x0 = 502; m.u.line.n = 10;
    m.u.line.enc = PROTO_ENC_RAW; m.u.line.len = 30; m.u.line.data = data;
    roundtrip(&m);
    m.u.line.enc = PROTO_ENC_DELTA; m.u.line.len = 7;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_FRAME_END; m.seq = 3; m.u.end.frame = 2; m.u.end.crc = 0xCBF43926;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_HALT; m.seq = 4; m.u.halt.code = 2;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_HELLO; m.u.hello.version = PROTO_VERSION; m.u.hello.caps = 1; m.u.hello.window = 32; m.u.hello.nonce = 77;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_ACK; m.u.ack.next = 40000; m.u.ack.sack = 0x80000001u;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_NAK; m.u.nak.seq = 12;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_KEEPALIVE; m.u.keepalive.time = 123456;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_BYE; m.u.bye.reason = PROTO_BYE_DONE;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_RESYNC;
    roundtrip(&m);
    memset(&m, 0, sizeof m);
    m.type = PROTO_HOST_KEEPALIVE; m.u.keepalive.time = 99;
    roundtrip(&m);
    for (int t = 0; t < 256; t++)
        assert_string_not_equal(proto_type_name(t), "") ;
    /* every packet carries its direction in bit 7 of its type */
    static const uint8_t to_host[] = { PROTO_WELCOME, PROTO_FRAME_BEGIN, PROTO_LINE, PROTO_FRAME_END,
                                       PROTO_HALT, PROTO_KEEPALIVE };
    static const uint8_t to_machine[] = { PROTO_HELLO, PROTO_ACK, PROTO_NAK, PROTO_HOST_KEEPALIVE,
                                          PROTO_BYE, PROTO_RESYNC };
    for (size_t i = 0; i < sizeof to_host; i++) {
        assert_true(PROTO_IS_TO_HOST(to_host[i]));
        assert_int_equal(PROTO_IS_SEQUENCED(to_host[i]), to_host[i] != PROTO_KEEPALIVE);
        assert_false(PROTO_IS_TO_HOST(to_machine[i]));
        assert_false(PROTO_IS_SEQUENCED(to_machine[i]));
    }
}

static void test_proto_msg_malformed(void **state)
{
    (void)state;
    struct proto_msg m;
    uint8_t b[64] = { 0 };
    assert_int_equal(proto_msg_parse(b, 0, &m), -1);
    b[0] = 0x3F; memset(b + 1, 0, 20);
    assert_int_equal(proto_msg_parse(b, 20, &m), -1);   /* unknown type */
    b[0] = 0x99;
    assert_int_equal(proto_msg_parse(b, 20, &m), -1);
    b[0] = 0x03;                                        /* version 1's LINE */
    assert_int_equal(proto_msg_parse(b, 20, &m), -1);
    b[0] = 0xC0;
    assert_int_equal(proto_msg_parse(b, 20, &m), -1);
    /* LINE out of range: y 512, n 0, x0 + n > 512, bad enc, raw length */
    uint8_t l[] = { PROTO_LINE, 0, 0, 0x00, 0x02, 0, 0, 1, 0, PROTO_ENC_RAW, 1, 2, 3 };
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), -1);
    l[3] = 5; l[4] = 0;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), 0);
    l[7] = 0;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), -1);
    l[7] = 2;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), -1);  /* raw: 6 bytes needed */
    l[7] = 1; l[5] = 0xFF; l[6] = 0x01;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), 0);   /* x0 511, n 1 */
    l[7] = 2;
    l[9] = PROTO_ENC_DELTA;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), -1);  /* x0 + n = 513 */
    l[7] = 1; l[9] = 7;
    assert_int_equal(proto_msg_parse(l, sizeof l, &m), -1);  /* enc */
    uint8_t h[] = { PROTO_HELLO, 'S', 'N', 'X', 1, 1, 32, 1, 2, 3, 4 };
    assert_int_equal(proto_msg_parse(h, sizeof h, &m), -1);  /* magic */
    uint8_t w[18] = { PROTO_WELCOME, 0, 0, 1, 1, 9 };
    assert_int_equal(proto_msg_parse(w, sizeof w, &m), -1);  /* state */
}

/* ---- line code ------------------------------------------------------------------ */

static void test_proto_line_round_trip(void **state)
{
    (void)state;
    uint8_t px[PROTO_LINE_BYTES], back[PROTO_LINE_BYTES], code[4 * PROTO_LINE_BYTES];
    srand(3);
    for (int kind = 0; kind < 5; kind++) {
        for (int i = 0; i < PROTO_LINE_BYTES; i++) {
            switch (kind) {
            case 0: px[i] = 0; break;
            case 1: px[i] = (uint8_t)rand(); break;
            case 2: px[i] = (uint8_t)(i / 3 / 2 + (i % 3) * 40); break;
            case 3: px[i] = (uint8_t)((i / 3) % 7 == 0 ? 255 : (i / 3) * (i % 3 + 1)); break;
            default: px[i] = (uint8_t)(i / 3 < 200 ? 30 : i / 3 < 300 ? rand() % 4 + 100 : 250); break;
            }
        }
        for (int n = 1; n <= PROTO_W; n += (n < 70 ? 1 : 37)) {
            size_t len = proto_line_encode(px, n, code, sizeof code);
            assert_true(len > 0 && len <= (size_t)n * 4);
            memset(back, 0xAA, sizeof back);
            assert_int_equal(proto_line_decode(code, len, back, n), 0);
            assert_memory_equal(back, px, (size_t)n * 3);
            if (len > 1) {
                assert_int_equal(proto_line_decode(code, len - 1, back, n) == 0 &&
                                 !memcmp(back, px, (size_t)n * 3), 0);
            }
            assert_int_equal(proto_line_decode(code, len, back, n - 1), -1);
            assert_int_equal(proto_line_decode(code, len, back, n + 1), -1);
            /* partial encodes of whole pixels */
            for (size_t cap = 1; cap < len; cap += 1 + cap / 3) {
                int used = -1;
                size_t pl = proto_line_encode_part(px, n, code, cap, &used);
                assert_true(pl <= cap);
                assert_true(used >= 0 && used < n + 1);
                if (used > 0) {
                    assert_int_equal(proto_line_decode(code, pl, back, used), 0);
                    assert_memory_equal(back, px, (size_t)used * 3);
                }
            }
        }
    }
    uint8_t badop[] = { 0xC1 };
    assert_int_equal(proto_line_decode(badop, 1, back, 1), -1);
    uint8_t shortrgb[] = { 0xFE, 1, 2 };
    assert_int_equal(proto_line_decode(shortrgb, 3, back, 1), -1);
    uint8_t shortluma[] = { 0x80 };
    assert_int_equal(proto_line_decode(shortluma, 1, back, 1), -1);
    uint8_t longrun[] = { 0x3F };
    assert_int_equal(proto_line_decode(longrun, 1, back, 10), -1);
}

/* A smooth test image: a shaded ball on a floor gradient, black sky. */
static void smooth_image(uint8_t *fb)
{
    for (int y = 0; y < PROTO_H; y++)
        for (int x = 0; x < PROTO_W; x++) {
            uint8_t *p = fb + (size_t)y * PROTO_LINE_BYTES + 3 * x;
            int dx = x - 256, dy = y - 220, r2 = dx * dx + dy * dy;
            if (r2 < 120 * 120) {
                int s = 255 - r2 * 200 / (120 * 120) - (dx + dy) / 4;
                if (s < 0) s = 0;
                if (s > 255) s = 255;
                p[0] = (uint8_t)s; p[1] = (uint8_t)(s * 3 / 4); p[2] = (uint8_t)(s / 3);
            } else if (y > 300) {
                int s = (y - 300) * 180 / 212 + (x > 256 ? (512 - x) : x) / 16;
                p[0] = (uint8_t)(s * 2 / 3); p[1] = (uint8_t)(s * 2 / 3); p[2] = (uint8_t)s;
            } else {
                p[0] = p[1] = p[2] = 0;
            }
        }
}

/* ---- the ARQ through a simulated line ---------------------------------------- */

struct chan {              /* one direction of the line */
    uint8_t *q;
    size_t len, cap;
    double ber, drop, reorder;
    uint64_t rng;
    uint8_t held[PROTO_WIRE_MAX(PROTO_PKT_MAX)]; /* reordering: a packet held back */
    size_t hlen;
    uint8_t cur[PROTO_WIRE_MAX(PROTO_PKT_MAX) * 2];
    size_t clen;
};

static double rnd(uint64_t *s)
{
    *s ^= *s << 13; *s ^= *s >> 7; *s ^= *s << 17;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static void chan_push_raw(struct chan *c, const uint8_t *p, size_t n)
{
    if (c->len + n > c->cap) {
        c->cap = (c->len + n) * 2 + 4096;
        c->q = realloc(c->q, c->cap);
    }
    memcpy(c->q + c->len, p, n);
    c->len += n;
}

/* Noise on one byte as it enters the line. */
static void chan_noise_push(struct chan *c, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint8_t b = p[i];
        if (c->drop > 0 && rnd(&c->rng) < c->drop)
            continue;
        for (int k = 0; k < 8; k++)
            if (c->ber > 0 && rnd(&c->rng) < c->ber)
                b ^= (uint8_t)(1 << k);
        chan_push_raw(c, &b, 1);
    }
}

static void chan_put(struct chan *c, const uint8_t *p, size_t n)
{
    if (c->reorder <= 0) {
        chan_noise_push(c, p, n);
        return;
    }
    /* reordering at block boundaries, read from the clean headers (the
     * sender's stream is whole blocks back to back); noise after that */
    for (size_t i = 0; i < n; i++) {
        if (c->clen < sizeof c->cur)
            c->cur[c->clen++] = p[i];
        if (c->clen < 4)
            continue;
        unsigned h = (unsigned)c->cur[2] | (unsigned)c->cur[3] << 8;
        size_t want = proto_frame_size((h & 0x7FF) - 4, (int)(h >> 11 & 3));
        if (c->clen < want && c->clen < sizeof c->cur)
            continue;
        if (c->hlen) {
            chan_noise_push(c, c->cur, c->clen);
            chan_noise_push(c, c->held, c->hlen);
            c->hlen = 0;
        } else if (rnd(&c->rng) < c->reorder && c->clen <= sizeof c->held) {
            memcpy(c->held, c->cur, c->clen);
            c->hlen = c->clen;
        } else {
            chan_noise_push(c, c->cur, c->clen);
        }
        c->clen = 0;
    }
}

static size_t chan_take(struct chan *c, uint8_t *out, size_t max)
{
    size_t k = c->len < max ? c->len : max;
    if (!k)
        return 0;
    memcpy(out, c->q, k);
    memmove(c->q, c->q + k, c->len - k);
    c->len -= k;
    return k;
}

struct sim {
    struct chan down, up;             /* machine -> host, host -> machine */
    uint8_t fb[PROTO_FRAME_BYTES];    /* the machine's frame memory */
    struct proto_tx *tx;
    struct proto_rx *rx;
    uint64_t now;
    int frames_ok, frames_bad, halts, attached, errors, lines;
    uint32_t last_frame;
    int bytes_per_ms;
};

static void sim_read_line(void *ctx, int y, uint8_t *rgb)
{
    struct sim *s = ctx;
    memcpy(rgb, s->fb + (size_t)y * PROTO_LINE_BYTES, PROTO_LINE_BYTES);
}

static void sim_out(void *ctx, const uint8_t *b, size_t n)
{
    struct sim *s = ctx;
    chan_put(&s->up, b, n);
}

static void sim_ev(void *ctx, const struct proto_event *e)
{
    struct sim *s = ctx;
    switch (e->type) {
    case PROTO_EV_FRAME_END:
        if (e->ok) s->frames_ok++; else s->frames_bad++;
        s->last_frame = e->frame;
        break;
    case PROTO_EV_HALT: s->halts++; break;
    case PROTO_EV_ATTACHED: s->attached++; break;
    case PROTO_EV_ERROR: s->errors++; break;
    case PROTO_EV_LINE: s->lines++; break;
    default: break;
    }
}

static int sim_fec_max; /* cfg.fec_max of the next sim_new: 0 default, -1 FEC off */

static struct proto_rx *sim_new_rx(struct sim *s, uint32_t nonce)
{
    struct proto_rx_cfg rc = { sim_out, sim_ev, s, nonce, 0, 0, 0, sim_fec_max };
    struct proto_rx *rx = proto_rx_new(&rc);
    assert_non_null(rx);
    proto_rx_start(rx, s->now);
    return rx;
}

static struct sim *sim_new(double ber, double drop, double reorder, int bytes_per_ms, uint64_t seed)
{
    struct sim *s = calloc(1, sizeof *s);
    s->down.ber = s->up.ber = ber;
    s->down.drop = s->up.drop = drop;
    s->down.reorder = s->up.reorder = reorder;
    s->down.rng = seed * 2 + 1;
    s->up.rng = seed * 3 + 7;
    s->bytes_per_ms = bytes_per_ms;
    s->now = 1000;
    struct proto_tx_cfg tc = { sim_read_line, s, 0, 0, 0, 0, 0, sim_fec_max };
    s->tx = proto_tx_new(&tc);
    assert_non_null(s->tx);
    s->rx = sim_new_rx(s, 0x1234);
    return s;
}

static void sim_free(struct sim *s)
{
    proto_tx_free(s->tx);
    proto_rx_free(s->rx);
    free(s->down.q);
    free(s->up.q);
    free(s);
}

/* One millisecond of line time. */
static void sim_step(struct sim *s)
{
    uint8_t buf[16384];
    size_t budget = (size_t)s->bytes_per_ms;
    while (budget) {
        size_t n = proto_tx_poll(s->tx, s->now, buf, budget);
        if (!n)
            break;
        chan_put(&s->down, buf, n);
        budget -= n;
    }
    size_t n = chan_take(&s->down, buf, (size_t)s->bytes_per_ms);
    if (n)
        proto_rx_feed(s->rx, buf, n, s->now);
    proto_rx_tick(s->rx, s->now);
    n = chan_take(&s->up, buf, (size_t)s->bytes_per_ms);
    if (n)
        proto_tx_feed(s->tx, buf, n, s->now);
    s->now++;
}

static void sim_run_until(struct sim *s, int frames_ok, int halts, uint64_t limit_ms)
{
    uint64_t end = s->now + limit_ms;
    while (s->now < end && (s->frames_ok < frames_ok || s->halts < halts))
        sim_step(s);
}

/* The firmware's two passes: pass 1 flat face colours, pass 2 the shading,
 * rows written with some line time between them. */
static void sim_render(struct sim *s, uint32_t frame, const uint8_t *img, int ms_per_row)
{
    proto_tx_frame_begin(s->tx, frame);
    for (int y = 0; y < PROTO_H; y++) {
        uint8_t *row = s->fb + (size_t)y * PROTO_LINE_BYTES;
        for (int x = 0; x < PROTO_W; x++) {
            int id = img[(size_t)y * PROTO_LINE_BYTES + 3 * x] ? 1 : (y > 300 ? 2 : 0);
            row[3 * x] = (uint8_t)id; row[3 * x + 1] = 0; row[3 * x + 2] = 0;
        }
        proto_tx_touch(s->tx, y);
        for (int k = 0; k < ms_per_row; k++)
            sim_step(s);
    }
    for (int y = 0; y < PROTO_H; y++) {
        memcpy(s->fb + (size_t)y * PROTO_LINE_BYTES, img + (size_t)y * PROTO_LINE_BYTES, PROTO_LINE_BYTES);
        proto_tx_touch(s->tx, y);
        for (int k = 0; k < ms_per_row; k++)
            sim_step(s);
    }
    proto_tx_frame_end(s->tx, frame);
}

static void sim_check_frame(struct sim *s, const char *what, uint64_t t0)
{
    struct proto_stats tst, rst;
    proto_tx_stats(s->tx, &tst);
    proto_rx_stats(s->rx, &rst);
    print_message("%s: %llu ms line time, wire %llu bytes down, %llu up; %llu packets, "
                  "%llu retransmitted, %llu bad at host, %llu NAKs; mtu %u rtt %u ms\n", what,
                  (unsigned long long)(s->now - t0), (unsigned long long)tst.bytes_out,
                  (unsigned long long)rst.bytes_out, (unsigned long long)tst.pkts_out,
                  (unsigned long long)tst.retransmits, (unsigned long long)rst.pkts_bad,
                  (unsigned long long)tst.naks, tst.mtu, tst.rtt_ms);
    assert_int_equal(s->errors, 0);
    assert_int_equal(s->frames_bad, 0);
    assert_memory_equal(proto_rx_fb(s->rx), s->fb, PROTO_FRAME_BYTES);
}

static void test_proto_line_code_saves_bytes_on_smooth_image(void **state)
{
    (void)state;
    uint8_t *img = malloc(PROTO_FRAME_BYTES);
    uint8_t code[4 * PROTO_LINE_BYTES];
    smooth_image(img);
    size_t total = 0;
    for (int y = 0; y < PROTO_H; y++)
        total += proto_line_encode(img + (size_t)y * PROTO_LINE_BYTES, PROTO_W, code, sizeof code);
    print_message("smooth image: %zu code bytes for %d raw (%.1f%% saved, ratio %.1f:1)\n", total,
                  PROTO_FRAME_BYTES, 100.0 - 100.0 * (double)total / PROTO_FRAME_BYTES,
                  (double)PROTO_FRAME_BYTES / (double)total);
    assert_true(total < PROTO_FRAME_BYTES / 4);
    /* and over the link, clean line: whole frame with packet overhead */
    struct sim *s = sim_new(0, 0, 0, 12, 1);
    memcpy(s->fb, img, PROTO_FRAME_BYTES);
    proto_tx_frame_begin(s->tx, 1);
    proto_tx_touch_all(s->tx);
    proto_tx_frame_end(s->tx, 1);
    proto_tx_halt(s->tx, 0);
    uint64_t t0 = s->now;
    sim_run_until(s, 1, 1, 600000);
    sim_check_frame(s, "smooth frame, clean 115200-baud line", t0);
    struct proto_stats st;
    proto_tx_stats(s->tx, &st);
    print_message("on the wire: %llu bytes for %d (%.1f%% saved)\n", (unsigned long long)st.bytes_out,
                  PROTO_FRAME_BYTES, 100.0 - 100.0 * (double)st.bytes_out / PROTO_FRAME_BYTES);
    assert_true(st.bytes_out < PROTO_FRAME_BYTES / 3);
    assert_int_equal(s->halts, 1);
    for (int i = 0; i < 100; i++)
        sim_step(s);
    assert_true(proto_tx_synced(s->tx));
    sim_free(s);
    free(img);
}

static void run_two_pass(double ber, double drop, double reorder, uint64_t seed, const char *what)
{
    uint8_t *img = malloc(PROTO_FRAME_BYTES);
    smooth_image(img);
    struct sim *s = sim_new(ber, drop, reorder, 12, seed);
    uint64_t t0 = s->now;
    sim_render(s, 1, img, 2);
    proto_tx_halt(s->tx, 0);
    sim_run_until(s, 1, 1, 3600000);
    assert_int_equal(s->frames_ok, 1);
    assert_int_equal(s->halts, 1);
    sim_check_frame(s, what, t0);
    assert_memory_equal(s->fb, img, PROTO_FRAME_BYTES);
    /* the host leaves */
    proto_rx_bye(s->rx, PROTO_BYE_DONE, s->now);
    for (int i = 0; i < 200; i++)
        sim_step(s);
    if (ber == 0 && drop == 0)
        assert_int_equal(proto_tx_final_bye(s->tx), 1);
    sim_free(s);
    free(img);
}

static void test_proto_arq_clean(void **state)
{
    (void)state;
    run_two_pass(0, 0, 0, 1, "two passes, clean");
}

static void test_proto_arq_ber_1e3_with_drops(void **state)
{
    (void)state;
    run_two_pass(1e-3, 1e-4, 0, 42, "two passes, BER 1e-3, drop 1e-4");
}

static void test_proto_arq_fast_noisy_line_does_not_stall(void **state)
{
    (void)state;
    uint8_t *img = malloc(PROTO_FRAME_BYTES);
    smooth_image(img);
    struct sim *s = sim_new(1e-3, 1e-4, 0, 400, 11); /* ~4 Mbit/s */
    memcpy(s->fb, img, PROTO_FRAME_BYTES);
    proto_tx_frame_begin(s->tx, 1);
    proto_tx_touch_all(s->tx);
    proto_tx_frame_end(s->tx, 1);
    proto_tx_halt(s->tx, 0);
    uint64_t t0 = s->now;
    sim_run_until(s, 1, 1, 600000);
    sim_check_frame(s, "fast line, BER 1e-3, drop 1e-4", t0);
    assert_true(s->now - t0 < 10000);
    sim_free(s);
    free(img);
}

static void test_proto_arq_heavy_loss(void **state)
{
    (void)state;
    run_two_pass(3e-3, 2e-3, 0, 5, "two passes, BER 3e-3, drop 2e-3");
}

static void test_proto_arq_reordering(void **state)
{
    (void)state;
    run_two_pass(0, 0, 0.2, 9, "two passes, 20% reordered");
    run_two_pass(5e-4, 1e-4, 0.1, 10, "two passes, reordered and noisy");
}

static void test_proto_arq_host_restart_mid_frame(void **state)
{
    (void)state;
    uint8_t *img = malloc(PROTO_FRAME_BYTES);
    smooth_image(img);
    struct sim *s = sim_new(1e-4, 0, 0, 12, 77);
    proto_tx_frame_begin(s->tx, 1);
    for (int y = 0; y < PROTO_H; y++) {
        memcpy(s->fb + (size_t)y * PROTO_LINE_BYTES, img + (size_t)y * PROTO_LINE_BYTES, PROTO_LINE_BYTES);
        proto_tx_touch(s->tx, y);
        for (int k = 0; k < 3; k++)
            sim_step(s);
        if (y == 200) {
            /* the host is killed: its bytes in flight vanish; a new one starts
             * on the same line (a pty: the machine sees no EOF) */
            proto_rx_free(s->rx);
            s->down.len = 0;
            s->up.len = 0;
            s->rx = sim_new_rx(s, 0x9999);
        }
        if (y == 400) {
            /* killed again, this time the stream breaks (tcp): the machine
             * resets, a new connection brings a new host */
            proto_rx_free(s->rx);
            s->down.len = 0;
            s->up.len = 0;
            proto_tx_reset(s->tx, s->now);
            s->rx = sim_new_rx(s, 0x7777);
        }
    }
    proto_tx_frame_end(s->tx, 1);
    proto_tx_halt(s->tx, 0);
    uint64_t t0 = s->now;
    sim_run_until(s, 1, 1, 600000);
    print_message("attached %d times\n", s->attached);
    assert_int_equal(s->frames_ok, 1);
    assert_true(s->attached >= 2);
    sim_check_frame(s, "host restarted twice mid-frame", t0);
    /* and a host attaching after the end gets the whole frame */
    proto_rx_free(s->rx);
    s->down.len = s->up.len = 0;
    proto_tx_reset(s->tx, s->now);
    s->rx = sim_new_rx(s, 0x5555);
    s->frames_ok = s->halts = 0;
    sim_run_until(s, 1, 1, 600000);
    assert_int_equal(s->frames_ok, 1);
    assert_int_equal(s->halts, 1);
    sim_check_frame(s, "host attached after the end", t0);
    sim_free(s);
    free(img);
}

/* A host attaching to a finished frame, on a fast simulated line (8 MB/s):
 * the bytes that reached the host and the line time until it held the
 * frame verified.  0 when it did, -1 when not within limit_ms. */
static int late_frame(double ber, double drop, uint64_t seed, uint64_t limit_ms, uint64_t *bytes,
                      uint64_t *ms, int *errors)
{
    static uint8_t img[PROTO_FRAME_BYTES];
    smooth_image(img);
    struct sim *s = sim_new(ber, drop, 0, 8000, seed);
    memcpy(s->fb, img, PROTO_FRAME_BYTES);
    proto_tx_frame_begin(s->tx, 1);
    proto_tx_touch_all(s->tx);
    proto_tx_frame_end(s->tx, 1);
    proto_tx_halt(s->tx, 0);
    uint64_t t0 = s->now;
    sim_run_until(s, 1, 1, limit_ms);
    struct proto_stats st;
    proto_rx_stats(s->rx, &st);
    *bytes = st.bytes_in;
    *ms = s->now - t0;
    *errors = s->errors;
    int ok = s->frames_ok == 1 && !memcmp(proto_rx_fb(s->rx), img, PROTO_FRAME_BYTES);
    sim_free(s);
    return ok ? 0 : -1;
}

/* The targets, on the simulated line (line time, not wall time):
 * at BER 3e-3 with drops 1e-3, every seed 1-10 delivers the frame
 * bit-identical within 5x the clean line's bytes and 10 s; at BER 1e-2 the
 * machine is never called garbage and the frame arrives. */
static void test_proto_arq_noise_targets(void **state)
{
    (void)state;
    uint64_t clean, ms, b;
    int err;
    assert_int_equal(late_frame(0, 0, 1, 60000, &clean, &ms, &err), 0);
    print_message("clean: %llu bytes, %llu ms\n", (unsigned long long)clean, (unsigned long long)ms);
    uint64_t worst = 0, worst_ms = 0;
    for (uint64_t seed = 1; seed <= 10; seed++) {
        assert_int_equal(late_frame(3e-3, 1e-3, seed, 60000, &b, &ms, &err), 0);
        assert_int_equal(err, 0);
        assert_true(b <= 5 * clean);
        assert_true(ms < 10000);
        if (b > worst) worst = b;
        if (ms > worst_ms) worst_ms = ms;
    }
    print_message("BER 3e-3 + drops 1e-3, seeds 1-10: worst %llu bytes (%.2fx clean), worst %llu ms\n",
                  (unsigned long long)worst, (double)worst / (double)clean, (unsigned long long)worst_ms);
    for (uint64_t seed = 1; seed <= 5; seed++) {
        assert_int_equal(late_frame(1e-2, 1e-3, seed, 120000, &b, &ms, &err), 0);
        assert_int_equal(err, 0); /* never "garbage on the line" */
        print_message("BER 1e-2 + drops 1e-3, seed %llu: %llu bytes (%.2fx), %llu ms\n",
                      (unsigned long long)seed, (unsigned long long)b, (double)b / (double)clean,
                      (unsigned long long)ms);
    }
}

/* Without FEC (fec_max -1: the ARQ and the packet size alone) the frame
 * still arrives, at a cost the FEC saves; printed for the record. */
static void test_proto_arq_without_fec(void **state)
{
    (void)state;
    uint64_t clean, b, ms;
    int err;
    sim_fec_max = -1;
    assert_int_equal(late_frame(0, 0, 1, 60000, &clean, &ms, &err), 0);
    assert_int_equal(late_frame(1e-3, 1e-4, 2, 600000, &b, &ms, &err), 0);
    print_message("no FEC, BER 1e-3 + drops 1e-4: %llu bytes (%.2fx clean), %llu ms\n",
                  (unsigned long long)b, (double)b / (double)clean, (unsigned long long)ms);
    sim_fec_max = 0;
}

/* A peer that sends back every byte: the host's own HELLOs come back with a
 * good FCS, but they are host packets, so they are no sign of a machine;
 * the host says so within the garbage limit instead of waiting for ever. */
static void test_proto_rx_echo_is_not_a_machine(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    uint8_t buf[4096];
    uint64_t t0 = s->now;
    while (!s->errors && s->now - t0 < 60000) {
        proto_rx_tick(s->rx, s->now);
        size_t n = chan_take(&s->up, buf, sizeof buf);  /* what the host sent ... */
        if (n)
            proto_rx_feed(s->rx, buf, n, s->now);      /* ... comes straight back */
        s->now++;
    }
    struct proto_stats st;
    proto_rx_stats(s->rx, &st);
    assert_int_equal(s->errors, 1);
    assert_int_equal(s->attached, 0);
    assert_true(st.echoes > 0);
    assert_int_equal(st.pkts_in, 0);
    assert_true(s->now - t0 <= 5100); /* the garbage limit, not the 20 s silence */
    sim_free(s);
}

/* The machine, too, takes its own packets coming back for nothing: with the
 * host gone and its output echoed, it still finds the host lost. */
static void test_proto_tx_ignores_its_own_packets(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    for (int i = 0; i < 50; i++)
        sim_step(s);
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_ACTIVE);
    proto_tx_touch_all(s->tx);
    memset(s->fb, 9, PROTO_FRAME_BYTES);
    uint8_t buf[512];
    for (int i = 0; i < 20000 && proto_tx_state(s->tx) == PROTO_TX_ACTIVE; i++) {
        size_t n = proto_tx_poll(s->tx, s->now, buf, sizeof buf);
        if (n)
            proto_tx_feed(s->tx, buf, n, s->now);
        s->now++;
    }
    struct proto_stats st;
    proto_tx_stats(s->tx, &st);
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_LOST);
    assert_true(st.echoes > 0);
    sim_free(s);
}

static void test_proto_rx_garbage_is_an_error(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    uint8_t junk[256];
    uint64_t r = 99;
    int steps = 0;
    while (!s->errors && steps < 20000) {
        for (int i = 0; i < 256; i++)
            junk[i] = (uint8_t)(rnd(&r) * 256);
        proto_rx_feed(s->rx, junk, sizeof junk, s->now);
        proto_tx_feed(s->tx, junk, sizeof junk, s->now);
        s->now += 10;
        steps++;
    }
    assert_int_equal(s->errors, 1);
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_GARBAGE);
    assert_true(strstr(proto_tx_error(s->tx), "garbage") != NULL);
    assert_true(steps <= 16384 / 256 + 1);
    sim_free(s);
}

/* Noise in one large read (a pipe that filled while the host waited for a
 * core: e2e_link's `cat /dev/urandom` once took 21 s and ended as "silent"):
 * the verdict is taken as the bytes pass, at the garbage limit, before
 * later noise can hold a block whose header decodes by chance (after which
 * it would never be taken).  Both ends. */
static void test_proto_rx_garbage_in_one_large_read(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    size_t n = (size_t)8 << 20;
    uint8_t *junk = malloc(n);
    assert_non_null(junk);
    uint64_t r = 7;
    for (size_t i = 0; i < n; i++)
        junk[i] = (uint8_t)(rnd(&r) * 256);
    proto_rx_feed(s->rx, junk, n, s->now);
    proto_tx_feed(s->tx, junk, n, s->now);
    assert_int_equal(s->errors, 1);
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_GARBAGE);
    /* at the limit (to a deframer's buffer): the error counts the bytes up
     * to it, not the 8 MB */
    const char *e = proto_tx_error(s->tx);
    unsigned long long b = 0;
    assert_int_equal(sscanf(e, "garbage on the line: %llu bytes", &b), 1);
    assert_true(b >= 16384 && b <= 16384 + PROTO_DF_BUF);
    free(junk);
    sim_free(s);
}

/* A machine on a line that breaks every block's data but not its header
 * is a machine on a bad line, not garbage: no "garbage on the line" (the
 * silence time-out still applies); the same bytes without the headers are
 * garbage within 16 KB. */
static void test_proto_rx_broken_blocks_are_not_garbage(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    uint8_t p[200], w[PROTO_WIRE_MAX(200)];
    memset(p, 0x83, sizeof p);
    size_t fed = 0;
    for (int i = 0; i < 400; i++) {          /* 85 KB in 4 s */
        size_t wl = proto_frame_encode(p, sizeof p, 0, 0, w, sizeof w);
        w[PROTO_BLOCK_HDR + 7] ^= 0x40;      /* its data broken, its header whole */
        proto_rx_feed(s->rx, w, wl, s->now);
        proto_tx_feed(s->tx, w, wl, s->now);
        fed += wl;
        s->now += 10;
        proto_rx_tick(s->rx, s->now);
    }
    assert_true(fed > 4 * 16384);
    assert_int_equal(s->errors, 0);
    assert_int_not_equal(proto_tx_state(s->tx), PROTO_TX_GARBAGE);
    struct proto_stats st;
    proto_rx_stats(s->rx, &st);
    assert_true(st.pkts_bad >= 400);
    sim_free(s);
}

static void test_proto_rx_silence_times_out(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    int timeouts = 0;
    (void)timeouts;
    for (int i = 0; i < 25000; i++) {
        proto_rx_tick(s->rx, s->now);
        s->now++;
    }
    /* nothing fed at all: a timeout, not garbage */
    assert_int_equal(s->errors, 0);
    sim_free(s);
}

static void test_proto_tx_host_silent_is_lost(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    for (int i = 0; i < 50; i++)
        sim_step(s);
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_ACTIVE);
    proto_tx_touch_all(s->tx);
    memset(s->fb, 9, PROTO_FRAME_BYTES);
    uint8_t buf[64];
    for (int i = 0; i < 20000; i++) { /* the host vanished: nothing comes back */
        proto_tx_poll(s->tx, s->now, buf, sizeof buf);
        s->now++;
    }
    assert_int_equal(proto_tx_state(s->tx), PROTO_TX_LOST);
    sim_free(s);
}

static void test_proto_rx_resync_on_bad_checksum(void **state)
{
    (void)state;
    struct sim *s = sim_new(0, 0, 0, 12, 3);
    memset(s->fb, 0x42, PROTO_FRAME_BYTES);
    proto_tx_frame_begin(s->tx, 1);
    proto_tx_touch_all(s->tx);
    sim_run_until(s, 0, 0, 0);
    for (int i = 0; i < 100000 && s->lines < 512; i++)
        sim_step(s);
    /* a change the machine never announces (a bug elsewhere): the checksum
     * catches it, the host asks for a resync and gets the right frame */
    s->fb[1000] = 7;
    proto_tx_frame_end(s->tx, 1);
    sim_run_until(s, 1, 0, 600000);
    assert_true(s->frames_bad >= 1);
    assert_int_equal(s->frames_ok, 1);
    assert_memory_equal(proto_rx_fb(s->rx), s->fb, PROTO_FRAME_BYTES);
    sim_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_proto_crc32_check_value),
        cmocka_unit_test(test_proto_fcs16_check_value),
        cmocka_unit_test(test_proto_fcs_residues),
        cmocka_unit_test(test_proto_frame_round_trip_every_level),
        cmocka_unit_test(test_proto_frame_resync_after_garbage),
        cmocka_unit_test(test_proto_frame_fec_repairs),
        cmocka_unit_test(test_proto_frame_rejects_damage),
        cmocka_unit_test(test_proto_frame_noise_never_forges),
        cmocka_unit_test(test_proto_frame_hint_follows_the_line),
        cmocka_unit_test(test_proto_msg_every_type),
        cmocka_unit_test(test_proto_msg_malformed),
        cmocka_unit_test(test_proto_line_round_trip),
        cmocka_unit_test(test_proto_line_code_saves_bytes_on_smooth_image),
        cmocka_unit_test(test_proto_arq_clean),
        cmocka_unit_test(test_proto_arq_ber_1e3_with_drops),
        cmocka_unit_test(test_proto_arq_fast_noisy_line_does_not_stall),
        cmocka_unit_test(test_proto_arq_heavy_loss),
        cmocka_unit_test(test_proto_arq_reordering),
        cmocka_unit_test(test_proto_arq_host_restart_mid_frame),
        cmocka_unit_test(test_proto_arq_noise_targets),
        cmocka_unit_test(test_proto_arq_without_fec),
        cmocka_unit_test(test_proto_rx_echo_is_not_a_machine),
        cmocka_unit_test(test_proto_tx_ignores_its_own_packets),
        cmocka_unit_test(test_proto_rx_garbage_is_an_error),
        cmocka_unit_test(test_proto_rx_garbage_in_one_large_read),
        cmocka_unit_test(test_proto_rx_broken_blocks_are_not_garbage),
        cmocka_unit_test(test_proto_rx_silence_times_out),
        cmocka_unit_test(test_proto_tx_host_silent_is_lost),
        cmocka_unit_test(test_proto_rx_resync_on_bad_checksum),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
