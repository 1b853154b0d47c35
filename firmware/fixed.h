/*
 * fixed.h -- senko's fixed-point arithmetic: the only numbers the firmware
 * has.  Formats are chosen from the ranges the renderer needs:
 *
 *   fx_len   lengths in metres, Q16.16 in int32.  Scene coordinates are
 *            limited to |x| <= FX_COORD_MAX_M metres (the scene reader
 *            enforces it), so coordinates need 22 bits and differences 23:
 *            products of two differences fit in int64 with room for sums.
 *            Resolution 2^-16 m = 15 um.  (Object vertices are stored in
 *            whole millimetres, int16; see scene.h.)
 *   fx_unit  unit-vector components, cosines, dimensionless ratios in
 *            [-2, 2): Q2.30 in int32.  Resolution 9.3e-10.
 *   fx_ang   angles in radians, Q2.30 -- in int64, because pi*2^30 does not
 *            fit in int32 (it is 3.37e9 > 2^31); any int64 is a valid angle.
 *   fx_lux   illuminance in lux, Q40.24 in int64 (10^5 lux uses 41 bits).
 *   lamp parameter  a point's distance along a lamp from its first end, and
 *            a lamp's length (classify.h's lit range, shadow.h's parts,
 *            illum.h): metres Q8.24 in int32 (FX_LAMP_FRAC).  A lamp inside
 *            the +-32.767 m cube is at most 113.5 m long (< 2^30.9 units);
 *            resolution 2^-24 m = 60 nm (Q16.16's 15 um was 17% of a
 *            visible part 0.1 mm long, deep in a penumbra).
 *
 * Every function states its error bound beside it; tests/test_fixed.c
 * checks each against libm on the host.  Overflow is either impossible for
 * the documented input range or saturates (never wraps silently); the
 * saturating functions say so.
 */
#ifndef SENKO_FIXED_H
#define SENKO_FIXED_H

#include <stdint.h>

/* The small helpers below are inlined even where the firmware is built for
 * size (the 68020 image, -Os): with a constant count they fold to a few
 * instructions, where a call would pass 64-bit values through memory. */
#define FX_INLINE static inline __attribute__((always_inline))

/* FX_OP: the 64- and 128-bit helpers that are more than a few instructions
 * on a 32-bit CPU (the 128-bit products, fx_sat32).  On the
 * host they are inline (the speed); in the 68020 image (FW_SMALL) each is
 * one routine in fixed.c, called: code is core there (docs/benchmarks.md,
 * "The 68020 image's words").  There FX_BODY is 0 and a file sees only the
 * prototype; fixed.c defines FX_EMIT and so compiles the one definition. */
#if defined(FW_SMALL) && !defined(FX_EMIT)
#define FX_BODY 0 /* the prototypes only: the call goes to fixed.c's */
#elif defined(FW_SMALL)
#define FX_BODY 1
#define FX_OP __attribute__((noinline))
#else
#define FX_BODY 1
#define FX_OP static inline __attribute__((always_inline))
#endif

#define FX_LEN_FRAC 16
#define FX_LEN_ONE ((int32_t)1 << FX_LEN_FRAC)
#define FX_UNIT_FRAC 30
#define FX_UNIT_ONE ((int32_t)1 << FX_UNIT_FRAC)
#define FX_LUX_FRAC 24
#define FX_LUX_ONE ((int64_t)1 << FX_LUX_FRAC)
#define FX_LAMP_FRAC 24 /* lamp parameters: metres Q8.24 */
#define FX_COORD_MAX_M 32 /* scene coordinates within +-32.767 m (int16 mm) */

/* pi in Q2.30, rounded. */
#define FX_PI_Q30 3373259426u  /* note: exceeds INT32_MAX (fx_ang is int64) */
#define FX_PI_2_Q30 ((int32_t)1686629713) /* pi/2 in Q2.30 */

typedef int32_t fx_len;
typedef int32_t fx_unit;
typedef int64_t fx_ang; /* Q2.30 radians, int64 so that +-pi fits */
typedef int64_t fx_lux;

/* A 3-vector; lengths (Q16.16) or unit components (Q2.30) by context. */
struct fx_vec {
    int32_t x, y, z;
};

