/*
 * shade.c -- pass 2 (shade.h): per row, per face pixel, E and its levels.
 *
 * Owns: the frame's set-up (shade_frame), the row (shade_row), the
 * certified span (shade_certified: pixels shd_lit_sections proves lit by
 * every lamp's whole range, taken without their points), the exact pixel
 * (shade_exact), the interpolation of runs of smooth pixels (shade_flush:
 * knots every 16 pixels that test one another for smoothness, a midpoint
 * check where they do not pass) and the levels (shade_level,
 * shade_thresholds).
 * Invariants:
 *  - pixel (i, j)'s point on face f is a pure function of (f, i, j)
 *    (shade_point): pixels may be evaluated in any order;
 *  - face data and lamp ranges are made once per run of a face on a row;
 *    lamp parts given to lum_part lie within [0, len];
 *  - levels come from shade_level only; an interpolated pixel is written
 *    only when every value within SHADE_MARGIN/4 tol of it has its level;
 *  - a certified span is counted and deferred as shade_exact would count
 *    and defer its pixels (one shade_defer), so the counts are the
 *    per-pixel ones; under HW_SW_PER_PIXEL every pixel takes shade_exact.
 * Error: P to 2e-9 of its distance; span = per-pixel but within ~1/64
 * level of a tie.
 * Derivation: docs/algorithm.md, "shade.c: the ray point and span
 * interpolation".
 */
#include "shade.h"
#include "classify.h"
#include "core.h"
#include "display.h"
#include "falsecolor.h"
#include "fw.h"
#include "hw.h"
#include "illum.h"
#include "scene.h"
#include "shadow.h"
#include "tube.h"
#include "view.h"

/* ---- levels -------------------------------------------------------------- */

int shade_level(uint32_t rho, fx_lux e, int32_t exposure, const int64_t *tab)
{
    if (e <= 0 || rho == 0)
        return 0;
    int64_t full = (int64_t)exposure * ((int64_t)1 << 20); /* Q36, < 2^51 */
    if (e >= ((int64_t)1 << 51))
        return 255;                    /* rho e >= 2^51 > full (rho >= 1) */
    int64_t x = (int64_t)rho * e;      /* Q36 lux, exact */
    if (x >= full)
        return 255;
    if (!tab)                          /* gamma 1: floor(255 x / X + 1/2) */
        return (int)((510 * x + full) / (2 * full));
    /* the count of tab[n] <= x (tab increasing), searched within x's bucket */
    const uint8_t *start = (const uint8_t *)(tab + 255);
    int sh = (int)tab[SHADE_TAB_LEN - 1];
    int b = (int)(x >> sh);
    int lo = start[b], len = (b < 255 ? start[b + 1] : 255) - lo;
    /* branch-free halving: every tab[k] with k < lo is <= x, every one
     * with k >= lo + len is > x */
    while (len > 1) {
        int half = len / 2;
        lo = tab[lo + half - 1] <= x ? lo + half : lo;
        len -= half;
    }
    return lo + (len == 1 && tab[lo] <= x);
}

/* log2(y), y in (0, 1] Q0.62, as Q8.56: exact to 2^-55. */
static int64_t shade_log2(int64_t y)
{
    int e = 2;                       /* y = m 2^-e with m in [1, 2) Q4.60 */
    while (y < ((int64_t)1 << 60)) {
        y <<= 1;
        e++;
    }
    while (y >= ((int64_t)1 << 61)) {
        y >>= 1;
        e--;
    }
    int64_t frac = 0;
    for (int b = 55; b >= 0; b--) {
        y = vw_mul_shr(y, y, 60);    /* [1, 4) */
        if (y >= ((int64_t)1 << 61)) {
            y >>= 1;
            frac |= (int64_t)1 << b;
        }
    }
    return frac - (int64_t)e * ((int64_t)1 << 56);
}

/* 2^z for z <= 0 (Q8.56), as Q0.62. */
static int64_t shade_exp2(int64_t z)
{
    int64_t ip = z >> 56;                          /* floor */
    int64_t f = z - ip * ((int64_t)1 << 56);       /* [0, 1) Q0.56 */
    const int64_t ln2 = 799144290325165979LL;      /* ln 2 in Q0.60 */
    int64_t a = vw_mul_shr(f, ln2, 56);            /* f ln 2, Q0.60 */
    int64_t term = (int64_t)1 << 60, sum = term;
    for (int n = 1; n < 24; n++) {
        term = vw_mul_shr(term, a, 60) / n;
        sum += term;
    }
    /* sum = 2^f in Q1.60, < 2^61; result = sum * 2^(ip + 2) in Q0.62 */
    int sh = (int)(-ip) - 2;
    if (sh < 0)
        return sum << (-sh);
    if (sh > 62)
        return 0;
    return fx_shr_round(sum, sh);
}

void shade_thresholds(int32_t gamma, int32_t exposure, int64_t *tab)
{
    int64_t full = (int64_t)exposure * ((int64_t)1 << 20);
    for (int n = 1; n <= 255; n++) {
        /* level >= n iff x >= ((n - 1/2) / 255)^gamma */
        int64_t y = fx_div_shl(2 * n - 1, 510, 62);
        int64_t z = vw_mul_shr(shade_log2(y), gamma, 16);
        int64_t t = shade_exp2(z);                 /* Q0.62 */
        int64_t th = vw_mul_shr(t, full, 62);
        tab[n - 1] = th; /* x >= th, up to the 1e-15 rounding of t */
    }
    /* buckets of x: 256 of 2^sh each cover [0, full); start[b] = count of
     * thresholds <= b 2^sh */
    int sh = 0;
    while ((full >> sh) >= 256)
        sh++;
    uint8_t *start = (uint8_t *)(tab + 255);
    int c = 0;
    for (int b = 0; b < 256; b++) {
        int64_t xb = (int64_t)b << sh;
        while (c < 255 && tab[c] <= xb)
            c++;
        start[b] = (uint8_t)c;
    }
    tab[SHADE_TAB_LEN - 1] = sh;
}

/* ---- pass 2 ---------------------------------------------------------------- */

struct shade_lamp {     /* per lamp, for the current face */
    int32_t s0, s1;
    int32_t cls;
    int32_t lit;        /* pixels up to here are SHD_LIT wholly (shd_lit_*) */
    int32_t hold;       /* no new query before this pixel */
};

struct shade_face {     /* the current face on the current row */
    int f;
    struct fx_vec n;
    int64_t hq;         /* eye's height over the plane, Q34.30 metres */
    int64_t hqn;        /* hq << hqa, in [2^62, 2^63) */
    int hqa;            /* t = (hqn / (den >> sd)) << (44 - hqa - sd) */
    int64_t base, nrs;  /* n . D = base + k nrs, units of 2^-30 */
    const uint16_t *rgb;
    struct fx_vec v0;   /* the plane's point (its first vertex), Q16.16 mm */
};

