/*
 * proto_rx.c -- the host's receiver: handshake, in-order delivery of the
 * machine's sequenced packets (selective repeat, 64-packet reorder buffer),
 * the frame-memory mirror, and the bytes it must send back (HELLO, ACK,
 * NAK, KEEPALIVE, RESYNC, BYE) through cfg.out.
 *
 * Invariants:
 *  - Nothing is applied to the mirror unless its packet passed the FCS, its
 *    contents parsed, and every earlier sequence number of the session was
 *    applied first (expect = the next one to apply).
 *  - A LINE is decoded into a scratch row and copied into the mirror only
 *    if the whole code is valid.
 *  - Every feed that brought sequenced packets is answered by one ACK; a
 *    gap or a damaged packet by a NAK for the first missing number (at
 *    most one per 20 ms).
 *  - The mirror is cleared at WELCOME: the machine resends every row.
 *  - Only machine packets (type bit 7) are signs of life: our own packets
 *    sent back by an echoing peer reset no timer and count as no good
 *    packet, so the garbage limit ends such a link (PROTO_E_ECHO).
 *  - Every block we send is at the level the machine's last hint asks for
 *    (level 3 until it has said, at most fec_max), and carries our own
 *    hint from what reaches us.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"

#define RX_SLOTS 64
#define RX_HELLO_MS 200
#define RX_REHELLO_MS 8000     /* silent this long in a session: say HELLO again */
#define RX_KEEPALIVE_MS 1000
#define RX_NAK_MS 20

struct rx_slot {
    uint16_t len;
    uint8_t full;
    uint8_t pkt[PROTO_PKT_MAX];
};

struct proto_rx {
    struct proto_rx_cfg cfg;
    int active;                /* WELCOME received */
    int started, timed_out, failed;
    uint32_t nonce;
    uint16_t expect;
    struct rx_slot *slots;
    uint64_t last_hello, last_good, last_sent, last_nak, first_byte;
    uint64_t bytes_since_good;
    int ever_good, need_ack;
    int fec_max;               /* highest level we send at (0: none) */
    struct proto_deframer df;
    struct proto_stats st;
    uint8_t row[PROTO_LINE_BYTES];
    uint8_t fb[PROTO_FRAME_BYTES];
};

/* As new, with the memory it has (rx->slots allocated). */
static void rx_init(struct proto_rx *rx, const struct proto_rx_cfg *cfg)
{
    struct rx_slot *slots = rx->slots;
    memset(rx, 0, sizeof *rx);
    memset(slots, 0, RX_SLOTS * sizeof *slots);
    rx->slots = slots;
    rx->cfg = *cfg;
    if (rx->cfg.silence_ms <= 0)
        rx->cfg.silence_ms = 20000;
    if (rx->cfg.garbage_ms <= 0)
        rx->cfg.garbage_ms = 5000;
    if (rx->cfg.garbage_bytes <= 0)
        rx->cfg.garbage_bytes = 16384;
    rx->fec_max = cfg->fec_max < 0 ? 0 : cfg->fec_max == 0 || cfg->fec_max >= PROTO_FEC_LEVELS
                                           ? PROTO_FEC_LEVELS - 1 : cfg->fec_max;
    rx->nonce = cfg->nonce;
    proto_deframer_init(&rx->df);
}

struct proto_rx *proto_rx_new(const struct proto_rx_cfg *cfg)
{
    struct proto_rx *rx = malloc(sizeof *rx);
    if (!rx)
        return NULL;
    rx->slots = malloc(RX_SLOTS * sizeof *rx->slots);
    if (!rx->slots) {
        free(rx);
        return NULL;
    }
    rx_init(rx, cfg);
    return rx;
}

void proto_rx_renew(struct proto_rx *rx, const struct proto_rx_cfg *cfg)
{
    rx_init(rx, cfg);
}

void proto_rx_free(struct proto_rx *rx)
{
    if (!rx)
        return;
    free(rx->slots);
    free(rx);
}

const uint8_t *proto_rx_fb(const struct proto_rx *rx)
{
    return rx->fb;
}