/* 64-bit shifts by a variable count s, 0 <= s <= 63: v << s, v >> s
 * (logical) and v >> s (arithmetic).  A 32-bit CPU has no 64-bit shift, and
 * the compiler's call for one (libgcc's __ashldi3 and kin) costs more than
 * the shift; on such a CPU (no __int128: the 68020) these are the shift on
 * the two halves, inline, elsewhere the plain operator.  Exact. */
#if defined(__SIZEOF_INT128__) && !defined(FX_NO_INT128)
static inline uint64_t fx_shl64_body(uint64_t v, int s) { return v << s; }
static inline uint64_t fx_shr64_body(uint64_t v, int s) { return v >> s; }
static inline int64_t fx_sar64_body(int64_t v, int s) { return v >> s; }
#else
/* The portable bodies (FX_INLINE: fold to a few instructions for a constant
 * count).  On the host fx_shr_round is inline; in the 68020 image (FW_SMALL)
 * a constant count is inline too and a variable one a call of fixed.c's one
 * copy (fx_*_call): inline at every use the variable shifts cost about
 * 2,800 words of the image, called everywhere the fill's constant ones cost
 * 20% of its time (docs/benchmarks.md, "The 68020 image's words"). */
FX_INLINE uint64_t fx_shl64_body(uint64_t v, int s)
{
    uint32_t hi = (uint32_t)(v >> 32), lo = (uint32_t)v;
    if (s >= 32) {
        hi = lo << (s - 32);
        lo = 0;
    } else if (s > 0) {
        hi = hi << s | lo >> (32 - s);
        lo <<= s;
    }
    return (uint64_t)hi << 32 | lo;
}
FX_INLINE uint64_t fx_shr64_body(uint64_t v, int s)
{
    uint32_t hi = (uint32_t)(v >> 32), lo = (uint32_t)v;
    if (s >= 32) {
        lo = hi >> (s - 32);
        hi = 0;
    } else if (s > 0) {
        lo = lo >> s | hi << (32 - s);
        hi >>= s;
    }
    return (uint64_t)hi << 32 | lo;
}
FX_INLINE int64_t fx_sar64_body(int64_t v, int s)
{
    int32_t hi = (int32_t)(v >> 32);
    uint32_t lo = (uint32_t)v;
    if (s >= 32) {
        lo = (uint32_t)(hi >> (s - 32));
        hi >>= 31;
    } else if (s > 0) {
        lo = lo >> s | (uint32_t)hi << (32 - s);
        hi >>= s;
    }
    return (int64_t)((uint64_t)(uint32_t)hi << 32 | lo);
}
#endif
#ifdef FW_SMALL
uint64_t fx_shl64_call(uint64_t v, int s);
uint64_t fx_shr64_call(uint64_t v, int s);
int64_t fx_sar64_call(int64_t v, int s);
#define FX_CONST_OR_CALL(f, v, s) (__builtin_constant_p(s) ? f##_body(v, s) : f##_call(v, s))
#define FX_CALL(f, v, s) f##_call(v, s)
#else
#define FX_CONST_OR_CALL(f, v, s) f##_body(v, s)
#define FX_CALL(f, v, s) f##_body(v, s)
#endif
FX_INLINE uint64_t fx_shl64(uint64_t v, int s) { return FX_CONST_OR_CALL(fx_shl64, v, s); }
FX_INLINE uint64_t fx_shr64(uint64_t v, int s) { return FX_CONST_OR_CALL(fx_shr64, v, s); }
FX_INLINE int64_t fx_sar64(int64_t v, int s) { return FX_CONST_OR_CALL(fx_sar64, v, s); }

/* Round-to-nearest arithmetic shift right of a signed 64-bit value by s
 * (0 <= s <= 62).  Exact to 0.5 unit of the result; ties away from zero.  */
FX_INLINE int64_t fx_shr_round_body(int64_t v, int s)
{
    if (s <= 0)
        return v;
    uint64_t half = fx_shl64_body((uint64_t)1, s - 1);
    return v >= 0 ? (int64_t)fx_shr64_body((uint64_t)v + half, s)
                  : -(int64_t)fx_shr64_body((uint64_t)0 - (uint64_t)v + half, s);
}
#ifdef FW_SMALL
int64_t fx_shr_round_call(int64_t v, int s);
#endif
FX_INLINE int64_t fx_shr_round(int64_t v, int s) { return FX_CALL(fx_shr_round, v, s); }
/* fx_shr_round inline on every build: for the fill's per-pixel loop */
FX_INLINE int64_t fx_shr_round_in(int64_t v, int s) { return fx_shr_round_body(v, s); }

