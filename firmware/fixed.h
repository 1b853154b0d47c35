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
 *   fx_ang   angles in radians, Q2.30 in int32 (|a| <= pi fits: pi*2^30 <
 *            2^31).
 *   fx_lux   illuminance in lux, Q40.24 in int64 (10^5 lux uses 41 bits).
 *
 * Every function states its error bound beside it; tests/test_fixed.c
 * checks each against libm on the host.  Overflow is either impossible for
 * the documented input range or saturates (never wraps silently); the
 * saturating functions say so.
 */
#ifndef SENKO_FIXED_H
#define SENKO_FIXED_H

#include <stdint.h>

#define FX_LEN_FRAC 16
#define FX_LEN_ONE ((int32_t)1 << FX_LEN_FRAC)
#define FX_UNIT_FRAC 30
#define FX_UNIT_ONE ((int32_t)1 << FX_UNIT_FRAC)
#define FX_LUX_FRAC 24
#define FX_LUX_ONE ((int64_t)1 << FX_LUX_FRAC)
#define FX_COORD_MAX_M 32 /* scene coordinates within +-32.767 m (int16 mm) */

/* pi in Q2.30, rounded. */
#define FX_PI_Q30 3373259426u  /* note: exceeds INT32_MAX; use FX_PI_2_Q30 */
#define FX_PI_2_Q30 ((int32_t)1686629713) /* pi/2 in Q2.30 */

typedef int32_t fx_len;
typedef int32_t fx_unit;
typedef int32_t fx_ang;
typedef int64_t fx_lux;

/* A 3-vector; lengths (Q16.16) or unit components (Q2.30) by context. */
struct fx_vec {
    int32_t x, y, z;
};

/* Round-to-nearest arithmetic shift right of a signed 64-bit value by s
 * (0 <= s <= 62).  Exact to 0.5 unit of the result; ties away from zero.  */
static inline int64_t fx_shr_round(int64_t v, int s)
{
    if (s <= 0)
        return v;
    int64_t half = (int64_t)1 << (s - 1);
    return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
}

/* a * b >> s, rounded to nearest.  The caller guarantees |a*b| < 2^63
 * (true for any two int32 operands).  Error <= 0.5 unit. */
static inline int64_t fx_mul_shr(int64_t a, int64_t b, int s)
{
    return fx_shr_round(a * b, s);
}

/* Saturating conversion of int64 to int32. */
static inline int32_t fx_sat32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < -INT32_MAX ? -INT32_MAX : (int32_t)v;
}

/* (a << s) / b rounded to nearest, saturating to +-INT64_MAX when the
 * quotient does not fit or b == 0 (sign of a, +INT64_MAX for 0/0).
 * Requires 0 <= s <= 62.  Exact to 0.5 unit when it does not saturate. */
int64_t fx_div_shl(int64_t a, int64_t b, int s);

/* floor(sqrt(v)) for v >= 0 (0 for v < 0).  Exact. */
uint32_t fx_isqrt64(uint64_t v);

/* Vector helpers on int32 components; results widen to int64 where stated. */
int64_t fx_dot(const struct fx_vec *a, const struct fx_vec *b); /* exact */
/* Cross product of a and b, each component shifted right by s (rounded):
 * exact to 0.5 unit.  Caller picks s so the result fits int32; components of
 * a and b below 2^30 in magnitude never overflow the int64 intermediate. */
void fx_cross_shr(const struct fx_vec *a, const struct fx_vec *b, int s,
                  struct fx_vec *out);
void fx_sub(const struct fx_vec *a, const struct fx_vec *b, struct fx_vec *out);

/* Normalise a non-zero vector of int64 components (any magnitude up to
 * 2^62) to a unit vector in Q2.30.  Returns 0 on success, -1 for a zero
 * vector.  Error <= 2 units of Q2.30 per component (|result| = 1 +- 4e-9). */
int fx_normalize64(int64_t x, int64_t y, int64_t z, struct fx_vec *out);

#endif
