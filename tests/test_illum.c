/* test-objs: fw/fixed fw/illum */
/*
 * test_illum.c -- lum_part against numerical quadrature, in long double, of
 * the original integral E = I Int sin(theta) cos(beta) / r^2 dl (PAPER.md
 * eq. 8), computed here by Gauss-Legendre on a mesh graded geometrically
 * towards the foot of the perpendicular (each piece at most half as wide as
 * its distance from the point, so 10 nodes give ~1e-15).
 *
 * Two references: "true" uses the exact lamp direction (q2 - q1)/|q2 - q1|;
 * "seen" uses the Q2.30 direction that lum_lamp_init stored, i.e. exactly
 * the geometry the firmware is given, and so measures its arithmetic alone.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>

#include "fixed.h"
#include "illum.h"

typedef long double ld;

#define RAND64_SEED 0x243f6a8885a308d3ULL
#include "rand64.h"
static ld urand(void) { return (ld)(rnd() >> 11) / 9007199254740992.0L; }
static ld logu(ld lo, ld hi) { return lo * powl(hi / lo, urand()); }

struct ref_geo {
    ld q1[3], dir[3], p[3], n[3], I;
};

static const ld GLX[5] = {0.148874338981631210884826001130L, 0.433395394129247190799265943166L,
                          0.679409568299024406234327365115L, 0.865063366688984510732096688423L,
                          0.973906528517171720077964012084L};
static const ld GLW[5] = {0.295524224714752870173892994651L, 0.269266719309996355091226921570L,
                          0.219086362515982043995534934228L, 0.149451349150580593145776339658L,
                          0.0666713443086881375935688098933L};

static ld integrand(const struct ref_geo *g, ld s, int absval)
{
    ld r[3], cr[3];
    for (int k = 0; k < 3; k++)
        r[k] = g->q1[k] + s * g->dir[k] - g->p[k];
    cr[0] = r[1] * g->dir[2] - r[2] * g->dir[1];
    cr[1] = r[2] * g->dir[0] - r[0] * g->dir[2];
    cr[2] = r[0] * g->dir[1] - r[1] * g->dir[0];
    ld rr = sqrtl(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    ld sint = sqrtl(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) / rr;
    ld cosb = (g->n[0] * r[0] + g->n[1] * r[1] + g->n[2] * r[2]) / rr;
    return g->I * sint * (absval ? 1.0L : cosb) / (rr * rr);
}

static ld gl(const struct ref_geo *g, ld a, ld b, int absval)
{
    ld c = (a + b) / 2, h = (b - a) / 2, s = 0;
    for (int i = 0; i < 5; i++)
        s += GLW[i] * (integrand(g, c - h * GLX[i], absval) + integrand(g, c + h * GLX[i], absval));
    return s * h;
}

/* Int over [s0, s1]; absval: with cos(beta) replaced by 1 (the scale) */
static ld ref_E(const struct ref_geo *g, ld s0, ld s1, int absval)
{
    ld d[3];
    for (int k = 0; k < 3; k++)
        d[k] = g->p[k] - g->q1[k];
    ld t0 = d[0] * g->dir[0] + d[1] * g->dir[1] + d[2] * g->dir[2];
    ld w2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - t0 * t0;
    ld rho = sqrtl(w2 > 0 ? w2 : 0);
    if (rho < 1e-12L)
        rho = 1e-12L;
    /* pieces graded towards t0: [a, b] with b - a <= 0.25 * dist */
    ld sum = 0, a = s0;
    while (a < s1) {
        ld dist = fmaxl(fabsl(a - t0), rho);
        ld step = 0.25L * dist;
        if (a < t0 && a + step > t0 - 0.25L * rho)
            step = fmaxl(t0 - a, 0.25L * rho);
        ld b = fminl(a + step, s1);
        /* moving away from t0 the distance grows: use the near end's */
        if (a < t0 && b > t0)
            b = fminl(t0 + 0.25L * rho, s1);
        sum += gl(g, a, b, absval);
        a = b;
    }
    return sum;
}

struct cfg {
    struct fx_vec q1, q2, p, n;
    int32_t I;
    struct lum_lamp l;
    struct lum_point pt;
    struct ref_geo tru, seen;
};

static int32_t q16(ld v) { return (int32_t)llroundl(v * 65536.0L); }

/* one unit of a lamp parameter (fixed.h: s and len in metres Q8.24) */
#define LP ((ld)(1 << FX_LAMP_FRAC))

