/*
 * fixed.c -- fixed-point primitives (see fixed.h for formats and bounds).
 * Integer only; no libc.  64-bit division is a single machine divide on the
 * host; 128-bit arithmetic is never used (it would call libgcc).
 */
#include "fixed.h"

int64_t fx_div_shl(int64_t a, int64_t b, int s)
{
    if (b == 0)
        return a < 0 ? -INT64_MAX : INT64_MAX;
    int neg = (a < 0) != (b < 0);
    uint64_t ua = a < 0 ? (uint64_t)0 - (uint64_t)a : (uint64_t)a;
    uint64_t ub = b < 0 ? (uint64_t)0 - (uint64_t)b : (uint64_t)b;
    /* long division, one bit at a time past the integer quotient, so that
     * (ua << s) never has to exist in 64 bits */
    uint64_t q = ua / ub, r = ua % ub;
    for (int i = 0; i < s; i++) {
        if (q >> 62)
            return neg ? -INT64_MAX : INT64_MAX;
        q <<= 1;
        r <<= 1; /* r < ub <= 2^63, so r << 1 < 2^64 */
        if (r >= ub) {
            r -= ub;
            q |= 1;
        }
    }
    if (r >= ub - r) /* remainder >= half the divisor: round away from zero */
        q++;
    if (q > (uint64_t)INT64_MAX)
        return neg ? -INT64_MAX : INT64_MAX;
    return neg ? -(int64_t)q : (int64_t)q;
}

uint32_t fx_isqrt64(uint64_t v)
{
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > v)
        bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

int64_t fx_dot(const struct fx_vec *a, const struct fx_vec *b)
{
    return (int64_t)a->x * b->x + (int64_t)a->y * b->y + (int64_t)a->z * b->z;
}

void fx_cross_shr(const struct fx_vec *a, const struct fx_vec *b, int s, struct fx_vec *out)
{
    int64_t x = (int64_t)a->y * b->z - (int64_t)a->z * b->y;
    int64_t y = (int64_t)a->z * b->x - (int64_t)a->x * b->z;
    int64_t z = (int64_t)a->x * b->y - (int64_t)a->y * b->x;
    out->x = (int32_t)fx_shr_round(x, s);
    out->y = (int32_t)fx_shr_round(y, s);
    out->z = (int32_t)fx_shr_round(z, s);
}

void fx_sub(const struct fx_vec *a, const struct fx_vec *b, struct fx_vec *out)
{
    out->x = a->x - b->x;
    out->y = a->y - b->y;
    out->z = a->z - b->z;
}

static uint64_t fx_abs64(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

int fx_normalize64(int64_t x, int64_t y, int64_t z, struct fx_vec *out)
{
    uint64_t m = fx_abs64(x) | fx_abs64(y) | fx_abs64(z);
    if (m == 0)
        return -1;
    /* scale so the largest component lies in [2^29, 2^30): the squared
     * length then fits comfortably (< 3 * 2^60) and keeps 29+ bits */
    int sh = 0;
    while ((m >> sh) >= ((uint64_t)1 << 30))
        sh++;
    int up = 0;
    while ((m << up) < ((uint64_t)1 << 29))
        up++;
    int64_t sx = sh ? fx_shr_round(x, sh) : x << up;
    int64_t sy = sh ? fx_shr_round(y, sh) : y << up;
    int64_t sz = sh ? fx_shr_round(z, sh) : z << up;
    uint64_t n2 = (uint64_t)(sx * sx + sy * sy + sz * sz);
    /* length in Q?: sqrt(n2 << 2) has one extra bit of resolution */
    uint64_t len = fx_isqrt64(n2 << 2); /* = 2|s| within 1 */
    if (len == 0)
        return -1;
    out->x = (int32_t)fx_div_shl(sx, (int64_t)len, FX_UNIT_FRAC + 1);
    out->y = (int32_t)fx_div_shl(sy, (int64_t)len, FX_UNIT_FRAC + 1);
    out->z = (int32_t)fx_div_shl(sz, (int64_t)len, FX_UNIT_FRAC + 1);
    return 0;
}