/* a * b >> s, rounded to nearest.  The caller guarantees |a*b| < 2^63
 * (true for any two int32 operands).  Error <= 0.5 unit. */
static inline int64_t fx_mul_shr(int64_t a, int64_t b, int s)
{
    return fx_shr_round(a * b, s);
}

/* Saturating conversion of int64 to int32. */
#ifdef FW_SMALL
int32_t fx_sat32(int64_t v);
#endif
#if FX_BODY
FX_OP int32_t fx_sat32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < -INT32_MAX ? -INT32_MAX : (int32_t)v;
}
#endif

/* (a << s) / b rounded to nearest, saturating to +-INT64_MAX when the
 * quotient does not fit or b == 0 (sign of a, +INT64_MAX for 0/0).
 * Requires 0 <= s <= 62.  Exact to 0.5 unit when it does not saturate. */
int64_t fx_div_shl(int64_t a, int64_t b, int s);

/* (nh:nl) / v and its remainder, for nh < v (so the quotient fits): the
 * portable two-digit division fx_div_shl uses where the CPU has no 128/64
 * divide instruction (the 68020); exact. */
uint64_t fx_udiv128_64(uint64_t nh, uint64_t nl, uint64_t v, uint64_t *rem);

/* floor(sqrt(v)) for v >= 0 (0 for v < 0).  Exact. */
uint32_t fx_isqrt64(uint64_t v);

/* Vector helpers on int32 components; results widen to int64 where stated. */
/* Exact when every component of a and b is below 2^30.5 in magnitude (the
 * sum of three products then stays below 2^63); Q16.16 coordinates (< 2^23)
 * and Q2.30 unit vectors (<= 2^30 + a few) always are. */
int64_t fx_dot(const struct fx_vec *a, const struct fx_vec *b);
/* n . (x - v0): the height of x over the plane (n, v0), e.g. a lamp end
 * over a face (n Q2.30, x and v0 Q16.16 mm: units of 2^-16 mm 2^-30).
 * Exact when |x - v0| < 2^32.8 and |n| <= 1 + 2^-29 (every partial sum
 * below 2^62.8), as for any two points of a scene. */
int64_t fx_height(const struct fx_vec *n, const struct fx_vec *x, const struct fx_vec *v0);
/* Cross product of a and b, each component shifted right by s (rounded):
 * exact to 0.5 unit, saturating to +-INT32_MAX when a component does not fit
 * int32.  Components of a and b below 2^30 in magnitude never overflow the
 * int64 intermediate. */
void fx_cross_shr(const struct fx_vec *a, const struct fx_vec *b, int s,
                  struct fx_vec *out);
/* a - b per component, exact; saturates to +-INT32_MAX (never wraps). */
void fx_sub(const struct fx_vec *a, const struct fx_vec *b, struct fx_vec *out);

/* Normalise a non-zero vector of int64 components (any magnitude up to
 * 2^62) to a unit vector in Q2.30.  Returns 0 on success, -1 for a zero
 * vector.  Error <= 2 units of Q2.30 per component (|result| = 1 +- 4e-9). */
int fx_normalize64(int64_t x, int64_t y, int64_t z, struct fx_vec *out);

/* --- 128-bit integers -------------------------------------------------------
 * The wide products need 64 x 64 -> 128 bits.  Where the compiler has
 * __int128 (gcc on x86-64) the layer is that type; elsewhere (m68k gcc has
 * none) it is two 64-bit halves, and every operation below is the same
 * arithmetic written on the halves.  Defining FX_NO_INT128 selects the
 * portable path on any compiler (tests/test_fixed128.c checks it against
 * __int128).  Both give identical bits: every operation is exact, in two's
 * complement modulo 2^128 (wrapping only where __int128 would overflow,
 * which the callers' bounds exclude).  fx_u128 is unsigned, fx_i128 signed;
 * shifts take 0 <= s <= 127.  There is no 128-bit division. */
