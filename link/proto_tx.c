/*
 * proto_tx.c -- the machine's sender: selective-repeat ARQ over the framed
 * packets (docs/protocol.md, "Reliability").
 *
 * Invariants:
 *  - shadow[] is what the host's mirror holds once every packet sent so far
 *    has been delivered; a LINE is built from the difference between the
 *    frame memory (read_line) and shadow[], and updates shadow[] when built.
 *  - Sequenced packets seq in [una, next) are kept in slots[seq % SLOTS]
 *    until acknowledged; next - una <= window <= SLOTS.
 *  - FRAME_END and HALT leave only when no row is dirty and no row is half
 *    sent, so FRAME_END's crc is proto_crc32(shadow) of a complete frame.
 *  - At most one packet sits in wire[] at a time; its timer starts when it
 *    is put there.
 *  - Nothing is sent before a HELLO; a new HELLO (new nonce) or RESYNC
 *    restarts the stream with a full resync of the frame memory.
 *  - Blocks go out at the level the host's last hint asks for (level 3 on
 *    a new connection or session until it has said, at most fec_max); mtu
 *    never exceeds the level's cap.  Our own packets coming back (type bit
 *    7 set) are no sign of the host.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"

#define TX_SLOTS 64
#define TX_EVQ 16
#define TX_MTU_MIN 32
#define TX_KEEPALIVE_MS 1000
#define TX_RTO_MIN 50
#define TX_RTO_MAX 8000

struct tx_slot {
    uint16_t len;
    uint8_t acked, tries, nak;
    uint64_t sent_ms;
    uint8_t pkt[PROTO_PKT_MAX];
};

struct tx_ev { uint8_t type; uint32_t arg; };

struct proto_tx {
    struct proto_tx_cfg cfg;
    int st;
    /* frame state as the machine reported it */
    uint32_t frame;
    int fstate;                 /* PROTO_STATE_* */
    int halt_code;
    /* what is still to send */
    uint8_t dirty[PROTO_H];
    uint8_t force[PROTO_H];     /* send the whole row, not a difference */
    int cursor;                 /* round-robin scan start */
    int cur_y, cur_x, cur_end;  /* row being sent in chunks, -1 none */
    uint8_t cur[PROTO_LINE_BYTES];
    struct tx_ev evq[TX_EVQ];
    int nev;
    /* session */
    uint32_t nonce;
    uint8_t caps;
    int window;
    uint16_t una, next;
    struct tx_slot *slots;
    int final_bye;              /* BYE(DONE) with the final frame held */
    /* output */
    uint8_t wire[PROTO_WIRE_MAX(PROTO_PKT_MAX)];
    size_t wlen, wpos;
    uint64_t last_sent, last_good, first_byte;
    uint64_t bytes_since_good;
    int ever_good;
    int srtt, rttvar, rto, mtu;
    int level, fec_max;         /* FEC level we send at, its ceiling */
    int peer_hint;              /* the host's hint the level was set from */
    struct proto_deframer df;
    struct proto_stats st_;
    char err[160];
    uint8_t shadow[PROTO_FRAME_BYTES];
};

/* The largest LINE packet worth sending at the current FEC level: a noisy
 * line (high level) also drops bytes, and a dropped byte costs the block. */
static int tx_mtu_cap(const struct proto_tx *tx)
{
    static const int cap[PROTO_FEC_LEVELS] = { PROTO_PKT_MAX, 512, 256, 160 };
    return tx->cfg.mtu < cap[tx->level] ? tx->cfg.mtu : cap[tx->level];
}

/* Follow the host's hint (it says at which level our blocks reach it):
 * a cleaner line may take big packets again at once; a noisier one keeps
 * the current size if it is below the new cap. */
static void tx_follow_hint(struct proto_tx *tx)
{
    int h = tx->df.hint;
    if (h == tx->peer_hint || h == 0)
        return;
    tx->peer_hint = h;
    int lv = h - 1 > tx->fec_max ? tx->fec_max : h - 1;
    if (lv == tx->level)
        return;
    int up = lv > tx->level;
    tx->level = lv;
    int cap = tx_mtu_cap(tx);
    if (!up || tx->mtu > cap)
        tx->mtu = cap;
}

