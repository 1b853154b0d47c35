/*
 * illum.c -- direct illuminance from a linear source (PAPER.md 3.5.1).
 *
 * Geometry (lum_point_init, once per point and lamp).  d = P - Q1, L the
 * lamp's unit direction, N the unit normal.  The foot of the perpendicular
 * is F = Q1 + t0 L with t0 = d.L; c = d x L is exact in Q46 and |c| = rho.
 * P - F = L x c, so h = N.(F - P) = -c.(N x L), eta = h / rho, g = N.L.
 * A lamp point s metres from Q1 is at x = s - t0 along L from F.
 *
 * The closed form (LUM_EXACT).  With alpha = atan(x / rho) the integral is
 *   E = (I / rho) Int (eta cos^2 a + g sin a cos a) da
 *     = (I / 2) [ eta T1 + (eta A + g sin S) T2 ]
 * where D = a2 - a1, S = a1 + a2, r_i^2 = x_i^2 + rho^2, R = r1 r2 and
 *   T2 = sin D / rho = (x2 - x1) / R          (no cancellation: x2 - x1 is
 *                                              the part's length, exact)
 *   sin S = rho (x1 + x2) / R
 *   A = 1 + cos S = (R - x1 x2 + rho^2) / R, and when x1 x2 > 0 (both ends on
 *       one side of F) R - x1 x2 = rho^2 (x1^2 + x2^2 + rho^2) / (R + x1 x2)
 *   T1 = (D - sin D) / rho, tan D = rho (x2 - x1) / (rho^2 + x1 x2); for
 *       tan D <= 1/16 by the series z^3 (1/6 - 7 z^2/40 + ...), else atan2.
 * Every quantity is a sum of terms of one sign, so it keeps full relative
 * precision whatever the scale: rho -> 0, u = x/rho up to any size, tiny
 * parts, far points.  (Algebraically identical to PAPER.md's
 * [(h/2rho^2)(rho x/(x^2+rho^2) + atan(x/rho)) - g rho/(2(x^2+rho^2))].)
 * The arithmetic is a small binary floating point (struct lum_fl: a 62-bit
 * integer mantissa and an exponent) built on fixed.h's 128-bit products and
 * Newton reciprocals; no divide instruction is needed per part except inside
 * fx_recip_norm.
 *
 * rho == 0 (P on the lamp's line): every element sees P along its own axis,
 * where a diffuse tube emits nothing (I sin(theta) = 0), so E = 0 outside
 * the segment; a point on the segment itself gets LUM_SAT (the integral
 * diverges).  rho > 0 but tiny gives the right limit continuously.
 *
 * LUM_PAPER: see lum_paper() below for eq. 11-14 and their thresholds.
 *
 * lum_point fields:
 *   v[0] t0, Q46 metres (int64)       v[1], w[0]  rho      (lum_fl m, e)
 *   v[2], w[1] 1/rho  (lum_fl)        v[3], w[2]  rho^2    (lum_fl)
 *   v[4] eta = h/rho, Q60             v[5] g = N.L, Q60
 *   w[3] 1 when rho == 0 (P on the lamp's line), else 0; v[6], v[7] unused.
 */
#include "illum.h"

/* --- a small floating point: value = m * 2^e, 2^61 <= |m| < 2^62 or m = 0 --- */

struct lum_fl {
    int64_t m;
    int32_t e;
};

static inline struct lum_fl fl_make(int64_t m, int32_t e)
{
    struct lum_fl r;
    if (m == 0) {
        r.m = 0;
        r.e = 0;
        return r;
    }
    uint64_t a = m < 0 ? (uint64_t)0 - (uint64_t)m : (uint64_t)m;
    int k = __builtin_clzll(a) - 2; /* bring the top bit to 61 */
    if (k > 0) {
        a <<= k;
    } else if (k < 0) {
        int s = -k;
        a = (a >> s) + ((a >> (s - 1)) & 1);
        if (a >> 62) {
            a >>= 1;
            s++;
        }
        k = -s;
    }
    r.m = m < 0 ? -(int64_t)a : (int64_t)a;
    r.e = e - k;
    return r;
}

static inline struct lum_fl fl_mul(struct lum_fl a, struct lum_fl b)
{
    __int128 p = (__int128)a.m * b.m; /* |p| in [2^122, 2^124) */
    return fl_make((int64_t)(p >> 62), a.e + b.e + 62);
}

