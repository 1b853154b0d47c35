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

static uint64_t rng_s = 0x243f6a8885a308d3ULL;
static uint64_t rnd(void)
{
    rng_s ^= rng_s << 13;
    rng_s ^= rng_s >> 7;
    rng_s ^= rng_s << 17;
    return rng_s;
}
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
    lum_point_init(&c->pt, &c->l, &c->p, &c->n);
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

/* the range of s (Q16.16) in front of the point's plane, rounded inwards;
 * returns 0 when empty */
static int cfg_front(const struct cfg *c, int32_t *lo, int32_t *hi)
{
    const struct ref_geo *g = &c->tru;
    ld f0 = 0, fs = 0;
    for (int k = 0; k < 3; k++) {
        f0 += g->n[k] * (g->q1[k] - g->p[k]);
        fs += g->n[k] * g->dir[k];
    }
    ld a = 0, b = c->l.len / 65536.0L;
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
    *lo = (int32_t)ceill(a * 65536.0L);
    *hi = (int32_t)floorl(b * 65536.0L);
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
    ld a = s0 / 65536.0L, b = s1 / 65536.0L;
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
        if (!cfg_front(&c, &lo, &hi) || hi - lo < 20)
            continue;
        int32_t w = 1 + (int32_t)(rnd() % 16); /* 15 um to 0.25 mm */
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
        assert_true(c.pt.v[5] == 0); /* g is exactly 0 */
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
        lum_point_init(&pt, &l, &p, &n);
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
    assert_true(lum_part(&c.pt, &c.l, 0, 1000, LUM_EXACT) == 0); /* part away from P */
    /* a point just off the axis beyond the end: the limit is continuous */
    ld n2[3] = {-1, 0, 0};
    cfg_setup(&c, q1, q2, near, n2, 253);
    fx_lux e = lum_part(&c.pt, &c.l, 0, c.l.len, LUM_EXACT);
    ld want = ref_E(&c.seen, 0, c.l.len / 65536.0L, 0);
    assert_true(fabsl(e / 16777216.0L - want) <= 1e-9L * want + 1e-7L);
    assert_int_equal(lum_part(&c.pt, &c.l, 100, 100, LUM_EXACT), 0);
    assert_int_equal(lum_part(&c.pt, &c.l, 100, 50, LUM_EXACT), 0);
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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