static void shade_face_set(struct fw *fw, const struct vw_view *v, int f, int64_t m,
                           struct shade_face *sf, struct shade_lamp *lamps, unsigned nl)
{
    struct scn_face *fc = scn_face(fw, (unsigned)f);
    struct scn_object *o = scn_object(fw, fc->object);
    struct scn_plane pl;
    struct fx_vec rel;
    scn_plane(fw, (unsigned)f, &pl);
    vw_rel_mm(v, scn_vertex(fw, o, scn_face_verts(fc)[0]), &rel);
    sf->f = f;
    sf->n = pl.n;
    scn_plane_point(fw, (unsigned)f, &sf->v0);
    int64_t h = -fx_dot(&pl.n, &rel);
    sf->hq = fx_shr_round(h, 24);
    if (sf->hq < 1)
        sf->hq = 1;
    int64_t nfc = fx_shr_round(fx_dot(&pl.n, &v->fc), 30);
    int64_t nus = fx_shr_round(fx_dot(&pl.n, &v->us), 30);
    sf->nrs = fx_shr_round(fx_dot(&pl.n, &v->rs), 30);
    sf->base = 512 * nfc + m * nus;
    sf->hqa = __builtin_clzll((uint64_t)sf->hq) - 1;
    sf->hqn = sf->hq << sf->hqa;
    sf->rgb = o->rgb;
    for (unsigned l = 0; l < nl; l++) {
        lamps[l].cls = (int32_t)cls_face(fw, l, (unsigned)f, &lamps[l].s0, &lamps[l].s1);
        lamps[l].lit = -1;
        lamps[l].hold = -1;
    }
}

/* t = hq 2^44 / den (Q20.44) in one native division: hq normalised to
 * [2^62, 2^63), den scaled to its top 31 bits (per pixel, so that t is a
 * pure function of the face and the pixel: span evaluation may recompute
 * it in any order).  Relative error < 2^-29 (den's scaling 2^-31, the
 * quotient's >= 31 bits). */
static int64_t shade_t(const struct shade_face *sf, int64_t den)
{
    int bits = 64 - __builtin_clzll((uint64_t)den);
    int sd = bits > 31 ? bits - 31 : 0;
    int tsh = 44 - sf->hqa - sd;
    int64_t dn = sd ? (den + ((int64_t)1 << (sd - 1))) >> sd : den;
    if (dn < 1)
        dn = 1;
    uint64_t q = (uint64_t)sf->hqn / (uint64_t)dn;
    if (tsh >= 0)
        return (int64_t)(q << tsh);
    return (int64_t)((q + ((uint64_t)1 << (-tsh - 1))) >> -tsh);
}

/* eye + d t in Q16.16 (d from vw_ray, t Q20.44), within +-2^30 of Q8.24 of
 * the eye (64 m); and in Q16.16 mm (*fine: eye 1000 + rel 125 / 32,
 * rounded: 7.6 nm instead of 7.6 um), clamped to the scene's limits */
static int32_t shade_at(int32_t eye, int64_t d, int64_t tau, int32_t *fine)
{
    int64_t rel = vw_mul_shr(d, tau, 50); /* Q8.24 */
    if (rel > ((int64_t)1 << 30))
        rel = (int64_t)1 << 30;
    if (rel < -((int64_t)1 << 30))
        rel = -((int64_t)1 << 30);
    int64_t f = (int64_t)eye * 1000 + fx_shr_round_in(rel * 125, 5); /* per pixel: inline */
    const int64_t lim = (int64_t)32767 * 65536;
    *fine = (int32_t)(f > lim ? lim : f < -lim ? -lim : f);
    return eye + (int32_t)fx_shr_round_in(rel, 8);
}

/* Whether pixel i's ray grazes the current face (shade_point's answer,
 * without the point).  Between two pixels of a row whose rays do not graze,
 * none does (den is linear in i), and shade_point's points lie within 0.52
 * units of the segment between the exact intersections of the rays with the
 * plane that the rounded n . fc, n . rs, n . us define (den is exact for
 * it; the rest is t's 2^-29 and P's rounding). */
static int shade_graze(const struct shade_face *sf, int i)
{
    int64_t k = 2 * i - 511;
    int64_t den = -(sf->base + k * sf->nrs);
    return den < (sf->hq >> 17) + 1;
}

/* The point of pixel (i, j) on the current face, in Q16.16 metres (p: the
 * shadows) and Q16.16 mm (pf: the illuminance); returns 1 when the ray
 * grazes the face (t bounded: not a smooth function of i there). */
static int shade_point(const struct shade_face *sf, const struct vw_view *v, int i, int j,
                       struct fx_vec *p, struct fx_vec *pf)
{
    int64_t k = 2 * i - 511;
    int64_t den = -(sf->base + k * sf->nrs);
    int graze = 0;
    /* a ray grazing the face (pass 1 gave it the pixel by rounding):
     * keep t bounded so every number below stays in range */
    if (den < (sf->hq >> 17) + 1) {
        den = (sf->hq >> 17) + 1;
        graze = 1;
    }
    int64_t tau = shade_t(sf, den); /* t, Q20.44 */
    int64_t d[3];
    vw_ray(v, i, j, d);
    p->x = shade_at(v->eye.x, d[0], tau, &pf->x);
    p->y = shade_at(v->eye.y, d[1], tau, &pf->y);
    p->z = shade_at(v->eye.z, d[2], tau, &pf->z);
    return graze;
}

/* A channel's last level and its range of x = rho e (shade_level's
 * variable, Q36): level lv for x in [xa, xb) (and for every e <= 0 when lv
 * is 0).  The ranges do not depend on rho, so a hint
 * is valid for any face; {-1, INT64_MAX, INT64_MIN} matches nothing. */
struct shade_hint {
    int lv;
    int64_t xa, xb;
};

/* everything pass 2 needs per frame and row, in one place */
struct shade_ctx {
    struct fw *fw;
    const struct vw_view *v;
    const struct lum_lamp *ll;
    struct shade_lamp *lamps;
    const int64_t *tab;
    uint16_t *cline;
    fx_lux ambient;
    fx_lux tolx;         /* min(exposure, E) cap of the tolerance, Q40.24 */
    int64_t tolg;        /* gamma, Q16.16 */
    int32_t exposure;
    unsigned nl;
    enum lum_mode mode;
    int j;
    struct shade_hint *hint; /* [3], the interpolated pixels' last levels */
    core_ix fc;          /* the false-colour state (falsecolor.h), or CORE_NIL */
    int noshadows;       /* HW_SW_NO_SHADOWS: every lamp lights every pixel */
    int perpix;          /* every pixel evaluated exactly (HW_SW_PER_PIXEL, false colour) */
    uint16_t bg0, bg1;   /* the background's two line words */
};

static inline void shade_hint_set(const struct shade_ctx *cx, struct shade_hint *h, int lv)
{
    h->lv = lv;
    if (cx->tab) {
        h->xa = lv == 0 ? INT64_MIN : cx->tab[lv - 1];
        h->xb = lv == 255 ? INT64_MAX : cx->tab[lv];
        return;
    }
    /* gamma 1: level n iff 510 x + full >= 2 full n, below full scale */
    int64_t full = (int64_t)cx->exposure * ((int64_t)1 << 20);
    h->xa = lv == 0 ? INT64_MIN : ((2 * lv - 1) * full + 509) / 510;
    h->xb = lv == 255 ? INT64_MAX : ((2 * lv + 1) * full + 509) / 510;
}

