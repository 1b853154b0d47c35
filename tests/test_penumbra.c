/* test-objs: fw/penumbra fw/fixed fw/core fw/io tests/hw_double emu/dev_display fw/scene fw/lex */
/*
 * test_penumbra.c -- visible parts of a lamp seen from a point (penumbra.c,
 * PAPER.md 3.5.3) against an exact double-precision computation: the set of
 * lamp points whose sight line from P meets a convex polyhedron, found by
 * clipping the triangle P-Q1-Q2 by the polyhedron's face planes (as
 * senko-ref does).  Random configurations and the hard cases of the brief.
 *
 * The scene accessors of scene.h are implemented here on host arrays (the
 * same layout rules: faces clockwise seen from outside, vertices in whole
 * millimetres), so this test depends on no other module's progress.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fw.h"
#include "penumbra.h"
#include "scene.h"

#include "shd_scene.h"

static void t_vec(struct fx_vec *v, double x, double y, double z)
{
    v->x = (int32_t)llround(x * 65536);
    v->y = (int32_t)llround(y * 65536);
    v->z = (int32_t)llround(z * 65536);
}

/* run pen_visible_all and compare; returns the disagreement (metres) */
static double t_check(double px, double py, double pz, double ax, double ay, double az,
                      double bx, double by, double bz, unsigned skip, enum shd_state *st_out)
{
    struct pen_lamp pl;
    struct fx_vec p, q1, q2;
    struct shd_part parts[SHD_MAX_PARTS];
    int np = -1;
    t_vec(&p, px, py, pz);
    t_vec(&q1, ax, ay, az);
    t_vec(&q2, bx, by, bz);
    pen_lamp_init(&pl, &q1, &q2);
    enum shd_state st = pen_visible_all(t_fw(), &pl, T_FINE(p), 0, pl.len, skip, parts, &np);
    assert_true(np >= 0 && np <= SHD_MAX_PARTS);
    for (int k = 0; k < np; k++) {
        assert_true(parts[k].s0 < parts[k].s1);
        assert_true(parts[k].s0 >= 0 && parts[k].s1 <= pl.len);
        if (k)
            assert_true(parts[k - 1].s1 < parts[k].s0);
    }
    if (st_out)
        *st_out = st;
    return t_disagreement(&pl, &p, 0, pl.len, parts, np, skip);
}

#define TOL 5e-4 /* metres of lamp (lamps here are 1-3 m long) */

/* --- tests -------------------------------------------------------------- */

static void test_penumbra_box_half_hides_lamp(void **state)
{
    (void)state;
    t_reset();
    t_box(-500, -500, 1000, 0, 500, 1200); /* a slab under the lamp's left half */
    enum shd_state st;
    double d = t_check(0, 0, 0, -1, 0, 2, 1, 0, 2, 99, &st);
    assert_int_equal(st, SHD_PENUMBRA);
    assert_true(d < TOL);
}

static void test_penumbra_umbra_and_lit(void **state)
{
    (void)state;
    t_reset();
    t_box(-2000, -500, 1000, 2000, 500, 1200); /* covers the whole lamp */
    enum shd_state st;
    assert_true(t_check(0, 0, 0, -1, 0, 2, 1, 0, 2, 99, &st) < TOL);
    assert_int_equal(st, SHD_UMBRA);
    assert_true(t_check(0, 3, 0, -1, 0, 2, 1, 0, 2, 99, &st) < TOL);
    assert_int_equal(st, SHD_LIT);
}

static void test_penumbra_two_objects_three_parts(void **state)
{
    (void)state;
    t_reset();
    t_box(-600, -300, 1000, -300, 300, 1100);
    t_box(200, -300, 1000, 400, 300, 1100);
    enum shd_state st;
    assert_true(t_check(0, 0, 0, -1, 0, 2, 1, 0, 2, 99, &st) < TOL);
    assert_int_equal(st, SHD_PENUMBRA);
}

/* case B: the lamp line runs through the object */
static void test_penumbra_lamp_through_object(void **state)
{
    (void)state;
    t_reset();
    t_box(-200, -200, 1800, 200, 200, 2200);
    for (int i = 0; i < 50; i++) {
        double x = -2 + 0.08 * i;
        assert_true(t_check(x, 0.3, 0, -1, 0, 2, 1, 0, 2, 99, NULL) < TOL);
        assert_true(t_check(x, 0.1, 2.5, -1, 0, 2, 1, 0, 2, 99, NULL) < TOL);
    }
}

/* lamp parallel to an edge, and in the plane of a face */
static void test_penumbra_lamp_parallel_and_coplanar(void **state)
{
    (void)state;
    t_reset();
    t_box(-300, -300, 1000, 300, 0, 1400); /* face y = 0 */
    for (int i = 0; i < 40; i++) {
        double y = -0.8 + 0.04 * i;
        /* lamp along x at height 2, in the face's plane y = 0 */
        { double dd = t_check(0.05 * i - 1, y, 0, -1, 0, 2, 1, 0, 2, 99, NULL); if (dd >= TOL) fprintf(stderr, "i=%d y=%g d=%g\n", i, y, dd); assert_true(dd < TOL); }
        /* lamp along x at the height of the top face: coplanar with it */
        assert_true(t_check(0.05 * i - 1, y, 0, -1, 0.5, 1.4, 1, 0.5, 1.4, 99, NULL) < TOL);
        /* lamp parallel to a top edge, just above it */
        assert_true(t_check(0.05 * i - 1, y, 0, -1, 0.0, 1.401, 1, 0.0, 1.401, 99, NULL) < TOL);
    }
}