static void cfg_setup(struct cfg *c, const ld q1[3], const ld q2[3], const ld p[3], const ld n[3],
                      ld I)
{
    c->q1 = (struct fx_vec){q16(q1[0]), q16(q1[1]), q16(q1[2])};
    c->q2 = (struct fx_vec){q16(q2[0]), q16(q2[1]), q16(q2[2])};
    c->p = (struct fx_vec){q16(p[0]), q16(p[1]), q16(p[2])};
    ld nn = sqrtl(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    c->n = (struct fx_vec){(int32_t)llroundl(n[0] / nn * 1073741824.0L),
                           (int32_t)llroundl(n[1] / nn * 1073741824.0L),
                           (int32_t)llroundl(n[2] / nn * 1073741824.0L)};
    c->I = q16(I);
    lum_lamp_init(&c->l, &c->q1, &c->q2, c->I);
    lum_point_init(&c->pt, &c->l, &c->p, &c->n, 0);
    ld D[3] = {(c->q2.x - c->q1.x) / 65536.0L, (c->q2.y - c->q1.y) / 65536.0L,
               (c->q2.z - c->q1.z) / 65536.0L};
    ld dl = sqrtl(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
    int32_t fq[3] = {c->q1.x, c->q1.y, c->q1.z}, fp[3] = {c->p.x, c->p.y, c->p.z},
            fn[3] = {c->n.x, c->n.y, c->n.z}, fd[3] = {c->l.dir.x, c->l.dir.y, c->l.dir.z};
    for (int k = 0; k < 3; k++) {
        c->tru.q1[k] = c->seen.q1[k] = fq[k] / 65536.0L;
        c->tru.p[k] = c->seen.p[k] = fp[k] / 65536.0L;
        c->tru.n[k] = c->seen.n[k] = fn[k] / 1073741824.0L;
        c->tru.dir[k] = D[k] / dl;
        c->seen.dir[k] = fd[k] / 1073741824.0L;
    }
    ld sl = sqrtl(c->seen.dir[0] * c->seen.dir[0] + c->seen.dir[1] * c->seen.dir[1] +
                  c->seen.dir[2] * c->seen.dir[2]);
    for (int k = 0; k < 3; k++)
        c->seen.dir[k] /= sl;
    c->tru.I = c->seen.I = c->I / 65536.0L;
}

/* the range of s (Q8.24) in front of the point's plane, rounded inwards;
 * returns 0 when empty */
static int cfg_front(const struct cfg *c, int32_t *lo, int32_t *hi)
{
    const struct ref_geo *g = &c->tru;
    ld f0 = 0, fs = 0;
    for (int k = 0; k < 3; k++) {
        f0 += g->n[k] * (g->q1[k] - g->p[k]);
        fs += g->n[k] * g->dir[k];
    }
    ld a = 0, b = c->l.len / LP;
    if (fabsl(fs) < 1e-15L) {
        if (f0 <= 0)
            return 0;
    } else {
        ld r = -f0 / fs; /* f(s) = f0 + s fs >= 0 */
        if (fs > 0)
            a = fmaxl(a, r + 1e-4L);
        else
            b = fminl(b, r - 1e-4L);
    }
    if (b <= a)
        return 0; /* (and b may be far below 0: out of Q8.24's range) */
    *lo = (int32_t)ceill(a * LP);
    *hi = (int32_t)floorl(b * LP);
    if (*hi > c->l.len)
        *hi = c->l.len;
    return *hi > *lo;
}

struct stats {
    ld worst_seen, worst_true, worst_paper;
    int n;
};

/* lum_part in both modes against both references */
static void check_part(struct cfg *c, int32_t s0, int32_t s1, struct stats *st, ld tol_true,
                       ld tol_paper)
{
    ld a = s0 / LP, b = s1 / LP;
    ld et = ref_E(&c->tru, a, b, 0), es = ref_E(&c->seen, a, b, 0);
    ld scale = ref_E(&c->tru, a, b, 1); /* E with every element facing */
    ld lsb = 1.0L / 16777216.0L;
    ld ex = lum_part(&c->pt, &c->l, s0, s1, LUM_EXACT) * lsb;
    ld pa = lum_part(&c->pt, &c->l, s0, s1, LUM_PAPER) * lsb;
    /* tolerances: relative, plus an absolute floor for results that are
     * small by cancellation (a lamp nearly in the point's plane): the
     * inputs' own Q2.30 quantisation moves E by ~1e-9 of the scale */
    ld ts = 1e-9L * fabsl(es) + 1e-12L * scale + 2 * lsb;
    ld tt = tol_true * fabsl(et) + 1e-9L * scale + 2 * lsb;
    ld tp = tol_paper * fabsl(et) + 1e-6L * scale + 2 * lsb;
    ld ds = fabsl(ex - es), dt = fabsl(ex - et), dp = fabsl(pa - et);
    if (fabsl(et) > 1e-3L * scale && fabsl(et) > 100.0L) { /* LSB below 6e-10 */ /* a relative error means something */
        if (ds / fabsl(es) > st->worst_seen)
            st->worst_seen = ds / fabsl(es);
        if (dt / fabsl(et) > st->worst_true)
            st->worst_true = dt / fabsl(et);
        if (dp / fabsl(et) > st->worst_paper)
            st->worst_paper = dp / fabsl(et);
    }
    st->n++;
    if (ds > ts || dt > tt || dp > tp)
        print_message("part [%Lg, %Lg] E exact %.12Lg paper %.12Lg ref seen %.12Lg true %.12Lg "
                      "scale %Lg p=(%Lg %Lg %Lg) n=(%Lg %Lg %Lg) q1=(%Lg %Lg %Lg) "
                      "dir=(%Lg %Lg %Lg)\n",
                      a, b, ex, pa, es, et, scale, c->tru.p[0], c->tru.p[1], c->tru.p[2],
                      c->tru.n[0], c->tru.n[1], c->tru.n[2], c->tru.q1[0], c->tru.q1[1],
                      c->tru.q1[2], c->tru.dir[0], c->tru.dir[1], c->tru.dir[2]);
    if (ds > ts || dt > tt || dp > tp)
        print_message("raw: q1 %d %d %d dir %d %d %d p %d %d %d n %d %d %d s %d %d I %d\n",
                      c->q1.x, c->q1.y, c->q1.z, c->l.dir.x, c->l.dir.y, c->l.dir.z, c->p.x,
                      c->p.y, c->p.z, c->n.x, c->n.y, c->n.z, s0, s1, c->I);
    assert_true(ds <= ts);
    assert_true(dt <= tt);
    assert_true(dp <= tp);
}

static void report(const char *what, const struct stats *st)
{
    print_message("%s: %d parts, worst rel. error exact/seen %.3Lg exact/true %.3Lg paper %.3Lg\n",
                  what, st->n, st->worst_seen, st->worst_true, st->worst_paper);
}

static void rand_unit(ld v[3])
{
    ld n;
    do {
        for (int k = 0; k < 3; k++)
            v[k] = 2 * urand() - 1;
        n = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    } while (n > 1 || n < 1e-4L);
    n = sqrtl(n);
    for (int k = 0; k < 3; k++)
        v[k] /= n;
}

/* a room-sized random configuration: lamp 0.1-3 m, rho 1 cm - 20 m */
static void rand_cfg(struct cfg *c)
{
    ld q1[3], dir[3], q2[3], p[3], n[3], perp[3];
    for (int k = 0; k < 3; k++)
        q1[k] = 6 * urand() - 3;
    rand_unit(dir);
    ld len = logu(0.1L, 3.0L);
    for (int k = 0; k < 3; k++)
        q2[k] = q1[k] + len * dir[k];
    ld rho = logu(0.01L, 20.0L);
    ld along = (urand() * 1.6L - 0.3L) * len * (rnd() % 4 == 0 ? 4 : 1);
    rand_unit(perp);
    ld dp = perp[0] * dir[0] + perp[1] * dir[1] + perp[2] * dir[2];
    for (int k = 0; k < 3; k++)
        perp[k] -= dp * dir[k];
    ld pn = sqrtl(perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2]);
    for (int k = 0; k < 3; k++)
        p[k] = q1[k] + along * dir[k] + rho * perp[k] / pn;
    rand_unit(n);
    cfg_setup(c, q1, q2, p, n, logu(10, 3000));
}

static void test_illum_random_configurations(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    int done = 0;
    while (done < 3000) {
        struct cfg c;
        rand_cfg(&c);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi))
            continue;
        check_part(&c, lo, hi, &st, 1e-5L, 1e-2L);
        done++;
    }
    report("random", &st);
}

static void test_illum_clipped_parts(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    int done = 0;
    while (done < 2000) {
        struct cfg c;
        rand_cfg(&c);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi))
            continue;
        int32_t a = lo + (int32_t)(rnd() % (uint64_t)(hi - lo));
        int32_t b = a + 1 + (int32_t)(rnd() % (uint64_t)(hi - a));
        check_part(&c, a, b, &st, 1e-5L, 1e-2L);
        done++;
    }
    report("clipped", &st);
}

static void test_illum_tiny_parts(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    int done = 0;
    while (done < 2000) {
        struct cfg c;
        rand_cfg(&c);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi) || hi - lo < 5000)
            continue;
        int32_t w = 1 + (int32_t)(rnd() % 4096); /* 60 nm to 0.25 mm */
        int32_t a = lo + (int32_t)(rnd() % (uint64_t)(hi - lo - w));
        check_part(&c, a, a + w, &st, 1e-5L, 1e-2L);
        done++;
    }
    report("tiny", &st);
}

/* normal perpendicular to the lamp (g = 0): a horizontal tube above a floor
 * point looking up, any position along and across */