/* The level of every x in [xlo, xhi] (xlo <= xhi) by the channel hint h:
 * h's own, or the next one up or down (h becomes it); -1 when the band
 * meets h's range without lying in it (then lo's x is below xa or hi's at
 * or above xb: two levels); -2 when only a search can tell. */
static inline int shade_hint_level(const struct shade_ctx *cx, struct shade_hint *h, int64_t xlo,
                                   int64_t xhi)
{
    if (xlo >= h->xa && xhi < h->xb)
        return h->lv;
    if (h->lv < 0)
        return -2;
    if (xlo < h->xb && xhi >= h->xa)
        return -1;
    /* wholly above or below: not past 255 or 0, whose ranges are open */
    struct shade_hint t;
    shade_hint_set(cx, &t, xlo >= h->xb ? h->lv + 1 : h->lv - 1);
    if (xlo < t.xa || xhi >= t.xb)
        return -2;
    h->lv = t.lv; /* field by field: a struct copy is a memcpy call at -Os */
    h->xa = t.xa;
    h->xb = t.xb;
    return t.lv;
}

/* Lamp l's illuminance at p over the visible parts (clipped to the lamp) */
static fx_lux shade_lamp_lux(const struct shade_ctx *cx, unsigned l, const struct fx_vec *pf,
                             const struct shade_face *sf, const struct shd_part *parts, int np)
{
    const struct lum_lamp *lp = &cx->ll[l];
    struct lum_point pt;
    cx->fw->lamp_evals++;
    lum_point_init_fine(&pt, lp, pf, &sf->n, &sf->v0);
    fx_lux el = 0;
    for (int q = 0; q < np && q < SHD_MAX_PARTS; q++) {
        int32_t s0 = parts[q].s0 < 0 ? 0 : parts[q].s0;
        int32_t s1 = parts[q].s1 > lp->len ? lp->len : parts[q].s1;
        if (s1 > s0)
            el += lum_part(&pt, lp, s0, s1, cx->mode);
    }
    if (el > ((fx_lux)1 << 46))
        el = (fx_lux)1 << 46; /* 4e6 lux: saturates every level */
    return el;
}

static void shade_add(const struct shade_ctx *cx, unsigned l, fx_lux el, fx_lux e[3])
{
    static const uint16_t white[3] = {SCN_RGB_ONE, SCN_RGB_ONE, SCN_RGB_ONE};
    /* false colour shows lux: lamp colours left out */
    const uint16_t *lc = cx->fc ? white : scn_lamp(cx->fw, l)->rgb;
    for (int c = 0; c < 3; c++)
        e[c] += (el * lc[c]) >> 12;
}

static int shade_lamp_on(const struct shade_lamp *la)
{
    return la->cls != CLS_C && la->s1 > la->s0;
}

/* E of a fully lit pixel: every lamp's whole lit range (what shd_visible
 * gives for SHD_LIT) -- the same arithmetic as the per-pixel path */
static void shade_lit_lux(const struct shade_ctx *cx, const struct shade_face *sf, int i,
                          fx_lux e[3])
{
    struct fx_vec p, pf;
    shade_point(sf, cx->v, i, cx->j, &p, &pf);
    e[0] = e[1] = e[2] = cx->ambient;
    for (unsigned l = 0; l < cx->nl; l++) {
        if (!shade_lamp_on(&cx->lamps[l]))
            continue;
        struct shd_part part;
        part.s0 = cx->lamps[l].s0;
        part.s1 = cx->lamps[l].s1;
        shade_add(cx, l, shade_lamp_lux(cx, l, &pf, sf, &part, 1), e);
    }
}

static void shade_put(const struct shade_ctx *cx, const struct shade_face *sf, int i,
                      const fx_lux e[3])
{
    int lv[3];
#ifndef FW_SMALL /* -Os ignores it, with a warning */
#pragma GCC unroll 3
#endif
    for (int c = 0; c < 3; c++) {
        /* shade_level's answer: the channel hint's when x = rho e is in
         * its range (|e| < 2^50, so |x| < 2^62), else by its search */
        int64_t rho = sf->rgb[c];
        struct shade_hint *h = &cx->hint[c];
        lv[c] = -2;
        if ((uint64_t)(e[c] + ((int64_t)1 << 50)) < ((uint64_t)1 << 51))
            lv[c] = shade_hint_level(cx, h, rho * e[c], rho * e[c]);
        if (lv[c] < 0) {
            lv[c] = shade_level((uint32_t)rho, e[c], cx->exposure, cx->tab);
            shade_hint_set(cx, h, lv[c]);
        }
    }
    cx->cline[2 * i] = (uint16_t)(lv[0] << 8 | lv[1]);
    cx->cline[2 * i + 1] = (uint16_t)lv[2];
}

/* ---- span interpolation (docs/algorithm.md, "shade.c") ---- */

#define SHADE_NF 16      /* fraction bits of the Newton coefficients */
#define SHADE_NK 4       /* knots per interpolant: a cubic */

#ifndef FW_SMALL
/* floor(2^64 / d) + 1 for d = 2..63 */
static const uint64_t shade_recip[64] = {
    0, 0, 9223372036854775809ULL,
    6148914691236517206ULL, 4611686018427387905ULL, 3689348814741910324ULL,
    3074457345618258603ULL, 2635249153387078803ULL, 2305843009213693953ULL,
    2049638230412172402ULL, 1844674407370955162ULL, 1676976733973595602ULL,
    1537228672809129302ULL, 1418980313362273202ULL, 1317624576693539402ULL,
    1229782938247303442ULL, 1152921504606846977ULL, 1085102592571150096ULL,
    1024819115206086201ULL, 970881267037344822ULL, 922337203685477581ULL,
    878416384462359601ULL, 838488366986797801ULL, 802032351030850071ULL,
    768614336404564651ULL, 737869762948382065ULL, 709490156681136601ULL,
    683212743470724134ULL, 658812288346769701ULL, 636094623231363849ULL,
    614891469123651721ULL, 595056260442243601ULL, 576460752303423489ULL,
    558992244657865201ULL, 542551296285575048ULL, 527049830677415761ULL,
    512409557603043101ULL, 498560650640798693ULL, 485440633518672411ULL,
    472993437787424401ULL, 461168601842738791ULL, 449920587163647601ULL,
    439208192231179801ULL, 428994048225803526ULL, 419244183493398901ULL,
    409927646082434481ULL, 401016175515425036ULL, 392483916461905354ULL,
    384307168202282326ULL, 376464164769582687ULL, 368934881474191033ULL,
    361700864190383366ULL, 354745078340568301ULL, 348051774975651918ULL,
    341606371735362067ULL, 335395346794719121ULL, 329406144173384851ULL,
    323627089012448274ULL, 318047311615681925ULL, 312656679215416130ULL,
    307445734561825861ULL, 302405640552615601ULL, 297528130221121801ULL,
    292805461487453201ULL,
};

/* v / d as C's / (truncated), by a multiply when |v| < 2^54 and 2 <= d <=
 * 63 (then r = shade_recip[d], else r = 0): a = |v|, r = 2^64/d + eps (0 <
 * eps <= 1), so a r / 2^64 = a/d + delta with 0 < delta <= a / 2^64 <
 * 2^-10 < 1/d, less than what separates a/d from the next integer: the
 * floor is a/d's. */
