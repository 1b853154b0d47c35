/*
 * proto_frame.c -- HDLC-like framing (RFC 1662 section 4, octet stuffing):
 * a packet on the wire is 0x7E, escaped(packet || FCS-32 LSB first), 0x7E.
 * Only 0x7E and 0x7D are escaped (0x7D, b ^ 0x20).  Back-to-back packets may
 * share a flag.  Invariants of the deframer: it never holds more than
 * PROTO_PKT_MAX + 4 bytes; any byte sequence resynchronises at the next flag;
 * a packet is returned only if its FCS residue is PROTO_FCS32_GOOD.
 */
#include <string.h>

#include "proto.h"

size_t proto_frame_encode(const uint8_t *p, size_t n, uint8_t *out, size_t cap)
{
    if (n == 0 || n > PROTO_PKT_MAX)
        return 0;
    uint32_t fcs = ~proto_fcs32(PROTO_FCS32_INIT, p, n);
    uint8_t tail[4] = { (uint8_t)fcs, (uint8_t)(fcs >> 8), (uint8_t)(fcs >> 16), (uint8_t)(fcs >> 24) };
    size_t o = 0;
    if (o >= cap)
        return 0;
    out[o++] = PROTO_FLAG;
    for (size_t i = 0; i < n + 4; i++) {
        uint8_t b = i < n ? p[i] : tail[i - n];
        if (b == PROTO_FLAG || b == PROTO_ESC) {
            if (o + 2 > cap)
                return 0;
            out[o++] = PROTO_ESC;
            out[o++] = b ^ 0x20;
        } else {
            if (o + 1 > cap)
                return 0;
            out[o++] = b;
        }
    }
    if (o >= cap)
        return 0;
    out[o++] = PROTO_FLAG;
    return o;
}

void proto_deframer_init(struct proto_deframer *d)
{
    memset(d, 0, sizeof *d);
}

int proto_deframe_byte(struct proto_deframer *d, uint8_t b)
{
    d->bytes++;
    if (b == PROTO_FLAG) {
        int aborted = d->esc, over = d->overflow;
        size_t len = d->len;
        d->len = 0;
        d->esc = 0;
        d->overflow = 0;
        if (len == 0 && !over && !aborted)
            return 0;
        if (aborted || over || len < 5 ||
            proto_fcs32(PROTO_FCS32_INIT, d->buf, len) != PROTO_FCS32_GOOD) {
            d->bad++;
            return -1;
        }
        d->good++;
        return (int)(len - 4);
    }
    if (d->overflow)
        return 0;
    if (b == PROTO_ESC && !d->esc) {
        d->esc = 1;
        return 0;
    }
    if (d->esc) {
        b ^= 0x20;
        d->esc = 0;
    }
    if (d->len >= sizeof d->buf) {
        d->overflow = 1;
        return 0;
    }
    d->buf[d->len++] = b;
    return 0;
}