/* lamp touching or very close to an object; a lamp end closer to the face
 * than the occluder's vertices */
static void test_penumbra_lamp_touching(void **state)
{
    (void)state;
    t_reset();
    t_box(-300, -300, 1000, 300, 300, 1500);
    for (int i = 0; i < 40; i++) {
        double x = -1 + 0.05 * i;
        assert_true(t_check(x, 0.2, 0, -1, 0, 1.5, 1, 0, 1.5, 99, NULL) < TOL);      /* on top */
        assert_true(t_check(x, 0.2, 0, -1, 0, 1.5001, 1, 0, 1.5001, 99, NULL) < TOL);
        assert_true(t_check(x, 0.2, 0, 0.2, 0, 0.5, 0.2, 0.4, 2.5, 99, NULL) < TOL); /* end low */
        assert_true(t_check(x, 0.7, 1.2, 0.31, -1, 1.2, 0.31, 1, 1.2, 99, NULL) < TOL);
    }
}

/* contact shadows: points on the floor right at the foot of a box */
static void test_penumbra_contact_shadow(void **state)
{
    (void)state;
    t_reset();
    t_box(0, 0, 0, 500, 500, 500); /* resting on the floor z = 0 */
    t_box(-3000, -3000, -40, 3000, 3000, 0); /* the floor */
    for (int i = 0; i < 60; i++) {
        double d = 0.0003 + 0.002 * i;
        /* just beside the face x = 0.5, on the floor; lamp over the box */
        assert_true(t_check(0.5 + d, 0.25, 0, 0, 0.25, 1.5, 0.4, 0.25, 1.6, 1, NULL) < TOL);
        assert_true(t_check(0.5 + d, 0.5 + d, 0, -0.5, -0.5, 1.2, 0.2, 0.1, 1.6, 1, NULL) < TOL);
    }
}

/* many overlapping penumbrae and random configurations against the exact
 * computation */
static void test_penumbra_random_against_exact(void **state)
{
    (void)state;
    srand(1982);
    double worst = 0;
    int cases = 0, pen = 0;
    for (int sc = 0; sc < 40; sc++) {
        t_reset();
        int nobj = 1 + rand() % 12;
        for (int k = 0; k < nobj; k++) {
            int cx = rand() % 2000 - 1000, cy = rand() % 2000 - 1000, cz = 300 + rand() % 1200;
            int kind = rand() % 3;
            if (kind == 0) {
                t_box(cx, cy, cz, cx + 50 + rand() % 600, cy + 50 + rand() % 600,
                      cz + 20 + rand() % 400);
            } else if (kind == 1) {
                int v[4][3];
                for (int q = 0; q < 4; q++) {
                    v[q][0] = cx + rand() % 600;
                    v[q][1] = cy + rand() % 600;
                    v[q][2] = cz + rand() % 600;
                }
                /* avoid flat tetrahedra */
                int64_t a[3], b[3], c[3];
                for (int q = 0; q < 3; q++) {
                    a[q] = v[1][q] - v[0][q];
                    b[q] = v[2][q] - v[0][q];
                    c[q] = v[3][q] - v[0][q];
                }
                int64_t det = a[0] * (b[1] * c[2] - b[2] * c[1]) -
                              a[1] * (b[0] * c[2] - b[2] * c[0]) +
                              a[2] * (b[0] * c[1] - b[1] * c[0]);
                if (llabs(det) < 3000000) {
                    k--;
                    continue;
                }
                t_tet((const int(*)[3])v);
            } else {
                t_prism(cx, cy, 30 + rand() % 300, cz, cz + 30 + rand() % 500);
            }
        }
        for (int t = 0; t < 60; t++) {
            double ax = (rand() % 3000 - 1500) / 1e3, ay = (rand() % 3000 - 1500) / 1e3;
            double az = 1.6 + (rand() % 1000) / 1e3;
            double bx = ax + (rand() % 3000 - 1500) / 1e3, by = ay + (rand() % 3000 - 1500) / 1e3;
            double bz = 1.6 + (rand() % 1000) / 1e3;
            double px = (rand() % 4000 - 2000) / 1e3, py = (rand() % 4000 - 2000) / 1e3;
            double pz = (rand() % 600) / 1e3 - 0.3;
            enum shd_state st;
            double d = t_check(px, py, pz, ax, ay, az, bx, by, bz, 999, &st);
            if (d > worst)
                worst = d;
            if (d >= TOL)
                { fprintf(stderr, "scene %d case %d: disagreement %.6f m\n", sc, t, d); t_debug_case(px, py, pz, ax, ay, az, bx, by, bz); }
            assert_true(d < TOL);
            cases++;
            pen += st == SHD_PENUMBRA;
        }
    }
    fprintf(stderr, "random: %d cases, %d in penumbra, worst disagreement %.3g m of lamp\n",
            cases, pen, worst);
}

/* The hidden part's ends to the lamp parameter's unit: pen_hidden's
 * [h0, h1] against the exact interval, object by object, for points well
 * off the objects (no contact rule) in room-sized scenes.  The ends are
 * app. 4 crossings rounded to 2^-24 m (60 nm); the ratios behind them hold
 * 30 bits.  Deep in a penumbra a visible part may be a millimetre of lamp,
 * so its ends carry the lux meter's error (docs/algorithm.md, "Accuracy at
 * the edges"): with the ends in Q16.16 (15 um) the worst was 7.6 um and
 * this test failed. */
