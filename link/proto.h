/*
 * proto.h -- the senko link protocol, version 2 (docs/protocol.md).
 * Pure code: no sockets, no threads, no clock.  Bytes go in through *_feed,
 * bytes come out through a callback (receiver) or *_poll (sender), and time
 * is passed in explicitly as now_ms (any monotonic millisecond count), so
 * tests are deterministic.
 *
 *   host:     rx = proto_rx_new(&cfg);            cfg.out writes to the xport,
 *             proto_rx_start(rx, now);            cfg.ev gets the events
 *             loop: n = xp_read(x, buf, ..., proto_rx_wait_ms(rx, now));
 *                   if (n > 0) proto_rx_feed(rx, buf, n, now); else proto_rx_tick(rx, now);
 *                   events: PROTO_EV_LINE (y, x0, n updated in proto_rx_fb(rx)),
 *                   PROTO_EV_FRAME_END (ok = checksum verified), PROTO_EV_HALT,
 *                   PROTO_EV_ERROR (exit 4), PROTO_EV_TIMEOUT (machine silent)
 *             done: proto_rx_bye(rx, now); xp_close(x); proto_rx_free(rx);
 *
 *   machine:  tx = proto_tx_new(&cfg);            cfg.read_line reads frame memory
 *             proto_tx_touch(tx, y) / _frame_begin / _frame_end / _halt
 *             loop: proto_tx_feed(tx, in, n, now); n = proto_tx_poll(tx, now, out, cap);
 *             host gone: proto_tx_reset(tx);  done when proto_tx_done(tx)
 *
 * Layers, bottom up: CRC (FCS-32/FCS-16, RFC 1662), blocks with forward
 * error correction (Reed-Solomon, libfec) and adaptive level, messages,
 * line compression, ARQ.
 */
#ifndef SENKO_PROTO_H
#define SENKO_PROTO_H

#include <stddef.h>
#include <stdint.h>

#define PROTO_VERSION 2
#define PROTO_W 512
#define PROTO_H 512
#define PROTO_LINE_BYTES (PROTO_W * 3)              /* R,G,B per pixel */
#define PROTO_FRAME_BYTES (PROTO_LINE_BYTES * PROTO_H) /* 786432 */

/* ---- CRC (proto_crc.c) ----------------------------------------------------
 * FCS-32 and FCS-16 exactly as RFC 1662 (reflected; init all ones; the
 * transmitted FCS is the complement, least significant byte first; running
 * the FCS over data + transmitted FCS leaves the GOOD residue). */
#define PROTO_FCS32_INIT 0xFFFFFFFFu
#define PROTO_FCS32_GOOD 0xDEBB20E3u
#define PROTO_FCS16_INIT 0xFFFFu
#define PROTO_FCS16_GOOD 0xF0B8u
uint32_t proto_fcs32(uint32_t fcs, const void *p, size_t n);
uint16_t proto_fcs16(uint16_t fcs, const void *p, size_t n);
/* The standard CRC-32 (= ~proto_fcs32(INIT, p, n)); "123456789" -> 0xCBF43926.
 * The frame checksum is proto_crc32 of the 786432 bytes, rows top to bottom,
 * pixels left to right, R G B. */
uint32_t proto_crc32(const void *p, size_t n);

/* ---- framing (proto_frame.c) ----------------------------------------------
 * Version 2: every packet travels in one block (docs/protocol.md section 2)
 *
 *     SYNC 0x1A 0xCF | HEADER: 2 bytes + 6 RS parity | DATA
 *
 * HEADER bits 0-10: L, the DATA length = packet + FCS-32 (5..1604); bits
 * 11-12: the FEC level F of DATA; bits 13-15: the sender's hint Q for the
 * other direction (0 none yet, 1..4: "send to me at level Q-1").  DATA is
 * packet || FCS-32, at F = 0 as is, else cut into pieces of at most
 * 223 (F 1), 96 (F 2) or 48 (F 3) bytes, each followed by the 32 parity
 * bytes of the CCSDS Reed-Solomon (255,223) code shortened to it.  No byte
 * stuffing: bit errors stay where they hit, and the FEC repairs them; a
 * receiver finds blocks by their sync and header (any 16 bits within 3 of
 * the sync, a header that decodes), so it is back in step after a dropped
 * byte or any garbage. */
