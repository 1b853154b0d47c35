/*
 * depthkey.h -- the depth key of pass 1's depth line: the one code by which
 * the faces (hsr.c) and the visible lamps (tube.c) compare their depths, so
 * neither file needs the other for it.  Owns: hsr_key, hsr_key_shift.
 * Error bound: relative resolution 2^-26 of 1/z.
 */
#ifndef SENKO_DEPTHKEY_H
#define SENKO_DEPTHKEY_H
#include <stdint.h>

/* The depth key of 1/z: a monotone (non-decreasing) 32-bit code of the
 * positive value v < 2^63, 6 bits of exponent and 26 of mantissa, so
 * relative resolution 2^-26 (1.5e-8: 75 nm at 5 m).  0 for v <= 0.
 * For v in [2^b, 2^(b+1)), b >= 26, it is (b - 25) << 26 | the 26 bits
 * below v's top one, which is (v >> sh) + (sh << 26) with sh = b - 26 (v >>
 * sh holds the top one as 2^26); v itself for b < 26 (sh = 0).  Pass 1
 * keys v = 2^58 sn / zf (zf Q26.38: view.h). */
static inline int hsr_key_shift(int64_t v)
{
    int sh = 37 - __builtin_clzll((uint64_t)v); /* b - 26, for v > 0 */
    return sh < 0 ? 0 : sh;
}

static inline uint32_t hsr_key(int64_t v)
{
    if (v <= 0)
        return 0;
    int sh = hsr_key_shift(v);
    return (uint32_t)((uint64_t)v >> sh) + ((uint32_t)sh << 26);
}

#endif