#define PEN_END_TOL 5e-7 /* metres of lamp */
static void test_penumbra_hidden_ends_to_the_unit(void **state)
{
    (void)state;
    srand(2412);
    double worst = 0;
    int ends = 0;
    for (int sc = 0; sc < 60; sc++) {
        t_reset();
        int nobj = 1 + rand() % 8;
        for (int k = 0; k < nobj; k++) {
            int cx = rand() % 2000 - 1000, cy = rand() % 2000 - 1000, cz = 400 + rand() % 1000;
            if (rand() % 2) {
                t_box(cx, cy, cz, cx + 50 + rand() % 600, cy + 50 + rand() % 600,
                      cz + 20 + rand() % 400);
            } else {
                t_prism(cx, cy, 30 + rand() % 300, cz, cz + 30 + rand() % 500);
            }
        }
        for (int t = 0; t < 80; t++) {
            struct fx_vec p, q1, q2;
            t_vec(&q1, (rand() % 3000 - 1500) / 1e3, (rand() % 3000 - 1500) / 1e3,
                  2.0 + (rand() % 800) / 1e3);
            t_vec(&q2, t_q(q1.x) + (rand() % 3000 - 1500) / 1e3,
                  t_q(q1.y) + (rand() % 3000 - 1500) / 1e3, 2.0 + (rand() % 800) / 1e3);
            t_vec(&p, (rand() % 4000 - 2000) / 1e3, (rand() % 4000 - 2000) / 1e3,
                  (rand() % 300) / 1e3);
            struct pen_lamp pl;
            pen_lamp_init(&pl, &q1, &q2);
            double P[3] = {t_q(p.x), t_q(p.y), t_q(p.z)};
            double Q1[3] = {t_q(q1.x), t_q(q1.y), t_q(q1.z)};
            double Q2[3] = {t_q(q2.x), t_q(q2.y), t_q(q2.z)};
            double L = sqrt((Q2[0] - Q1[0]) * (Q2[0] - Q1[0]) + (Q2[1] - Q1[1]) * (Q2[1] - Q1[1]) +
                            (Q2[2] - Q1[2]) * (Q2[2] - Q1[2]));
            for (unsigned o = 0; o < T_sc.nobjects; o++) {
                int32_t h0, h1;
                struct d_iv iv;
                int a = pen_hidden(t_fw(), o, &pl, T_FINE(p), 0, pl.len, &h0, &h1);
                int b = d_hidden(o, P, Q1, Q2, L, &iv);
                if (!a || !b || iv.b - iv.a < 1e-4)
                    continue; /* (whether a sliver is hidden: the other tests) */
                double e0 = fabs(t_s(h0) - iv.a);
                double e1 = fabs(t_s(h1) - (iv.b >= L ? t_s(pl.len) : iv.b));
                double e = e0 > e1 ? e0 : e1;
                if (e > worst)
                    worst = e;
                if (e > PEN_END_TOL)
                    fprintf(stderr, "scene %d case %d object %u: [%.9f %.9f] exact [%.9f %.9f]\n",
                            sc, t, o, t_s(h0), t_s(h1), iv.a, iv.b);
                assert_true(e <= PEN_END_TOL);
                ends += 2;
            }
        }
    }
    fprintf(stderr, "hidden ends: %d, worst %.3g m of lamp\n", ends, worst);
    assert_true(ends > 2000);
}

/* objects of many faces and vertices (the face-value cache overflows) */
static void test_penumbra_many_faced_objects(void **state)
{
    (void)state;
    srand(606);
    double worst = 0;
    for (int sc = 0; sc < 6; sc++) {
        t_reset();
        t_barrel(rand() % 1000 - 500, rand() % 1000 - 500, 200 + rand() % 300, 400 + rand() % 300,
                 100 + rand() % 100, 4, 16);
        t_barrel(rand() % 1000 - 500, rand() % 1000 - 500, 100 + rand() % 200, 300 + rand() % 300,
                 80, 3, 24);
        for (int t = 0; t < 40; t++) {
            double ax = (rand() % 2000 - 1000) / 1e3, ay = (rand() % 2000 - 1000) / 1e3;
            double d = t_check((rand() % 3000 - 1500) / 1e3, (rand() % 3000 - 1500) / 1e3, 0, ax,
                               ay, 2.0, ax + (rand() % 2000 - 1000) / 1e3,
                               ay + (rand() % 2000 - 1000) / 1e3, 2.2, 999, NULL);
            if (d > worst)
                worst = d;
            if (d >= TOL)
                fprintf(stderr, "scene %d case %d: %.6f\n", sc, t, d);
            assert_true(d < TOL);
        }
    }
    fprintf(stderr, "many faces: worst disagreement %.3g m of lamp\n", worst);
}

/* the far corners of the coordinate range: differences near 2^22 units */
static void test_penumbra_far_coordinates(void **state)
{
    (void)state;
    t_reset();
    t_box(-2000, -32000, 1000, 2000, -20000, 3000);
    t_box(-32000, 30000, 200, -20000, 32000, 800);
    double worst = 0;
    for (int i = 0; i < 40; i++) {
        double d = t_check(-32 + 1.6 * i, -32.5, 0, 30, 32, 20, -31, 30, 22, 999, NULL);
        if (d > worst)
            worst = d;
        d = t_check(-32 + 1.6 * i, 32.5, 0, 30, -32, 20, 31, -30, 22, 999, NULL);
        if (d > worst)
            worst = d;
    }
    fprintf(stderr, "far: worst disagreement %.3g m of a %.0f m lamp\n", worst, 61.0);
    assert_true(worst < 5e-3);
}