void proto_rx_stats(const struct proto_rx *rx, struct proto_stats *st)
{
    *st = rx->st;
    st->fec_corrected = rx->df.corrected;
}

/* The level we send at: what the machine's last hint asks for (the most
 * robust one until it has said), within fec_max. */
static int rx_level(const struct proto_rx *rx)
{
    int lv = rx->df.hint ? rx->df.hint - 1 : PROTO_FEC_LEVELS - 1;
    return lv > rx->fec_max ? rx->fec_max : lv;
}

static void rx_send(struct proto_rx *rx, const struct proto_msg *m, uint64_t now)
{
    uint8_t pkt[32], wire[PROTO_WIRE_MAX(32)];
    int lv = rx_level(rx);
    size_t n = proto_msg_build(m, pkt, sizeof pkt);
    size_t w = n ? proto_frame_encode(pkt, n, lv, proto_deframe_hint(&rx->df), wire, sizeof wire) : 0;
    if (!w)
        return;
    rx->st.fec_level = (uint32_t)lv;
    rx->st.fec_blocks[lv]++;
    rx->st.bytes_out += w;
    rx->last_sent = now;
    rx->cfg.out(rx->cfg.ctx, wire, w);
}

static void rx_event(struct proto_rx *rx, struct proto_event *e)
{
    rx->cfg.ev(rx->cfg.ctx, e);
}

static void rx_error(struct proto_rx *rx, int code, const char *msg)
{
    struct proto_event e;
    memset(&e, 0, sizeof e);
    e.type = PROTO_EV_ERROR;
    e.code = code;
    e.msg = msg;
    rx_event(rx, &e);
}

static void rx_hello(struct proto_rx *rx, uint64_t now)
{
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = PROTO_HELLO;
    m.u.hello.version = PROTO_VERSION;
    m.u.hello.caps = PROTO_CAP_DELTA;
    m.u.hello.window = RX_SLOTS / 2;
    m.u.hello.nonce = rx->nonce;
    rx->last_hello = now;
    rx_send(rx, &m, now);
}

void proto_rx_start(struct proto_rx *rx, uint64_t now)
{
    if (!rx->nonce)
        rx->nonce = (uint32_t)(now * 2654435761u) ^ 0x5E4C0u ^ (uint32_t)(uintptr_t)rx;
    if (!rx->nonce)
        rx->nonce = 1;
    rx->started = 1;
    rx->active = 0;
    rx->last_good = now;
    rx_hello(rx, now);
}

static void rx_ack(struct proto_rx *rx, uint64_t now)
{
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = PROTO_ACK;
    m.u.ack.next = rx->expect;
    for (int i = 0; i < 32; i++)
        if (rx->slots[(uint16_t)(rx->expect + 1 + i) % RX_SLOTS].full)
            m.u.ack.sack |= 1u << i;
    rx->need_ack = 0;
    rx_send(rx, &m, now);
}

static void rx_nak(struct proto_rx *rx, uint64_t now)
{
    if (!rx->active || (rx->last_nak && now - rx->last_nak < RX_NAK_MS))
        return;
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = PROTO_NAK;
    m.u.nak.seq = rx->expect;
    rx->last_nak = now;
    rx->st.naks++;
    rx_send(rx, &m, now);
}

