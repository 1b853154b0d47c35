/*
 * proto_frame.c -- blocks, version 2 (docs/protocol.md section 2): one packet
 * per block, SYNC (0x1A 0xCF), a Reed-Solomon protected header, the packet
 * and its FCS-32 as DATA, at FEC level 0 (none) to 3 (32 parity bytes every
 * 48).  The codes are Phil Karn's (libfec): the header is an RS(8,2) code
 * over GF(2^8) (field x^8+x^4+x^3+x^2+1, generator roots alpha^0..alpha^5),
 * correcting 3 byte errors; DATA pieces use the CCSDS (255,223) code,
 * shortened, correcting 16 in each piece.
 *
 * Invariants of the deframer:
 *  - buf[pos..len) holds the bytes not yet consumed, len <= PROTO_DF_BUF,
 *    and a block is never longer than PROTO_DF_BUF, so a block that starts
 *    at pos always fits once enough bytes are pushed;
 *  - a packet is returned only if its header decoded, every DATA piece
 *    decoded (or the FCS held without decoding), and the FCS-32 residue of
 *    the repaired DATA is PROTO_FCS32_GOOD;
 *  - after a block that failed, or any byte that does not start a block,
 *    the search goes on at the next byte: nothing is skipped on the word of
 *    a damaged header, so a dropped byte costs one block, not the stream.
 * The quality estimate (q_err / q_sym) counts the symbol errors the codes
 * repaired, and for a piece that could not be repaired one more than they
 * can, over the symbols seen, halved whenever more than 8192 are counted.
 */
#include <fec.h>
#include <pthread.h>
#include <string.h>

#include "proto.h"

#define FR_HDR_ROOTS 6
#define FR_HDR_BYTES 8              /* 2 information bytes + 6 parity */
#define FR_SYNC_SLACK 3             /* bits of the 16-bit sync that may be wrong */
#define FR_Q_WINDOW 8192            /* symbols the quality estimate remembers */
#define FR_Q_MIN 64                 /* symbols before it says anything */
#define FR_Q_CLEAN 2048             /* symbols before it may say "no FEC" */

static void *fr_hdr_code;
static pthread_once_t fr_hdr_once = PTHREAD_ONCE_INIT;

static void fr_hdr_init(void)
{
    fr_hdr_code = init_rs_char(8, 0x11d, 0, 1, FR_HDR_ROOTS, 255 - FR_HDR_BYTES);
}

static void *fr_hdr(void)
{
    pthread_once(&fr_hdr_once, fr_hdr_init);
    return fr_hdr_code;
}

/* DATA of L bytes at level f: pieces and the wire bytes they take. */
static size_t fr_pieces(size_t L, int f)
{
    size_t k = PROTO_FEC_PIECE(f);
    return (L + k - 1) / k;
}

static size_t fr_data_wire(size_t L, int f)
{
    return f == 0 ? L : L + PROTO_FEC_PARITY * fr_pieces(L, f);
}

size_t proto_frame_size(size_t n, int level)
{
    if (level < 0 || level >= PROTO_FEC_LEVELS)
        level = PROTO_FEC_LEVELS - 1;
    return PROTO_BLOCK_HDR + fr_data_wire(n + 4, level);
}

size_t proto_frame_encode(const uint8_t *p, size_t n, int level, int hint, uint8_t *out, size_t cap)
{
    void *hc = fr_hdr();
    if (n == 0 || n > PROTO_PKT_MAX || level < 0 || level >= PROTO_FEC_LEVELS || hint < 0 ||
        hint > PROTO_FEC_LEVELS || !hc)
        return 0;
    size_t L = n + 4, w = proto_frame_size(n, level);
    if (w > cap)
        return 0;
    uint32_t fcs = ~proto_fcs32(PROTO_FCS32_INIT, p, n);
    uint8_t d[PROTO_PKT_MAX + 4];
    memcpy(d, p, n);
    d[n] = (uint8_t)fcs;
    d[n + 1] = (uint8_t)(fcs >> 8);
    d[n + 2] = (uint8_t)(fcs >> 16);
    d[n + 3] = (uint8_t)(fcs >> 24);
    unsigned h = (unsigned)L | (unsigned)level << 11 | (unsigned)hint << 13;
    out[0] = PROTO_SYNC0;
    out[1] = PROTO_SYNC1;
    out[2] = (uint8_t)h;
    out[3] = (uint8_t)(h >> 8);
    encode_rs_char(hc, out + 2, out + 4);
    uint8_t *o = out + PROTO_BLOCK_HDR;
    if (level == 0) {
        memcpy(o, d, L);
        return w;
    }
    size_t c = fr_pieces(L, level), base = L / c, extra = L % c, at = 0;
    for (size_t i = 0; i < c; i++) {
        size_t k = base + (i < extra);
        memcpy(o, d + at, k);
        encode_rs_8(o, o + k, (int)(223 - k));
        o += k + PROTO_FEC_PARITY;
        at += k;
    }
    return w;
}

int proto_fec_env(const char *s)
{
    if (!s || !*s)
        return 0;
    if (!strcmp(s, "off"))
        return -1;
    if (s[0] >= '1' && s[0] <= '3' && !s[1])
        return s[0] - '0';
    return -2;
}

void proto_deframer_init(struct proto_deframer *d)
{
    memset(d, 0, sizeof *d);
}