static inline struct lum_fl fl_recip(struct lum_fl a) /* a != 0 */
{
    uint64_t am = a.m < 0 ? (uint64_t)-a.m : (uint64_t)a.m;
    uint64_t r = fx_recip_norm(am << 1); /* 2^123 / |m| */
    return fl_make(a.m < 0 ? -(int64_t)r : (int64_t)r, -123 - a.e);
}

static inline struct lum_fl fl_div(struct lum_fl a, struct lum_fl b)
{
    return fl_mul(a, fl_recip(b));
}

static inline struct lum_fl fl_add(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return b;
    if (b.m == 0)
        return a;
    if (a.e < b.e) {
        struct lum_fl t = a;
        a = b;
        b = t;
    }
    int d = a.e - b.e;
    if (d > 62)
        return a;
    return fl_make(a.m + (b.m >> d), a.e); /* |sum| < 2^63 */
}

static inline struct lum_fl fl_neg(struct lum_fl a)
{
    a.m = -a.m;
    return a;
}

static inline int fl_sign(struct lum_fl a)
{
    return (a.m > 0) - (a.m < 0);
}

/* 1/sqrt(1 + (j + 1/2)/64) in Q60 */
static const int64_t lum_rsqrt_tab[64] = {
    1148444122626057558LL, 1139643654834080986LL, 1131042447700248189LL, 1122633093521718011LL,
    1114408564493545040LL, 1106362188020953859LL, 1098487623964570611LL, 1090778843642260544LL,
    1083230110429527857LL, 1075835961816617250LL, 1068591192794786910LL, 1061490840456934146LL,
    1054530169709049285LL, 1047704659999024946LL, 1041009992978307458LL, 1034442041019875718LL,
    1027996856523184133LL, 1021670661943109415LL, 1015459840485682361LL, 1009360927418540883LL,
    1003370601948675555LL, 997485679624211760LL, 991703105220734108LL, 986019946076053870LL,
    980433385840388259LL, 974940718611696247LL, 969539343428429992LL, 964226759094241161LL,
    959000559311251468LL, 953858428100378130LL, 948798135488916637LL, 943817533447142148LL,
    938914552057112074LL, 934087195898149465LL, 929333540634671584LL, 924651729793111415LL,
    920039971715671325LL, 915496536679556328LL, 911019754171167143LL, 906608010305497415LL,
    902259745381681328LL, 897973451566283032LL, 893747670696512866LL, 889580992196101882LL,
    885472051097069782LL, 881419526161085804LL, 877422138094550708LL, 873478647851923885LL,
    869587855022185481LL, 865748596293661890LL, 861959743992756184LL, 858220204692415201LL,
    854528917886433960LL, 850884854725947470LL, 847287016814691534LL, 843734435059829120LL,
    840226168575338704LL, 836761303635146750LL, 833338952673359412LL, 829958253329109440LL,
    826618367533684276LL, 823318480637741043LL, 820057800576544514LL, 816835557071285782LL};
#define LUM_RSQRT1_2_Q60 ((int64_t)815238614083298888LL) /* 1/sqrt 2 */

/* 1/sqrt(a) for a > 0: table seed (0.4%) and three Newton steps, relative
 * error < 2^-58. */
static struct lum_fl fl_rsqrt(struct lum_fl a)
{
    int64_t M = a.m >> 1; /* Q60 value in [1, 2) */
    int32_t E = a.e + 61;
    int odd = E & 1;
    int64_t y = lum_rsqrt_tab[(M - FX_Q60_ONE) >> 54];
    for (int i = 0; i < 3; i++) {
        int64_t t = 3 * FX_Q60_ONE - fx_mul60(M, fx_mul60(y, y));
        y = fx_mulq(y, t, 61);
    }
    if (odd) {
        y = fx_mul60(y, LUM_RSQRT1_2_Q60);
        E -= 1;
    }
    return fl_make(y, -60 - E / 2);
}

static inline struct lum_fl fl_sqrt(struct lum_fl a)
{
    return a.m == 0 ? a : fl_mul(a, fl_rsqrt(a));
}

/* value * 2^frac as int64, saturating at +-lim (lim > 0), rounded */
static int64_t fl_to_fixed(struct lum_fl a, int frac, int64_t lim)
{
    if (a.m == 0)
        return 0;
    int s = a.e + frac;
    int64_t v;
    if (s >= 1) {
        return a.m < 0 ? -lim : lim; /* |value| >= 2^62 */
    } else if (s == 0) {
        v = a.m;
    } else if (s < -63) {
        v = 0;
    } else {
        v = fx_shr_round(a.m, -s);
    }
    return v > lim ? lim : v < -lim ? -lim : v;
}