#if defined(__SIZEOF_INT128__) && !defined(FX_NO_INT128)
#define FX_INT128_NATIVE 1
typedef unsigned __int128 fx_u128;
typedef __int128 fx_i128;
static inline fx_u128 fx_u128_of(uint64_t v) { return v; }
static inline fx_i128 fx_i128_of(int64_t v) { return v; }
static inline fx_u128 fx_u128_pow2(int s) { return (fx_u128)1 << s; }
static inline fx_i128 fx_i128_pow2(int s) { return (fx_i128)1 << s; }
static inline fx_u128 fx_umul128(uint64_t a, uint64_t b) { return (fx_u128)a * b; }
static inline fx_i128 fx_smul128(int64_t a, int64_t b) { return (fx_i128)a * b; }
static inline fx_u128 fx_u128_add(fx_u128 a, fx_u128 b) { return a + b; }
static inline fx_u128 fx_u128_sub(fx_u128 a, fx_u128 b) { return a - b; }
static inline fx_i128 fx_i128_add(fx_i128 a, fx_i128 b)
{
    return (fx_i128)((fx_u128)a + (fx_u128)b);
}
static inline fx_i128 fx_i128_sub(fx_i128 a, fx_i128 b)
{
    return (fx_i128)((fx_u128)a - (fx_u128)b);
}
static inline fx_i128 fx_i128_neg(fx_i128 a) { return (fx_i128)((fx_u128)0 - (fx_u128)a); }
static inline fx_u128 fx_u128_shr(fx_u128 v, int s) { return v >> s; }
static inline fx_u128 fx_u128_shl(fx_u128 v, int s) { return v << s; }
static inline fx_i128 fx_i128_sar(fx_i128 v, int s) { return v >> s; }
static inline uint64_t fx_u128_lo(fx_u128 v) { return (uint64_t)v; }
static inline uint64_t fx_u128_hi(fx_u128 v) { return (uint64_t)(v >> 64); }
static inline int64_t fx_i128_lo(fx_i128 v) { return (int64_t)(uint64_t)(fx_u128)v; }
static inline int64_t fx_i128_hi(fx_i128 v) { return (int64_t)(v >> 64); }
static inline fx_u128 fx_i128_as_u(fx_i128 v) { return (fx_u128)v; }
static inline fx_i128 fx_u128_as_i(fx_u128 v) { return (fx_i128)v; }
static inline int fx_u128_lt(fx_u128 a, fx_u128 b) { return a < b; }
static inline int fx_i128_lt(fx_i128 a, fx_i128 b) { return a < b; }
#else
typedef struct { uint64_t lo, hi; } fx_u128;
typedef struct { uint64_t lo, hi; } fx_i128; /* hi: the two's complement top half */
#ifdef FW_SMALL /* FX_OP's external definitions (fixed.c) */
fx_u128 fx_umul128(uint64_t a, uint64_t b);
fx_i128 fx_smul128(int64_t a, int64_t b);
#endif
static inline fx_u128 fx_u128_of(uint64_t v)
{
    fx_u128 r = {v, 0};
    return r;
}
static inline fx_i128 fx_i128_of(int64_t v)
{
    fx_i128 r = {(uint64_t)v, v < 0 ? ~(uint64_t)0 : 0};
    return r;
}
static inline fx_u128 fx_u128_pow2(int s)
{
    fx_u128 r = {s < 64 ? (uint64_t)1 << s : 0, s < 64 ? 0 : (uint64_t)1 << (s - 64)};
    return r;
}
static inline fx_i128 fx_i128_pow2(int s)
{
    fx_u128 u = fx_u128_pow2(s);
    fx_i128 r = {u.lo, u.hi};
    return r;
}
/* four 32 x 32 -> 64-bit products (mulu.l on the 68020) */
FX_INLINE fx_u128 fx_umul128_body(uint64_t a, uint64_t b)
{
    uint64_t a0 = (uint32_t)a, a1 = a >> 32, b0 = (uint32_t)b, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (uint32_t)p01 + (uint32_t)p10; /* < 3 2^32 */
    fx_u128 r;
    r.lo = mid << 32 | (uint32_t)p00;
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    return r;
}
#if FX_BODY
FX_OP fx_u128 fx_umul128(uint64_t a, uint64_t b)
{
    return fx_umul128_body(a, b);
}
#endif
/* the unsigned product of the two's complement bit patterns, less
 * 2^64 b for a < 0 and 2^64 a for b < 0 (mod 2^128) */
