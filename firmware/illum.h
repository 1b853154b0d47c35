/*
 * illum.h -- direct illuminance from a linear source (PAPER.md 3.5.1).
 *
 * A lamp is a segment from q1 of length len along the unit direction dir.
 * A "part" of it is the piece between s0 and s1 metres from q1 (Q8.24,
 * fixed.h's lamp parameter).  The
 * caller guarantees the part is in front of the receiving point's plane
 * (classify.h clips it) and unoccluded (shadow.h finds the visible parts),
 * so per point the work is: lum_point_init once, then lum_part per visible
 * part.
 *
 *   LUM_EXACT  the closed form of PAPER.md for every part;
 *   LUM_PAPER  the paper's own numerics: e(u) by eq. 11 (with U1, U2 as
 *              documented in illum.c), eq. 12 when the normal is
 *              perpendicular to the lamp, eq. 13 when parallel, eq. 14
 *              (numerical integration, step growing with min(r1,r2)/L)
 *              otherwise.
 */
#ifndef SENKO_ILLUM_H
#define SENKO_ILLUM_H

#include <stdint.h>
#include "fixed.h"

enum lum_mode { LUM_EXACT = 0, LUM_PAPER = 1 };

struct lum_lamp {
    struct fx_vec q1;     /* Q16.16 millimetres (2^-16 mm, LUM_FINE units) */
    struct fx_vec dir;    /* unit, Q2.30 */
    int32_t len;          /* metres Q8.24, rounded: the lamp parts' unit */
    int32_t intensity;    /* cd/m Q16.16 */
    int32_t lenr;         /* the exact length in Q50 metres is (len << 26) +
                             (lenr << 3): a part that ends at len ends there,
                             at the lamp's own end (no int64 here: core
                             holds these records 32-bit aligned) */
    /* per-lamp factors of lum_point_init, int64s as (hi, lo) pairs: 1/|dir|
     * in Q60, that times 0.016 (t0 to Q50 metres), and |dir|^-2 times the
     * fine unit's 10^-6 2^-32 and 10^-3 2^-16 (square and length to
     * metres) as (mantissa hi, lo, exponent) */
    int32_t iq[2], iqk[2], k6[3], k3[3];
};

/* Lamp ends, plane points: Q16.16 millimetres (int32, |x| <= 32.767 m).
 * Object vertices (whole mm), Q16.16-metre points (x 1000) and lamp ends
 * read at 2^-16 mm are all exact in it, so every difference between them
 * is an exact integer. */
#define LUM_FINE_PER_MM 65536

/* Per receiving point: everything lum_part needs, derived once
 * (lum_point_init).  The small floats (illum.c's lum_fl, value m 2^e) are
 * held as their mantissa _m here and their exponent _e below, so the
 * record packs in 80 bytes; I2 = I / 2.  rho_m == 0: P on the lamp's line
 * (or no lamp), when only t0 and g are set and the rest is 0. */
struct lum_point {
    int64_t t0;     /* P's foot along the lamp from q1, Q50 metres */
    int64_t rho_m;  /* rho, P's distance from the lamp's line */
    int64_t rho2_m; /* rho^2 */
    int64_t ei_m;   /* I2 eta / rho */
    int64_t eta;    /* h / rho, Q60 (h: the lamp's line height over P's plane) */
    int64_t g;      /* N . L, Q60 (|eta|, |g| <= 1 + 4e-9) */
    int64_t ea_m;   /* I2 eta */
    int64_t gi_m;   /* I2 g rho */
    int16_t rho_e, rho2_e, ei_e, ea_e, gi_e;
    int16_t pad[3]; /* 0 */
};

/* Ends in metres Q16.16 (tests), or in Q16.16 mm with the length as the
 * scene holds it (lum_lamp_init_fine, the scene's lamps: scene.h len and
 * lenr, |q2 - q1| = (len << 23) + lenr in 2^-47 m). */
void lum_lamp_init(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                   int32_t intensity);
void lum_lamp_init_fine(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                        int32_t len, int32_t lenr, int32_t intensity);
/* The receiving point p (metres Q16.16) on the plane through v0 (Q16.16
 * mm) with normal n; v0 == 0: the plane through p.  The point taken is p
 * moved along n onto that plane (when it lies within 64 mm of it), so the
 * lamp's height over the plane, which E scales with when the lamp is near
 * it, is the exact plane's and not p's rounding's. */
void lum_point_init(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *p,
                    const struct fx_vec *n, const struct fx_vec *v0);
/* The same with P in Q16.16 mm (2^-16 mm: pass 2's ray point, held that
 * finely so that the sample point, not only its height, is the ray's). */
void lum_point_init_fine(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *pf,
                         const struct fx_vec *n, const struct fx_vec *v0);
/* lum_part's result never exceeds LUM_SAT (2^30 lux), reached only by a
 * point on the lamp itself; sums of up to 2^9 saturated parts still fit. */
#define LUM_SAT ((fx_lux)1 << 54)

/* Illuminance (lux Q40.24, >= 0) from the part [s0, s1] of the lamp,
 * 0 <= s0 <= s1 <= len, metres Q8.24 (s1 <= s0 gives 0; s0 and s1 are
 * exact in the Q50 of the geometry, s1 == len is the lamp's exact end).
 * Error bound, against eq. 8 integrated exactly for the geometry as stored
 * (q1, the Q2.30 dir, s0, s1, p, n):
 *   LUM_EXACT  |err| <= 1e-9 E + 1e-12 Es + 2^-23 lux, where Es = I Int
 *              sin(theta)/r^2 dl (E with every element facing the point):
 *              relative 1e-9 except where E is small by cancellation (a lamp
 *              nearly in the point's plane), plus at most 5 2^-51 m / rho
 *              of Es from the rounding of the foot's position t0 (illum.c):
 *              below 1e-12 Es for rho >= 2.2 mm, 1e-9 Es for rho >= 2.2 um
 *              (the code before perf-lum2 had the same term 16 times larger
 *              and did not state it).  Measured against a __float128
 *              closed form (14 M cases, down to rho ~ 1e-6 m): <= 2.1e-10 E
 *              beyond the output's half LSB (perf-lum3: 26 M more cases,
 *              <= 2.4e-10 E, the same for the code before it; 1.7e-16 E
 *              with the reference's foot at the stored t0).  The stored direction's own
 *              rounding (<= 2 units of Q2.30) moves E by up to ~2e-9 |x|/rho
 *              relative against the exact q1..q2 line: <= 3e-7 measured in
 *              room geometry.
 *   LUM_PAPER  |err| <= 0.5% E + 1e-6 Es + 2^-23 lux (measured <= 0.4%).
 * Saturates at LUM_SAT (a point on the lamp itself). */
fx_lux lum_part(const struct lum_point *pt, const struct lum_lamp *l, int32_t s0, int32_t s1,
                enum lum_mode mode);

/* cos asin(j/256) in Q62, rounded, j = 0..181: lum_part's table entry as the
 * 68020 image computes it (illum.c); for the tests on the host. */
int64_t lum_cosa_calc(int j);

#endif