static void test_illum_parallel_case(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    for (int i = 0; i < 2000; i++) {
        ld z = logu(0.02L, 8.0L), len = logu(0.1L, 3.0L);
        ld q1[3] = {-1, 0.5L, z}, q2[3] = {-1 + len, 0.5L, z};
        ld p[3] = {-1 + (urand() * 3 - 1) * len, 0.5L + (urand() - 0.5L) * 2 * z, 0};
        ld n[3] = {0, 0, 1};
        struct cfg c;
        cfg_setup(&c, q1, q2, p, n, 253);
        assert_true(c.pt.g == 0); /* g is exactly 0 */
        int32_t lo, hi;
        assert_true(cfg_front(&c, &lo, &hi));
        int32_t a = lo, b = hi;
        if (i & 1) {
            a = lo + (int32_t)(rnd() % (uint64_t)(hi - lo));
            b = a + 1 + (int32_t)(rnd() % (uint64_t)(hi - a));
        }
        check_part(&c, a, b, &st, 1e-5L, 1e-2L);
    }
    report("parallel (g = 0)", &st);
}

/* normal parallel to the lamp (h = 0): a vertical tube above the plane of a
 * point whose normal points up */
static void test_illum_perpendicular_case(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    for (int i = 0; i < 2000; i++) {
        ld z = logu(0.01L, 5.0L), len = logu(0.1L, 3.0L);
        ld q1[3] = {0.25L, -0.5L, z}, q2[3] = {0.25L, -0.5L, z + len};
        ld ang = urand() * 6.283185307L, rho = logu(0.01L, 20.0L);
        ld p[3] = {0.25L + rho * cosl(ang), -0.5L + rho * sinl(ang), 0};
        ld n[3] = {0, 0, 1};
        struct cfg c;
        cfg_setup(&c, q1, q2, p, n, 253);
        int32_t lo, hi;
        assert_true(cfg_front(&c, &lo, &hi));
        check_part(&c, lo, hi, &st, 1e-5L, 1e-2L);
    }
    report("perpendicular (h = 0)", &st);
}

/* a 60 m tube seen from its middle: E -> pi I / (2 rho) */
static void test_illum_infinite_tube_limit(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    for (int i = 0; i < 200; i++) {
        ld rho = logu(0.005L, 0.5L);
        ld q1[3] = {-30, 0, 2}, q2[3] = {30, 0, 2};
        ld p[3] = {(urand() - 0.5L) * 0.2L, 0, 2 - rho}, n[3] = {0, 0, 1};
        struct cfg c;
        cfg_setup(&c, q1, q2, p, n, 100);
        ld rr = 2 - c.p.z / 65536.0L;
        ld want = 3.14159265358979323846L * 100 / (2 * rr);
        ld ex = lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT) / 16777216.0L;
        ld pa = lum_part(&c.pt, &c.l, 0, c.l.len, LUM_PAPER) / 16777216.0L;
        /* the finite tube falls short of the limit by (2/pi)(2/3)(rho/x)^3
         * at each end (x >= 29.9 m) */
        ld def = 2 * (2 / 3.14159265L) * (2 / 3.0L) * powl(rr / 29.9L, 3);
        if (fabsl(ex - want) / want > def + 1e-8L)
            print_message("tube rho %Lg exact %.12Lg want %.12Lg\n", rr, ex, want);
        assert_true(fabsl(ex - want) / want <= def + 1e-8L);
        assert_true(fabsl(pa - want) / want <= 1e-2L);
        check_part(&c, 0, c.l.len, &st, 1e-5L, 1e-2L);
    }
    report("infinite tube", &st);
}

/* far points: rho up to 30 m and points far beyond the ends, nearly on axis */
static void test_illum_far_points(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    int done = 0;
    while (done < 2000) {
        ld len = logu(0.1L, 3.0L);
        ld q1[3] = {-15, 0, 0}, q2[3] = {-15 + len, 0, 0};
        ld p[3], n[3];
        if (done & 1) { /* beyond the end, near the axis */
            ld x = -15 + len + logu(0.5L, 40.0L);
            if (x > 30)
                x = 30;
            ld off = logu(0.01L, 2.0L), ang = urand() * 6.2832L;
            p[0] = x;
            p[1] = off * cosl(ang);
            p[2] = off * sinl(ang);
        } else { /* far to the side */
            ld r = logu(5.0L, 30.0L), ang = urand() * 6.2832L;
            p[0] = -15 + urand() * 45;
            p[1] = r * cosl(ang) * 0.99L;
            p[2] = r * sinl(ang) * 0.99L;
            if (fabsl(p[1]) > 31 || fabsl(p[2]) > 31)
                continue;
        }
        rand_unit(n);
        struct cfg c;
        cfg_setup(&c, q1, q2, p, n, 253);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi))
            continue;
        check_part(&c, lo, hi, &st, 1e-5L, 1e-2L);
        done++;
    }
    report("far", &st);
}

/* very short (1 mm) to very long (50 m) lamps, points anywhere in the room */
static void test_illum_lamp_lengths(void **st_)
{
    (void)st_;
    struct stats st = {0, 0, 0, 0};
    int done = 0;
    while (done < 2000) {
        ld q1[3], dir[3], q2[3], p[3], n[3];
        ld len = logu(0.001L, 50.0L);
        rand_unit(dir);
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            q1[k] = -len / 2 * dir[k] + (urand() - 0.5L);
            q2[k] = q1[k] + len * dir[k];
            p[k] = (urand() - 0.5L) * 10;
            ok &= fabsl(q1[k]) < 31 && fabsl(q2[k]) < 31;
        }
        if (!ok)
            continue;
        rand_unit(n);
        struct cfg c;
        cfg_setup(&c, q1, q2, p, n, 253);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi))
            continue;
        check_part(&c, lo, hi, &st, 1e-5L, 1e-2L);
        done++;
    }
    report("lamp lengths", &st);
}

/* the parts of a lamp add up to the whole, in both modes */
static void test_illum_parts_add_up(void **st_)
{
    (void)st_;
    int done = 0;
    while (done < 2000) {
        struct cfg c;
        rand_cfg(&c);
        int32_t lo, hi;
        if (!cfg_front(&c, &lo, &hi) || hi - lo < 4)
            continue;
        int32_t m = lo + 1 + (int32_t)(rnd() % (uint64_t)(hi - lo - 2));
        for (int mode = 0; mode < 2; mode++) {
            fx_lux w = lum_part(&c.pt, &c.l, lo, hi, (enum lum_mode)mode);
            fx_lux a = lum_part(&c.pt, &c.l, lo, m, (enum lum_mode)mode);
            fx_lux b = lum_part(&c.pt, &c.l, m, hi, (enum lum_mode)mode);
            ld tol = mode == LUM_EXACT ? 2e-9L * (ld)w + 3 : 1e-2L * (ld)w + 3;
            assert_true(fabsl((ld)(a + b - w)) <= tol);
        }
        done++;
    }
}

/* any coordinates within the scene limits, any unit normal, any part:
 * no overflow (the sanitizers watch), 0 <= E <= LUM_SAT */
