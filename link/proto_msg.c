/*
 * proto_msg.c -- packets <-> struct proto_msg (docs/protocol.md, "Messages").
 * Little-endian fields.  A packet shorter than its type's fixed part, or with
 * a field out of range, is malformed; bytes beyond the fixed part of a
 * fixed-size message are ignored (room for later versions).  LINE's code runs
 * to the end of the packet.  Bit 7 of the type byte is the direction (1:
 * machine to host), bit 6 clear on a machine packet: sequenced.
 */
#include <string.h>

#include "proto.h"

static uint16_t rd16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint8_t *wr16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); return p + 2; }
static uint8_t *wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
    return p + 4;
}

/* Fixed length (type byte, seq and fields) of each type; 0: unknown. */
static size_t msg_fixed(int type)
{
    switch (type) {
    case PROTO_WELCOME: return 3 + 3 + 4 + 4 + 2 + 2;
    case PROTO_FRAME_BEGIN: return 3 + 4;
    case PROTO_LINE: return 3 + 7;
    case PROTO_FRAME_END: return 3 + 8;
    case PROTO_HALT: return 3 + 1;
    case PROTO_HELLO: return 1 + 3 + 3 + 4;
    case PROTO_ACK: return 1 + 2 + 4;
    case PROTO_NAK: return 1 + 2;
    case PROTO_KEEPALIVE: return 1 + 4;
    case PROTO_HOST_KEEPALIVE: return 1 + 4;
    case PROTO_BYE: return 1 + 1;
    case PROTO_RESYNC: return 1;
    default: return 0;
    }
}

const char *proto_type_name(int type)
{
    switch (type) {
    case PROTO_WELCOME: return "WELCOME";
    case PROTO_FRAME_BEGIN: return "FRAME_BEGIN";
    case PROTO_LINE: return "LINE";
    case PROTO_FRAME_END: return "FRAME_END";
    case PROTO_HALT: return "HALT";
    case PROTO_HELLO: return "HELLO";
    case PROTO_ACK: return "ACK";
    case PROTO_NAK: return "NAK";
    case PROTO_KEEPALIVE: return "KEEPALIVE";
    case PROTO_HOST_KEEPALIVE: return "HOST_KEEPALIVE";
    case PROTO_BYE: return "BYE";
    case PROTO_RESYNC: return "RESYNC";
    default: return "?";
    }
}

int proto_msg_parse(const uint8_t *p, size_t n, struct proto_msg *m)
{
    memset(m, 0, sizeof *m);
    if (n < 1)
        return -1;
    size_t fixed = msg_fixed(p[0]);
    if (fixed == 0 || n < fixed)
        return -1;
    m->type = p[0];
    const uint8_t *q = p + 1;
    if (PROTO_IS_SEQUENCED(m->type)) {
        m->seq = rd16(q);
        q += 2;
    }
    switch (m->type) {
    case PROTO_WELCOME:
        m->u.welcome.version = q[0];
        m->u.welcome.caps = q[1];
        m->u.welcome.state = q[2];
        m->u.welcome.nonce = rd32(q + 3);
        m->u.welcome.frame = rd32(q + 7);
        m->u.welcome.width = rd16(q + 11);
        m->u.welcome.height = rd16(q + 13);
        if (m->u.welcome.state > PROTO_STATE_HALTED)
            return -1;
        break;
    case PROTO_FRAME_BEGIN:
        m->u.begin.frame = rd32(q);
        break;
    case PROTO_LINE: {
        struct proto_msg *l = m;
        l->u.line.y = rd16(q);
        l->u.line.x0 = rd16(q + 2);
        l->u.line.n = rd16(q + 4);
        l->u.line.enc = q[6];
        l->u.line.data = p + fixed;
        l->u.line.len = (uint16_t)(n - fixed);
        if (l->u.line.y >= PROTO_H || l->u.line.n == 0 || l->u.line.x0 >= PROTO_W ||
            l->u.line.n > PROTO_W - l->u.line.x0)
            return -1;
        if (l->u.line.enc == PROTO_ENC_RAW) {
            if (l->u.line.len != 3u * l->u.line.n)
                return -1;
        } else if (l->u.line.enc == PROTO_ENC_DELTA) {
            if (l->u.line.len == 0)
                return -1;
        } else {
            return -1;
        }
        break;
    }
    case PROTO_FRAME_END:
        m->u.end.frame = rd32(q);
        m->u.end.crc = rd32(q + 4);
        break;
    case PROTO_HALT:
        m->u.halt.code = q[0];
        break;
    case PROTO_HELLO:
        if (q[0] != 'S' || q[1] != 'N' || q[2] != 'K')
            return -1;
        m->u.hello.version = q[3];
        m->u.hello.caps = q[4];
        m->u.hello.window = q[5];
        m->u.hello.nonce = rd32(q + 6);
        break;
    case PROTO_ACK:
        m->u.ack.next = rd16(q);
        m->u.ack.sack = rd32(q + 2);
        break;
    case PROTO_NAK:
        m->u.nak.seq = rd16(q);
        break;
    case PROTO_KEEPALIVE:
    case PROTO_HOST_KEEPALIVE:
        m->u.keepalive.time = rd32(q);
        break;
    case PROTO_BYE:
        m->u.bye.reason = q[0];
        break;
    case PROTO_RESYNC:
        break;
    }
    return 0;
}