#define PROTO_PKT_MAX 1600                           /* packet, FCS excluded */
#define PROTO_SYNC0 0x1A
#define PROTO_SYNC1 0xCF
#define PROTO_BLOCK_HDR 10                           /* sync + header */
#define PROTO_FEC_LEVELS 4                           /* F = 0..3 */
#define PROTO_FEC_PARITY 32                          /* RS parity bytes per piece */
#define PROTO_FEC_PIECE(f) ((f) == 1 ? 223 : (f) == 2 ? 96 : 48) /* F >= 1 */
/* worst-case wire size of a packet of n bytes (level 3) */
#define PROTO_WIRE_MAX(n) (PROTO_BLOCK_HDR + (size_t)(n) + 4 + \
                           PROTO_FEC_PARITY * (((size_t)(n) + 4 + 47) / 48))

/* Frame packet p[0..n) onto out (cap bytes) at FEC level `level` (0..3),
 * with hint `hint` (0..4) in its header.  Returns the wire length, or 0 if
 * it does not fit or n is 0 or above PROTO_PKT_MAX. */
size_t proto_frame_encode(const uint8_t *p, size_t n, int level, int hint, uint8_t *out, size_t cap);
/* Wire bytes of a packet of n bytes at that level. */
size_t proto_frame_size(size_t n, int level);

/* SENKO_LINK_FEC, the measurement knob of both programs: NULL or "" the
 * default (0), "off" no FEC (-1), "1".."3" the highest level; -2 if s is
 * none of these. */
int proto_fec_env(const char *s);

#define PROTO_DF_BUF 6144    /* >= the largest block, PROTO_WIRE_MAX(PROTO_PKT_MAX) */

struct proto_deframer {
    uint8_t buf[PROTO_DF_BUF];        /* bytes not yet consumed */
    size_t len, pos;                  /* buf[pos..len) is waiting */
    uint8_t pkt[PROTO_PKT_MAX + 4];   /* the last good packet (FCS included) */
    int hint;                         /* the peer's last hint Q (0: none yet) */
    uint64_t good, bad, bytes;        /* blocks passed / whose data failed, bytes fed */
    uint64_t corrected;               /* symbols the FEC repaired */
    uint32_t q_err, q_sym;            /* quality: recent symbol errors (x256) / symbols */
};
void proto_deframer_init(struct proto_deframer *d);
/* Give the deframer bytes: it takes as many as it has room for and returns
 * that count (then call proto_deframe_next until it returns 0, and push the
 * rest). */
size_t proto_deframe_push(struct proto_deframer *d, const uint8_t *p, size_t n);
/* The next packet from what was pushed: its length (packet in d->pkt, FCS
 * stripped), -1 for a block whose header was good but whose data could not
 * be repaired, 0 when more bytes are needed. */
int proto_deframe_next(struct proto_deframer *d);
/* The hint Q this receiver's quality estimate gives the peer: 0 (no data
 * yet), else 1 + the lowest FEC level that should carry blocks through. */
int proto_deframe_hint(const struct proto_deframer *d);
/* The garbage rule of both ends (proto_rx_feed, proto_tx_feed): bytes
 * came (first_byte != 0) but never a packet of the peer's (ever_good 0),
 * nothing that even looks like our protocol -- blocks whose header decoded
 * but whose data the line broke (d's good and bad counts) are a peer on a
 * bad line, not garbage, unless only our own packets came back (echoes) --
 * for max_bytes bytes (since_good) or max_ms milliseconds. */
int proto_garbage(const struct proto_deframer *d, int ever_good, uint64_t echoes,
                  uint64_t first_byte, uint64_t since_good, uint64_t now, int max_bytes,
                  int max_ms);

/* ---- messages (proto_msg.c) -----------------------------------------------
 * Multi-byte fields little-endian.  Bit 7 of the type is the direction (1:
 * machine to host), so a receiver can refuse its own packets sent back to
 * it.  Sequenced types (machine -> host, bit 6 clear) carry a 16-bit
 * sequence number after the type byte and are delivered in order, exactly
 * once, by the ARQ; the others are single packets. */