static void test_illum_extreme_inputs_stay_in_range(void **st_)
{
    (void)st_;
    const int32_t lim = FX_COORD_MAX_M * FX_LEN_ONE;
    for (int i = 0; i < 20000; i++) {
        int32_t v[9];
        for (int k = 0; k < 9; k++) {
            v[k] = (int32_t)(rnd() % (uint64_t)(2 * lim + 1)) - lim;
            if (rnd() % 8 == 0)
                v[k] = (rnd() & 1) ? lim : -lim;
            if (rnd() % 8 == 0)
                v[k] = (int32_t)(rnd() % 5) - 2;
        }
        struct fx_vec q1 = {v[0], v[1], v[2]}, q2 = {v[3], v[4], v[5]}, p = {v[6], v[7], v[8]};
        if (i % 5 == 0)
            p = q1; /* on the lamp's end */
        ld n3[3];
        rand_unit(n3);
        struct fx_vec n = {(int32_t)(n3[0] * 1073741823.0L), (int32_t)(n3[1] * 1073741823.0L),
                           (int32_t)(n3[2] * 1073741823.0L)};
        struct lum_lamp l;
        struct lum_point pt;
        lum_lamp_init(&l, &q1, &q2, (int32_t)(rnd() % (32768u << 16)));
        lum_point_init(&pt, &l, &p, &n, 0);
        int32_t a = l.len ? (int32_t)(rnd() % (uint64_t)l.len) : 0;
        int32_t b = a + (l.len > a ? (int32_t)(rnd() % (uint64_t)(l.len - a + 1)) : 0);
        for (int mode = 0; mode < 2; mode++) {
            fx_lux e = lum_part(&pt, &l, a, b, (enum lum_mode)mode);
            assert_true(e >= 0 && e <= LUM_SAT);
            e = lum_part(&pt, &l, 0, l.len, (enum lum_mode)mode);
            assert_true(e >= 0 && e <= LUM_SAT);
        }
    }
}

/* P on the lamp's line: 0 beyond the ends, saturated on the tube */
static void test_illum_on_lamp_line(void **st_)
{
    (void)st_;
    ld q1[3] = {0, 0, 2}, q2[3] = {1.2L, 0, 2}, n[3] = {0, 0, -1};
    ld beyond[3] = {2, 0, 2}, on[3] = {0.6L, 0, 2}, near[3] = {2, 0, 2.0001L};
    struct cfg c;
    cfg_setup(&c, q1, q2, beyond, n, 253);
    assert_int_equal(lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT), 0);
    assert_int_equal(lum_part(&c.pt, &c.l, 0, c.l.len, LUM_PAPER), 0);
    cfg_setup(&c, q1, q2, on, n, 253);
    assert_true(lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT) == LUM_SAT);
    assert_true(lum_part(&c.pt, &c.l, 0, 1000 << 8, LUM_EXACT) == 0); /* part away from P */
    /* a point just off the axis beyond the end: the limit is continuous */
    ld n2[3] = {-1, 0, 0};
    cfg_setup(&c, q1, q2, near, n2, 253);
    fx_lux e = lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT);
    ld want = ref_E(&c.seen, 0, c.l.len / LP, 0);
    assert_true(fabsl(e / 16777216.0L - want) <= 1e-9L * want + 1e-7L);
    assert_int_equal(lum_part(&c.pt, &c.l, 100, 100, LUM_EXACT), 0);
    assert_int_equal(lum_part(&c.pt, &c.l, 100, 50, LUM_EXACT), 0);
}

/* Fixed inputs with the outputs the Q60 code before perf-lum2 gave (golden
 * values).  perf-lum2 computes t0 in Q50 instead of Q46 and no longer clamps
 * g, eta at 1 (a Q2.30 normal may exceed unit length by 4e-9), so bits move
 * by up to ~5e-12 relative: each output is checked against lum_closed (the
 * stored geometry in long double) within the header's bounds, and against
 * the old value within the same bound. */