static inline int64_t shade_div(int64_t v, int d, uint64_t r)
{
    if (!r || v >= ((int64_t)1 << 54) || v <= -((int64_t)1 << 54))
        return v / d;
    uint64_t a = v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
    uint64_t q = fx_umul_shr(a, r, 64);
    return v < 0 ? -(int64_t)q : (int64_t)q;
}
#endif

/* The interpolant at pixel x before its scaling: sum_k c[k] prod_{q<k} (x -
 * a[q]), an integer polynomial in x.  Within the knots' span plus 4 pixels
 * (|x - a_k| <= 3 SHADE_S + 4) |sum| < 2^44 (1 + 52 + 52^2 + 52^3) < 2^62. */
static inline int64_t shade_newton_raw(const int *a, const int64_t *c, int nk, int x)
{
#ifndef FW_SMALL /* the cubic unrolled: the host's speed; the same steps as the loop */
    if (nk == 4) {
        int64_t r4 = c[3] * (x - a[2]);
        r4 = (r4 + c[2]) * (x - a[1]);
        return (r4 + c[1]) * (x - a[0]);
    }
#endif
    int64_t r = 0;
    for (int k = nk - 1; k >= 1; k--)
        r = (r + c[k]) * (x - a[k - 1]);
    return r;
}

/* the interpolant at pixel x (Q40.24) */
static inline fx_lux shade_newton_at(const int *a, const int64_t *c, int nk, int x)
{
    return c[0] + fx_shr_round_in(shade_newton_raw(a, c, nk, x), SHADE_NF);
}

/* Forward differences of the unscaled interpolant (a cubic with integer
 * coefficients) from pixel x0 on: p = raw(x), stepped by three additions.
 * The recurrence is exact modulo 2^64, so it is done in uint64_t: p is
 * raw(x) mod 2^64, and raw(x) itself fits an int64 (the bound above), so
 * the value read back is raw(x) exactly -- the same bits as Horner.  (The
 * start values come from the polynomial's coefficients, also mod 2^64.) */
struct shade_fd {
    uint64_t p, d1, d2, d3;
};

static void shade_fd_init(struct shade_fd *fd, const int *a, const int64_t *c, int nk, int x0)
{
    /* raw(x0 + t) = A t^3 + B t^2 + C t + D, and raw(x0) = D and its
     * differences at t = 0 are A + B + C, 6A + 2B, 6A.  All in uint64_t:
     * exact modulo 2^64 (a ring), so any expansion of the Newton form gives
     * the same bits: the host's written out (its speed), the 68020's as the
     * Horner steps r = (r + c_k)(x - a_(k-1)) done on the polynomial in t, x
     * = x0 + t (P[i]: the coefficient of t^i; 240 words fewer) */
#ifdef FW_SMALL
    uint64_t P[SHADE_NK]; /* nk <= SHADE_NK = 4: degree <= 3 */
    P[0] = P[1] = P[2] = P[3] = 0; /* (an initialiser is a memset call on the 68020) */
    for (int k = nk - 1; k >= 1; k--) {
        uint64_t r = (uint64_t)(int64_t)(x0 - a[k - 1]);
        P[0] += (uint64_t)c[k];
        for (int i = 3; i >= 1; i--)
            P[i] = P[i] * r + P[i - 1];
        P[0] *= r;
    }
    uint64_t A = P[3], B = P[2], C = P[1], D = P[0];
#else /* r_q = x0 - a[q] */
    uint64_t c1 = (uint64_t)(nk > 1 ? c[1] : 0), c2 = (uint64_t)(nk > 2 ? c[2] : 0),
             c3 = (uint64_t)(nk > 3 ? c[3] : 0);
    uint64_t r0 = (uint64_t)(int64_t)(x0 - a[0]), r1 = (uint64_t)(int64_t)(x0 - (nk > 1 ? a[1] : 0)),
             r2 = (uint64_t)(int64_t)(x0 - (nk > 2 ? a[2] : 0));
    uint64_t A = c3;
    uint64_t B = c3 * (r0 + r1 + r2) + c2;
    uint64_t C = c3 * (r0 * r1 + r0 * r2 + r1 * r2) + c2 * (r0 + r1) + c1;
    uint64_t D = (c3 * r2 + c2) * r1 * r0 + c1 * r0;
#endif
    fd->p = D;
    fd->d1 = A + B + C;
    fd->d2 = 6 * A + 2 * B;
    fd->d3 = 6 * A;
}

static inline void shade_fd_step(struct shade_fd *fd)
{
    fd->p += fd->d1;
    fd->d1 += fd->d2;
    fd->d2 += fd->d3;
}

/* The tolerance for channel values near want (Q40.24): 1/SHADE_TOL_LV of
 * a level or less (docs/algorithm.md, "shade.c") */
#define SHADE_TOL_LV 64
#define SHADE_MARGIN 4
static void shade_tol(const struct shade_ctx *cx, const fx_lux *want, int64_t *tol)
{
    for (int c = 0; c < 3; c++) {
        fx_lux w = want[c] < 0 ? 0 : want[c];
        fx_lux cap = w < cx->tolx ? w : cx->tolx;
        /* cap < 2^39 (exposure < 32768 lux), gamma <= 10: < 2^51 */
        tol[c] = ((cap >> 8) * cx->tolg) / (255 * SHADE_TOL_LV) >> 8;
    }
}

static int shade_close(const fx_lux *got, const fx_lux *want, const int64_t *tol)
{
    for (int c = 0; c < 3; c++) {
        int64_t d = got[c] - want[c];
        if (d > tol[c] || d < -tol[c])
            return 0;
    }
    return 1;
}

/* The level of every value in [elo, ehi] (elo <= ehi) if they share one,
 * else -1: one level search and a threshold comparison */
static int shade_level_band(uint32_t rho, fx_lux elo, fx_lux ehi, int32_t exposure,
                            const int64_t *tab)
{
    int lv = shade_level(rho, elo, exposure, tab);
    if (lv == 255 || rho == 0 || ehi <= 0)
        return lv;                     /* levels are monotonic in e */
    if (!tab || ehi >= ((int64_t)1 << 51))
        return shade_level(rho, ehi, exposure, tab) == lv ? lv : -1;
    int64_t x = (int64_t)rho * ehi;    /* as in shade_level */
    if (x >= (int64_t)exposure * ((int64_t)1 << 20))
        return -1;                     /* 255 there, lv < 255 */
    return tab[lv] > x ? lv : -1;      /* tab[lv]: the least x of level lv + 1 */
}

/* Pixels a1 < x < b1 but xm of a verified interval, from the interpolant
 * (Newton coefficients c[3][] at knots a[], nk of them).  A pixel takes the
 * interpolated levels when every value within the margin mg (SHADE_MARGIN/4
 * tol) of e gives the same level in every channel (so the exact value,
 * within that distance of the interpolant, does too), else its exact ones.
 * The band test is exact either way: first against the channel's hint
 * (for |e| < 2^50: x = rho e < 2^62 with rho <= 2^12, and rho lo, rho hi =
 * x -+ rho mg exactly, shade_hint_level), then shade_level_band. */