/* more objects than one batch of crossings (PEN_MAX_CROSS): folding keeps
 * it exact */
static void test_penumbra_many_overlapping_penumbrae(void **state)
{
    (void)state;
    t_reset();
    for (int k = 0; k < 200; k++)
        t_box(-1000 + 7 * k, -100 - k, 1000, -1000 + 7 * k + 60, 100 + k, 1010 + k);
    for (int i = 0; i < 20; i++)
        assert_true(t_check(-0.3 + 0.03 * i, 0.05, 0, -1, 0, 2, 1, 0, 2, 999, NULL) < TOL);
}

/* more visible parts than SHD_MAX_PARTS: the smallest hidden gaps are
 * filled, the parts stay valid */
static void test_penumbra_too_many_parts_degrade_gracefully(void **state)
{
    (void)state;
    t_reset();
    for (int k = 0; k < 200; k++)
        t_box(-2000 + 20 * k, -100, 1000, -2000 + 20 * k + 8, 100, 1010);
    for (int i = 0; i < 20; i++) {
        double d = t_check(-0.3 + 0.03 * i, 0.05, 0, -1, 0, 2, 1, 0, 2, 999, NULL);
        assert_true(d < 1.0); /* 16 of ~50 parts: the gaps between them filled */
    }
}


/* --- the previous implementation, for bit-for-bit comparison ------------- */

/* pen_hidden and pen_box_may_hide as they were before the box fast path,
 * the one-shift pen_clip, the back-face-only neighbour search and the
 * per-point box thresholds (the same scene accessors): every answer of
 * the firmware must equal these exactly. */
static void r_clip(int64_t g1, int64_t g2, int32_t len, int32_t *lo, int32_t *hi)
{
    if (g1 >= 0 && g2 >= 0)
        return;
    if (g1 < 0 && g2 < 0) {
        *lo = len;
        *hi = 0;
        return;
    }
    while (g1 > INT32_MAX || g1 < -INT32_MAX || g2 > INT32_MAX || g2 < -INT32_MAX) {
        g1 /= 2;
        g2 /= 2;
    }
    int64_t den = g1 - g2;
    int64_t num = (int64_t)len * g1;
    if (den < 0) {
        num = -num;
        den = -den;
    }
    int64_t s = num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
    if (s < 0)
        s = 0;
    if (s > len)
        s = len;
    if (g1 < 0) {
        if (s > *lo)
            *lo = (int32_t)s;
    } else {
        if (s < *hi)
            *hi = (int32_t)s;
    }
}

struct r_fval {
    int64_t p, q1, q2;
};

static void r_face_vals(struct fw *fw, const struct scn_object *o, unsigned f,
                        const struct fx_vec *p, const struct pen_lamp *pl, struct r_fval *out)
{
    struct scn_plane fp;
    scn_plane(fw, f, &fp);
    int64_t n[3] = {fx_shr_round(fp.n.x, 2), fx_shr_round(fp.n.y, 2), fx_shr_round(fp.n.z, 2)};
    struct scn_face *fc = scn_face(fw, f);
    const uint16_t *fv = scn_face_verts(fc);
    const struct scn_vtx *vt = scn_vertex(fw, o, 0);
    int64_t c[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        if (n[k] == 0)
            continue;
        for (unsigned i = 0; i < fc->nverts; i++) {
            const struct scn_vtx *v = vt + fv[i];
            c[k] += k == 0 ? v->x : k == 1 ? v->y : v->z;
        }
        int64_t t = c[k] * 65536, m = fc->nverts;
        c[k] = t >= 0 ? (t + m / 2) / m : -((-t + m / 2) / m);
    }
    const struct fx_vec *xs[3] = {p, &pl->q1, &pl->q2};
    int64_t r[3];
    for (int i = 0; i < 3; i++) {
        const int32_t *x = &xs[i]->x;
        r[i] = n[0] * ((int64_t)x[0] * 1000 - c[0]) + n[1] * ((int64_t)x[1] * 1000 - c[1]) +
               n[2] * ((int64_t)x[2] * 1000 - c[2]);
    }
    out->p = r[0];
    out->q1 = r[1];
    out->q2 = r[2];
}

static int r_fit(int64_t v, int bits)
{
    int len = v > 0 ? 64 - __builtin_clzll((uint64_t)v) : 0;
    return len > bits ? len - bits : 0;
}

static int64_t r_abs(int64_t v)
{
    return v < 0 ? -v : v;
}