struct golden_cfg {
    struct fx_vec q1, q2, p, n;
    int32_t I;
    struct {
        int32_t s0, s1;
        int64_t exact, paper;
    } part[4];
};
static const struct golden_cfg golden[24] = {
    {{0, 0, 131072}, {78643, 0, 131072}, {39321, 65536, 0}, {0, 0, 1073741824}, 16580608,
     {{0, 78643, 870078765LL, 870066059LL},
      {26214, 26215, 11403LL, 11403LL},
      {39314, 39330, 185377LL, 185377LL},
      {39321, 78638, 434994013LL, 434987666LL}}},
    {{0, 0, 131072}, {78643, 0, 131072}, {200000, 30000, 0}, {0, 0, 1073741824}, 16580608,
     {{0, 78643, 212074222LL, 212074222LL},
      {26214, 26215, 2103LL, 2103LL},
      {39221, 39421, 508834LL, 508834LL},
      {1, 78642, 212068213LL, 212068213LL}}},
    {{0, 0, 131072}, {78643, 0, 131072}, {39321, 0, 131071}, {0, 0, 1073741824}, 16580608,
     {{0, 78643, 436958533023238LL, 436958533023238LL},
      {26214, 26215, 0LL, 0LL},
      {39314, 39330, 436569339393227LL, 436569339393227LL},
      {39321, 78638, 218479266511619LL, 218479266511619LL}}},
    {{0, 0, 131072}, {78643, 0, 131072}, {39321, 3, 131072}, {0, -1073741824, 0}, 16580608,
     {{0, 78643, 145652844341053LL, 145652844341053LL},
      {26214, 26215, 0LL, 0LL},
      {39314, 39330, 142659045717741LL, 142659045717741LL},
      {39321, 78638, 72826422170526LL, 72826422170526LL}}},
    {{0, 0, 131072}, {78643, 0, 131072}, {39321, 0, 0}, {1073741824, 0, 0}, 16580608,
     {{0, 78643, 4089LL, 4089LL},
      {26214, 26215, 0LL, 1587LL},
      {39314, 39330, 2LL, 2LL},
      {39321, 78638, 87599819LL, 87599819LL}}},
    {{0, 0, 131072}, {78643, 0, 131072}, {39321, 0, 0}, {0, 759250125, 759250125}, 16580608,
     {{0, 78643, 850426999LL, 850396843LL},
      {26214, 26215, 11224LL, 11224LL},
      {39314, 39330, 183192LL, 183192LL},
      {39321, 78638, 425170133LL, 425155070LL}}},
    {{-2097152, -2097152, -2097152}, {2097152, 2097152, 2097152}, {2097152, -2097152, 0}, {0, 0, 1073741824}, 2147483647,
     {{0, 7264748, 171LL, 171LL},
      {2421582, 2421583, 0LL, 709LL},
      {3632366, 3632382, 0LL, 0LL},
      {3632373, 7264743, 2104093521LL, 2104093521LL}}},
    {{-2097152, -2097152, -2097152}, {2097152, 2097152, 2097152}, {-2097152, 2097152, 2097152}, {619925131, -619925131, -619925131}, 2147483647,
     {{0, 7264748, 13050448468LL, 13050431503LL},
      {2421582, 2421583, 1609LL, 1609LL},
      {4843158, 4843174, 46341LL, 46341LL},
      {4843165, 7264743, 4805819547LL, 4805791292LL}}},
    {{100, 200, 300}, {104, 197, 301}, {-2097152, 2097152, -2097152}, {0, -1073741824, 0}, 65536,
     {{0, 5, 0LL, 0LL},
      {1, 2, 0LL, 0LL},
      {0, 5, 0LL, 0LL},
      {1, 4, 0LL, 0LL}}},
    {{65536, 65536, 196608}, {65537, 65536, 196608}, {65536, 65536, 0}, {0, 0, 1073741824}, 32768000,
     {{0, 1, 14222LL, 14222LL},
      {0, 1, 14222LL, 14222LL},
      {0, 1, 14222LL, 14222LL},
      {1, 0, 0LL, 0LL}}},
    {{-1522383, 539285, 519124}, {-741692, 436922, -1523988}, {1396180, -806313, -1905446}, {-974178591, -424305091, 154475777}, 1918255271,
     {{0, 2189581, 3301848198LL, 3301751686LL},
      {729860, 729861, 1090LL, 1090LL},
      {1094690, 1094890, 280050LL, 280050LL},
      {1, 2189580, 3301844806LL, 3301748293LL}}},
    {{824062, 1824751, -206286}, {1660459, -585331, 1659983}, {1026815, -484267, 158313}, {706005633, 688259383, 425178281}, 1916371732,
     {{0, 3160857, 33317842824LL, 33317991970LL},
      {1053619, 1053620, 7730LL, 7730LL},
      {2029488, 2029504, 327000LL, 327000LL},
      {2029495, 3160852, 14691780866LL, 14691712441LL}}},
    {{-48527, 1205794, -1794759}, {-185, 1186538, -1794759}, {291751, -81451, 197210}, {660103674, 743894879, -404728368}, 1112163458,
     {{0, 52036, 97409213LL, 97409213LL},
      {17345, 17346, 1860LL, 1860LL},
      {25918, 26118, 374393LL, 374393LL},
      {1, 52035, 97405470LL, 97405469LL}}},
    {{-1846950, 383665, -761661}, {-992063, 1270925, 88909}, {-1419517, 827332, -336396}, {-643180569, -669205884, 539818250}, 230432299,
     {{0, 1497174, 81302065140365LL, 81306116596120LL},
      {499058, 499059, 5LL, 5LL},
      {748584, 748600, 18722835429181LL, 18724241646164LL},
      {748591, 1497169, 22535970501445LL, 22535724396624LL}}},
    {{-982666, 837654, -333586}, {21690, -696893, 249049}, {-35679, 1050111, -1176126}, {-204604579, -552907981, 897413636}, 1975533625,
     {{0, 1924326, 20938075129LL, 20938404926LL},
      {641442, 641443, 14804LL, 14804LL},
      {69728, 69744, 259281LL, 259281LL},
      {69735, 1924321, 19831669045LL, 19831890273LL}}},
    {{1056022, -1325358, 547117}, {842099, -1314558, 547117}, {-1831078, -749018, -1661230}, {490832481, 624072721, 722868049}, 1436631214,
     {{0, 214195, 168642700LL, 168642695LL},
      {71398, 71399, 767LL, 767LL},
      {106997, 107197, 157312LL, 157312LL},
      {1, 214194, 168641122LL, 168641117LL}}},
    {{1232504, -1092488, -670107}, {-1841617, -1632979, 1755115}, {1855430, -34899, -1749922}, {47529119, -764069801, 752900940}, 160912431,
     {{0, 3952727, 420558645LL, 420605406LL},
      {1317575, 1317576, 95LL, 95LL},
      {1976263, 1976463, 9737LL, 9737LL},
      {0, 3952722, 420558588LL, 420605349LL}}},
    {{1184544, 587145, 1913114}, {-2018853, -1049154, 1233407}, {-417102, -230962, 1573316}, {-536432889, -300124465, -880390007}, 405075440,
     {{0, 3660769, 160904050171928LL, 160908338369758LL},
      {1220256, 1220257, 0LL, 0LL},
      {1830302, 1830318, 36712953243243LL, 36714915655765LL},
      {1830309, 3660764, 135370631164352LL, 135375659982243LL}}},
    {{317159, -276426, 1549192}, {186782, -248182, 1549192}, {1522456, -278648, 748698}, {-620441211, -71902446, 873386653}, 1939403664,
     {{0, 133401, 994533936LL, 994535400LL},
      {44467, 44468, 7741LL, 7741LL},
      {66600, 66800, 1486869LL, 1486869LL},
      {0, 133396, 994500955LL, 994502418LL}}},
    {{1139701, 1416129, -1001123}, {-1535529, -1333304, -523494}, {1297016, -779314, 314900}, {532576815, 231540560, -903145840}, 1750909895,
     {{0, 3865794, 4225907675LL, 4225917649LL},
      {1288598, 1288599, 2568LL, 2568LL},
      {1615169, 1615185, 31657LL, 31657LL},
      {1615176, 3865789, 162721278LL, 162543104LL}}},
    {{-1791723, -1949465, 2045578}, {847908, -289125, -677298}, {1094304, 854621, 2042046}, {-28127688, -189192667, -1056568252}, 2105707745,
     {{0, 4139859, 9766339598LL, 9766485231LL},
      {1379953, 1379954, 1310LL, 1310LL},
      {2967098, 2967114, 62689LL, 62689LL},
      {2967105, 4139854, 4676829763LL, 4677111251LL}}},
    {{1854014, -1524268, -947857}, {1659547, -1568577, -947857}, {1756772, -1546387, -947918}, {-7807059, -1021248666, -331529358}, 2122876546,
     {{0, 199451, 165576132992571LL, 165580596459103LL},
      {66483, 66484, 0LL, 0LL},
      {99718, 99734, 23560317076324LL, 23561813770789LL},
      {99725, 199446, 138822824715267LL, 138828006457541LL}}},
    {{-1119998, 1659418, 2069606}, {-1684636, 1095508, 647980}, {-1132832, 96481, 1705144}, {149843589, 917163709, 537846755}, 956556055,
     {{0, 1630286, 7497999607LL, 7498129089LL},
      {543428, 543429, 6364LL, 6364LL},
      {862866, 862882, 87644LL, 87644LL},
      {862873, 1630281, 2376037866LL, 2375883970LL}}},
    {{722122, -626064, 992032}, {-1570866, 716577, 694440}, {419975, 940955, 1216440}, {-730709076, -198382385, 761334472}, 1548565656,
     {{0, 2673769, 8461785145LL, 8461736800LL},
      {891256, 891257, 3829LL, 3829LL},
      {1021016, 1021032, 74057LL, 74057LL},
      {1021023, 2673764, 6789894364LL, 6790035206LL}}},
};

/* E and Es (lux) for the stored geometry of lamp l, point p, normal n (raw
 * Q2.30, not renormalised, as lum_point_init takes it), part [s0, s1]: the
 * closed form of illum.c's header in long double, with the same
 * cancellation-free forms of A and D - sin D.  Returns 0 when the part is
 * empty or not wholly in front of the point's plane, or p is on the lamp's
 * line. */
/* The same in long double geometry: lamp from q1 (metres) along L (any
 * length), point p, normal N (any length: taken as given, like the Q2.30
 * one), part [a, b] metres from q1. */