/* Apply one in-order sequenced message. */
static void rx_apply(struct proto_rx *rx, const struct proto_msg *m, uint64_t now)
{
    struct proto_event e;
    memset(&e, 0, sizeof e);
    switch (m->type) {
    case PROTO_FRAME_BEGIN:
        e.type = PROTO_EV_FRAME_BEGIN;
        e.frame = m->u.begin.frame;
        rx_event(rx, &e);
        break;
    case PROTO_LINE: {
        int n = m->u.line.n;
        int bad = 0;
        if (m->u.line.enc == PROTO_ENC_RAW)
            memcpy(rx->row, m->u.line.data, (size_t)n * 3);
        else
            bad = proto_line_decode(m->u.line.data, m->u.line.len, rx->row, n) < 0;
        if (bad) {
            rx->st.pkts_bad++;
            rx_error(rx, PROTO_E_MALFORMED, "a LINE packet with a good FCS but an invalid code");
            break;
        }
        memcpy(rx->fb + (size_t)m->u.line.y * PROTO_LINE_BYTES + 3u * m->u.line.x0, rx->row, (size_t)n * 3);
        rx->st.line_raw += (uint64_t)n * 3;
        rx->st.line_code += m->u.line.len + 10u;
        e.type = PROTO_EV_LINE;
        e.y = m->u.line.y;
        e.x0 = m->u.line.x0;
        e.n = n;
        rx_event(rx, &e);
        break;
    }
    case PROTO_FRAME_END:
        e.type = PROTO_EV_FRAME_END;
        e.frame = m->u.end.frame;
        e.crc = m->u.end.crc;
        e.ok = proto_crc32(rx->fb, sizeof rx->fb) == m->u.end.crc;
        if (e.ok) {
            rx->st.frames++;
        } else {
            struct proto_msg r;
            memset(&r, 0, sizeof r);
            r.type = PROTO_RESYNC;
            rx_send(rx, &r, now);
        }
        rx_event(rx, &e);
        break;
    case PROTO_HALT:
        e.type = PROTO_EV_HALT;
        e.code = m->u.halt.code;
        rx_event(rx, &e);
        break;
    default:
        break; /* a second WELCOME within a session cannot be in order */
    }
}

static void rx_welcome(struct proto_rx *rx, const struct proto_msg *m, uint64_t now)
{
    if (m->u.welcome.nonce != rx->nonce || m->seq != 0)
        return; /* an answer to someone else's (or an older) HELLO */
    if (m->u.welcome.version != PROTO_VERSION || m->u.welcome.width != PROTO_W ||
        m->u.welcome.height != PROTO_H) {
        rx->failed = 1;
        rx_error(rx, PROTO_E_VERSION, "the machine speaks another protocol version or frame size");
        return;
    }
    rx->active = 1;
    rx->expect = 1;
    for (int i = 0; i < RX_SLOTS; i++)
        rx->slots[i].full = 0;
    memset(rx->fb, 0, sizeof rx->fb);
    struct proto_event e;
    memset(&e, 0, sizeof e);
    e.type = PROTO_EV_ATTACHED;
    e.frame = m->u.welcome.frame;
    e.state = m->u.welcome.state;
    rx_event(rx, &e);
    (void)now;
}

static void rx_packet(struct proto_rx *rx, const uint8_t *p, size_t n, uint64_t now)
{
    struct proto_msg m;
    if (proto_msg_parse(p, n, &m) < 0) {
        rx->st.pkts_bad++;
        return;
    }
    if (!PROTO_IS_TO_HOST(m.type)) {
        /* a host's packet -- ours, come back: an echo, not a sign of life */
        rx->st.echoes++;
        return;
    }
    rx->st.pkts_in++;
    rx->ever_good = 1;
    rx->bytes_since_good = 0;
    rx->last_good = now;
    if (!PROTO_IS_SEQUENCED(m.type)) {
        if (m.type == PROTO_KEEPALIVE && rx->active)
            rx->need_ack = 1; /* answered by an ACK: the machine hears us */
        return;
    }
    if (!rx->active) {
        if (m.type == PROTO_WELCOME) {
            rx_welcome(rx, &m, now);
            rx->need_ack = rx->active;
        }
        return;
    }
    rx->need_ack = 1;
    uint16_t d = (uint16_t)(m.seq - rx->expect);
    if (d >= RX_SLOTS)
        return; /* a duplicate of something applied, or beyond the window */
    struct rx_slot *s = &rx->slots[m.seq % RX_SLOTS];
    if (!s->full) {
        memcpy(s->pkt, p, n);
        s->len = (uint16_t)n;
        s->full = 1;
    }
    if (d > 0)
        rx_nak(rx, now);
    while (rx->active && rx->slots[rx->expect % RX_SLOTS].full) {
        struct rx_slot *h = &rx->slots[rx->expect % RX_SLOTS];
        h->full = 0;
        rx->expect++;
        struct proto_msg q;
        if (proto_msg_parse(h->pkt, h->len, &q) == 0)
            rx_apply(rx, &q, now);
    }
}