size_t proto_msg_build(const struct proto_msg *m, uint8_t *out, size_t cap)
{
    size_t fixed = msg_fixed(m->type);
    if (fixed == 0)
        return 0;
    size_t total = fixed + (m->type == PROTO_LINE ? m->u.line.len : 0);
    if (total > cap || total > PROTO_PKT_MAX)
        return 0;
    uint8_t *q = out;
    *q++ = m->type;
    if (PROTO_IS_SEQUENCED(m->type))
        q = wr16(q, m->seq);
    switch (m->type) {
    case PROTO_WELCOME:
        *q++ = m->u.welcome.version;
        *q++ = m->u.welcome.caps;
        *q++ = m->u.welcome.state;
        q = wr32(q, m->u.welcome.nonce);
        q = wr32(q, m->u.welcome.frame);
        q = wr16(q, m->u.welcome.width);
        q = wr16(q, m->u.welcome.height);
        break;
    case PROTO_FRAME_BEGIN:
        q = wr32(q, m->u.begin.frame);
        break;
    case PROTO_LINE:
        q = wr16(q, m->u.line.y);
        q = wr16(q, m->u.line.x0);
        q = wr16(q, m->u.line.n);
        *q++ = m->u.line.enc;
        if (m->u.line.len)
            memcpy(q, m->u.line.data, m->u.line.len);
        q += m->u.line.len;
        break;
    case PROTO_FRAME_END:
        q = wr32(q, m->u.end.frame);
        q = wr32(q, m->u.end.crc);
        break;
    case PROTO_HALT:
        *q++ = m->u.halt.code;
        break;
    case PROTO_HELLO:
        *q++ = 'S'; *q++ = 'N'; *q++ = 'K';
        *q++ = m->u.hello.version;
        *q++ = m->u.hello.caps;
        *q++ = m->u.hello.window;
        q = wr32(q, m->u.hello.nonce);
        break;
    case PROTO_ACK:
        q = wr16(q, m->u.ack.next);
        q = wr32(q, m->u.ack.sack);
        break;
    case PROTO_NAK:
        q = wr16(q, m->u.nak.seq);
        break;
    case PROTO_KEEPALIVE:
    case PROTO_HOST_KEEPALIVE:
        q = wr32(q, m->u.keepalive.time);
        break;
    case PROTO_BYE:
        *q++ = m->u.bye.reason;
        break;
    case PROTO_RESYNC:
        break;
    }
    return (size_t)(q - out);
}