static void shade_fill(const struct shade_ctx *cx, const struct shade_face *sf, int a1, int b1,
                       int xm, const int *a, int64_t (*c)[SHADE_NK], int nk, const int64_t *tol)
{
    struct shade_fd fd[3];
    int64_t mg[3], rho[3], rmg[3];
    for (int ch = 0; ch < 3; ch++) {
        shade_fd_init(&fd[ch], a, c[ch], nk, a1 + 1);
        mg[ch] = tol[ch] * SHADE_MARGIN / 4;
        rho[ch] = sf->rgb[ch];
        rmg[ch] = rho[ch] * mg[ch]; /* < 2^12 2^40 */
    }
    struct shade_hint *hint = cx->hint;
    for (int x = a1 + 1; x < b1; x++) {
        fx_lux e[3];
        int lv[3], ok = 1;
#ifndef FW_SMALL /* -Os ignores it, with a warning */
#pragma GCC unroll 3
#endif
        for (int ch = 0; ch < 3; ch++) {
            e[ch] = c[ch][0] + fx_shr_round_in((int64_t)fd[ch].p, SHADE_NF);
            shade_fd_step(&fd[ch]);
        }
        if (x == xm)
            continue;
#ifndef FW_SMALL /* -Os ignores it, with a warning */
#pragma GCC unroll 3
#endif
        for (int ch = 0; ch < 3 && ok; ch++) {
            struct shade_hint *h = &hint[ch];
            if ((uint64_t)(e[ch] + ((int64_t)1 << 50)) < ((uint64_t)1 << 51)) {
                int64_t xlo = rho[ch] * e[ch] - rmg[ch];
                lv[ch] = shade_hint_level(cx, h, xlo, xlo + 2 * rmg[ch]);
                if (lv[ch] >= 0)
                    continue;
                if (lv[ch] == -1) {
                    ok = 0;
                    break;
                }
            }
            lv[ch] = shade_level_band((uint32_t)rho[ch], e[ch] - mg[ch], e[ch] + mg[ch],
                                      cx->exposure, cx->tab);
            if (lv[ch] < 0)
                ok = 0;
            else
                shade_hint_set(cx, h, lv[ch]);
        }
        if (ok) {
            cx->cline[2 * x] = (uint16_t)(lv[0] << 8 | lv[1]);
            cx->cline[2 * x + 1] = (uint16_t)lv[2];
            continue;
        }
        shade_lit_lux(cx, sf, x, e);
        shade_put(cx, sf, x, e);
    }
}

/* Knot j's diagonal of divided differences from knot j - 1's: dg[l]
 * becomes f[x_{j-l} .. x_j] (l = 1 .. min(j, 4), units of 2^-SHADE_NF,
 * each quotient truncated as C's /).  0 when knots j - 1 and j differ by
 * 2^36 or more in a channel: below that every level is < 2^52 (level 1:
 * dy 2^16 / d; level l > 1: a difference of two values < 2^52 over a span
 * of d >= l >= 2 pixels). */
static int shade_diag(const int *kx, const fx_lux (*ky)[3], int j, int64_t (*dg)[3])
{
    int top = j < SHADE_NK ? j : SHADE_NK;
    int64_t v[3];
    for (int ch = 0; ch < 3; ch++) {
        v[ch] = j ? ky[j][ch] - ky[j - 1][ch] : 0;
        if (v[ch] >= ((int64_t)1 << 36) || v[ch] <= -((int64_t)1 << 36))
            return 0;
        v[ch] *= (int64_t)1 << SHADE_NF; /* level 1's difference: dy 2^NF */
    }
    for (int l = 1; l <= top; l++) {
        int d = kx[j] - kx[j - l];
#ifndef FW_SMALL
        uint64_t r = d >= 2 && d <= 63 ? shade_recip[d] : 0;
#endif
        for (int ch = 0; ch < 3; ch++) {
            int64_t num = l == 1 ? v[ch] : v[ch] - dg[l - 1][ch];
            if (l > 1)
                dg[l - 1][ch] = v[ch];
#ifdef FW_SMALL /* the same quotient, by the library's divide: no table in core */
            v[ch] = num / d;
#else
            v[ch] = shade_div(num, d, r);
#endif
        }
    }
    for (int ch = 0; ch < 3; ch++)
        dg[top][ch] = v[ch];
    return 1;
}

/* The Newton form of the cubic (or lower: nk <= SHADE_NK points) through
 * points x[0 .. nk - 1] with values y, from the last point down, given the
 * last point's diagonal (shade_diag; dl[l - 1] = its level l): nodes a[q]
 * = x[nk - 1 - q], c[ch][0] = y[nk - 1][ch], c[ch][l] = f[x[nk - 1 - l] ..
 * x[nk - 1]] (the nodes in any order give the one polynomial).  0 when a
 * coefficient reaches 2^44 in magnitude (shade_newton_raw's bound). */
static int shade_coef(const int *x, const fx_lux (*y)[3], int nk, const int64_t (*dl)[3], int *a,
                      int64_t (*c)[SHADE_NK])
{
    for (int q = 0; q < nk; q++)
        a[q] = x[nk - 1 - q];
    for (int ch = 0; ch < 3; ch++) {
        c[ch][0] = y[nk - 1][ch];
        for (int l = 1; l < nk; l++) {
            c[ch][l] = dl[l - 1][ch];
            if (c[ch][l] >= ((int64_t)1 << 44) || c[ch][l] <= -((int64_t)1 << 44))
                return 0;
        }
    }
    return 1;
}

/* The same from the points alone: 0 also when two neighbouring values
 * differ by 2^36 or more (shade_diag). */
static int shade_cubic(const int *x, const fx_lux (*y)[3], int nk, int *a, int64_t (*c)[SHADE_NK])
{
    int64_t dg[SHADE_NK + 1][3];
    for (int j = 0; j < nk; j++)
        if (!shade_diag(x, y, j, dg))
            return 0;
    return shade_coef(x, y, nk, (const int64_t (*)[3])(dg + 1), a, c);
}

/* The points of a run evaluated exactly so far, near the current interval,
 * in increasing pixel order */
#define SHADE_KNOWN 12
struct shade_known {
    int n;
    int x[SHADE_KNOWN];
    fx_lux y[SHADE_KNOWN][3];
};

static void shade_known_add(struct shade_known *kn, int x, const fx_lux *y)
{
    int k = kn->n++;
    while (k > 0 && kn->x[k - 1] > x) {
        kn->x[k] = kn->x[k - 1];
        for (int c = 0; c < 3; c++)
            kn->y[k][c] = kn->y[k - 1][c];
        k--;
    }
    kn->x[k] = x;
    for (int c = 0; c < 3; c++)
        kn->y[k][c] = y[c];
}

/* Interval (x0, x1) of a run, x0 and x1 known: verify the cubic through the
 * four known points around it at the midpoint; interpolate, or halve the
 * interval and try again, or (at SHADE_MINI pixels) evaluate every pixel.
 * a, c and tol are the caller's room for the cubic and its margin; given
 * 1: a and c hold the cubic through the four known points already, 2: and
 * tol its margin, to be used unchecked (shade_flush). */
