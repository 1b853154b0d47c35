/*
 * fixed128.c -- the wide products of fixed.h on 32-bit halves, for compilers
 * without __int128 (the 68020 build): a 64 x 64 -> 128-bit product from four
 * 32 x 32 -> 64-bit multiplies (mulu.l on the 68020), then the 64 bits at a
 * bit offset, with rounding and sign as each function says.  Exact: the
 * same bits as the __int128 expressions in fixed.h's native branch
 * (tests/test_fixed128.c compares them on millions of operands).
 *
 * Compiled into every build; only the portable branch of fixed.h calls it.
 */
#include "fixed.h"

/* w = a * b, unsigned, as four 32-bit words (w[0] lowest) */
static inline __attribute__((always_inline)) void fx_p128_mul(uint64_t a, uint64_t b, uint32_t w[4])
{
    uint32_t a0 = (uint32_t)a, a1 = (uint32_t)(a >> 32);
    uint32_t b0 = (uint32_t)b, b1 = (uint32_t)(b >> 32);
    uint64_t p00 = (uint64_t)a0 * b0, p01 = (uint64_t)a0 * b1;
    uint64_t p10 = (uint64_t)a1 * b0, p11 = (uint64_t)a1 * b1;
    uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10; /* < 3 2^32 */
    uint64_t hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    w[0] = (uint32_t)p00;
    w[1] = (uint32_t)mid;
    w[2] = (uint32_t)hi;
    w[3] = (uint32_t)(hi >> 32);
}

/* the signed product of the two's complement patterns: the unsigned one
 * less 2^64 b for a < 0 and 2^64 a for b < 0 (mod 2^128) */
static inline __attribute__((always_inline)) void fx_p128_smul(int64_t a, int64_t b, uint32_t w[4])
{
    fx_p128_mul((uint64_t)a, (uint64_t)b, w);
    uint64_t hi = (uint64_t)w[3] << 32 | w[2];
    if (a < 0)
        hi -= (uint64_t)b;
    if (b < 0)
        hi -= (uint64_t)a;
    w[2] = (uint32_t)hi;
    w[3] = (uint32_t)(hi >> 32);
}

/* w += 2^(s-1), for 1 <= s <= 127 */
static inline __attribute__((always_inline)) void fx_p128_round(uint32_t w[4], int s)
{
    int k = (s - 1) >> 5;
    uint32_t add = (uint32_t)1 << ((s - 1) & 31);
    for (; k < 4; k++) {
        uint32_t o = w[k];
        w[k] = o + add;
        if (w[k] >= o)
            break;
        add = 1;
    }
}

/* the low 64 bits of w >> s (0 <= s <= 127), `fill` the words above w[3]
 * (0, or all ones for an arithmetic shift of a negative w) */
static inline __attribute__((always_inline)) uint64_t fx_p128_take(const uint32_t w[4], int s, uint32_t fill)
{
    uint32_t x[6];
    x[0] = w[0];
    x[1] = w[1];
    x[2] = w[2];
    x[3] = w[3];
    x[4] = fill;
    x[5] = fill;
    int k = s >> 5, r = s & 31;
    uint32_t lo = x[k], hi = x[k + 1];
    if (r) {
        lo = lo >> r | hi << (32 - r);
        hi = hi >> r | x[k + 2] << (32 - r);
    }
    return (uint64_t)hi << 32 | lo;
}

uint64_t fx_p128_umul_shr(uint64_t a, uint64_t b, int s)
{
    uint32_t w[4];
    fx_p128_mul(a, b, w);
    return fx_p128_take(w, s, 0);
}

uint64_t fx_p128_umul_shr_rnd(uint64_t a, uint64_t b, int s)
{
    uint32_t w[4];
    fx_p128_mul(a, b, w);
    if (s > 0)
        fx_p128_round(w, s);
    return fx_p128_take(w, s, 0);
}

int64_t fx_p128_smul_sar(int64_t a, int64_t b, int s)
{
    uint32_t w[4];
    fx_p128_smul(a, b, w);
    return (int64_t)fx_p128_take(w, s, (int32_t)w[3] < 0 ? ~(uint32_t)0 : 0);
}

int64_t fx_p128_mulq(int64_t a, int64_t b, int s)
{
    uint32_t w[4];
    fx_p128_smul(a, b, w);
    if (s > 0)
        fx_p128_round(w, s);
    return (int64_t)fx_p128_take(w, s, (int32_t)w[3] < 0 ? ~(uint32_t)0 : 0);
}