static int lum_closed_ld(const ld q1[3], const ld Lr[3], const ld p[3], const ld N[3], ld I, ld a,
                         ld b, ld *E, ld *Es)
{
    ld L[3] = {Lr[0], Lr[1], Lr[2]};
    ld ll = sqrtl(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
    if (ll == 0 || b <= a)
        return 0;
    for (int k = 0; k < 3; k++)
        L[k] /= ll;
    ld d[3] = {p[0] - q1[0], p[1] - q1[1], p[2] - q1[2]};
    ld t0 = d[0] * L[0] + d[1] * L[1] + d[2] * L[2];
    ld c[3] = {d[1] * L[2] - d[2] * L[1], d[2] * L[0] - d[0] * L[2], d[0] * L[1] - d[1] * L[0]};
    ld rho2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2], rho = sqrtl(rho2);
    ld g = N[0] * L[0] + N[1] * L[1] + N[2] * L[2];
    ld h = 0;
    for (int k = 0; k < 3; k++)
        h += N[k] * (t0 * L[k] - d[k]);
    ld x1 = a - t0, x2 = b - t0, dx = b - a;
    if (rho == 0 || h + g * x1 < 0 || h + g * x2 < 0)
        return 0;
    ld r1 = sqrtl(x1 * x1 + rho2), r2 = sqrtl(x2 * x2 + rho2), R = r1 * r2, x12 = x1 * x2;
    ld A = x12 > 0 ? (rho2 * (x1 * x1 + x2 * x2 + rho2) / (R + x12) + rho2) / R
                   : (R - x12 + rho2) / R;
    ld D = atan2l(rho * dx, rho2 + x12), DmS;
    if (D < 0.01L) {
        ld D2 = D * D;
        DmS = D * D2 * (1.0L / 6 - D2 * (1.0L / 120 - D2 * (1.0L / 5040 - D2 / 362880)));
    } else {
        DmS = D - sinl(D);
    }
    ld eta = h / rho;
    *E = I / 2 * (eta * DmS / rho + (eta * A + g * rho * (x1 + x2) / R) * dx / R);
    *Es = I * (x2 / r2 - x1 / r1) / rho;
    return 1;
}

static int lum_closed(const struct lum_lamp *l, const struct fx_vec *p, const struct fx_vec *n,
                      int32_t s0, int32_t s1, ld *E, ld *Es)
{
    /* l->q1 is in Q16.16 mm (illum.h) */
    ld q1[3] = {l->q1.x / 65536000.0L, l->q1.y / 65536000.0L, l->q1.z / 65536000.0L};
    ld L[3] = {l->dir.x, l->dir.y, l->dir.z};
    ld pp[3] = {p->x / 65536.0L, p->y / 65536.0L, p->z / 65536.0L};
    ld N[3] = {n->x / 1073741824.0L, n->y / 1073741824.0L, n->z / 1073741824.0L};
    return lum_closed_ld(q1, L, pp, N, l->intensity / 65536.0L, s0 / LP, s1 / LP, E, Es);
}

/* lum_part within the header's bounds of lum_closed; old, when >= 0, an
 * earlier output that must be within the same bound (of the reference) */
static void check_closed(const struct lum_lamp *l, const struct lum_point *pt,
                         const struct fx_vec *p, const struct fx_vec *n, int32_t s0, int32_t s1,
                         fx_lux old_exact, fx_lux old_paper)
{
    fx_lux e = lum_part(pt, l, s0, s1, LUM_EXACT), f = lum_part(pt, l, s0, s1, LUM_PAPER);
    assert_true(e >= 0 && f >= 0);
    ld E, Es;
    if (!lum_closed(l, p, n, s0, s1, &E, &Es) || E > 1e9L) /* behind, on the line, saturated */
        return;
    ld lsb = 1.0L / 16777216.0L, ex = e * lsb, pa = f * lsb;
    ld te = 1e-9L * E + 1e-12L * Es + 2 * lsb, tp = 5e-3L * E + 1e-6L * Es + 2 * lsb;
    int bad = fabsl(ex - E) > te || fabsl(pa - E) > tp ||
              (old_exact >= 0 && fabsl(old_exact * lsb - ex) > 2 * te) ||
              (old_paper >= 0 && fabsl(old_paper * lsb - pa) > 2 * te + 1e-3L * E);
    if (bad)
        print_message("closed form: s %d %d: exact %.15Lg paper %.15Lg ref %.15Lg Es %Lg "
                      "(old %lld %lld)\n", s0, s1, ex, pa, E, Es, (long long)old_exact,
                      (long long)old_paper);
    assert_false(bad);
}

static void test_illum_golden_values(void **st_)
{
    (void)st_;
    for (int i = 0; i < (int)(sizeof golden / sizeof golden[0]); i++) {
        const struct golden_cfg *g = &golden[i];
        struct lum_lamp l;
        struct lum_point pt;
        lum_lamp_init(&l, &g->q1, &g->q2, g->I);
        lum_point_init(&pt, &l, &g->p, &g->n, 0);
        for (int k = 0; k < 4; k++) {
            /* the parts were Q16.16 when the values were taken: the same
             * metres in Q8.24, the same x1, x2 of lum_part; a part that
             * ended at the old Q16.16 length may now lie past len's finer
             * rounding: it ends at len, and the old value is not its */
            int32_t s0 = g->part[k].s0 << 8, s1 = g->part[k].s1 << 8;
            int past = s1 > l.len;
            check_closed(&l, &pt, &g->p, &g->n, s0 > l.len ? l.len : s0, past ? l.len : s1,
                         past ? -1 : g->part[k].exact, past ? -1 : g->part[k].paper);
        }
    }
}

/* Random configurations from a fixed xorshift sequence (once the input of a
 * bit-locking hash of the Q60 code; perf-lum2 moved bits by design, so each
 * output is now checked against lum_closed within the header's bounds):
 * random lamps and points within the scene limits, points near the lamp's
 * line, normals facing the lamp's middle, parts over the whole lamp, a random
 * piece, around the foot of the perpendicular and a 1-unit piece. */