/* As new, with the memory it has (tx->slots allocated). */
static void tx_init(struct proto_tx *tx, const struct proto_tx_cfg *cfg)
{
    struct tx_slot *slots = tx->slots;
    memset(tx, 0, sizeof *tx);
    memset(slots, 0, TX_SLOTS * sizeof *slots);
    tx->slots = slots;
    tx->cfg = *cfg;
    if (tx->cfg.window <= 0 || tx->cfg.window > TX_SLOTS)
        tx->cfg.window = 32;
    if (tx->cfg.mtu <= 0)
        tx->cfg.mtu = 1024;
    if (tx->cfg.mtu < TX_MTU_MIN)
        tx->cfg.mtu = TX_MTU_MIN;
    if (tx->cfg.mtu > PROTO_PKT_MAX)
        tx->cfg.mtu = PROTO_PKT_MAX;
    if (tx->cfg.garbage_ms <= 0)
        tx->cfg.garbage_ms = 5000;
    if (tx->cfg.garbage_bytes <= 0)
        tx->cfg.garbage_bytes = 16384;
    if (tx->cfg.host_silence_ms <= 0)
        tx->cfg.host_silence_ms = 15000;
    tx->cur_y = -1;
    tx->st = PROTO_TX_WAIT;
    tx->fec_max = cfg->fec_max < 0 ? 0 : cfg->fec_max == 0 || cfg->fec_max >= PROTO_FEC_LEVELS
                                           ? PROTO_FEC_LEVELS - 1 : cfg->fec_max;
    tx->level = tx->fec_max;
    tx->mtu = tx_mtu_cap(tx);
    tx->rto = 1000;
    proto_deframer_init(&tx->df);
}

struct proto_tx *proto_tx_new(const struct proto_tx_cfg *cfg)
{
    struct proto_tx *tx = malloc(sizeof *tx);
    if (!tx)
        return NULL;
    tx->slots = malloc(TX_SLOTS * sizeof *tx->slots);
    if (!tx->slots) {
        free(tx);
        return NULL;
    }
    tx_init(tx, cfg);
    return tx;
}

void proto_tx_renew(struct proto_tx *tx, const struct proto_tx_cfg *cfg)
{
    tx_init(tx, cfg);
}

void proto_tx_free(struct proto_tx *tx)
{
    if (!tx)
        return;
    free(tx->slots);
    free(tx);
}

void proto_tx_touch(struct proto_tx *tx, int y)
{
    if (y >= 0 && y < PROTO_H)
        tx->dirty[y] = 1;
}

void proto_tx_touch_all(struct proto_tx *tx)
{
    memset(tx->dirty, 1, sizeof tx->dirty);
}

static void ev_push(struct proto_tx *tx, int type, uint32_t arg)
{
    if (tx->nev == TX_EVQ) { /* coalesce: the oldest events are history */
        memmove(tx->evq, tx->evq + 1, sizeof tx->evq[0] * (TX_EVQ - 1));
        tx->nev--;
    }
    tx->evq[tx->nev].type = (uint8_t)type;
    tx->evq[tx->nev].arg = arg;
    tx->nev++;
}

void proto_tx_frame_begin(struct proto_tx *tx, uint32_t frame)
{
    tx->frame = frame;
    tx->fstate = PROTO_STATE_FRAME;
    tx->final_bye = 0;
    if (tx->st == PROTO_TX_ACTIVE)
        ev_push(tx, PROTO_FRAME_BEGIN, frame);
}

void proto_tx_frame_end(struct proto_tx *tx, uint32_t frame)
{
    tx->frame = frame;
    if (tx->fstate < PROTO_STATE_ENDED)
        tx->fstate = PROTO_STATE_ENDED;
    if (tx->st == PROTO_TX_ACTIVE)
        ev_push(tx, PROTO_FRAME_END, frame);
}