size_t proto_deframe_push(struct proto_deframer *d, const uint8_t *p, size_t n)
{
    if (d->pos) {
        memmove(d->buf, d->buf + d->pos, d->len - d->pos);
        d->len -= d->pos;
        d->pos = 0;
    }
    size_t k = sizeof d->buf - d->len;
    if (k > n)
        k = n;
    memcpy(d->buf + d->len, p, k);
    d->len += k;
    d->bytes += k;
    return k;
}

static void fr_quality(struct proto_deframer *d, unsigned errors, size_t symbols)
{
    d->q_err += errors * 256u;
    d->q_sym += (uint32_t)symbols;
    while (d->q_sym > FR_Q_WINDOW) {
        d->q_err /= 2;
        d->q_sym /= 2;
    }
}

int proto_garbage(const struct proto_deframer *d, int ever_good, uint64_t echoes,
                  uint64_t first_byte, uint64_t since_good, uint64_t now, int max_bytes,
                  int max_ms)
{
    return !ever_good && first_byte && (echoes || !(d->good + d->bad)) &&
           (since_good >= (uint64_t)max_bytes || now - first_byte >= (uint64_t)max_ms);
}

int proto_deframe_hint(const struct proto_deframer *d)
{
    if (d->q_sym < FR_Q_MIN)
        return 0;
    /* p = q_err / (256 q_sym): the byte error rate seen lately.  Level 1's
     * 255-byte pieces carry 16 errors, enough below p = 2 %; level 2's
     * 128-byte ones below 4.5 %; level 3's 80-byte ones to about 9 %. */
    uint64_t e = d->q_err, s = (uint64_t)d->q_sym * 256u;
    if (e * FR_Q_WINDOW < s && d->q_sym >= FR_Q_CLEAN)
        return 1;
    if (e * 50 < s)
        return 2;
    if (e * 1000 < s * 45)
        return 3;
    return 4;
}

/* Repair and join the DATA of a block at b (L bytes at level f) into
 * d->pkt.  1 when its FCS holds. */
static int fr_data(struct proto_deframer *d, const uint8_t *b, size_t L, int f)
{
    if (f == 0) {
        memcpy(d->pkt, b, L);
        int ok = proto_fcs32(PROTO_FCS32_INIT, d->pkt, L) == PROTO_FCS32_GOOD;
        fr_quality(d, ok ? 0 : 1, L);
        return ok;
    }
    size_t c = fr_pieces(L, f), base = L / c, extra = L % c, at = 0;
    const uint8_t *q = b;
    for (size_t i = 0; i < c; i++) {  /* first as received: most blocks are whole */
        size_t k = base + (i < extra);
        memcpy(d->pkt + at, q, k);
        q += k + PROTO_FEC_PARITY;
        at += k;
    }
    if (proto_fcs32(PROTO_FCS32_INIT, d->pkt, L) == PROTO_FCS32_GOOD) {
        fr_quality(d, 0, L);
        return 1;
    }
    q = b;
    at = 0;
    int ok = 1;
    for (size_t i = 0; i < c; i++) {
        size_t k = base + (i < extra);
        uint8_t cw[255];
        memcpy(cw, q, k + PROTO_FEC_PARITY);
        int r = decode_rs_8(cw, NULL, 0, (int)(223 - k));
        if (r < 0) {
            fr_quality(d, PROTO_FEC_PARITY / 2 + 1, k + PROTO_FEC_PARITY);
            ok = 0;
        } else {
            fr_quality(d, (unsigned)r, k + PROTO_FEC_PARITY);
            d->corrected += (uint64_t)r;
            memcpy(d->pkt + at, cw, k);
        }
        q += k + PROTO_FEC_PARITY;
        at += k;
    }
    return ok && proto_fcs32(PROTO_FCS32_INIT, d->pkt, L) == PROTO_FCS32_GOOD;
}

int proto_deframe_next(struct proto_deframer *d)
{
    void *hc = fr_hdr();
    if (!hc)
        return 0;
    for (;;) {
        size_t avail = d->len - d->pos;
        if (avail < PROTO_BLOCK_HDR)
            return 0;
        const uint8_t *b = d->buf + d->pos;
        if (__builtin_popcount((unsigned)(b[0] ^ PROTO_SYNC0) << 8 | (b[1] ^ PROTO_SYNC1)) >
            FR_SYNC_SLACK) {
            d->pos++;
            continue;
        }
        uint8_t h[FR_HDR_BYTES];
        memcpy(h, b + 2, sizeof h);
        int r = decode_rs_char(hc, h, NULL, 0);
        unsigned w = (unsigned)h[0] | (unsigned)h[1] << 8;
        size_t L = w & 0x7FF;
        int f = (int)(w >> 11 & 3), hint = (int)(w >> 13);
        if (r < 0 || L < 5 || L > PROTO_PKT_MAX + 4 || hint > PROTO_FEC_LEVELS) {
            d->pos++;
            continue;
        }
        size_t need = PROTO_BLOCK_HDR + fr_data_wire(L, f);
        if (avail < need)
            return 0; /* wait for the rest of the block */
        d->hint = hint; /* the header passed its code: the peer said so */
        fr_quality(d, (unsigned)r, FR_HDR_BYTES);
        d->corrected += (uint64_t)r;
        if (fr_data(d, b + PROTO_BLOCK_HDR, L, f)) {
            d->pos += need;
            d->good++;
            return (int)(L - 4);
        }
        d->pos++;
        d->bad++;
        return -1;
    }
}