#if FX_BODY
FX_OP fx_i128 fx_smul128(int64_t a, int64_t b)
{
    fx_u128 u = fx_umul128_body((uint64_t)a, (uint64_t)b);
    fx_i128 r;
    r.lo = u.lo;
    r.hi = u.hi - (a < 0 ? (uint64_t)b : 0) - (b < 0 ? (uint64_t)a : 0);
    return r;
}
#endif
static inline fx_u128 fx_u128_add(fx_u128 a, fx_u128 b)
{
    fx_u128 r;
    r.lo = a.lo + b.lo;
    r.hi = a.hi + b.hi + (r.lo < a.lo);
    return r;
}
static inline fx_u128 fx_u128_sub(fx_u128 a, fx_u128 b)
{
    fx_u128 r;
    r.lo = a.lo - b.lo;
    r.hi = a.hi - b.hi - (a.lo < b.lo);
    return r;
}
static inline fx_u128 fx_i128_as_u(fx_i128 v)
{
    fx_u128 r = {v.lo, v.hi};
    return r;
}
static inline fx_i128 fx_u128_as_i(fx_u128 v)
{
    fx_i128 r = {v.lo, v.hi};
    return r;
}
static inline fx_i128 fx_i128_add(fx_i128 a, fx_i128 b)
{
    return fx_u128_as_i(fx_u128_add(fx_i128_as_u(a), fx_i128_as_u(b)));
}
static inline fx_i128 fx_i128_sub(fx_i128 a, fx_i128 b)
{
    return fx_u128_as_i(fx_u128_sub(fx_i128_as_u(a), fx_i128_as_u(b)));
}
static inline fx_i128 fx_i128_neg(fx_i128 a)
{
    return fx_u128_as_i(fx_u128_sub(fx_u128_of(0), fx_i128_as_u(a)));
}
static inline fx_u128 fx_u128_shr(fx_u128 v, int s)
{
    fx_u128 r;
    if (s == 0)
        return v;
    if (s < 64) {
        r.lo = v.lo >> s | v.hi << (64 - s);
        r.hi = v.hi >> s;
    } else {
        r.lo = v.hi >> (s - 64);
        r.hi = 0;
    }
    return r;
}
static inline fx_u128 fx_u128_shl(fx_u128 v, int s)
{
    fx_u128 r;
    if (s == 0)
        return v;
    if (s < 64) {
        r.hi = v.hi << s | v.lo >> (64 - s);
        r.lo = v.lo << s;
    } else {
        r.hi = v.lo << (s - 64);
        r.lo = 0;
    }
    return r;
}
static inline fx_i128 fx_i128_sar(fx_i128 v, int s)
{
    int64_t h = (int64_t)v.hi;
    fx_i128 r;
    if (s == 0)
        return v;
    if (s < 64) {
        r.lo = v.lo >> s | v.hi << (64 - s);
        r.hi = (uint64_t)(h >> s);
    } else {
        r.lo = (uint64_t)(h >> (s - 64));
        r.hi = (uint64_t)(h >> 63);
    }
    return r;
}
static inline uint64_t fx_u128_lo(fx_u128 v) { return v.lo; }
static inline uint64_t fx_u128_hi(fx_u128 v) { return v.hi; }
static inline int64_t fx_i128_lo(fx_i128 v) { return (int64_t)v.lo; }
static inline int64_t fx_i128_hi(fx_i128 v) { return (int64_t)v.hi; }
static inline int fx_u128_lt(fx_u128 a, fx_u128 b)
{
    return a.hi < b.hi || (a.hi == b.hi && a.lo < b.lo);
}
static inline int fx_i128_lt(fx_i128 a, fx_i128 b)
{
    return (int64_t)a.hi < (int64_t)b.hi || (a.hi == b.hi && a.lo < b.lo);
}
#endif

/* The hot shapes of a wide product, as scalars (no 128-bit value passed
 * around: on the 68020 these are one call each to fixed128.c):
 *   fx_umul_shr(a, b, s)      (a b) >> s                   unsigned
 *   fx_umul_shr_rnd(a, b, s)  (a b + 2^(s-1)) >> s         unsigned, s >= 1
 *   fx_smul_sar(a, b, s)      floor(a b / 2^s)             signed
 *   fx_mulq(a, b, s)          floor((a b + 2^(s-1)) / 2^s) signed (below)
 * each the low 64 bits of the exact 128-bit value, 0 <= s <= 127.  The
 * fx_p128_* functions (fixed128.c) are the portable path's. */