void proto_tx_halt(struct proto_tx *tx, int code)
{
    tx->halt_code = code;
    tx->fstate = PROTO_STATE_HALTED;
    if (tx->st == PROTO_TX_ACTIVE)
        ev_push(tx, PROTO_HALT, (uint32_t)code);
}

/* Queue the frame state for a host that knows nothing (new session or
 * resync): every row, then where the frame stands. */
static void tx_replay(struct proto_tx *tx, int zero_shadow)
{
    tx->nev = 0;
    tx->cur_y = -1;
    if (zero_shadow)
        memset(tx->shadow, 0, sizeof tx->shadow);
    else
        memset(tx->force, 1, sizeof tx->force);
    proto_tx_touch_all(tx);
    if (tx->fstate >= PROTO_STATE_FRAME)
        ev_push(tx, PROTO_FRAME_BEGIN, tx->frame);
    if (tx->fstate >= PROTO_STATE_ENDED)
        ev_push(tx, PROTO_FRAME_END, tx->frame);
    if (tx->fstate >= PROTO_STATE_HALTED)
        ev_push(tx, PROTO_HALT, (uint32_t)tx->halt_code);
}

static void tx_session_clear(struct proto_tx *tx)
{
    for (int i = 0; i < TX_SLOTS; i++) {
        tx->slots[i].len = 0;
        tx->slots[i].acked = 0;
    }
    tx->una = tx->next = 0;
    tx->wlen = tx->wpos = 0;
    tx->final_bye = 0;
    memset(tx->force, 0, sizeof tx->force);
}

void proto_tx_reset(struct proto_tx *tx, uint64_t now_ms)
{
    tx_session_clear(tx);
    tx->st = PROTO_TX_WAIT;
    tx->nev = 0;
    tx->ever_good = 0;
    tx->bytes_since_good = 0;
    tx->first_byte = 0;
    tx->last_good = now_ms;
    tx->level = tx->fec_max;   /* a new line, perhaps: robust until told */
    tx->peer_hint = 0;
    tx->mtu = tx_mtu_cap(tx);
    proto_deframer_init(&tx->df);
}

static int tx_inflight(const struct proto_tx *tx)
{
    return (uint16_t)(tx->next - tx->una);
}

/* Store a built sequenced packet in its slot. */
static struct tx_slot *tx_store(struct proto_tx *tx, const struct proto_msg *m)
{
    struct tx_slot *s = &tx->slots[tx->next % TX_SLOTS];
    size_t len = proto_msg_build(m, s->pkt, sizeof s->pkt);
    if (!len)
        return NULL;
    s->len = (uint16_t)len;
    s->acked = 0;
    s->tries = 0;
    s->nak = 0;
    tx->next++;
    return s;
}

static void tx_start_session(struct proto_tx *tx, uint32_t nonce, uint8_t caps, int window, uint64_t now)
{
    tx_session_clear(tx);
    tx->st = PROTO_TX_ACTIVE;
    tx->nonce = nonce;
    tx->caps = caps;
    tx->window = window > 0 && window < tx->cfg.window ? window : tx->cfg.window;
    tx->level = tx->fec_max;   /* the most robust until the host's hint says */
    tx->peer_hint = 0;
    tx->mtu = tx_mtu_cap(tx);
    tx_follow_hint(tx);
    tx->srtt = 0;
    tx->rto = 1000;
    tx->last_good = now;
    struct proto_msg w;
    memset(&w, 0, sizeof w);
    w.type = PROTO_WELCOME;
    w.seq = 0;
    w.u.welcome.version = PROTO_VERSION;
    w.u.welcome.caps = caps & PROTO_CAP_DELTA;
    w.u.welcome.state = (uint8_t)tx->fstate;
    w.u.welcome.nonce = nonce;
    w.u.welcome.frame = tx->frame;
    w.u.welcome.width = PROTO_W;
    w.u.welcome.height = PROTO_H;
    tx_store(tx, &w);
    tx_replay(tx, 1);
}