/* a <= b for a, b >= 0 */
static int fl_le_pos(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return 1;
    if (b.m == 0)
        return 0;
    return a.e != b.e ? a.e < b.e : a.m <= b.m;
}

static inline struct lum_fl fl_q60(int64_t v) { return fl_make(v, -60); }

/* --- set-up --------------------------------------------------------------------- */

void lum_lamp_init(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                   int32_t intensity)
{
    int64_t dx = (int64_t)q2->x - q1->x, dy = (int64_t)q2->y - q1->y,
            dz = (int64_t)q2->z - q1->z;
    l->q1 = *q1;
    l->intensity = intensity;
    if (fx_normalize64(dx, dy, dz, &l->dir) != 0) {
        l->dir.x = l->dir.y = l->dir.z = 0;
        l->len = 0;
        return;
    }
    /* |q2 - q1| < 2^24 in Q16.16, so the square fits in 2^49 */
    l->len = (int32_t)fx_sqrt_q((uint64_t)(dx * dx + dy * dy + dz * dz), 0);
}

void lum_point_init(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *p,
                    const struct fx_vec *n)
{
    int64_t d[3] = {(int64_t)p->x - l->q1.x, (int64_t)p->y - l->q1.y, (int64_t)p->z - l->q1.z};
    const struct fx_vec *L = &l->dir;
    /* L is unit to 4e-9; its exact length is divided out below so that the
     * geometry is the stored direction's, whatever its rounding */
    int64_t L2 = (int64_t)L->x * L->x + (int64_t)L->y * L->y + (int64_t)L->z * L->z;
    for (int i = 6; i < 8; i++)
        pt->v[i] = 0;
    if (L2 == 0) { /* no lamp: lum_part returns 0 for any part */
        for (int i = 0; i < 6; i++)
            pt->v[i] = 0;
        pt->w[0] = pt->w[1] = pt->w[2] = 0;
        pt->w[3] = 1;
        return;
    }
    struct lum_fl iL = fl_rsqrt(fl_make(L2, -60)), iL2 = fl_mul(iL, iL);
    /* |d_i| < 2^24, |L_i| <= 2^30 + 2: every product below is exact */
    int64_t t0 = d[0] * L->x + d[1] * L->y + d[2] * L->z; /* Q46 */
    pt->v[0] = fl_to_fixed(fl_mul(fl_make(t0, -46), iL), 46, INT64_MAX);
    int64_t c[3] = {d[1] * L->z - d[2] * L->y, d[2] * L->x - d[0] * L->z,
                    d[0] * L->y - d[1] * L->x}; /* Q46, |c_i| < 2^55 */
    /* m = N x L in Q60, exact */
    int64_t m[3] = {(int64_t)n->y * L->z - (int64_t)n->z * L->y,
                    (int64_t)n->z * L->x - (int64_t)n->x * L->z,
                    (int64_t)n->x * L->y - (int64_t)n->y * L->x};
    int64_t g = (int64_t)n->x * L->x + (int64_t)n->y * L->y + (int64_t)n->z * L->z;
    pt->v[5] = fl_to_fixed(fl_mul(fl_make(g, -60), iL), 60, FX_Q60_ONE);
    if (c[0] == 0 && c[1] == 0 && c[2] == 0) {
        pt->v[1] = pt->v[2] = pt->v[3] = pt->v[4] = 0;
        pt->w[0] = pt->w[1] = pt->w[2] = 0;
        pt->w[3] = 1;
        return;
    }
    struct lum_fl cx = fl_make(c[0], -46), cy = fl_make(c[1], -46), cz = fl_make(c[2], -46);
    struct lum_fl rho2 = fl_add(fl_add(fl_mul(cx, cx), fl_mul(cy, cy)), fl_mul(cz, cz));
    rho2 = fl_mul(rho2, iL2);
    struct lum_fl irho = fl_rsqrt(rho2);
    struct lum_fl rho = fl_mul(rho2, irho);
    /* h = -c.m / |L|^2: 128-bit sum of exact products (Q106, < 2^117) */
    __int128 hm = (__int128)c[0] * m[0] + (__int128)c[1] * m[1] + (__int128)c[2] * m[2];
    int sh = 0;
    __int128 ah = hm < 0 ? -hm : hm;
    while ((ah >> sh) >= ((__int128)1 << 62))
        sh++;
    struct lum_fl h = fl_mul(fl_make((int64_t)(-(hm >> sh)), sh - 106), iL2);
    int64_t eta = fl_to_fixed(fl_mul(h, irho), 60, FX_Q60_ONE); /* |eta| <= 1 */
    pt->v[1] = rho.m;
    pt->w[0] = rho.e;
    pt->v[2] = irho.m;
    pt->w[1] = irho.e;
    pt->v[3] = rho2.m;
    pt->w[2] = rho2.e;
    pt->v[4] = eta;
    pt->w[3] = 0;
}