uint64_t fx_p128_umul_shr(uint64_t a, uint64_t b, int s);
uint64_t fx_p128_umul_shr_rnd(uint64_t a, uint64_t b, int s);
int64_t fx_p128_smul_sar(int64_t a, int64_t b, int s);
int64_t fx_p128_mulq(int64_t a, int64_t b, int s);
#ifdef FX_INT128_NATIVE
static inline uint64_t fx_umul_shr(uint64_t a, uint64_t b, int s)
{
    return (uint64_t)(((fx_u128)a * b) >> s);
}
static inline uint64_t fx_umul_shr_rnd(uint64_t a, uint64_t b, int s)
{
    return (uint64_t)(((fx_u128)a * b + ((fx_u128)1 << (s - 1))) >> s);
}
static inline int64_t fx_smul_sar(int64_t a, int64_t b, int s)
{
    return (int64_t)(uint64_t)(fx_u128)(((fx_i128)a * b) >> s);
}
#else
static inline uint64_t fx_umul_shr(uint64_t a, uint64_t b, int s)
{
    return fx_p128_umul_shr(a, b, s);
}
static inline uint64_t fx_umul_shr_rnd(uint64_t a, uint64_t b, int s)
{
    return fx_p128_umul_shr_rnd(a, b, s);
}
static inline int64_t fx_smul_sar(int64_t a, int64_t b, int s)
{
    return fx_p128_smul_sar(a, b, s);
}
#endif

/* Derived operations, the same code on both paths. */
static inline int fx_i128_neg_p(fx_i128 v) { return fx_i128_hi(v) < 0; }
static inline int fx_u128_nz(fx_u128 v) { return (fx_u128_lo(v) | fx_u128_hi(v)) != 0; }
static inline fx_i128 fx_i128_add64(fx_i128 a, int64_t b) { return fx_i128_add(a, fx_i128_of(b)); }
static inline fx_u128 fx_u128_add64(fx_u128 a, uint64_t b) { return fx_u128_add(a, fx_u128_of(b)); }
/* low 64 bits of v >> s (arithmetic) and of v >> s (logical) */
static inline int64_t fx_i128_sar64(fx_i128 v, int s) { return fx_i128_lo(fx_i128_sar(v, s)); }
static inline uint64_t fx_u128_shr64(fx_u128 v, int s) { return fx_u128_lo(fx_u128_shr(v, s)); }

/* --- wide products (on the 128-bit layer; no 128-bit division) ------------- */

/* a * b >> s rounded to nearest (ties up), 0 <= s <= 126.  The caller
 * guarantees the result fits int64.  Error <= 0.5 unit. */
static inline int64_t fx_mulq(int64_t a, int64_t b, int s)
{
#ifdef FX_INT128_NATIVE
    fx_i128 p = fx_smul128(a, b);
    if (s > 0)
        p = fx_i128_add(p, fx_i128_pow2(s - 1));
    return fx_i128_sar64(p, s);
#else
    return fx_p128_mulq(a, b, s);
#endif
}
#define FX_Q60_ONE ((int64_t)1 << 60)
static inline int64_t fx_mul60(int64_t a, int64_t b) { return fx_mulq(a, b, 60); }

/* --- reciprocal, divide, square root ------------------------------------- */

/* Reciprocal of a normalised mantissa: d in [2^62, 2^63) (the value d/2^62
 * in [1, 2)); returns r ~ 2^124 / d in (2^61, 2^62].  One 64/64 divide and
 * one Newton step.  Error <= 2 units of r (relative 2^-60).  Out-of-range d
 * is a caller bug (the result is then meaningless but never traps). */
uint64_t fx_recip_norm(uint64_t d);

/* num / den in Q60 for 0 <= num <= den, den > 0 (result in [0, 2^60]).
 * Error <= 3 units of Q60 (2.6e-18). */
uint64_t fx_ratio60(uint64_t num, uint64_t den);

/* 2^s / b rounded to nearest, 0 <= s <= 62; saturates like fx_div_shl
 * (b == 0 gives INT64_MAX).  Exact to 0.5 unit. */
int64_t fx_recip(int64_t b, int s);

/* sqrt of the Qf value v in Qf: round(sqrt(v * 2^f)), 0 <= f <= 62, v >= 0.
 * Exact to 0.5 unit (always fits: result < 2^63). */