enum proto_type {
    /* machine -> host (bit 7 set), sequenced (bit 6 clear) */
    PROTO_WELCOME = 0x81,     /* version, caps, nonce, width, height, frame, state */
    PROTO_FRAME_BEGIN = 0x82, /* frame */
    PROTO_LINE = 0x83,        /* y, x0, n, enc, data: pixels x0..x0+n-1 of row y */
    PROTO_FRAME_END = 0x84,   /* frame, crc (proto_crc32 of the whole frame) */
    PROTO_HALT = 0x85,        /* code: the machine halted; no more changes */
    PROTO_KEEPALIVE = 0xC3,   /* machine -> host, unsequenced: time (ms, informative) */
    /* host -> machine (bit 7 clear), unsequenced */
    PROTO_HELLO = 0x40,       /* magic "SNK", version, caps, nonce, window */
    PROTO_ACK = 0x41,         /* next expected seq, sack bitmap */
    PROTO_NAK = 0x42,         /* seq missing / packet damaged */
    PROTO_HOST_KEEPALIVE = 0x43, /* time (ms, informative) */
    PROTO_BYE = 0x44,         /* reason; the host leaves */
    PROTO_RESYNC = 0x45       /* please resend everything */
};
/* Every packet says which way it goes: bit 7 of its type. */
#define PROTO_TO_HOST 0x80
#define PROTO_IS_TO_HOST(type) (((type) & 0x80) != 0)
#define PROTO_IS_SEQUENCED(type) (((type) & 0xC0) == 0x80)

#define PROTO_ENC_RAW 0      /* n*3 bytes R G B */
#define PROTO_ENC_DELTA 1    /* proto_line_encode */

#define PROTO_CAP_DELTA 0x01 /* understands PROTO_ENC_DELTA */

#define PROTO_STATE_IDLE 0   /* WELCOME.state: no frame begun yet */
#define PROTO_STATE_FRAME 1  /* a frame is being drawn */
#define PROTO_STATE_ENDED 2  /* the last frame ended */
#define PROTO_STATE_HALTED 3 /* ...and the machine halted */

#define PROTO_BYE_DONE 0     /* host holds what it wanted */
#define PROTO_BYE_QUIT 1     /* host interrupted */

struct proto_msg {
    uint8_t type;
    uint16_t seq;
    union {
        struct { uint8_t version, caps, window; uint32_t nonce; } hello;
        struct { uint8_t version, caps, state; uint32_t nonce, frame; uint16_t width, height; } welcome;
        struct { uint32_t frame; } begin;
        struct { uint16_t y, x0, n; uint8_t enc; uint16_t len; const uint8_t *data; } line;
        struct { uint32_t frame, crc; } end;
        struct { uint8_t code; } halt;
        struct { uint16_t next; uint32_t sack; } ack; /* sack bit i: next+1+i received */
        struct { uint16_t seq; } nak;
        struct { uint32_t time; } keepalive;
        struct { uint8_t reason; } bye;
    } u;
};
/* Parse a packet (FCS stripped).  0 ok, -1 malformed (unknown type, wrong
 * length, field out of range).  line.data points into p. */
int proto_msg_parse(const uint8_t *p, size_t n, struct proto_msg *m);
/* Build a packet.  Returns its length, 0 if it does not fit in cap. */
size_t proto_msg_build(const struct proto_msg *m, uint8_t *out, size_t cap);
const char *proto_type_name(int type);

/* ---- line compression (proto_line.c) -----------------------------------
 * Per-pixel delta (mod 256, per channel, from the pixel to the left; the
 * first pixel of a run from 0,0,0) coded in one of four ops:
 *   00nnnnnn           RUN: the previous pixel n+1 more times (1..64)
 *   01rrggbb           DIFF: dr, dg, db each -2..1 (stored +2)
 *   10gggggg rrrrbbbb  LUMA: dg -32..31 (+32); dr-dg, db-dg -8..7 (+8)
 *   11111110 R G B     RGB: literal pixel
 * (other 11xxxxxx bytes are invalid). */
/* Encode n pixels (rgb, 3n bytes) into out.  Returns the code length, or 0
 * if it would exceed cap. */
size_t proto_line_encode(const uint8_t *rgb, int n, uint8_t *out, size_t cap);
/* Encode as many whole pixels of rgb[0..n) as fit in cap; *used = pixels
 * taken.  Returns the code length. */