/* --- the closed form -------------------------------------------------------- */

/* Series coefficients of (atan z - z/sqrt(1+z^2)) / z^3 in z^2, Q60 */
static const int64_t lum_dms_c[6] = {
    (int64_t)(1152921504606846976LL / 6), -(int64_t)(1152921504606846976LL / 40 * 7),
    (int64_t)(1152921504606846976LL / 112 * 19), -(int64_t)(1152921504606846976LL / 1152 * 187),
    (int64_t)(1152921504606846976LL / 2816 * 437), -(int64_t)(1152921504606846976LL / 13312 * 1979)};

struct lum_geo { /* one part, as lum_fl, from lum_point and s0, s1 */
    struct lum_fl rho, irho, rho2, x1, x2, dx, I2; /* I2 = I / 2 in lux m */
    int64_t eta, g; /* Q60 */
};

static struct lum_fl lum_exact(const struct lum_geo *q)
{
    struct lum_fl x1s = fl_mul(q->x1, q->x1), x2s = fl_mul(q->x2, q->x2);
    struct lum_fl r1s = fl_add(x1s, q->rho2), r2s = fl_add(x2s, q->rho2);
    struct lum_fl RR = fl_mul(r1s, r2s);
    struct lum_fl iR = fl_rsqrt(RR), R = fl_mul(RR, iR);
    struct lum_fl x12 = fl_mul(q->x1, q->x2);
    struct lum_fl T2 = fl_mul(q->dx, iR);
    struct lum_fl sinS = fl_mul(fl_mul(q->rho, fl_add(q->x1, q->x2)), iR);
    struct lum_fl Anum; /* R - x1 x2 + rho^2 */
    if (fl_sign(x12) > 0) {
        struct lum_fl s = fl_add(fl_add(x1s, x2s), q->rho2);
        Anum = fl_add(fl_div(fl_mul(q->rho2, s), fl_add(R, x12)), q->rho2);
    } else {
        Anum = fl_add(fl_add(R, fl_neg(x12)), q->rho2);
    }
    struct lum_fl A = fl_mul(Anum, iR);
    /* tan D = num / den */
    struct lum_fl num = fl_mul(q->rho, q->dx), den = fl_add(q->rho2, x12);
    struct lum_fl T1;
    struct lum_fl den16 = den;
    den16.e -= 4;
    if (fl_sign(den) > 0 && fl_le_pos(num, den16)) {
        struct lum_fl z = fl_div(num, den);
        int64_t t = fl_to_fixed(fl_mul(z, z), 60, FX_Q60_ONE); /* <= 2^-8 */
        int64_t p = lum_dms_c[5];
        for (int k = 4; k >= 0; k--)
            p = lum_dms_c[k] + fx_mul60(t, p);
        T1 = fl_mul(fl_mul(fl_mul(z, fl_mul(z, z)), fl_q60(p)), q->irho);
    } else {
        /* D >= atan(1/16): D - sin D >= 4e-5, computed in Q60 */
        int e = num.e > den.e ? num.e : den.e;
        int64_t yn = fl_to_fixed(num, -e, INT64_MAX);
        int64_t xd = fl_to_fixed(den, -e, INT64_MAX);
        int64_t D = fx_atan2_q60(yn, xd);
        int64_t sD = fl_to_fixed(fl_mul(num, iR), 60, FX_Q60_ONE);
        T1 = fl_mul(fl_q60(D - sD), q->irho);
    }
    struct lum_fl eta = fl_q60(q->eta), g = fl_q60(q->g);
    struct lum_fl k = fl_add(fl_mul(eta, A), fl_mul(g, sinS));
    return fl_mul(q->I2, fl_add(fl_mul(eta, T1), fl_mul(k, T2)));
}