uint64_t fx_sqrt_q(uint64_t v, int f);

/* --- angles ------------------------------------------------------------------ */

/* atan(z) for z in [0, 1], both Q60 (z > 2^60 is treated as 1).  Table of 33
 * atan(j/32) plus a 5-term odd series on the reduced argument (|t| <= 1/64).
 * Error <= 4 units of Q60 (3.5e-18 rad); for z < 1/64 at most 0.5 unit +
 * 2^-58 relative, so tiny arguments keep their precision. */
int64_t fx_atan_q60(int64_t z);

/* atan2(y, x) in Q60, in (-pi, pi] (pi*2^60 < 2^62).  atan2(0, 0) = 0.
 * Any int64 y, x (same units).  Error <= 8 units of Q60 (7e-18 rad). */
int64_t fx_atan2_q60(int64_t y, int64_t x);

/* atan(u) for u in Q32 (any int64, i.e. |u| < 2^31; |u| > 1 uses
 * pi/2 - atan(1/u), exact for large u) -> Q2.30 in (-pi/2, pi/2).
 * Error <= 0.5 unit + 1e-17 rad (<= 4.7e-10 rad), from the final rounding. */
fx_ang fx_atan(int64_t u);

/* atan2(y, x) -> Q2.30 in [-pi, pi]; any int64 y, x; atan2(0, 0) = 0.
 * Error <= 0.5 unit + 1e-17 rad (<= 4.7e-10 rad). */
fx_ang fx_atan2(int64_t y, int64_t x);

/* sin and cos of any angle a (Q2.30 radians) in Q2.30.  Reduction by pi/2
 * in 128-bit products, Taylor series to degree 18 on |r| <= pi/4.
 * Error <= 0.5 unit + 1e-17 + |a| 2^-61 (the last from the Q60 pi/2
 * constant): <= 4.7e-10 for any |a| <= 1000 rad. */
void fx_sincos(fx_ang a, int32_t *s, int32_t *c);

/* tan(deg) for deg in degrees Q16.16 (any int32; exact reduction mod 180),
 * result Q2.30 in int64, saturating to +-INT64_MAX near 90 deg (tan > 8.6e9
 * never happens below 90 deg in Q16.16 steps).  Error <= 0.5 unit + 1e-15
 * relative + tan^2 * 2^-60 (the Q60 angle, felt only near 90 deg): 0.5 unit
 * + 1e-15 for |tan| <= 1000; e.g. the camera's s = tan(fov/2). */
int64_t fx_tan_deg(int32_t deg);

/* --- logarithm, exponential, power -------------------------------------- */

/* log2 of the Qf value x (x > 0, 0 <= f <= 63) in Q56 (range +-64).
 * x <= 0 gives INT64_MIN.  Error <= 8 units of Q56 (1.2e-16). */
int64_t fx_log2(uint64_t x, int f);

/* 2^y for y in Q56, result in Qf (0 <= f <= 62) rounded to nearest,
 * saturating to INT64_MAX when it does not fit, 0 when below half a unit.
 * Error <= 0.5 unit + 1e-15 relative. */
int64_t fx_exp2(int64_t y, int f);

/* x^p for x in [0, 1] (Q2.30; below 0 is 0, above 1 is 1) and p > 0 in
 * Q16.16 (p <= 0 gives FX_UNIT_ONE), result Q2.30.  Display gamma:
 * v = fx_pow_unit(x, 1/gamma).  Error <= 0.5 unit + 1e-14 relative
 * (<= 1 unit of Q2.30). */
int32_t fx_pow_unit(int32_t x, int32_t p);

/* --- printing ------------------------------------------------------------------ */

/* Decimal text of a lux value (Q40.24), correctly rounded (ties away from
 * zero) from the exact binary value, with 7 significant digits: "123.4567",
 * "0.001234567", "1234567", integers above 10^7 in full ("12345678"), and
 * exponent form below 1e-4 ("5.960464e-08"); "0" for 0, "-" before
 * negatives.  Writes at most bufsize bytes including the final NUL; returns
 * the length, or -1 (and "" when bufsize > 0) when it does not fit.  At most
 * 22 characters plus the NUL are ever needed. */
int fx_format_lux(fx_lux v, char *buf, int bufsize);

#endif
