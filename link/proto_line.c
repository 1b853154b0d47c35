/*
 * proto_line.c -- lossless scan-line code for smooth shading (PROTO_ENC_DELTA).
 * Each pixel is coded against its left neighbour (the first against 0,0,0),
 * per channel, modulo 256:
 *   00nnnnnn           RUN   previous pixel repeated n+1 times (1..64)
 *   01rrggbb           DIFF  dr, dg, db in -2..1, stored +2
 *   10gggggg rrrrbbbb  LUMA  dg in -32..31 (+32); dr-dg, db-dg in -8..7 (+8)
 *   11111110 R G B     RGB   literal
 * Other 11xxxxxx bytes are invalid.  Invariants: the decoder writes at most
 * 3n bytes and accepts a code only if it yields exactly n pixels and uses
 * every byte; encode_part emits whole pixels only.
 */
#include "proto.h"

#define OP_RUN 0x00
#define OP_DIFF 0x40
#define OP_LUMA 0x80
#define OP_RGB 0xFE

size_t proto_line_encode_part(const uint8_t *rgb, int n, uint8_t *out, size_t cap, int *used)
{
    uint8_t pr = 0, pg = 0, pb = 0;
    size_t o = 0;
    int run = 0, done = 0;
    for (int i = 0; i < n; i++) {
        uint8_t r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
        if (r == pr && g == pg && b == pb && run < 64) {
            run++;
            continue;
        }
        if (run) {
            if (o + 1 > cap)
                goto out;
            out[o++] = (uint8_t)(OP_RUN | (run - 1));
            done += run;
            run = 0;
            if (r == pr && g == pg && b == pb) { /* run was full */
                run = 1;
                continue;
            }
        }
        int dr = (int8_t)(uint8_t)(r - pr), dg = (int8_t)(uint8_t)(g - pg),
            db = (int8_t)(uint8_t)(b - pb);
        int drg = dr - dg, dbg = db - dg;
        if (dr >= -2 && dr <= 1 && dg >= -2 && dg <= 1 && db >= -2 && db <= 1) {
            if (o + 1 > cap)
                goto out;
            out[o++] = (uint8_t)(OP_DIFF | (dr + 2) << 4 | (dg + 2) << 2 | (db + 2));
        } else if (dg >= -32 && dg <= 31 && drg >= -8 && drg <= 7 && dbg >= -8 && dbg <= 7) {
            if (o + 2 > cap)
                goto out;
            out[o++] = (uint8_t)(OP_LUMA | (dg + 32));
            out[o++] = (uint8_t)((drg + 8) << 4 | (dbg + 8));
        } else {
            if (o + 4 > cap)
                goto out;
            out[o++] = OP_RGB;
            out[o++] = r;
            out[o++] = g;
            out[o++] = b;
        }
        done++;
        pr = r; pg = g; pb = b;
    }
    if (run && o + 1 <= cap) {
        out[o++] = (uint8_t)(OP_RUN | (run - 1));
        done += run;
    }
out:
    *used = done;
    return o;
}

size_t proto_line_encode(const uint8_t *rgb, int n, uint8_t *out, size_t cap)
{
    int used;
    size_t len = proto_line_encode_part(rgb, n, out, cap, &used);
    return used == n ? len : 0;
}

int proto_line_decode(const uint8_t *in, size_t len, uint8_t *rgb, int n)
{
    uint8_t r = 0, g = 0, b = 0;
    size_t p = 0;
    int i = 0;
    if (n < 0)
        return -1;
    while (p < len) {
        uint8_t op = in[p++];
        int cnt = 1;
        if (op < 0x40) {
            cnt = (op & 0x3F) + 1;
        } else if (op < 0x80) {
            r = (uint8_t)(r + ((op >> 4) & 3) - 2);
            g = (uint8_t)(g + ((op >> 2) & 3) - 2);
            b = (uint8_t)(b + (op & 3) - 2);
        } else if (op < 0xC0) {
            if (p >= len)
                return -1;
            int dg = (op & 0x3F) - 32;
            uint8_t t = in[p++];
            r = (uint8_t)(r + dg + (t >> 4) - 8);
            g = (uint8_t)(g + dg);
            b = (uint8_t)(b + dg + (t & 15) - 8);
        } else if (op == OP_RGB) {
            if (len - p < 3)
                return -1;
            r = in[p];
            g = in[p + 1];
            b = in[p + 2];
            p += 3;
        } else {
            return -1;
        }
        if (cnt > n - i)
            return -1;
        while (cnt--) {
            rgb[3 * i] = r;
            rgb[3 * i + 1] = g;
            rgb[3 * i + 2] = b;
            i++;
        }
    }
    return i == n ? 0 : -1;
}