static int r_hidden(struct fw *fw, unsigned obj, const struct pen_lamp *pl, const struct fx_vec *p,
                    int32_t lo, int32_t hi, int32_t *h0, int32_t *h1)
{
    struct scn_object *o = scn_object(fw, obj);
    unsigned nf = o->nfaces, k;
    struct r_fval fk, fj;
    int64_t fmax = INT64_MIN;
    const int64_t eps = PEN_EPS * ((int64_t)1000 << 28);
    if (lo >= hi)
        return 0;
    for (k = 0; k < nf; k++) {
        r_face_vals(fw, o, o->first_face + k, p, pl, &fk);
        if (fk.p > fmax)
            fmax = fk.p;
        if (fk.p > 0) {
            if (-fk.q1 <= 0 && -fk.q2 <= 0)
                return 0;
            r_clip(-fk.q1, -fk.q2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
    }
    if (fmax <= eps) {
        for (k = 0; k < nf; k++) {
            r_face_vals(fw, o, o->first_face + k, p, pl, &fk);
            if (fk.p < -eps)
                continue;
            if (-fk.q1 <= 0 && -fk.q2 <= 0)
                return 0;
            r_clip(-fk.q1, -fk.q2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
        *h0 = lo;
        *h1 = hi;
        return 1;
    }
    for (k = 0; k < nf; k++) {
        r_face_vals(fw, o, o->first_face + k, p, pl, &fk);
        if (fk.p <= 0)
            continue;
        struct scn_face *fc = scn_face(fw, o->first_face + k);
        const uint16_t *fv = scn_face_verts(fc);
        unsigned n = fc->nverts;
        for (unsigned e = 0; e < n; e++) {
            uint16_t va = fv[e], vb = fv[e + 1 == n ? 0 : e + 1];
            unsigned j;
            for (j = 0; j < nf; j++)
                if (j != k && scn_face_has_edge(scn_face(fw, o->first_face + j), vb, va))
                    break;
            if (j == nf)
                continue;
            r_face_vals(fw, o, o->first_face + j, p, pl, &fj);
            if (fj.p > 0)
                continue;
            if (fk.p < eps && -fj.p < eps)
                continue;
            int sp = r_fit(r_abs(fk.p) | r_abs(fj.p), 30);
            int sq = r_fit(r_abs(fk.q1) | r_abs(fk.q2) | r_abs(fj.q1) | r_abs(fj.q2), 31);
            int64_t kp = fx_shr_round(fk.p, sp), jp = fx_shr_round(fj.p, sp);
            int64_t g1 = jp * fx_shr_round(fk.q1, sq) - kp * fx_shr_round(fj.q1, sq);
            int64_t g2 = jp * fx_shr_round(fk.q2, sq) - kp * fx_shr_round(fj.q2, sq);
            if (g1 <= 0 && g2 <= 0)
                return 0;
            r_clip(g1, g2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
    }
    *h0 = lo;
    *h1 = hi;
    return 1;
}

static int r_box_may_hide(const struct scn_object *o, const struct pen_lamp *pl,
                          const struct fx_vec *p)
{
    const int32_t *pp = &p->x, *q1 = &pl->q1.x, *q2 = &pl->q2.x;
    const int16_t *bmin = &o->bmin.x, *bmax = &o->bmax.x;
    for (int k = 0; k < 3; k++) {
        /* the lamp's ends one unit wider: their planes are taken at 2^-16 mm */
        int32_t lo = pp[k], hi = pp[k];
        if (q1[k] - 1 < lo) lo = q1[k] - 1;
        if (q2[k] - 1 < lo) lo = q2[k] - 1;
        if (q1[k] + 1 > hi) hi = q1[k] + 1;
        if (q2[k] + 1 > hi) hi = q2[k] + 1;
        int64_t bl = ((int64_t)bmin[k] - 1) * FX_LEN_ONE / 1000;
        int64_t bh = ((int64_t)bmax[k] + 1) * FX_LEN_ONE / 1000;
        if (bh < lo || bl > hi)
            return 0;
    }
    return 1;
}

/* A box in the reader's layout (scene.h SCN_OBJ_BOX: vertex b has x from
 * bit 0, y bit 1, z bit 2; faces z max, z min, x max, x min, y max, y min),
 * flagged as a box when `flag`. */
static unsigned t_sbox(int x0, int y0, int z0, int x1, int y1, int z1, int flag)
{
    int v[8][3];
    for (int i = 0; i < 8; i++) {
        v[i][0] = i & 1 ? x1 : x0;
        v[i][1] = i & 2 ? y1 : y0;
        v[i][2] = i & 4 ? z1 : z0;
    }
    static const int fn[6] = {4, 4, 4, 4, 4, 4};
    static const int fv[24] = {6, 7, 5, 4, 0, 1, 3, 2, 5, 7, 3, 1,
                               0, 2, 6, 4, 7, 6, 2, 3, 1, 0, 4, 5};
    unsigned o = t_poly(8, (const int(*)[3])v, 6, fn, fv);
    for (int f = 0; f < 6; f++) {
        const uint16_t *iv = scn_face_verts(T_face[T_obj[o].first_face + f]);
        for (int k = 0; k < 4; k++)
            assert_int_equal(iv[k], fv[4 * f + k]); /* clockwise as given */
    }
    if (flag)
        T_obj[o].flags |= SCN_OBJ_BOX;
    return o;
}

/* a random coordinate, Q16.16 metres: mostly near the objects, sometimes on
 * a box's planes (mm exact) or far out */
static int32_t t_rcoord(int mm_lo, int mm_hi)
{
    int r = rand() % 8;
    if (r == 0) /* exactly on a millimetre (a face plane, often) */
        return t_mm_to_q16(mm_lo + rand() % (mm_hi - mm_lo + 1));
    if (r == 1) /* far */
        return (int32_t)((rand() % 60000 - 30000) * 65.536);
    return (int32_t)((mm_lo + (double)rand() / RAND_MAX * (mm_hi - mm_lo)) * 65.536);
}

static void t_rpoint(struct fx_vec *v, int lo, int hi)
{
    v->x = t_rcoord(lo, hi);
    v->y = t_rcoord(lo, hi);
    v->z = t_rcoord(lo, hi);
}

/* pen_hidden equals the previous implementation bit for bit (boxes with
 * and without the box flag, tetrahedra, prisms, barrels of more faces
 * than the face-value cache; points on faces, edges and corners, lamps in
 * face planes), and pen_box_may_hide its previous form */
static void test_penumbra_same_as_previous_implementation(void **state)
{
    (void)state;
    srand(4242);
    static uint16_t tblk[40000] __attribute__((aligned(8)));
    long cases = 0, hidden = 0, box_cases = 0;
    for (int sc = 0; sc < 60; sc++) {
        t_reset();
        for (int k = 0; k < 6; k++) {
            int x0 = rand() % 2000 - 1000, y0 = rand() % 2000 - 1000, z0 = rand() % 1500;
            int x1 = x0 + 1 + rand() % 800, y1 = y0 + 1 + rand() % 800, z1 = z0 + 1 + rand() % 600;
            t_sbox(x0, y0, z0, x1, y1, z1, 1);
            t_sbox(x0, y0, z0, x1, y1, z1, 0); /* the same solid, the general path */
        }
        int v[4][3] = {{0, 0, 500}, {400, 30, 520}, {100, 500, 560}, {120, 140, 1100}};
        t_tet((const int(*)[3])v);
        t_prism(rand() % 1000 - 500, rand() % 1000 - 500, 50 + rand() % 300, 200, 900);
        if (sc % 10 == 0)
            t_barrel(rand() % 1000 - 500, rand() % 1000 - 500, 200, 300, 100, 3, 20);
        for (int t = 0; t < 400; t++) {
            struct fx_vec p, q1, q2;
            struct pen_lamp pl;
            t_rpoint(&p, -1200, 2200);
            t_rpoint(&q1, -1200, 2200);
            if (rand() % 4 == 0) {
                q2 = q1; /* parallel to an axis: along an edge or in a face plane */
                (&q2.x)[rand() % 3] += (rand() % 3 + 1) * 65536;
            } else {
                t_rpoint(&q2, -1200, 2200);
            }
            pen_lamp_init(&pl, &q1, &q2);
            if (pl.len <= 0)
                continue;
            int32_t lo = rand() % 2 ? 0 : (int32_t)(rand() % (pl.len / 2 + 1));
            int32_t hi = rand() % 2 ? pl.len : lo + (int32_t)(rand() % (pl.len - lo + 1));
            /* the same lamp with the scene tables (face planes stored) */
            struct pen_lamp pt;
            T_sc.nlamps = 1;
            T_lamp[0].q1 = q1;
            T_lamp[0].q2 = q2;
            T_lamp[0].f1 = pl.f1;
            T_lamp[0].f2 = pl.f2;
            T_lamp[0].len = pl.len;
            /* the lamp as the reader holds it (its length from the ends at
             * 2^-16 mm, which may differ from pen_lamp_init's by a unit) */
            t_fw();
            pen_lamp_scene(&pl, &T_lamp[0]);
            if (hi > pl.len)
                hi = pl.len;
            if (lo > hi)
                lo = hi;
            uint32_t tw = pen_tables_words(t_fw(), 1u << 20);
            assert_true(tw <= sizeof tblk / sizeof tblk[0]);
            pen_tables_fill(t_fw(), tblk, tw);
            pen_lamp_of(t_fw(), tblk, tw, 0, &pt);
            assert_non_null(pt.pofs);
            assert_int_equal(pt.len, pl.len);
            for (unsigned o = 0; o < T_sc.nobjects; o++) {
                int32_t a0 = -7, a1 = -7, b0 = -7, b1 = -7, t0 = -7, t1 = -7;
                int a = pen_hidden(t_fw(), o, &pl, T_FINE(p), lo, hi, &a0, &a1);
                int b = r_hidden(t_fw(), o, &pl, &p, lo, hi, &b0, &b1);
                int tt = pen_hidden(t_fw(), o, &pt, T_FINE(p), lo, hi, &t0, &t1);
                assert_int_equal(a, b);
                assert_int_equal(a, tt);
                if (a) {
                    assert_int_equal(a0, b0);
                    assert_int_equal(a1, b1);
                    assert_int_equal(a0, t0);
                    assert_int_equal(a1, t1);
                }
                if (T_obj[o].flags & SCN_OBJ_BOX) {
                    /* the flagged box and its unflagged twin (o + 1) */
                    int32_t c0 = -7, c1 = -7;
                    int c = pen_hidden(t_fw(), o + 1, &pl, T_FINE(p), lo, hi, &c0, &c1);
                    assert_int_equal(a, c);
                    if (a) {
                        assert_int_equal(a0, c0);
                        assert_int_equal(a1, c1);
                    }
                    box_cases++;
                }
                assert_int_equal(pen_box_may_hide(t_fw(), o, &pl, T_FINE(p)),
                                 r_box_may_hide(&T_obj[o], &pl, &p));
                cases++;
                hidden += a;
            }
        }
    }
    fprintf(stderr, "previous implementation: %ld cases (%ld boxes), %ld hiding, all equal\n",
            cases, box_cases, hidden);
}

/* pen_box_may_hide at the thresholds: boxes one millimetre either side of
 * the triangle's extent, the whole coordinate range */
static void test_penumbra_box_test_thresholds(void **state)
{
    (void)state;
    srand(77);
    t_reset();
    t_box(0, 0, 0, 1000, 1000, 1000);
    struct scn_object *o = &T_obj[0], *co = scn_object(t_fw(), 0); /* its bounds are set below */
    long agree = 0, fine = 0;
    for (int t = 0; t < 20000; t++) {
        struct fx_vec p, q1, q2;
        struct pen_lamp pl;
        int32_t base = (int32_t)((rand() % 64000 - 32000) * 65.536) + rand() % 131;
        p.x = base;
        p.y = base + rand() % 3000;
        p.z = base - rand() % 3000;
        q1 = p;
        q2 = p;
        q1.x += rand() % 200 - 100;
        q2.y += rand() % 200 - 100;
        pl.q1 = q1;
        pl.q2 = q2;
        pl.len = 1;
        pl.chunks = 0;
        int mm = (int)((int64_t)base * 1000 / 65536);
        for (int d = -3; d <= 3; d++) {
            int lo = mm + d, hi = mm + d + rand() % 3;
            if (lo < -32767 || hi > 32767)
                continue;
            o->bmin.x = o->bmin.y = o->bmin.z = (int16_t)lo;
            o->bmax.x = o->bmax.y = o->bmax.z = (int16_t)hi;
            co->bmin = o->bmin; /* pen_box_may_hide reads only the bounds */
            co->bmax = o->bmax;
            assert_int_equal(pen_box_may_hide(t_fw(), 0, &pl, T_FINE(p)), r_box_may_hide(o, &pl, &p));
            agree++;
        }
        /* P between two Q16.16 points (pass 2's 2^-16 mm point), the
         * lamp on one side of it so that P bounds the triangle: the box
         * is kept whenever a Q16.16 point of P's rounding (down or up,
         * per axis) keeps it */
        int sg = rand() % 2 ? 1 : -1;
        struct pen_lamp pm = pl;
        pm.q1.x = p.x + sg * (2 + rand() % 100);
        pm.q1.y = p.y + sg * (2 + rand() % 100);
        pm.q1.z = p.z + sg * (2 + rand() % 100);
        pm.q2 = pm.q1;
        pm.q2.x += sg * (rand() % 50);
        struct fx_vec pf = *T_FINE(p);
        int fr[3] = {1 + rand() % 999, 1 + rand() % 999, 1 + rand() % 999};
        pf.x += fr[0];
        pf.y += fr[1];
        pf.z += fr[2];
        /* a box at P's millimetres, give or take two */
        const int32_t *pc = &p.x;
        int16_t *bn = &o->bmin.x, *bx = &o->bmax.x;
        for (int k = 0; k < 3; k++) {
            int m = (int)((int64_t)pc[k] * 1000 / 65536);
            bn[k] = (int16_t)(m < -32760 || m > 32760 ? 0 : m + rand() % 5 - 2);
            bx[k] = (int16_t)(bn[k] + rand() % 3);
        }
        co->bmin = o->bmin;
        co->bmax = o->bmax;
        int keep = 0;
        for (int c = 0; c < 8; c++) {
            struct fx_vec pn = {p.x + (c & 1), p.y + (c >> 1 & 1), p.z + (c >> 2 & 1)};
            keep |= r_box_may_hide(o, &pm, &pn);
        }
        if (keep) {
            assert_true(pen_box_may_hide(t_fw(), 0, &pm, &pf));
            fine++;
        }
    }
    fprintf(stderr, "box thresholds: %ld cases equal; %ld kept from a point between\n", agree,
            fine);
    assert_true(fine > 1000);
}


/* The scene tables (pen_tables_fill, pen_lamp_of): the lamp as
 * pen_lamp_init makes it, and pen_visible_all with the chunk boxes gives
 * the answer without them, part for part: grids of boxes in file order
 * (chunks that are rows), shuffled boxes (chunks that span the scene),
 * object counts that leave a partial last chunk, the receiver's own object
 * left out */
static void test_penumbra_tables_same_answers(void **state)
{
    (void)state;
    srand(1606);
    static int32_t blk[20000];
    long cases = 0, pen = 0, skipped = 0, with_planes = 0;
    for (int sc = 0; sc < 12; sc++) {
        t_reset();
        int side = 4 + rand() % 13, n = side * side - rand() % side;
        if (n > 250)
            n = 250;
        t_box(-300, -300, -40, 300 * side + 300, 300 * side + 300, 0); /* the floor */
        for (int k = 0; k < n; k++) {
            int i = sc % 2 ? rand() % side : k % side, j = sc % 2 ? rand() % side : k / side;
            int x = 300 * i + 80, y = 300 * j + 80, h = 80 + 40 * ((i * 7 + j * 3) % 5);
            if (k % 5 == 4)
                t_prism(x + 70, y + 70, 60, 0, h);
            else if (k % 7 == 6)
                t_sbox(x, y, 0, x + 140, y + 140, h, 1); /* flagged: no planes stored */
            else
                t_box(x, y, 0, x + 140, y + 140, h);
        }
        if (n < 240) { /* more faces than pen_hidden's stack cache; a tetrahedron */
            t_barrel(150 * side, 150 * side, 200, 300, 100, 3, 20);
            int v[4][3] = {{100, 100, 500}, {500, 130, 520}, {200, 600, 560}, {220, 240, 1100}};
            t_tet((const int(*)[3])v);
        }
        double span = 0.3 * side;
        for (int t = 0; t < 150; t++) {
            /* lamps of 0.3-1.5 m along x or y, points near them and far */
            double ax = span * (rand() % 1000) / 1e3, ay = span * (rand() % 1000) / 1e3;
            double az = 0.5 + 0.1 * (rand() % 20), d = 0.3 + 0.1 * (rand() % 13);
            int along = rand() % 2;
            T_sc.nlamps = 0;
            for (int l = 0; l < 3; l++) /* lamp 1 is the one tested */
                t_lamp(ax + l - 1, ay, az, ax + (along ? 0 : d) + l - 1, ay + (along ? d : 0), az);
            /* with the face planes (room), without them (a little room) */
            uint32_t tw = pen_tables_words(t_fw(), t % 2 ? 1u << 20 : 200u);
            assert_true(tw > 0 && tw <= 2 * sizeof blk / sizeof blk[0]);
            assert_int_equal(tw % 2, 0);
            memset(blk, 0x55, sizeof blk);
            pen_tables_fill(t_fw(), blk, tw);
            with_planes += tw > 200;
            struct pen_lamp pl, pt;
            struct fx_vec p;
            pen_lamp_scene(&pl, &T_lamp[1]);
            pen_lamp_of(t_fw(), blk, tw, 1, &pt);
            assert_memory_equal(&pl.q1, &pt.q1, sizeof pl.q1);
            assert_memory_equal(&pl.q2, &pt.q2, sizeof pl.q2);
            assert_int_equal(pl.len, pt.len);
            assert_null(pl.chunks);
            assert_non_null(pt.chunks);
            assert_true((pt.pofs != 0) == (tw > 200));
            double r = rand() % 2 ? 1.0 : span;
            t_vec(&p, ax + r * ((rand() % 1000) / 1e3 - 0.5), ay + r * ((rand() % 1000) / 1e3 - 0.5),
                  rand() % 3 ? 0 : 0.001 * (rand() % 400));
            if (pl.len <= 0)
                continue;
            for (unsigned c = 0; c < (unsigned)(T_sc.nobjects + PEN_CHUNK - 1) / PEN_CHUNK; c++) {
                struct scn_object cb;
                memcpy(&cb.bmin, pt.chunks + 6 * c, 6);
                memcpy(&cb.bmax, pt.chunks + 6 * c + 3, 6);
                skipped += !r_box_may_hide(&cb, &pl, &p);
            }
            unsigned skip = rand() % 3 ? 0 : (unsigned)(rand() % T_sc.nobjects);
            struct shd_part a[SHD_MAX_PARTS], b[SHD_MAX_PARTS];
            int na = -1, nb = -1;
            enum shd_state sa = pen_visible_all(t_fw(), &pl, T_FINE(p), 0, pl.len, skip, a, &na);
            enum shd_state sb = pen_visible_all(t_fw(), &pt, T_FINE(p), 0, pt.len, skip, b, &nb);
            assert_int_equal(sa, sb);
            assert_int_equal(na, nb);
            for (int k = 0; k < na; k++) {
                assert_int_equal(a[k].s0, b[k].s0);
                assert_int_equal(a[k].s1, b[k].s1);
            }
            cases++;
            pen += sa != SHD_LIT;
        }
    }
    fprintf(stderr, "tables: %ld cases (%ld with face planes), %ld not wholly lit, %ld chunks "
                    "skipped, all equal\n", cases, with_planes, pen, skipped);
    assert_true(with_planes > 0 && with_planes < cases);
    assert_true(skipped > cases);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_penumbra_box_half_hides_lamp),
        cmocka_unit_test(test_penumbra_umbra_and_lit),
        cmocka_unit_test(test_penumbra_two_objects_three_parts),
        cmocka_unit_test(test_penumbra_lamp_through_object),
        cmocka_unit_test(test_penumbra_lamp_parallel_and_coplanar),
        cmocka_unit_test(test_penumbra_lamp_touching),
        cmocka_unit_test(test_penumbra_contact_shadow),
        cmocka_unit_test(test_penumbra_random_against_exact),
        cmocka_unit_test(test_penumbra_hidden_ends_to_the_unit),
        cmocka_unit_test(test_penumbra_far_coordinates),
        cmocka_unit_test(test_penumbra_many_faced_objects),
        cmocka_unit_test(test_penumbra_many_overlapping_penumbrae),
        cmocka_unit_test(test_penumbra_too_many_parts_degrade_gracefully),
        cmocka_unit_test(test_penumbra_same_as_previous_implementation),
        cmocka_unit_test(test_penumbra_box_test_thresholds),
        cmocka_unit_test(test_penumbra_tables_same_answers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
/* debug helper */
void t_debug_case(double px, double py, double pz, double ax, double ay, double az, double bx,
                  double by, double bz);
void t_debug_case(double px, double py, double pz, double ax, double ay, double az, double bx,
                  double by, double bz)
{
    struct pen_lamp pl;
    struct fx_vec p, q1, q2;
    t_vec(&p, px, py, pz);
    t_vec(&q1, ax, ay, az);
    t_vec(&q2, bx, by, bz);
    pen_lamp_init(&pl, &q1, &q2);
    double P[3] = {t_q(p.x), t_q(p.y), t_q(p.z)};
    double Q1[3] = {t_q(q1.x), t_q(q1.y), t_q(q1.z)};
    double Q2[3] = {t_q(q2.x), t_q(q2.y), t_q(q2.z)};
    double L = t_s(pl.len);
    for (unsigned o = 0; o < T_sc.nobjects; o++) {
        int32_t h0, h1;
        struct d_iv iv;
        int a = pen_hidden(t_fw(), o, &pl, T_FINE(p), 0, pl.len, &h0, &h1);
        int b = d_hidden(o, P, Q1, Q2, L, &iv);
        if (a || b)
            fprintf(stderr, "obj %u (nv %d): fw %d [%.6f %.6f]  exact %d [%.6f %.6f]\n", o,
                    T_obj[o].nverts, a, a ? t_s(h0) : 0, a ? t_s(h1) : 0, b, iv.a, iv.b);
    }
}