#define SHADE_MINI 4
static void shade_span(const struct shade_ctx *cx, const struct shade_face *sf,
                       struct shade_known *kn, int x0, int x1, int given, int *a,
                       int64_t (*c)[SHADE_NK], int64_t *tol)
{
    int todo[2 * 8], nt = 0; /* intervals left, depth-first */
    todo[nt++] = x0;
    todo[nt++] = x1;
    while (nt > 0) {
        int b1 = todo[--nt], a1 = todo[--nt];
        if (b1 - a1 < 2)
            continue;
        int xm = (a1 + b1) / 2, nk = SHADE_NK, ok = 1;
        fx_lux em[3], im[3];
        if (given == 2) {
            xm = a1; /* no midpoint */
            given = 0;
        } else {
            shade_lit_lux(cx, sf, xm, em);
            shade_tol(cx, em, tol);
            /* the (up to) four known points around the interval, a1 second */
            int ia = 0;
            while (kn->x[ia] != a1)
                ia++;
            nk = kn->n < SHADE_NK ? kn->n : SHADE_NK;
            int b = ia - 1;
            if (b > kn->n - nk)
                b = kn->n - nk;
            if (b < 0)
                b = 0;
            ok = given || shade_cubic(&kn->x[b], kn->y + b, nk, a, c);
            given = 0;
            if (ok) {
                for (int ch = 0; ch < 3; ch++)
                    im[ch] = shade_newton_at(a, c[ch], nk, xm);
                ok = shade_close(im, em, tol);
            }
        }
        if (ok) {
            shade_fill(cx, sf, a1, b1, xm, a, c, nk, tol);
            if (xm != a1)
                shade_put(cx, sf, xm, em); /* after its neighbours: their levels hint */
        } else if (b1 - a1 > SHADE_MINI && kn->n < SHADE_KNOWN && nt + 4 <= 16) {
            shade_put(cx, sf, xm, em);
            shade_known_add(kn, xm, em);
            todo[nt++] = xm;
            todo[nt++] = b1;
            todo[nt++] = a1;
            todo[nt++] = xm;
        } else {
            shade_put(cx, sf, xm, em);
            for (int x = a1 + 1; x < b1; x++) {
                fx_lux e[3];
                if (x == xm)
                    continue;
                shade_lit_lux(cx, sf, x, e);
                shade_put(cx, sf, x, e);
            }
        }
    }
}

/* Shade the pending run [r0, r0 + n) of fully lit pixels of face sf. */
#define SHADE_S 16       /* knot stride, pixels */
#define SHADE_MINK 4     /* fewest intervals of a run (5 knots: one spare for the test) */
#define SHADE_RUN 256    /* longest run flushed at once */
#define SHADE_MAXK (SHADE_RUN / SHADE_S + 2)
#define SHADE_LOO_K 4    /* the knots' smoothness bound, in tol */

/* Knot k's smoothness: its value within SHADE_LOO_K tol of the cubic
 * through the four other knots of window w (knots w .. w + 4), in every
 * channel.  d4: the window's divided difference f[x_w .. x_{w+4}] in units
 * of 2^-SHADE_NF; the residual is d4 prod_{q != k} (x_k - x_q). */
static int shade_smooth(const struct shade_ctx *cx, const int *kx, const fx_lux *y, int k, int w,
                        const int64_t *d4)
{
    int64_t pr = 1, tl[3];
    for (int q = w; q <= w + SHADE_NK; q++)
        if (q != k)
            pr *= kx[k] - kx[q]; /* |pr| <= 64 48 32 16 < 2^21 */
    shade_tol(cx, y, tl);
    for (int ch = 0; ch < 3; ch++) {
        if (d4[ch] >= ((int64_t)1 << 40) || d4[ch] <= -((int64_t)1 << 40))
            return 0;
        int64_t res = fx_sar64(d4[ch] * pr, SHADE_NF); /* |d4 pr| < 2^61 */
        if (res > SHADE_LOO_K * tl[ch] || res < -SHADE_LOO_K * tl[ch])
            return 0;
    }
    return 1;
}

/* The run's smooth knots, bit k for knot k (shade_smooth in window k - 2
 * clamped to the run, which is complete when knot w + 4 is), for m >= 4;
 * bit 31: every knot's diagonal exists (shade_diag), else the result is 0.
 * kd (not 0): each knot's diagonal kept, levels 1 .. 3 (kd[j][l - 1]).
 * Not inlined: its room is off the stack before the run's pixels are
 * shaded. */
#define SHADE_DIAGS ((uint32_t)1 << 31)
static __attribute__((noinline)) uint32_t shade_smooth_run(const struct shade_ctx *cx,
                                                           const int *kx, const fx_lux (*ky)[3],
                                                           int m, int64_t (*kd)[SHADE_NK - 1][3])
{
    uint32_t sm = SHADE_DIAGS;
    int64_t dg[SHADE_NK + 1][3];
    for (int j = 0; j <= m; j++) {
        if (!shade_diag(kx, ky, j, dg))
            return 0;
#ifdef FW_SMALL
        (void)kd; /* the 68020 passes none */
#else
        for (int l = 1; kd && l < SHADE_NK; l++)
            for (int ch = 0; ch < 3; ch++)
                kd[j][l - 1][ch] = dg[l][ch];
#endif
        int w = j - SHADE_NK;
        for (int k = w == 0 ? 0 : w + 2; w >= 0 && k <= (w == m - SHADE_NK ? m : w + 2); k++)
            if (shade_smooth(cx, kx, ky[k], k, w, dg[SHADE_NK]))
                sm |= (uint32_t)1 << k;
    }
    return sm;
}

static void shade_flush(const struct shade_ctx *cx, const struct shade_face *sf, int r0, int n)
{
    if (n <= 0)
        return;
    int m = (n - 1 + SHADE_S - 1) / SHADE_S; /* intervals */
    if (m < SHADE_MINK)
        m = n - 1 < SHADE_MINK ? n - 1 : SHADE_MINK;
    int kx[SHADE_MAXK];
    fx_lux ky[SHADE_MAXK][3];
    for (int k = 0; k <= m; k++) {
        kx[k] = m ? r0 + (int)((int64_t)k * (n - 1) / m) : r0;
        shade_lit_lux(cx, sf, kx[k], ky[k]);
    }
    /* each knot's levels are put after the pixels before it: their levels
     * are its hint (shade_put) */
    shade_put(cx, sf, kx[0], ky[0]);
    int nk = m + 1 < SHADE_NK ? m + 1 : SHADE_NK;
#ifdef FW_SMALL
    int64_t (*kd)[SHADE_NK - 1][3] = 0; /* core is scarce: the cubics made anew */
#else
    int64_t kdb[SHADE_MAXK][SHADE_NK - 1][3], (*kd)[SHADE_NK - 1][3] = kdb;
#endif
    uint32_t sm = m >= SHADE_NK ? shade_smooth_run(cx, kx, ky, m, kd) : 0;
    struct shade_known kn;
    int a[SHADE_NK];
    int64_t c[3][SHADE_NK], tl[3], t1[3];
    for (int k = 0; k < m; k++) {
        if (kx[k + 1] - kx[k] < 2) {
            shade_put(cx, sf, kx[k + 1], ky[k + 1]);
            continue;
        }
        int b = k - 1;
        if (b > m + 1 - nk)
            b = m + 1 - nk;
        if (b < 0)
            b = 0;
        /* the four knots of the interval's cubic all smooth: the cubic,
         * unchecked by shade_span's midpoint, within the smaller tol of the
         * interval's ends */
        int given = 0;
        if (kd && (sm & SHADE_DIAGS))
            given = shade_coef(&kx[b], ky + b, SHADE_NK, (const int64_t (*)[3])kd[b + 3], a, c);
        int use = (sm >> b & 15) == 15 && (given || shade_cubic(&kx[b], ky + b, SHADE_NK, a, c));
        kn.n = 0;
        if (use) {
            shade_tol(cx, ky[k], tl);
            shade_tol(cx, ky[k + 1], t1);
            for (int ch = 0; ch < 3; ch++)
                tl[ch] = tl[ch] < t1[ch] ? tl[ch] : t1[ch];
        } else {
            for (int q = 0; q < nk; q++)
                shade_known_add(&kn, kx[b + q], ky[b + q]);
        }
        shade_span(cx, sf, &kn, kx[k], kx[k + 1], use ? 2 : given, a, c, tl);
        shade_put(cx, sf, kx[k + 1], ky[k + 1]);
    }
}