static void test_illum_golden_hash(void **st_)
{
    (void)st_;
    const int n = 20000;
    uint64_t s = 0x2545f4914f6cdd1dULL;
#define GOLDEN_RND() (s ^= s << 13, s ^= s >> 7, s ^= s << 17, s)
#define GOLDEN_R(lim) ((int32_t)(GOLDEN_RND() % (uint64_t)(2 * (int64_t)(lim) + 1)) - (int32_t)(lim))
    const int32_t lim = 32 << 16, u = 1 << 30;
    for (int i = 0; i < n; i++) {
        struct fx_vec q1 = {GOLDEN_R(lim), GOLDEN_R(lim), GOLDEN_R(lim)}, q2, p, nv;
        int64_t r = (int64_t)1 << (GOLDEN_RND() % 22 + 1);
        q2.x = q1.x + GOLDEN_R(r);
        q2.y = q1.y + GOLDEN_R(r);
        q2.z = q1.z + GOLDEN_R(r);
        if (i % 4 == 0) { /* near the lamp's line */
            int64_t t = (int64_t)(GOLDEN_RND() % 1025) - 256, off = (int64_t)1 << (GOLDEN_RND() % 20);
            p.x = (int32_t)(q1.x + (q2.x - q1.x) * t / 512 + GOLDEN_R(off));
            p.y = (int32_t)(q1.y + (q2.y - q1.y) * t / 512 + GOLDEN_R(off));
            p.z = (int32_t)(q1.z + (q2.z - q1.z) * t / 512 + GOLDEN_R(off));
        } else {
            p.x = GOLDEN_R(lim);
            p.y = GOLDEN_R(lim);
            p.z = GOLDEN_R(lim);
        }
        /* a normal with components of one scale (not unit: any Q2.30 is taken) */
        nv.x = GOLDEN_R(u / 2);
        nv.y = GOLDEN_R(u / 2);
        nv.z = GOLDEN_R(u / 2);
        int64_t mx = ((int64_t)q1.x + q2.x) / 2 - p.x, my = ((int64_t)q1.y + q2.y) / 2 - p.y,
                mz = ((int64_t)q1.z + q2.z) / 2 - p.z;
        if (mx * (nv.x >> 8) + my * (nv.y >> 8) + mz * (nv.z >> 8) < 0) {
            nv.x = -nv.x;
            nv.y = -nv.y;
            nv.z = -nv.z;
        }
        int32_t I = (int32_t)(GOLDEN_RND() % 0x7fffffffu) + 1;
        struct lum_lamp l;
        struct lum_point pt;
        lum_lamp_init(&l, &q1, &q2, I);
        lum_point_init(&pt, &l, &p, &nv, 0);
        int32_t len = l.len, t0 = (int32_t)(pt.t0 >> 26); /* Q50 -> Q8.24 */
        int32_t a = len ? (int32_t)(GOLDEN_RND() % (uint64_t)len) : 0;
        int32_t b = a + (int32_t)(GOLDEN_RND() % (uint64_t)(len - a + 1));
        int32_t f0 = t0 - (int32_t)(GOLDEN_RND() % (4096 << 8)),
                f1 = t0 + (int32_t)(GOLDEN_RND() % (4096 << 8));
        f0 = f0 < 0 ? 0 : f0 > len ? len : f0;
        f1 = f1 < 0 ? 0 : f1 > len ? len : f1;
        int32_t sp[4][2] = {{0, len}, {a, b}, {f0, f1}, {a, a + 1 > len ? len : a + 1}};
        for (int k = 0; k < 4; k++)
            check_closed(&l, &pt, &p, &nv, sp[k][0], sp[k][1], -1, -1);
    }
#undef GOLDEN_R
#undef GOLDEN_RND
}

/* a point facing away gets no light (the tiny negative is clamped) */
static void test_illum_never_negative(void **st_)
{
    (void)st_;
    for (int i = 0; i < 2000; i++) {
        struct cfg c;
        rand_cfg(&c);
        assert_true(lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT) >= 0);
        assert_true(lum_part(&c.pt, &c.l, 0, c.l.len, LUM_PAPER) >= 0);
    }
}

/* A lamp d from a plane (parallel to it, or leaning away from it), its
 * ends at 2^-16 mm (lum_lamp_init_fine), and points of the plane given as
 * the renderer has them: rounded to Q16.16 metres, so up to 7.6 um off
 * the plane.  With the plane's point v0, lum_part takes the point onto the
 * plane and matches the closed form there (long double, exact geometry
 * of the stored ends, direction and normal) to 1e-7; without it, the
 * rounding is seen: E is off by up to offset / d. */
/* scene.h's len and lenr of a lamp with ends f1, f2 (Q16.16 mm): the
 * reader's rule (scene.c rd_lamp_length) */
static void fine_len(const struct fx_vec *f1, const struct fx_vec *f2, int32_t *len, int32_t *lenr)
{
    ld dx = (ld)f2->x - f1->x, dy = (ld)f2->y - f1->y, dz = (ld)f2->z - f1->z;
    ld lu = floorl(sqrtl(dx * dx + dy * dy + dz * dz)) * 256; /* 2^-24 m / 1000 */
    *len = (int32_t)llroundl(lu / 1000);
    *lenr = (int32_t)llroundl((lu - 1000.0L * *len) * 8388608.0L / 1e3L);
}

static void near_case(const ld n3[3], ld d, ld lean, int *bad_with, int *bad_without)
{
    /* the plane through v0 = (0, 3, 1.2) m with the unit normal n3; two
     * tangent directions: along x, and u = n x x */
    ld v0m[3] = {0, 3.0L, 1.2L};
    ld nn = sqrtl(n3[0] * n3[0] + n3[1] * n3[1] + n3[2] * n3[2]);
    ld n[3] = {n3[0] / nn, n3[1] / nn, n3[2] / nn};
    ld u[3] = {0, n[2], -n[1]};
    struct fx_vec nq = {(int32_t)llroundl(n[0] * 1073741824.0L), (int32_t)llroundl(n[1] * 1073741824.0L),
                        (int32_t)llroundl(n[2] * 1073741824.0L)};
    struct fx_vec v0 = {0, 3000 * 65536, 1200 * 65536};
    ld e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = v0m[k] + (k == 0 ? -0.6L : 0) + d * n[k];
        e2[k] = v0m[k] + (k == 0 ? 0.6L : 0) + (d + lean) * n[k];
    }
    struct fx_vec f1 = {(int32_t)llroundl(e1[0] * 65536000.0L), (int32_t)llroundl(e1[1] * 65536000.0L),
                        (int32_t)llroundl(e1[2] * 65536000.0L)};
    struct fx_vec f2 = {(int32_t)llroundl(e2[0] * 65536000.0L), (int32_t)llroundl(e2[1] * 65536000.0L),
                        (int32_t)llroundl(e2[2] * 65536000.0L)};
    struct lum_lamp l;
    int32_t ln, lr;
    fine_len(&f1, &f2, &ln, &lr);
    lum_lamp_init_fine(&l, &f1, &f2, ln, lr, 253 << 16);
    ld q1[3] = {f1.x / 65536000.0L, f1.y / 65536000.0L, f1.z / 65536000.0L};
    ld L[3] = {(ld)f2.x - f1.x, (ld)f2.y - f1.y, (ld)f2.z - f1.z};
    ld len = ((ld)ln * 8388608.0L + lr) / 140737488355328.0L; /* as held: 2^-47 m */
    /* the firmware's plane: normal nq as stored, through v0 exactly */
    ld N[3] = {nq.x / 1073741824.0L, nq.y / 1073741824.0L, nq.z / 1073741824.0L};
    ld N2 = N[0] * N[0] + N[1] * N[1] + N[2] * N[2];
    static const ld off[] = {0, 2e-5L, 6e-5L, 2e-4L, 1e-3L, 1e-2L, 0.1L, 0.6L};
    static const ld xs[] = {-0.7L, -0.6L, -0.3L, 0.0L, 0.45L, 0.6L, 0.65L};
    for (unsigned a = 0; a < sizeof xs / sizeof xs[0]; a++)
        for (unsigned b = 0; b < sizeof off / sizeof off[0]; b++) {
            ld pm[3];
            for (int k = 0; k < 3; k++)
                pm[k] = v0m[k] + (k == 0 ? xs[a] : 0) + off[b] * u[k];
            struct fx_vec p = {(int32_t)llroundl(pm[0] * 65536.0L), (int32_t)llroundl(pm[1] * 65536.0L),
                               (int32_t)llroundl(pm[2] * 65536.0L)};
            /* the rounded point, moved along N onto the plane (the point
             * lum_point_init takes) */
            ld pr[3] = {p.x / 65536.0L, p.y / 65536.0L, p.z / 65536.0L}, ev = 0;
            for (int k = 0; k < 3; k++)
                ev += N[k] * (pr[k] - v0m[k]);
            for (int k = 0; k < 3; k++)
                pr[k] -= ev * N[k] / N2;
            ld E, Es;
            if (!lum_closed_ld(q1, L, pr, N, 253, 0, len, &E, &Es))
                continue;
            struct lum_point pt;
            lum_point_init(&pt, &l, &p, &nq, &v0);
            ld got = lum_part(&pt, &l, 0, l.len, LUM_EXACT) / 16777216.0L;
            if (fabsl(got - E) > 1e-7L * E + 1e-12L * Es + 4.0L / 16777216.0L) {
                print_message("near plane d %Lg lean %Lg at x %Lg, %Lg off: %.12Lg, want %.12Lg\n", d,
                              lean, xs[a], off[b], got, E);
                (*bad_with)++;
            }
            lum_point_init(&pt, &l, &p, &nq, 0);
            got = lum_part(&pt, &l, 0, l.len, LUM_EXACT) / 16777216.0L;
            if (fabsl(got - E) > 0.05L * E)
                (*bad_without)++;
        }
}