size_t proto_line_encode_part(const uint8_t *rgb, int n, uint8_t *out, size_t cap, int *used);
/* Decode exactly n pixels from in[0..len) (all of it) into rgb.  0, or -1
 * if the code is malformed, short or long.  Never writes beyond 3n bytes. */
int proto_line_decode(const uint8_t *in, size_t len, uint8_t *rgb, int n);

/* ---- statistics ------------------------------------------------------- */
struct proto_stats {
    uint64_t bytes_in, bytes_out;        /* wire bytes */
    uint64_t pkts_in, pkts_bad;          /* packets good / failed FCS (or malformed) */
    uint64_t pkts_out, retransmits;      /* sequenced packets sent / re-sent */
    uint64_t naks, timeouts;             /* NAKs received or sent, RTO expiries */
    uint64_t line_raw, line_code;        /* pixel bytes carried raw vs. on the wire in LINEs */
    uint64_t frames;                     /* frame ends (rx: verified) */
    uint32_t rtt_ms, mtu;                /* sender: smoothed RTT, current LINE payload limit */
    uint64_t fec_corrected;              /* symbols the FEC repaired (received) */
    uint64_t echoes;                     /* good packets of our own direction (ignored) */
    uint32_t fec_level;                  /* the level it sends at now */
    uint32_t fec_blocks[PROTO_FEC_LEVELS]; /* blocks sent at each level */
};

/* ---- the host's receiver (proto_rx.c) ------------------------------------ */
enum proto_ev_type {
    PROTO_EV_ATTACHED = 1,  /* WELCOME received: frame, state; the mirror was
                               cleared and a full resync follows */
    PROTO_EV_FRAME_BEGIN,   /* frame */
    PROTO_EV_LINE,          /* y, x0, n: pixels updated in proto_rx_fb() */
    PROTO_EV_FRAME_END,     /* frame, crc, ok: 1 = mirror matches crc (else a
                               resync was requested automatically) */
    PROTO_EV_HALT,          /* code: the machine halted; after a verified
                               FRAME_END the mirror is final */
    PROTO_EV_ERROR,         /* code PROTO_E_*, msg: the link failed (exit 4) */
    PROTO_EV_TIMEOUT        /* nothing valid heard for silence_ms (msg) */
};
#define PROTO_E_GARBAGE 1   /* bytes keep coming but no valid packet */
#define PROTO_E_VERSION 2   /* the machine speaks another version */
#define PROTO_E_MALFORMED 3 /* a packet with a good FCS but bad contents */
#define PROTO_E_ECHO 4      /* no valid packet, but our own came back: an echo */

struct proto_event {
    int type;
    uint32_t frame, crc;
    int y, x0, n;
    int ok, code, state;
    const char *msg;
};

typedef void (*proto_out_fn)(void *ctx, const uint8_t *bytes, size_t n);
typedef void (*proto_ev_fn)(void *ctx, const struct proto_event *ev);

struct proto_rx_cfg {
    proto_out_fn out;      /* bytes to send to the machine (required) */
    proto_ev_fn ev;        /* events (required) */
    void *ctx;
    uint32_t nonce;        /* session nonce for HELLO (0: derived from time) */
    int silence_ms;        /* PROTO_EV_TIMEOUT after this (0: 20000) */
    int garbage_ms;        /* PROTO_E_GARBAGE: bytes but no valid packet for
                              this long (0: 5000) ... */
    int garbage_bytes;     /* ... or this many bytes (0: 16384) */
    int fec_max;           /* highest FEC level it sends at, 1..3 (0: 3);
                              -1: none (FEC off, for measurements) */
};

struct proto_rx;
struct proto_rx *proto_rx_new(const struct proto_rx_cfg *cfg);
void proto_rx_free(struct proto_rx *rx);
/* Make rx exactly as proto_rx_new(cfg) made it, in the memory it has (for
 * fuzzers and tests that need a fresh receiver per input, cheaply). */