static void tx_rtt_sample(struct proto_tx *tx, int r)
{
    if (r < 1)
        r = 1;
    if (!tx->srtt) {
        tx->srtt = r;
        tx->rttvar = r / 2;
    } else {
        int d = r - tx->srtt;
        tx->rttvar += ((d < 0 ? -d : d) - tx->rttvar) / 4;
        tx->srtt += d / 8;
    }
    tx->rto = tx->srtt + 4 * tx->rttvar + 20;
    if (tx->rto < TX_RTO_MIN)
        tx->rto = TX_RTO_MIN;
    if (tx->rto > TX_RTO_MAX)
        tx->rto = TX_RTO_MAX;
}

static void tx_acked(struct proto_tx *tx, struct tx_slot *s, uint64_t now)
{
    if (s->acked || !s->len)
        return;
    s->acked = 1;
    if (s->tries == 1)
        tx_rtt_sample(tx, (int)(now - s->sent_ms));
    int cap = tx_mtu_cap(tx);
    if (s->pkt[0] == PROTO_LINE && s->tries == 1 && tx->mtu < cap)
        tx->mtu = tx->mtu + 8 < cap ? tx->mtu + 8 : cap;
}

static void tx_handle(struct proto_tx *tx, const struct proto_msg *m, uint64_t now)
{
    switch (m->type) {
    case PROTO_HELLO:
        if (m->u.hello.version != PROTO_VERSION && m->u.hello.version < 1)
            return;
        if (tx->st == PROTO_TX_ACTIVE && m->u.hello.nonce == tx->nonce) {
            /* a repeat: the host has no WELCOME yet (it would not repeat
             * itself otherwise) -- resend it now, not after its timer */
            struct tx_slot *w = &tx->slots[0];
            if (tx->una == 0 && tx->next > 0 && !w->acked && w->tries)
                w->nak = 1;
            return;
        }
        tx_start_session(tx, m->u.hello.nonce, m->u.hello.caps, m->u.hello.window, now);
        return;
    default:
        break;
    }
    if (tx->st != PROTO_TX_ACTIVE)
        return;
    switch (m->type) {
    case PROTO_ACK: {
        uint16_t nx = m->u.ack.next;
        if ((uint16_t)(nx - tx->una) > (uint16_t)(tx->next - tx->una))
            return; /* stale or bogus */
        for (uint16_t s = tx->una; s != nx; s++)
            tx_acked(tx, &tx->slots[s % TX_SLOTS], now);
        for (int i = 0; i < 32; i++) {
            uint16_t s = (uint16_t)(nx + 1 + i);
            if ((uint16_t)(s - tx->una) >= (uint16_t)(tx->next - tx->una))
                break;
            if (m->u.ack.sack & (1u << i))
                tx_acked(tx, &tx->slots[s % TX_SLOTS], now);
        }
        /* a packet still missing while a later one (sent after it) has
         * arrived was lost: resend it without waiting for its timer */
        uint16_t hi = nx;
        for (int i = 31; i >= 0; i--)
            if (m->u.ack.sack & (1u << i)) {
                hi = (uint16_t)(nx + 1 + i);
                break;
            }
        uint64_t late = (uint64_t)(tx->srtt + 2 * tx->rttvar + 5);
        if (hi != nx && (uint16_t)(hi - tx->una) < (uint16_t)(tx->next - tx->una)) {
            uint64_t hi_sent = tx->slots[hi % TX_SLOTS].sent_ms;
            for (uint16_t s = tx->una; s != hi; s++) {
                struct tx_slot *sl = &tx->slots[s % TX_SLOTS];
                if (!sl->acked && sl->sent_ms + late <= now && sl->sent_ms <= hi_sent)
                    sl->nak = 1;
            }
        }
        while (tx->una != tx->next && tx->slots[tx->una % TX_SLOTS].acked)
            tx->una++;
        break;
    }
    case PROTO_NAK: {
        uint16_t s = m->u.nak.seq;
        tx->st_.naks++;
        if ((uint16_t)(s - tx->una) >= (uint16_t)(tx->next - tx->una))
            return;
        struct tx_slot *sl = &tx->slots[s % TX_SLOTS];
        /* retransmit soon, unless it was (re)sent less than an RTT ago */
        int guard = tx->srtt ? tx->srtt : 50;
        if (!sl->acked && now - sl->sent_ms >= (uint64_t)guard)
            sl->nak = 1;
        break;
    }
    case PROTO_BYE:
        if (m->u.bye.reason == PROTO_BYE_DONE && tx->fstate >= PROTO_STATE_ENDED)
            tx->final_bye = 1;
        tx->st = PROTO_TX_BYE;
        break;
    case PROTO_RESYNC:
        tx_replay(tx, 0);
        break;
    default:
        break; /* KEEPALIVE: being heard is all */
    }
}