/* Garbage from the machine's side (proto_garbage): the receiver fails with
 * its message.  Returns 1 when it failed so. */
static int rx_garbage(struct proto_rx *rx, uint64_t now)
{
    if (rx->failed || !proto_garbage(&rx->df, rx->ever_good, rx->st.echoes, rx->first_byte,
                                     rx->bytes_since_good, now, rx->cfg.garbage_bytes,
                                     rx->cfg.garbage_ms))
        return 0;
    rx->failed = 1;
    if (rx->st.echoes)
        rx_error(rx, PROTO_E_ECHO, "the peer sends our own packets back (an echo or a loopback, "
                                   "not a senko machine): not one packet from a machine");
    else
        rx_error(rx, PROTO_E_GARBAGE, "garbage on the line: bytes keep coming but not one "
                                      "valid packet");
    return 1;
}

void proto_rx_feed(struct proto_rx *rx, const uint8_t *p, size_t n, uint64_t now)
{
    if (rx->failed)
        return;
    rx->st.bytes_in += n;
    if (n && !rx->first_byte)
        rx->first_byte = now ? now : 1;
    while (n) {
        size_t k = proto_deframe_push(&rx->df, p, n);
        p += k;
        n -= k;
        rx->bytes_since_good += k;
        int r;
        while ((r = proto_deframe_next(&rx->df)) != 0) {
            if (r > 0) {
                rx_packet(rx, rx->df.pkt, (size_t)r, now);
            } else {
                rx->st.pkts_bad++;
                rx_nak(rx, now);
            }
            if (rx->failed)
                return;
        }
        /* decided as the bytes pass, not once a read: a large read of noise
         * (a pipe that filled while the host waited for a core) would
         * otherwise carry on to a block whose header decodes by chance,
         * after which the rule below never holds */
        if (rx_garbage(rx, now))
            return;
    }
    if (rx->need_ack)
        rx_ack(rx, now);
    rx_garbage(rx, now);
}

void proto_rx_tick(struct proto_rx *rx, uint64_t now)
{
    if (rx->failed || !rx->started)
        return;
    if (!rx->active) {
        if (now - rx->last_hello >= RX_HELLO_MS)
            rx_hello(rx, now);
    } else if (now - rx->last_good >= RX_REHELLO_MS && now - rx->last_hello >= RX_REHELLO_MS) {
        /* the machine may have dropped our session: ask for a new one */
        rx->nonce = rx->nonce * 1664525u + 1013904223u;
        if (!rx->nonce)
            rx->nonce = 1;
        rx->active = 0;
        rx_hello(rx, now);
    } else if (now - rx->last_sent >= RX_KEEPALIVE_MS) {
        rx_ack(rx, now); /* an ACK doubles as our keepalive */
    }
    if (!rx->timed_out && now - rx->last_good >= (uint64_t)rx->cfg.silence_ms) {
        rx->timed_out = 1;
        struct proto_event e;
        memset(&e, 0, sizeof e);
        e.type = PROTO_EV_TIMEOUT;
        e.msg = "the machine has been silent";
        rx_event(rx, &e);
    }
    if (rx->timed_out && now - rx->last_good < (uint64_t)rx->cfg.silence_ms)
        rx->timed_out = 0;
}

int proto_rx_wait_ms(const struct proto_rx *rx, uint64_t now)
{
    if (!rx->started || rx->failed)
        return 1000;
    uint64_t next = rx->active ? rx->last_sent + RX_KEEPALIVE_MS : rx->last_hello + RX_HELLO_MS;
    if (next <= now)
        return 0;
    uint64_t w = next - now;
    return w > 1000 ? 1000 : (int)w;
}

void proto_rx_bye(struct proto_rx *rx, int reason, uint64_t now)
{
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = PROTO_BYE;
    m.u.bye.reason = (uint8_t)reason;
    if (rx->active)
        rx_ack(rx, now);
    for (int i = 0; i < 3; i++)
        rx_send(rx, &m, now);
}