/* --- the paper's numerics (LUM_PAPER) ------------------------------------------
 *
 * Paths, by the point's geometry:
 *   |g| <= LUM_FLAT (2^-20): the normal is perpendicular to the lamp; eq. 12,
 *     E = (I/rho) eta [e(u2) - e(u1)], u = x/rho, e(u) by eq. 11:
 *       |u| <= LUM_U1 = 0.012:   e(u) = u             (rel. error <= 2/3 u^2 <= 1e-4)
 *       |u| <= LUM_U2 = 0.34:    e(u) = u (1 - 2/3 u^2 + 3/5 u^4 - 4/7 u^6)
 *                                                      (rel. error <= 5/9 u^8 <= 1e-4)
 *       beyond:                  e(u) = (atan u + u/(1+u^2)) / 2, exact.
 *     The neglected g term is below 2^-20 of the eta term's scale.
 *   |eta| <= LUM_FLAT: the normal is parallel to the lamp; eq. 13,
 *     E = (I rho |g| / 2) |1/r1^2 - 1/r2^2| = (I rho |g|/2) |dx (x1+x2)| / (r1^2 r2^2).
 *   otherwise, and also when eq. 12's difference e(u2) - e(u1) is smaller than
 *     500 times the branch errors of its two ends (a tiny part, where eq. 11's
 *     1e-4 would not survive the subtraction): eq. 14, Simpson's rule on
 *     E = I rho Int (h + g x) / (x^2 + rho^2)^2 dx with panels whose width grows
 *     with the distance: a panel starting at x is LUM_STEP * max(|x|, rho)
 *     wide (the paper's step growing with min(r1, r2)/L, applied panel by
 *     panel), at most LUM_PANELS panels.  Error <= 0.5% (tests: <= 0.1%).
 */
#define LUM_FLAT ((int64_t)1 << 40)        /* 2^-20 in Q60 */
#define LUM_U1 ((int64_t)13835058055282164LL)  /* 0.012 in Q60 */
#define LUM_U2 ((int64_t)391993311566327972LL) /* 0.34 in Q60 */
#define LUM_STEP_SH 2                      /* LUM_STEP = 1/4 */
#define LUM_PANELS 4096

/* e(u) of eq. 11 in Q60, and a bound on its branch error (Q60) */
static int64_t lum_e11(struct lum_fl u, int64_t *err)
{
    struct lum_fl au = u;
    if (au.m < 0)
        au.m = -au.m;
    int64_t uq = fl_to_fixed(u, 60, INT64_MAX / 2);
    int64_t a = uq < 0 ? -uq : uq;
    if (fl_le_pos(au, fl_q60(LUM_U1))) {
        *err = fx_mul60(2 * (FX_Q60_ONE / 3), fx_mul60(a, fx_mul60(a, a))) + 2;
        return uq;
    }
    if (a <= LUM_U2) {
        int64_t t = fx_mul60(uq, uq);
        int64_t p = -(4 * FX_Q60_ONE / 7);
        p = 3 * (FX_Q60_ONE / 5) + fx_mul60(t, p);
        p = -(2 * (FX_Q60_ONE / 3)) + fx_mul60(t, p);
        p = FX_Q60_ONE + fx_mul60(t, p);
        int64_t t4 = fx_mul60(t, t);
        *err = fx_mul60(5 * (FX_Q60_ONE / 9), fx_mul60(a, fx_mul60(t4, t4))) + 4;
        return fx_mul60(uq, p);
    }
    *err = 16;
    /* exact: for |u| <= 1 directly, else with w = 1/u:
     * atan u = sign pi/2 - atan w, u/(1+u^2) = w/(1+w^2) */
    struct lum_fl one = fl_q60(FX_Q60_ONE);
    if (fl_le_pos(au, one)) {
        int64_t at = fx_atan_q60(a);
        int64_t q = fl_to_fixed(fl_div(au, fl_add(one, fl_mul(au, au))), 60, FX_Q60_ONE);
        int64_t e = (at + q) / 2;
        return uq < 0 ? -e : e;
    }
    struct lum_fl w = fl_recip(au);
    int64_t wq = fl_to_fixed(w, 60, FX_Q60_ONE);
    int64_t at = 1811004864519280711LL - fx_atan_q60(wq);
    int64_t q = fl_to_fixed(fl_div(w, fl_add(one, fl_mul(w, w))), 60, FX_Q60_ONE);
    int64_t e = (at + q) / 2;
    return fl_sign(u) < 0 ? -e : e;
}

/* (h + g x) / (x^2 + rho^2)^2, in units of 1/m^3 */
static struct lum_fl lum_f14(const struct lum_geo *q, struct lum_fl h, struct lum_fl g,
                             struct lum_fl x)
{
    struct lum_fl r2 = fl_add(fl_mul(x, x), q->rho2);
    return fl_div(fl_add(h, fl_mul(g, x)), fl_mul(r2, r2));
}