/* Garbage from the host's side (proto_garbage): the connection's state
 * becomes PROTO_TX_GARBAGE with its message.  Returns 1 when it is so. */
static int tx_garbage(struct proto_tx *tx, uint64_t now)
{
    if (tx->st == PROTO_TX_GARBAGE)
        return 1;
    if (!proto_garbage(&tx->df, tx->ever_good, tx->st_.echoes, tx->first_byte,
                       tx->bytes_since_good, now, tx->cfg.garbage_bytes, tx->cfg.garbage_ms))
        return 0;
    tx->st = PROTO_TX_GARBAGE;
    snprintf(tx->err, sizeof tx->err,
             "garbage on the line: %llu bytes in %llu ms and not one valid packet%s",
             (unsigned long long)tx->bytes_since_good, (unsigned long long)(now - tx->first_byte),
             tx->st_.echoes ? " (only our own packets, sent back)" : "");
    return 1;
}

void proto_tx_feed(struct proto_tx *tx, const uint8_t *p, size_t n, uint64_t now)
{
    if (tx->st == PROTO_TX_GARBAGE)
        return;
    tx->st_.bytes_in += n;
    if (n && !tx->first_byte)
        tx->first_byte = now ? now : 1;
    while (n) {
        size_t k = proto_deframe_push(&tx->df, p, n);
        p += k;
        n -= k;
        tx->bytes_since_good += k;
        int r;
        while ((r = proto_deframe_next(&tx->df)) != 0) {
            if (r < 0) {
                tx->st_.pkts_bad++;
                continue;
            }
            struct proto_msg m;
            if (proto_msg_parse(tx->df.pkt, (size_t)r, &m) < 0) {
                tx->st_.pkts_bad++;
                continue;
            }
            if (PROTO_IS_TO_HOST(m.type)) { /* ours, come back */
                tx->st_.echoes++;
                continue;
            }
            tx->st_.pkts_in++;
            tx->ever_good = 1;
            tx->bytes_since_good = 0;
            tx->last_good = now;
            tx_follow_hint(tx);
            tx_handle(tx, &m, now);
        }
        /* decided as the bytes pass, not once a feed (proto_rx.c's
         * rx_garbage says why) */
        if (tx_garbage(tx, now))
            return;
    }
    tx_garbage(tx, now);
}

/* Next row with work: the half-sent one, else the first dirty row from the
 * cursor on.  Reads it and computes its changed span; -1 when none. */
static int tx_pick_row(struct proto_tx *tx)
{
    while (tx->cur_y < 0) {
        int y = -1;
        for (int k = 0; k < PROTO_H; k++) {
            int c = (tx->cursor + k) % PROTO_H;
            if (tx->dirty[c]) {
                y = c;
                break;
            }
        }
        if (y < 0)
            return -1;
        tx->dirty[y] = 0;
        tx->cursor = (y + 1) % PROTO_H;
        tx->cfg.read_line(tx->cfg.ctx, y, tx->cur);
        const uint8_t *sh = tx->shadow + (size_t)y * PROTO_LINE_BYTES;
        int a = 0, b = PROTO_W;
        if (!tx->force[y] && !memcmp(tx->cur, sh, PROTO_LINE_BYTES))
            continue; /* unchanged after all (a replay's black rows) */
        if (!tx->force[y]) {
            while (a < PROTO_W && !memcmp(tx->cur + 3 * a, sh + 3 * a, 3))
                a++;
            while (b > a && !memcmp(tx->cur + 3 * (b - 1), sh + 3 * (b - 1), 3))
                b--;
        }
        tx->force[y] = 0;
        if (a < b) {
            tx->cur_y = y;
            tx->cur_x = a;
            tx->cur_end = b;
        }
    }
    return tx->cur_y;
}

