/*
 * fuzz_proto.c -- libFuzzer target for the host's decoder (make fuzz).
 * The first input byte picks what is attacked:
 *   0..63   the raw byte stream into a proto_rx (block search, Reed-Solomon
 *           decoding, FCS, parser, reorder buffer, mirror) -- mostly
 *           garbage, as from a bad line;
 *   64..127 the rest is a list of packets [len][damage][bytes...], each
 *           framed into a block (then damaged as fz_damage says: 0 none)
 *           after a valid WELCOME, so that the fuzzer reaches
 *           the message parser, the ARQ and the line decoder;
 *   128..191 proto_line_decode on the rest (n from the next byte);
 *   192..255 the same packets into a machine's proto_tx (HELLO, ACK, NAK...).
 * Invariants checked: no crash, no sanitizer report, the mirror is only
 * written inside its 786432 bytes, the decoder never reports success for a
 * code that does not re-encode to the same pixels' count.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"

static void fz_out(void *ctx, const uint8_t *b, size_t n)
{
    (void)ctx; (void)b; (void)n;
}

static void fz_ev(void *ctx, const struct proto_event *e)
{
    (void)ctx;
    if (e->type == PROTO_EV_LINE && (e->y < 0 || e->y >= PROTO_H || e->x0 < 0 || e->n < 1 ||
                                     e->x0 + e->n > PROTO_W))
        abort();
}

/* The sender's frame memory: 16 rows of shaded pixels, the rest black (a
 * new session replays every non-black row: sixteen keep each input cheap
 * and still fill the window, shrink packets and resend them). */
static void fz_line(void *ctx, int y, uint8_t *rgb)
{
    (void)ctx;
    memset(rgb, 0, PROTO_LINE_BYTES);
    if (y % 32 == 5)
        for (int i = 0; i < PROTO_LINE_BYTES; i++)
            rgb[i] = (uint8_t)(y + i / 3 + (i % 3) * 50 + (i / 96) * 7);
}

static uint8_t wire[PROTO_WIRE_MAX(PROTO_PKT_MAX)];

/* The line's damage to one block, from one byte c of the input: c & 31
 * bytes changed, spread with a stride from c >> 5, anywhere in the block
 * (sync, header, data, parity), so that the fuzzer reaches the repairs of
 * both codes and the blocks beyond repair. */
static void fz_damage(uint8_t *w, size_t wl, uint8_t c)
{
    size_t pos = (size_t)c * 7u % wl, step = 1u + (size_t)(c >> 5) * 11u;
    for (unsigned k = 0; k < (c & 31u); k++) {
        w[pos] ^= (uint8_t)(0x5Au + k * 37u) | 1u;
        pos = (pos + step) % wl;
    }
}

static void feed_packet(struct proto_rx *rx, struct proto_tx *tx, const uint8_t *p, size_t n,
                        uint8_t damage, uint64_t t)
{
    /* the level and hint from the packet's length: every level gets its turn */
    size_t w = proto_frame_encode(p, n, (int)(n % PROTO_FEC_LEVELS), (int)(n % 5), wire, sizeof wire);
    if (!w)
        return;
    fz_damage(wire, w, damage);
    if (rx)
        proto_rx_feed(rx, wire, w, t);
    if (tx)
        proto_tx_feed(tx, wire, w, t);
}

int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);
int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n)
{
    if (n < 1)
        return 0;
    int mode = d[0] >> 6;
    d++;
    n--;
    if (mode == 2) {
        static uint8_t rgb[PROTO_LINE_BYTES];
        if (n < 1)
            return 0;
        int px = d[0] * 2 + 1;
        if (proto_line_decode(d + 1, n - 1, rgb, px) == 0) {
            static uint8_t code[4 * PROTO_LINE_BYTES], back[PROTO_LINE_BYTES];
            size_t len = proto_line_encode(rgb, px, code, sizeof code);
            if (!len || proto_line_decode(code, len, back, px) != 0 || memcmp(back, rgb, (size_t)px * 3))
                abort();
        }
        return 0;
    }
    struct proto_rx_cfg rc = { fz_out, fz_ev, NULL, 0x51, 0, 0, 0, 0 };
    /* the sender codes its own blocks at level 0 (coding is no attack
     * surface, and it would be most of the time); what it receives is
     * coded at every level by feed_packet */
    /* window 8, packets of at most 160 bytes: less to build per ACK */
    struct proto_tx_cfg tc = { fz_line, NULL, 8, 160, 0, 0, 0, -1 };
    /* one receiver and one sender for the whole campaign, made as new for
     * every input (a fresh megabyte each time costs 4 ms in page faults) */
    static struct proto_rx *rx0;
    static struct proto_tx *tx0;
    if (!rx0 || !tx0) {
        rx0 = proto_rx_new(&rc);
        tx0 = proto_tx_new(&tc);
        if (!rx0 || !tx0)
            abort();
    }
    struct proto_rx *rx = mode == 3 ? NULL : rx0;
    struct proto_tx *tx = mode == 3 ? tx0 : NULL;
    if (rx)
        proto_rx_renew(rx, &rc);
    if (tx)
        proto_tx_renew(tx, &tc);
    uint64_t t = 1000;
    if (rx)
        proto_rx_start(rx, t);
    if (mode == 0) {
        for (size_t i = 0; i < n; i += 7) {
            size_t k = n - i < 7 ? n - i : 7;
            proto_rx_feed(rx, d + i, k, t);
            t += d[i] & 15;
            proto_rx_tick(rx, t);
        }
    } else {
        if (rx) { /* a valid WELCOME first, so the session is live */
            struct proto_msg w;
            uint8_t p[64];
            memset(&w, 0, sizeof w);
            w.type = PROTO_WELCOME;
            w.u.welcome.version = PROTO_VERSION;
            w.u.welcome.caps = PROTO_CAP_DELTA;
            w.u.welcome.nonce = 0x51;
            w.u.welcome.width = PROTO_W;
            w.u.welcome.height = PROTO_H;
            size_t pl = proto_msg_build(&w, p, sizeof p);
            feed_packet(rx, NULL, p, pl, 0, t);
        } else {
            proto_tx_frame_begin(tx, 1);
            proto_tx_touch_all(tx);
        }
        size_t i = 0;
        while (i < n) {
            size_t len = d[i++];
            uint8_t damage = i < n ? d[i++] : 0;
            if (len > n - i)
                len = n - i;
            if (len)
                feed_packet(rx, tx, d + i, len, damage, t);
            i += len;
            t += 3;
            if (rx)
                proto_rx_tick(rx, t);
            if (tx) {
                uint8_t out[512];
                /* what the sender does next (at most 16 polls: enough for
                 * its window, not a frame's worth per input packet) */
                for (int k = 0; k < 16 && proto_tx_poll(tx, t, out, sizeof out) > 0; k++)
                    ;
            }
        }
    }
    return 0;
}