/* The row being shaded: the current face, its run of pixels, and the run
 * of fully lit pixels waiting for interpolation. */
struct shade_row {
    struct shade_face sf; /* sf.f = -1: none */
    int r0, rn;           /* the pending run: pixels r0 .. r0 + rn - 1 */
    int fend;             /* the last pixel of face sf.f's run on the row */
    int64_t m;            /* 511 - 2j: the row's ray offset */
    const uint16_t *fline;
};

/* Shade the pending run, if any. */
static void shade_pend(const struct shade_ctx *cx, struct shade_row *rw)
{
    shade_flush(cx, &rw->sf, rw->r0, rw->rn);
    rw->rn = 0;
}

/* Pixels i .. i + cnt - 1, lit wholly by every lamp and smooth, are
 * counted lit and join the pending run; a full run is shaded at once (the
 * runs are those of deferring the pixels one by one). */
static void shade_defer(const struct shade_ctx *cx, struct shade_row *rw, int i, int cnt)
{
    cx->fw->pixels_lit += (uint32_t)cnt;
    while (cnt > 0) {
        if (rw->rn == 0)
            rw->r0 = i;
        int take = SHADE_RUN - rw->rn < cnt ? SHADE_RUN - rw->rn : cnt;
        rw->rn += take;
        i += take;
        cnt -= take;
        if (rw->rn == SHADE_RUN)
            shade_pend(cx, rw);
    }
}

/* The last pixel from i on that lamp l certainly lights wholly (SHD_LIT,
 * the whole range) on face sf, from the sections (shd_lit_sections); i - 1
 * when pixel i needs its query (then lamp l holds off its next query until
 * past the section holding i, or for the row when the face has no
 * sections on it: those pixels take the per-pixel path, as any may). */
static int shade_lit_query(const struct shade_ctx *cx, const struct shade_face *sf, unsigned l,
                           int i)
{
    int nosec, resume, e = shd_lit_sections(cx->fw, l, (unsigned)sf->f, i, &nosec, &resume);
    if (nosec)
        cx->lamps[l].hold = INT16_MAX; /* not for this face on this row */
    else if (e < i)
        cx->lamps[l].hold = resume;    /* inside a section: not before its end */
    return e;
}

/* Pixel i starts face f's run on the row: its face data, lamp ranges and
 * the run's end (faces ahead are still unread by the colours: 512 + k >
 * 2i + 1 for k > i). */
static void shade_enter(const struct shade_ctx *cx, struct shade_row *rw, int f, int i)
{
    shade_pend(cx, rw);
    shade_face_set(cx->fw, cx->v, f, rw->m, &rw->sf, cx->lamps, cx->nl);
    int fend = i;
    while (fend + 1 < HW_DSP_WIDTH && rw->fline[fend + 1] == rw->fline[i])
        fend++;
    rw->fend = fend;
    if (!cx->noshadows)
        shd_run_range(cx->fw, (unsigned)f, i, fend);
}

/* The certified span at pixel i: the last pixel of the span from i that
 * every lamp certainly lights wholly (shade_lit_query), none of whose rays
 * grazes -- what shade_exact would find there (SHD_LIT with the whole
 * range from every lamp: lit, smooth, deferred), without the points; i - 1
 * when pixel i is not certified (or every pixel is evaluated). */
static int shade_certified(const struct shade_ctx *cx, struct shade_row *rw, int i)
{
    struct shade_lamp *lamps = cx->lamps;
    if (cx->perpix || shade_graze(&rw->sf, i))
        return i - 1;
    for (unsigned l = 0; l < cx->nl; l++) {
        if (!shade_lamp_on(&lamps[l]))
            continue;
        if (lamps[l].lit < i && lamps[l].hold <= i)
            lamps[l].lit = cx->noshadows ? INT16_MAX : shade_lit_query(cx, &rw->sf, l, i);
        if (lamps[l].lit < i)
            return i - 1;
    }
    /* the pixels up to the first end of a certified span are lit alike,
     * unless one grazes: none does between two that do not (den is linear
     * in i) */
    int end = rw->fend;
    for (unsigned l = 0; l < cx->nl; l++)
        if (shade_lamp_on(&lamps[l]) && lamps[l].lit < end)
            end = lamps[l].lit;
    if (end > i && shade_graze(&rw->sf, end))
        end = i;
    return end;
}

/* Lamp l's visible parts at p, pf (pixel i of face f) and their state. */
static enum shd_state shade_visible(const struct shade_ctx *cx, unsigned l, int f, int i,
                                    const struct fx_vec *p, const struct fx_vec *pf,
                                    struct shd_part *parts, int *np)
{
    if (!cx->noshadows)
        return shd_visible(cx->fw, l, (unsigned)f, i, p, pf, parts, np);
    parts[0].s0 = cx->lamps[l].s0;
    parts[0].s1 = cx->lamps[l].s1;
    *np = 1;
    return SHD_LIT;
}

/* Pixel i evaluated exactly: its point, every lamp's visible parts, its
 * count; a smooth pixel (no graze, every lamp SHD_LIT whole) is deferred
 * to the run's interpolation, any other is put after the pending run. */