/* The code of a LINE of the pixels px[0..n) in room bytes, into code:
 * delta (when the peer takes it) where it carries more pixels than raw, or
 * as many in fewer bytes, else raw.  *used: the pixels it carries, *enc its
 * encoding; returns its bytes. */
static size_t tx_line_code(const struct proto_tx *tx, const uint8_t *px, int n, int room,
                           uint8_t *code, int *used, uint8_t *enc)
{
    int u = 0;
    size_t len = 0;
    if (tx->caps & PROTO_CAP_DELTA)
        len = proto_line_encode_part(px, n, code, (size_t)room, &u);
    int raw = room / 3 < n ? room / 3 : n;
    if (u < 1 || u < raw || (u == raw && len >= (size_t)raw * 3)) {
        *enc = PROTO_ENC_RAW;
        u = raw;
        memcpy(code, px, (size_t)raw * 3);
        len = (size_t)raw * 3;
    } else {
        *enc = PROTO_ENC_DELTA;
    }
    *used = u;
    return len;
}

/* Build the next LINE chunk of the current row into a slot. */
static int tx_build_line(struct proto_tx *tx)
{
    uint8_t code[PROTO_PKT_MAX];
    int y = tx->cur_y, x = tx->cur_x, n = tx->cur_end - x;
    int room = tx->mtu - 10;
    const uint8_t *px = tx->cur + 3 * x;
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = PROTO_LINE;
    m.seq = tx->next;
    m.u.line.y = (uint16_t)y;
    m.u.line.x0 = (uint16_t)x;
    int used;
    size_t len = tx_line_code(tx, px, n, room, code, &used, &m.u.line.enc);
    m.u.line.n = (uint16_t)used;
    m.u.line.len = (uint16_t)len;
    m.u.line.data = code;
    if (!tx_store(tx, &m))
        return -1;
    memcpy(tx->shadow + (size_t)y * PROTO_LINE_BYTES + 3 * x, px, (size_t)used * 3);
    tx->st_.line_raw += (uint64_t)used * 3;
    tx->st_.line_code += len + 10;
    tx->cur_x += used;
    if (tx->cur_x >= tx->cur_end)
        tx->cur_y = -1;
    return 0;
}

/* Build the next new sequenced packet, if there is one.  1 built, 0 none. */
static int tx_build_new(struct proto_tx *tx)
{
    if (tx->nev && tx->evq[0].type == PROTO_FRAME_BEGIN) {
        /* fall through to send it first */
    } else if (tx_pick_row(tx) >= 0) {
        return tx_build_line(tx) == 0;
    }
    if (!tx->nev)
        return 0;
    struct tx_ev e = tx->evq[0];
    memmove(tx->evq, tx->evq + 1, sizeof tx->evq[0] * (size_t)(tx->nev - 1));
    tx->nev--;
    struct proto_msg m;
    memset(&m, 0, sizeof m);
    m.type = e.type;
    m.seq = tx->next;
    if (e.type == PROTO_FRAME_BEGIN) {
        m.u.begin.frame = e.arg;
    } else if (e.type == PROTO_FRAME_END) {
        /* the checksum of the frame memory itself, not of what we sent:
         * a change we were never told about shows up as a mismatch */
        uint32_t f = PROTO_FCS32_INIT;
        for (int y = 0; y < PROTO_H; y++) {
            tx->cfg.read_line(tx->cfg.ctx, y, tx->cur);
            f = proto_fcs32(f, tx->cur, PROTO_LINE_BYTES);
        }
        m.u.end.frame = e.arg;
        m.u.end.crc = ~f;
    } else {
        m.u.halt.code = (uint8_t)e.arg;
    }
    return tx_store(tx, &m) != NULL;
}