static struct lum_fl lum_simpson(const struct lum_geo *q)
{
    struct lum_fl h = fl_mul(fl_q60(q->eta), q->rho), g = fl_q60(q->g);
    struct lum_fl x = q->x1, fa = lum_f14(q, h, g, x), sum = {0, 0};
    struct lum_fl arho = q->rho;
    int n = 0;
    for (;;) {
        struct lum_fl ax = x;
        if (ax.m < 0)
            ax.m = -ax.m;
        struct lum_fl H = fl_le_pos(ax, arho) ? arho : ax;
        H.e -= LUM_STEP_SH;
        struct lum_fl rest = fl_add(q->x2, fl_neg(x));
        int last = fl_le_pos(rest, H) || ++n >= LUM_PANELS;
        if (last)
            H = rest;
        struct lum_fl hh = H;
        hh.e -= 1;
        struct lum_fl xm = fl_add(x, hh), xb = last ? q->x2 : fl_add(x, H);
        struct lum_fl fm = lum_f14(q, h, g, xm), fb = lum_f14(q, h, g, xb);
        /* H/6 (fa + 4 fm + fb) */
        struct lum_fl fm4 = fm;
        fm4.e += 2;
        struct lum_fl pan = fl_mul(H, fl_add(fl_add(fa, fm4), fb));
        sum = fl_add(sum, pan);
        if (last)
            break;
        x = xb;
        fa = fb;
    }
    /* E = I rho sum / 6 = I2 rho sum / 3 */
    return fl_mul(fl_mul(q->I2, q->rho), fl_mul(sum, fl_q60(FX_Q60_ONE / 3)));
}

static struct lum_fl lum_paper(const struct lum_geo *q)
{
    int64_t ag = q->g < 0 ? -q->g : q->g, ae = q->eta < 0 ? -q->eta : q->eta;
    if (ag <= LUM_FLAT) { /* eq. 12 */
        int64_t er1, er2;
        int64_t e1 = lum_e11(fl_mul(q->x1, q->irho), &er1);
        int64_t e2 = lum_e11(fl_mul(q->x2, q->irho), &er2);
        int64_t de = e2 - e1;
        if (de > 0 && (de >> 9) >= er1 + er2)
            return fl_mul(fl_mul(fl_mul(q->I2, q->irho), fl_q60(q->eta)), fl_make(de, -59));
    } else if (ae <= LUM_FLAT) { /* eq. 13 */
        struct lum_fl r1s = fl_add(fl_mul(q->x1, q->x1), q->rho2);
        struct lum_fl r2s = fl_add(fl_mul(q->x2, q->x2), q->rho2);
        struct lum_fl v = fl_div(fl_mul(q->dx, fl_add(q->x1, q->x2)), fl_mul(r1s, r2s));
        if (v.m < 0)
            v.m = -v.m;
        return fl_mul(fl_mul(fl_mul(q->I2, q->rho), fl_q60(ag)), v);
    }
    return lum_simpson(q); /* eq. 14 */
}

fx_lux lum_part(const struct lum_point *pt, const struct lum_lamp *l, int32_t s0, int32_t s1,
                enum lum_mode mode)
{
    if (s1 <= s0 || l->intensity <= 0)
        return 0;
    int64_t x1 = (int64_t)s0 * ((int64_t)1 << 30) - pt->v[0];
    int64_t x2 = (int64_t)s1 * ((int64_t)1 << 30) - pt->v[0];
    if (pt->w[3]) /* on the lamp's line: see the top of the file */
        return (x1 < 0 && x2 > 0) ? LUM_SAT : 0;
    struct lum_geo q;
    q.rho.m = pt->v[1];
    q.rho.e = pt->w[0];
    q.irho.m = pt->v[2];
    q.irho.e = pt->w[1];
    q.rho2.m = pt->v[3];
    q.rho2.e = pt->w[2];
    q.eta = pt->v[4];
    q.g = pt->v[5];
    q.x1 = fl_make(x1, -46);
    q.x2 = fl_make(x2, -46);
    q.dx = fl_make((int64_t)(s1 - s0), -16);
    q.I2 = fl_make(l->intensity, -17);
    struct lum_fl e = mode == LUM_PAPER ? lum_paper(&q) : lum_exact(&q);
    int64_t v = fl_to_fixed(e, FX_LUX_FRAC, LUM_SAT);
    return v < 0 ? 0 : v;
}