static void test_illum_near_plane(void **st_)
{
    (void)st_;
    static const ld ns[3][3] = {{0, -1, 0}, {0, -0.8L, 0.6L}, {0.3L, -0.9L, 0.2L}};
    static const ld ds[] = {0.01L, 1e-3L, 1e-4L, 2e-5L, 3e-6L};
    int bad_with = 0, bad_without = 0;
    for (int i = 0; i < 3; i++)
        for (unsigned k = 0; k < sizeof ds / sizeof ds[0]; k++) {
            near_case(ns[i], ds[k], 0, &bad_with, &bad_without);
            near_case(ns[i], ds[k], 0.3L, &bad_with, &bad_without);
        }
    assert_int_equal(bad_with, 0);
    /* the test can fail: without the plane, the rounding of P is seen */
    assert_true(bad_without > 20);
}

/* A part that ends at len ends at the lamp's own end, (len << 23) + lenr
 * in 2^-47 m, not at len's Q8.24: points near the far end of lamps of
 * random lengths, each against the closed form over the exact length
 * (1e-7), and over len's rounding the answer differs (the test can fail). */
static void test_illum_fine_length(void **st_)
{
    (void)st_;
    int checked = 0, differ = 0;
    for (int i = 0; i < 2000; i++) {
        struct fx_vec a = {(int32_t)(rnd() % 2000000) - 1000000, (int32_t)(rnd() % 2000000) - 1000000,
                           100000000};
        struct fx_vec b = {a.x + (int32_t)(rnd() % 80000000) + 1000000, a.y, a.z};
        int32_t ln, lr;
        fine_len(&a, &b, &ln, &lr);
        struct lum_lamp l;
        lum_lamp_init_fine(&l, &a, &b, ln, lr, 253 << 16);
        /* the true length of the held ends, not len and lenr's */
        ld exact = ((ld)b.x - a.x) / 65536000.0L;
        /* a point 20 um beyond the far end, 50 um below the lamp: E
         * there hangs on where the lamp ends */
        struct fx_vec p = {(int32_t)llroundl((b.x / 65536000.0L + 2e-5L) * 65536), 0,
                           (int32_t)llroundl((b.z / 65536000.0L - 5e-5L) * 65536)};
        p.y = (int32_t)llroundl(b.y / 65536000.0L * 65536);
        struct fx_vec n = {0, 0, 1 << 30};
        struct lum_point pt;
        lum_point_init(&pt, &l, &p, &n, 0);
        ld got = lum_part(&pt, &l, 0, l.len, LUM_EXACT) / 16777216.0L;
        ld q1[3] = {a.x / 65536000.0L, a.y / 65536000.0L, a.z / 65536000.0L};
        ld L[3] = {l.dir.x, l.dir.y, l.dir.z};
        ld pp[3] = {p.x / 65536.0L, p.y / 65536.0L, p.z / 65536.0L}, N[3] = {0, 0, 1};
        ld E, Es, E16, Es16;
        if (!lum_closed_ld(q1, L, pp, N, 253, 0, exact, &E, &Es) ||
            !lum_closed_ld(q1, L, pp, N, 253, 0, ln / LP, &E16, &Es16))
            continue;
        checked++;
        assert_true(fabsl(got - E) <= 1e-7L * E + 1e-12L * Es + 4.0L / 16777216.0L);
        differ += fabsl(E16 - E) > 1e-5L * E;
    }
    assert_true(checked > 1500);
    assert_true(differ > 100);
}

/* lum_angle's cos asin(j/256) as the 68020 image computes it (the host reads
 * a table): the correctly rounded sqrt((2^16 - j^2) 2^108) for every j,
 * checked two ways -- against fx_sqrt_q (digit by digit, 128 bits) and by
 * the definition in __int128: y^2 <= N < (y + 1)^2 for the floor, and the
 * rounding from y (y + 1) < N. */
static void test_illum_cosa_computed(void **state)
{
    (void)state;
    for (int j = 0; j <= 181; j++) {
        uint64_t M = 65536 - (uint64_t)(j * j);
        int64_t c = lum_cosa_calc(j);
        assert_int_equal(c, (int64_t)fx_sqrt_q(M << 46, 62));
        unsigned __int128 N = (unsigned __int128)M << 108, y = (uint64_t)c;
        /* c is floor or floor + 1; recover the floor and check it */
        unsigned __int128 f = y * y > N ? y - 1 : y;
        assert_true(f * f <= N && (f + 1) * (f + 1) > N);
        assert_int_equal(y == f + 1, f * (f + 1) < N);
    }
    assert_int_equal(lum_cosa_calc(0), (int64_t)1 << 62);
    assert_int_equal(lum_cosa_calc(1), 4611650833921080320LL); /* the table's first entries */
    assert_int_equal(lum_cosa_calc(2), 4611545278791483389LL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_illum_random_configurations),
        cmocka_unit_test(test_illum_clipped_parts),
        cmocka_unit_test(test_illum_tiny_parts),
        cmocka_unit_test(test_illum_parallel_case),
        cmocka_unit_test(test_illum_perpendicular_case),
        cmocka_unit_test(test_illum_infinite_tube_limit),
        cmocka_unit_test(test_illum_far_points),
        cmocka_unit_test(test_illum_lamp_lengths),
        cmocka_unit_test(test_illum_parts_add_up),
        cmocka_unit_test(test_illum_extreme_inputs_stay_in_range),
        cmocka_unit_test(test_illum_on_lamp_line),
        cmocka_unit_test(test_illum_never_negative),
        cmocka_unit_test(test_illum_golden_values),
        cmocka_unit_test(test_illum_golden_hash),
        cmocka_unit_test(test_illum_near_plane),
        cmocka_unit_test(test_illum_fine_length),
        cmocka_unit_test(test_illum_cosa_computed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