static void tx_wire(struct proto_tx *tx, const uint8_t *pkt, size_t len, uint64_t now)
{
    tx->wlen = proto_frame_encode(pkt, len, tx->level, proto_deframe_hint(&tx->df), tx->wire,
                                  sizeof tx->wire);
    tx->st_.fec_blocks[tx->level]++;
    tx->wpos = 0;
    tx->last_sent = now;
}

static size_t tx_drain(struct proto_tx *tx, uint8_t *out, size_t cap)
{
    size_t k = tx->wlen - tx->wpos;
    if (k > cap)
        k = cap;
    memcpy(out, tx->wire + tx->wpos, k);
    tx->wpos += k;
    tx->st_.bytes_out += k;
    if (tx->wpos == tx->wlen)
        tx->wlen = tx->wpos = 0;
    return k;
}

/* A LINE too big for the line as it is now: keep its first pixels, in a
 * packet that fits, under the same sequence number, and send the whole row
 * again later (read afresh, so it cannot undo anything newer). */
static void tx_shrink(struct proto_tx *tx, struct tx_slot *sl)
{
    struct proto_msg m;
    uint8_t px[PROTO_LINE_BYTES], code[PROTO_PKT_MAX], old[PROTO_PKT_MAX];
    memcpy(old, sl->pkt, sl->len);
    if (proto_msg_parse(old, sl->len, &m) < 0)
        return;
    int n = m.u.line.n;
    if (m.u.line.enc == PROTO_ENC_RAW)
        memcpy(px, m.u.line.data, (size_t)n * 3);
    else if (proto_line_decode(m.u.line.data, m.u.line.len, px, n) < 0)
        return;
    int used;
    size_t len = tx_line_code(tx, px, n, tx->mtu - 10, code, &used, &m.u.line.enc);
    if (used < 1 || used >= n)
        return;
    m.u.line.n = (uint16_t)used;
    m.u.line.len = (uint16_t)len;
    m.u.line.data = code;
    size_t pl = proto_msg_build(&m, sl->pkt, sizeof sl->pkt);
    if (!pl) { /* cannot happen: it is smaller; keep the old one */
        memcpy(sl->pkt, old, sl->len);
        return;
    }
    sl->len = (uint16_t)pl;
    tx->dirty[m.u.line.y] = 1;
    tx->force[m.u.line.y] = 1;
    if (tx->cur_y == m.u.line.y)
        tx->cur_y = -1; /* it will be read again whole */
}