void proto_rx_renew(struct proto_rx *rx, const struct proto_rx_cfg *cfg);
/* Say HELLO (repeated every 500 ms until WELCOME). */
void proto_rx_start(struct proto_rx *rx, uint64_t now_ms);
void proto_rx_feed(struct proto_rx *rx, const uint8_t *p, size_t n, uint64_t now_ms);
/* Run timers (HELLO repeat, delayed ACK, keepalive, silence). */
void proto_rx_tick(struct proto_rx *rx, uint64_t now_ms);
/* Milliseconds until proto_rx_tick has something to do (0..1000). */
int proto_rx_wait_ms(const struct proto_rx *rx, uint64_t now_ms);
/* Send BYE (reason PROTO_BYE_*) three times over; call before closing. */
void proto_rx_bye(struct proto_rx *rx, int reason, uint64_t now_ms);
/* The mirror of the frame memory, PROTO_FRAME_BYTES, row-major RGB. */
const uint8_t *proto_rx_fb(const struct proto_rx *rx);
void proto_rx_stats(const struct proto_rx *rx, struct proto_stats *st);

/* ---- the machine's sender (proto_tx.c) ------------------------------------ */
/* Copy row y of the frame memory (PROTO_LINE_BYTES) into rgb.  Called from
 * proto_tx_poll only. */
typedef void (*proto_line_fn)(void *ctx, int y, uint8_t *rgb);

struct proto_tx_cfg {
    proto_line_fn read_line;
    void *ctx;
    int window;            /* packets in flight, 1..64 (0: 32) */
    int mtu;               /* largest LINE packet, 64..PROTO_PKT_MAX (0: 1024);
                              shrinks on loss, regrows on success */
    int garbage_ms;        /* as in proto_rx_cfg (0: 5000, 0: 16384) */
    int garbage_bytes;
    int host_silence_ms;   /* data unacknowledged and nothing valid heard for
                              this long: the host is gone (0: 15000) */
    int fec_max;           /* as in proto_rx_cfg */
};

enum proto_tx_state {
    PROTO_TX_WAIT = 0,     /* no host: waiting for HELLO */
    PROTO_TX_ACTIVE,       /* a session is running */
    PROTO_TX_BYE,          /* the host said BYE (session over) */
    PROTO_TX_GARBAGE,      /* no valid packet within the garbage limits */
    PROTO_TX_LOST          /* the host fell silent with data outstanding */
};

struct proto_tx;
struct proto_tx *proto_tx_new(const struct proto_tx_cfg *cfg);
void proto_tx_free(struct proto_tx *tx);
/* As proto_tx_new(cfg) made it, in the memory it has (see proto_rx_renew). */
void proto_tx_renew(struct proto_tx *tx, const struct proto_tx_cfg *cfg);
/* Row y of the frame memory may have changed. */
void proto_tx_touch(struct proto_tx *tx, int y);
void proto_tx_touch_all(struct proto_tx *tx);
/* Frame events, in machine order.  FRAME_END is sent once every touched
 * row has been sent; its crc is that of the frame memory (read_line of
 * every row) at that moment.  HALT after it. */
void proto_tx_frame_begin(struct proto_tx *tx, uint32_t frame);
void proto_tx_frame_end(struct proto_tx *tx, uint32_t frame);
void proto_tx_halt(struct proto_tx *tx, int code);
/* Bytes from the host. */
void proto_tx_feed(struct proto_tx *tx, const uint8_t *p, size_t n, uint64_t now_ms);
/* Up to cap bytes to send now (new, retransmitted, keepalive).  Returns 0
 * when there is nothing to send yet. */
size_t proto_tx_poll(struct proto_tx *tx, uint64_t now_ms, uint8_t *out, size_t cap);
/* The byte stream to the host broke (EOF, new connection): forget the
 * session, wait for HELLO.  The frame state is kept for the next host. */
void proto_tx_reset(struct proto_tx *tx, uint64_t now_ms);
int proto_tx_state(const struct proto_tx *tx);
/* 1 when the host holds everything: all touched rows sent and acknowledged,
 * and FRAME_END and HALT (if given) acknowledged. */
int proto_tx_synced(const struct proto_tx *tx);
/* 1 when the host said BYE (done) while the frame state was ENDED or
 * HALTED: it holds the final frame. */
int proto_tx_final_bye(const struct proto_tx *tx);
/* Milliseconds until proto_tx_poll may have something new (0..100). */
int proto_tx_wait_ms(const struct proto_tx *tx, uint64_t now_ms);
void proto_tx_stats(const struct proto_tx *tx, struct proto_stats *st);
const char *proto_tx_error(const struct proto_tx *tx);

#endif