static void shade_exact(const struct shade_ctx *cx, struct shade_row *rw, int i)
{
    const struct shade_face *sf = &rw->sf;
    struct shade_lamp *lamps = cx->lamps;
    struct fx_vec p, pf;
    int smooth = !shade_point(sf, cx->v, i, cx->j, &p, &pf) && !cx->perpix;
    fx_lux e[3] = {cx->ambient, cx->ambient, cx->ambient};
    int pen = 0, could = 0, hidden = 0;
    for (unsigned l = 0; l < cx->nl; l++) {
        if (!shade_lamp_on(&lamps[l]))
            continue;
        struct shd_part parts[SHD_MAX_PARTS];
        int np;
        enum shd_state st = shade_visible(cx, l, sf->f, i, &p, &pf, parts, &np);
        if (st != SHD_DARK)
            could++;
        if (st == SHD_PENUMBRA)
            pen = 1;
        if (st == SHD_UMBRA)
            hidden++;
        int whole = st == SHD_LIT && np == 1 && parts[0].s0 == lamps[l].s0 &&
                    parts[0].s1 == lamps[l].s1;
        if (smooth && whole)
            continue; /* deferred: the run's interpolation */
        if (smooth) {
            /* not smooth after all: the lamps before l were lit wholly;
             * their share now */
            smooth = 0;
            for (unsigned l2 = 0; l2 < l; l2++) {
                if (!shade_lamp_on(&lamps[l2]))
                    continue;
                struct shd_part part;
                part.s0 = lamps[l2].s0;
                part.s1 = lamps[l2].s1;
                shade_add(cx, l2, shade_lamp_lux(cx, l2, &pf, sf, &part, 1), e);
            }
        }
        if (st == SHD_DARK || np <= 0)
            continue;
        shade_add(cx, l, shade_lamp_lux(cx, l, &pf, sf, parts, np), e);
    }
    if (smooth) { /* then every lamp was SHD_LIT: a lit pixel */
        shade_defer(cx, rw, i, 1);
        return;
    }
    if (pen)
        cx->fw->pixels_penumbra++;
    else if (could > 0 && hidden == could)
        cx->fw->pixels_umbra++;
    else
        cx->fw->pixels_lit++;
    shade_pend(cx, rw);
    if (cx->fc)
        fc_pixel(cx->fw, cx->fc, cx->j, i, (unsigned)sf->f, e[0], &cx->cline[2 * i]);
    else
        shade_put(cx, sf, i, e);
}

/* A pixel that shows no face: the background, or a lamp's tube (tube.h) in
 * full white; the face it hides part of may go on after it: its run
 * starts anew. */
static void shade_no_face(const struct shade_ctx *cx, struct shade_row *rw, int i, unsigned fn)
{
    shade_pend(cx, rw);
    cx->cline[2 * i] = cx->bg0;
    cx->cline[2 * i + 1] = cx->bg1;
    if (cx->fc)
        fc_pixel(cx->fw, cx->fc, cx->j, i, FC_FACE_NONE, 0, 0);
    if (fn == TUBE_PIXEL) {
        cx->cline[2 * i] = 0xFFFF;
        cx->cline[2 * i + 1] = 0xFF;
        rw->sf.f = -1;
    }
}

/* Row j: its faces in, its colours out. */
static void shade_row(struct shade_ctx *cx, int j)
{
    struct fw *fw = cx->fw;
    unsigned nfaces = scn_get(fw)->nfaces, nl = cx->nl;
    /* the shadow code first: it may remake its band of loops, which needs
     * no CORE_LINE block held */
    if (!cx->noshadows)
        shd_line(fw, j);
    /* one line of 1024 words: the faces are read into its upper half, pixel
     * i's colour goes to words 2i, 2i+1 -- which only ever overwrites faces
     * of pixels already read (512 + i' <= 2i + 1 means i' <= i); a deferred
     * run of pixels before i is written before or at pixel i, so the same
     * holds */
    core_ix cix = core_alloc(&fw->core, CORE_LINE, 2 * HW_DSP_WIDTH, "pass 2 line");
    core_ix fix = (core_ix)(cix + HW_DSP_WIDTH);
    core_ix lix = core_alloc(&fw->core, CORE_LINE,
                             (uint32_t)(sizeof(struct shade_lamp) / 2) * (nl ? nl : 1),
                             "pass 2 lamp ranges");
    dsp_read_faces(j, fix);
    struct shade_row rw;
    rw.fline = (const uint16_t *)core_ptr(&fw->core, fix);
    cx->cline = (uint16_t *)core_ptr(&fw->core, cix);
    cx->lamps = (struct shade_lamp *)core_ptr(&fw->core, lix);
    cx->j = j;
    rw.m = 511 - 2 * j;
    rw.sf.f = -1;
    rw.rn = 0;
    rw.fend = -1;
    for (int i = 0; i < HW_DSP_WIDTH; i++) {
        unsigned fn = rw.fline[i]; /* read before cline[2i], cline[2i+1] */
        if (fn == 0 || fn > nfaces) {
            shade_no_face(cx, &rw, i, fn);
            continue;
        }
        if ((int)fn - 1 != rw.sf.f)
            shade_enter(cx, &rw, (int)fn - 1, i);
        int end = shade_certified(cx, &rw, i);
        if (end >= i) {
            shade_defer(cx, &rw, i, end - i + 1);
            i = end;
        } else {
            shade_exact(cx, &rw, i);
        }
    }
    shade_pend(cx, &rw);
    if (cx->fc)
        fc_legend_row(fw, cx->fc, j, cx->cline);
    dsp_write_rgb(j, cix);
    core_release(&fw->core, CORE_LINE);
}

/* The frame's set-up: switches, lamps in illum.h form, level thresholds,
 * the channel hints (hint[3]). */
static void shade_frame(struct fw *fw, struct shade_ctx *cx, struct shade_hint *hint)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps;
    cx->fw = fw;
    cx->v = vw_get(fw);
    cx->nl = nl;
    cx->mode = (fw->switches & HW_SW_SHADING_PAPER) ? LUM_PAPER : LUM_EXACT;
    cx->noshadows = (fw->switches & HW_SW_NO_SHADOWS) != 0;
    /* false colour evaluates every pixel (its lines need each pixel's E) */
    cx->fc = (fw->switches & HW_SW_FALSECOLOR) ? fc_setup(fw) : CORE_NIL;
    cx->perpix = (fw->switches & HW_SW_PER_PIXEL) != 0 || cx->fc;
    uint32_t lw = (uint32_t)(sizeof(struct lum_lamp) / 2);
    core_ix llix = core_alloc(&fw->core, CORE_FRAME, lw * (nl ? nl : 1), "pass 2 lamps");
    struct lum_lamp *ll = (struct lum_lamp *)core_ptr(&fw->core, llix);
    for (unsigned l = 0; l < nl; l++) {
        const struct scn_lamp *la = scn_lamp(fw, l);
        lum_lamp_init_fine(&ll[l], &la->f1, &la->f2, la->len, la->lenr, la->intensity);
    }
    cx->ll = ll;
    cx->tab = 0;
    if (sc->gamma != FX_LEN_ONE) {
        core_ix tix = core_alloc(&fw->core, CORE_FRAME, 4 * SHADE_TAB_LEN + 2,
                                 "pass 2 level thresholds");
        int64_t *t = (int64_t *)vw_align64(core_ptr(&fw->core, tix));
        shade_thresholds(sc->gamma, sc->exposure, t);
        cx->tab = t;
    }
    cx->exposure = sc->exposure;
    cx->tolx = (fx_lux)sc->exposure * 256;
    cx->tolg = sc->gamma;
    cx->bg0 = (uint16_t)(sc->background[0] << 8 | sc->background[1]);
    cx->bg1 = sc->background[2];
    cx->ambient = (fx_lux)sc->ambient * 256; /* Q16.16 -> Q40.24 */
    for (int c = 0; c < 3; c++) {
        hint[c].lv = -1;
        hint[c].xa = INT64_MAX;
        hint[c].xb = INT64_MIN;
    }
    cx->hint = hint;
}

void shade_pass2(struct fw *fw)
{
    struct shade_ctx cx;
    struct shade_hint hint[3];
    shade_frame(fw, &cx, hint);
    for (int j = 0; j < HW_DSP_HEIGHT; j++)
        shade_row(&cx, j);
}