size_t proto_tx_poll(struct proto_tx *tx, uint64_t now, uint8_t *out, size_t cap)
{
    if (cap == 0)
        return 0;
    if (tx->wpos < tx->wlen)
        return tx_drain(tx, out, cap);
    if (tx->st != PROTO_TX_ACTIVE)
        return 0;
    /* the host fell silent with data outstanding */
    if (tx->una != tx->next && now - tx->last_good >= (uint64_t)tx->cfg.host_silence_ms) {
        tx->st = PROTO_TX_LOST;
        return 0;
    }
    /* 1. retransmit the oldest packet whose timer ran out */
    for (uint16_t s = tx->una; s != tx->next; s++) {
        struct tx_slot *sl = &tx->slots[s % TX_SLOTS];
        if (sl->acked)
            continue;
        if (sl->tries == 0) { /* stored but never sent (WELCOME) */
            sl->tries = 1;
            sl->sent_ms = now;
            tx->st_.pkts_out++;
            tx_wire(tx, sl->pkt, sl->len, now);
            return tx_drain(tx, out, cap);
        }
        int sh = sl->tries > 3 ? 2 : sl->tries - 1;
        uint64_t due = sl->sent_ms + ((uint64_t)tx->rto << (sh < 0 ? 0 : sh));
        if (now >= due || sl->nak) {
            if (!sl->nak)
                tx->st_.timeouts++;
            if (sl->pkt[0] == PROTO_LINE) { /* loss: smaller packets */
                tx->mtu = tx->mtu * 7 / 8;
                if (tx->mtu < TX_MTU_MIN)
                    tx->mtu = TX_MTU_MIN;
                if (sl->len > 2 * tx->mtu && sl->tries > 2)
                    tx_shrink(tx, sl);
            }
            sl->nak = 0;
            if (sl->tries < 255)
                sl->tries++;
            sl->sent_ms = now;
            tx->st_.retransmits++;
            tx_wire(tx, sl->pkt, sl->len, now);
            return tx_drain(tx, out, cap);
        }
    }
    /* 2. a new packet, window permitting */
    if (tx_inflight(tx) < tx->window && tx_build_new(tx)) {
        struct tx_slot *sl = &tx->slots[(uint16_t)(tx->next - 1) % TX_SLOTS];
        sl->tries = 1;
        sl->sent_ms = now;
        tx->st_.pkts_out++;
        tx_wire(tx, sl->pkt, sl->len, now);
        return tx_drain(tx, out, cap);
    }
    /* 3. nothing new may go: resend the oldest packet not acknowledged
     * well within a round trip (the line would idle anyway; on a lossy
     * line this keeps a lost head of the window from stalling it) */
    uint64_t late = (uint64_t)(tx->srtt + 2 * tx->rttvar + 5);
    for (uint16_t s = tx->una; s != tx->next; s++) {
        struct tx_slot *sl = &tx->slots[s % TX_SLOTS];
        if (sl->acked || now - sl->sent_ms < late)
            continue;
        if (sl->pkt[0] == PROTO_LINE) { /* most likely lost: smaller packets */
            tx->mtu = tx->mtu * 7 / 8;
            if (tx->mtu < TX_MTU_MIN)
                tx->mtu = TX_MTU_MIN;
        }
        if (sl->tries < 255)
            sl->tries++;
        sl->sent_ms = now;
        tx->st_.retransmits++;
        tx_wire(tx, sl->pkt, sl->len, now);
        return tx_drain(tx, out, cap);
    }
    /* 4. keepalive when idle */
    if (now - tx->last_sent >= TX_KEEPALIVE_MS) {
        uint8_t pkt[8];
        struct proto_msg m;
        memset(&m, 0, sizeof m);
        m.type = PROTO_KEEPALIVE;
        m.u.keepalive.time = (uint32_t)now;
        size_t len = proto_msg_build(&m, pkt, sizeof pkt);
        tx_wire(tx, pkt, len, now);
        return tx_drain(tx, out, cap);
    }
    return 0;
}

int proto_tx_state(const struct proto_tx *tx)
{
    return tx->st;
}

static int tx_all_sent(const struct proto_tx *tx)
{
    if (tx->cur_y >= 0 || tx->nev)
        return 0;
    for (int y = 0; y < PROTO_H; y++)
        if (tx->dirty[y])
            return 0;
    return 1;
}

int proto_tx_synced(const struct proto_tx *tx)
{
    return tx->st == PROTO_TX_ACTIVE && tx->una == tx->next && tx_all_sent(tx);
}

int proto_tx_final_bye(const struct proto_tx *tx)
{
    return tx->final_bye;
}

int proto_tx_wait_ms(const struct proto_tx *tx, uint64_t now)
{
    (void)now;
    if (tx->wpos < tx->wlen)
        return 0;
    if (tx->st != PROTO_TX_ACTIVE)
        return 100;
    if (tx_inflight(tx) < tx->window && !tx_all_sent(tx))
        return 0;
    return 10;
}

void proto_tx_stats(const struct proto_tx *tx, struct proto_stats *st)
{
    *st = tx->st_;
    st->rtt_ms = (uint32_t)tx->srtt;
    st->mtu = (uint32_t)tx->mtu;
    st->fec_level = (uint32_t)tx->level;
    st->fec_corrected = tx->df.corrected;
}

const char *proto_tx_error(const struct proto_tx *tx)
{
    switch (tx->st) {
    case PROTO_TX_GARBAGE: return tx->err[0] ? tx->err : "garbage on the line";
    case PROTO_TX_LOST: return "the host fell silent";
    default: return "";
    }
}
