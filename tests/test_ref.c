/* test-objs: host/ref_scene host/ref_geom host/ref_render host/ref_img link/img */
/*
 * test_ref.c -- validates the reference renderer (host/ref_*.c) against
 * independent, slower algorithms:
 *   - the closed form against composite Gauss-Legendre quadrature of
 *     E = I int sin(theta) cos(beta) / r^2 dl, evaluated from the geometry
 *     directly (no h/g decomposition), and against the infinite-tube limit
 *     pi I / (2 rho) and the paper's eq. 13;
 *   - occlusion intervals (triangle clipping) against lamp sampling with a
 *     segment-polyhedron test (Liang-Barsky clipping of the segment), ends
 *     found by bisection;
 *   - shadowed illuminance against 200000-point lamp sampling, each point
 *     tested for occlusion by that segment test;
 *   - ray casting against a brute-force per-face plane hit and
 *     point-in-polygon test;
 *   - the scene reader: millimetre rounding, boxes, errors with positions.
 * Measured worst errors are printed on stderr.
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
#include <unistd.h>

#include "ref.h"

/* ---- helpers -------------------------------------------------------------- */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static double urand(double lo, double hi)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return lo + (hi - lo) * ((double)(rng_state >> 11) / 9007199254740992.0);
}

static ref_vec rvec(double lo, double hi)
{
    return ref_v(urand(lo, hi), urand(lo, hi), urand(lo, hi));
}

static ref_vec runit(void)
{
    for (;;) {
        ref_vec v = rvec(-1, 1);
        double l = ref_len(v);
        if (l > 0.1 && l <= 1)
            return ref_scale(v, 1 / l);
    }
}

/* The integrand of (8) straight from the geometry. */
static double integrand(ref_vec p, ref_vec n, ref_vec q, ref_vec L, double I)
{
    ref_vec w = ref_sub(q, p);
    double r = ref_len(w);
    double sin_t = ref_len(ref_cross(L, w)) / r;
    double cos_b = ref_dot(n, w) / r;
    return I * sin_t * cos_b / (r * r);
}

/* Composite 5-point Gauss-Legendre over segment a-b, panels <= h long. */
static double quad(ref_vec p, ref_vec n, ref_vec a, ref_vec b, double I, double h)
{
    static const double x5[5] = {0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                 0.9061798459386640};
    static const double w5[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891,
                                 0.2369268850561891};
    ref_vec ab = ref_sub(b, a);
    double len = ref_len(ab);
    ref_vec L = ref_scale(ab, 1 / len);
    int m = (int)ceil(len / h);
    if (m < 64)
        m = 64;
    double sum = 0, hw = len / m;
    for (int k = 0; k < m; k++) {
        double c = (k + 0.5) * hw;
        for (int g = 0; g < 5; g++) {
            ref_vec q = ref_madd(a, c + 0.5 * hw * x5[g], L);
            sum += w5[g] * integrand(p, n, q, L, I);
        }
    }
    return sum * 0.5 * hw;
}

/* Distance from p to the line through a, b. */
static double line_dist(ref_vec p, ref_vec a, ref_vec b)
{
    ref_vec L = ref_norm(ref_sub(b, a));
    return ref_len(ref_cross(L, ref_sub(p, a)));
}

/* Segment p-q against convex ob shrunk by eps (Liang-Barsky): does the open
 * segment pass through it? */
static int seg_hits(const struct ref_object *ob, ref_vec p, ref_vec q, double eps)
{
    ref_vec d = ref_sub(q, p);
    double t0 = 0, t1 = 1;
    for (int k = 0; k < ob->nfaces; k++) {
        const struct ref_face *f = &ob->faces[k];
        double den = ref_dot(f->n, d), num = (f->d - eps) - ref_dot(f->n, p);
        if (den == 0) {
            if (num < 0)
                return 0;
        } else if (den > 0) {
            t1 = fmin(t1, num / den);
        } else {
            t0 = fmax(t0, num / den);
        }
        if (t0 >= t1)
            return 0;
    }
    return t0 < t1;
}

static const int box_faces[6][4] = {{6, 7, 5, 4}, {0, 1, 3, 2}, {5, 7, 3, 1}, {0, 2, 6, 4}, {7, 6, 2, 3}, {1, 0, 4, 5}};

/* A box of half-sizes h at c, rotated by a random rotation. */
static void make_rotated_box(struct ref_object *o, ref_vec c, ref_vec h)
{
    ref_vec ax = runit();
    ref_vec ay = ref_norm(ref_cross(runit(), ax));
    if (ref_len(ay) < 0.5)
        ay = ref_norm(ref_cross(ref_v(0.3, 0.5, 0.8), ax));
    ref_vec az = ref_cross(ax, ay);
    ref_vec v[8];
    for (int b = 0; b < 8; b++) {
        double sx = b & 1 ? h.x : -h.x, sy = b & 2 ? h.y : -h.y, sz = b & 4 ? h.z : -h.z;
        v[b] = ref_add(c, ref_add(ref_scale(ax, sx), ref_add(ref_scale(ay, sy), ref_scale(az, sz))));
    }
    const int *f[6];
    int nv[6];
    for (int k = 0; k < 6; k++)
        f[k] = box_faces[k], nv[k] = 4;
    char err[200];
    int rc = ref_object_build(o, v, 8, f, nv, 6, NULL, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
}

static void make_tetra(struct ref_object *o, ref_vec c, double size)
{
    ref_vec v[4];
    for (;;) {
        for (int i = 0; i < 4; i++)
            v[i] = ref_add(c, rvec(-size, size));
        double vol = ref_dot(ref_sub(v[1], v[0]), ref_cross(ref_sub(v[2], v[0]), ref_sub(v[3], v[0])));
        if (fabs(vol) > 0.05 * size * size * size)
            break;
    }
    static const int tri[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    int fl[4][3];
    const int *f[4];
    int nv[4];
    for (int k = 0; k < 4; k++) {
        int a = tri[k][0], b = tri[k][1], cc = tri[k][2], other = 6 - a - b - cc;
        /* outward (P1-P2)x(P3-P2) must point away from the fourth vertex */
        ref_vec n = ref_cross(ref_sub(v[a], v[b]), ref_sub(v[cc], v[b]));
        if (ref_dot(n, ref_sub(v[other], v[b])) > 0) {
            int t = a;
            a = cc;
            cc = t;
        }
        fl[k][0] = a, fl[k][1] = b, fl[k][2] = cc;
        f[k] = fl[k];
        nv[k] = 3;
    }
    char err[200];
    int rc = ref_object_build(o, v, 4, f, nv, 4, NULL, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
}

static void make_aabox(struct ref_object *o, ref_vec lo, ref_vec hi)
{
    char err[200];
    assert_int_equal(ref_object_box(o, lo, hi, err, sizeof err), 0);
}

static void scene_init(struct ref_scene *s, int nobj_cap)
{
    memset(s, 0, sizeof *s);
    s->objects = calloc((size_t)nobj_cap, sizeof *s->objects);
    s->lamps = calloc(4, sizeof *s->lamps);
    assert_non_null(s->objects);
    assert_non_null(s->lamps);
    s->fov = 40;
    s->exposure = 1000;
    s->gamma = 1;
}

static void scene_done_object(struct ref_scene *s)
{
    struct ref_object *o = &s->objects[s->nobjects];
    o->first_face = s->nfaces;
    s->nfaces += o->nfaces;
    s->nobjects++;
}

/* ---- illuminance ------------------------------------------------------------- */

static void test_ref_closed_form_matches_quadrature(void **state)
{
    (void)state;
    double worst = 0;
    int n = 0;
    while (n < 3000) {
        ref_vec q1 = rvec(-2, 2), q2 = rvec(-2, 2), p = rvec(-2, 2), nn = runit();
        double I = urand(1, 500);
        if (ref_len(ref_sub(q2, q1)) < 0.05 || line_dist(p, q1, q2) < 0.02)
            continue;
        double t0, t1;
        if (!ref_lit_range(p, nn, q1, q2, &t0, &t1) || t1 - t0 < 1e-3)
            continue;
        ref_vec d = ref_sub(q2, q1);
        ref_vec a = ref_madd(q1, t0, d), b = ref_madd(q1, t1, d);
        double e = ref_lum_segment(p, nn, a, b, I);
        double rho = line_dist(p, q1, q2);
        double qv = quad(p, nn, a, b, I, rho / 24);
        double scale = I / rho; /* the size of E at this distance */
        double err = fabs(e - qv) / fmax(fabs(qv), 1e-6 * scale);
        if (err > worst)
            worst = err;
        if (err > 1e-9)
            fprintf(stderr, "closed form %.15g quadrature %.15g (rel %.3g)\n", e, qv, err);
        assert_true(err <= 1e-9);
        n++;
    }
    fprintf(stderr, "closed form vs quadrature: %d configurations, worst relative error %.3g\n", n, worst);
}

static void test_ref_infinite_tube_limit(void **state)
{
    (void)state;
    double worst = 0;
    for (int k = 0; k < 50; k++) {
        double rho = urand(0.1, 3), I = urand(1, 1000), phi = urand(-1.4, 1.4);
        double X = 1e6 * rho;
        /* lamp along x at height rho; normal tilted by phi about the lamp axis */
        ref_vec p = ref_v(urand(-1, 1), 0, 0);
        ref_vec n = ref_v(0, sin(phi), cos(phi));
        double e = ref_lum_segment(p, n, ref_v(-X, 0, rho), ref_v(X, 0, rho), I);
        double lim = M_PI * I * cos(phi) / (2 * rho);
        double err = fabs(e - lim) / lim;
        worst = fmax(worst, err);
        assert_true(err < 3e-6); /* the tube's finite length: ~ (4/pi) rho / X */
    }
    fprintf(stderr, "infinite tube pi I/(2 rho): worst relative error %.3g (length 2e6 rho)\n", worst);
}

static void test_ref_perpendicular_normal_matches_eq13(void **state)
{
    (void)state;
    double worst = 0;
    for (int k = 0; k < 200; k++) {
        /* N parallel to the lamp: E = (I rho / 2) |1/r1^2 - 1/r2^2| */
        double rho = urand(0.05, 2), x1 = urand(0.01, 2), x2 = x1 + urand(0.01, 3), I = urand(1, 500);
        ref_vec p = ref_v(0, 0, 0), n = ref_v(1, 0, 0);
        double e = ref_lum_segment(p, n, ref_v(x1, rho, 0), ref_v(x2, rho, 0), I);
        double want = I * rho / 2 * fabs(1 / (x1 * x1 + rho * rho) - 1 / (x2 * x2 + rho * rho));
        double err = fabs(e - want) / want;
        worst = fmax(worst, err);
        assert_true(err < 1e-12);
    }
    fprintf(stderr, "eq. 13 (normal along the lamp): worst relative error %.3g\n", worst);
}

static void test_ref_lit_range_clips_to_front(void **state)
{
    (void)state;
    double t0, t1;
    ref_vec p = ref_v(0, 0, 0), n = ref_v(0, 0, 1);
    assert_int_equal(ref_lit_range(p, n, ref_v(0, 0, 1), ref_v(1, 0, 2), &t0, &t1), 1);
    assert_true(t0 == 0 && t1 == 1);
    assert_int_equal(ref_lit_range(p, n, ref_v(0, 0, -1), ref_v(1, 0, -2), &t0, &t1), 0);
    assert_int_equal(ref_lit_range(p, n, ref_v(0, 0, -1), ref_v(1, 0, 3), &t0, &t1), 1);
    assert_true(fabs(t0 - 0.25) < 1e-15 && t1 == 1);
    assert_int_equal(ref_lit_range(p, n, ref_v(0, 0, 3), ref_v(1, 0, -1), &t0, &t1), 1);
    assert_true(t0 == 0 && fabs(t1 - 0.75) < 1e-15);
}

/* ---- occlusion ------------------------------------------------------------- */

/* The exact transition between a hidden and a visible sample, by bisection. */
static double bisect(const struct ref_object *ob, ref_vec p, ref_vec q1, ref_vec q2, double hid, double vis)
{
    ref_vec d = ref_sub(q2, q1);
    for (int k = 0; k < 60; k++) {
        double m = 0.5 * (hid + vis);
        if (seg_hits(ob, p, ref_madd(q1, m, d), REF_EPS_CONTACT))
            hid = m;
        else
            vis = m;
    }
    return 0.5 * (hid + vis);
}

static void test_ref_occlusion_interval_matches_brute_force(void **state)
{
    (void)state;
    enum { N = 4000 };
    static char hit[N + 1];
    double worst = 0;
    int cases = 0, with_hits = 0;
    for (int k = 0; k < 400; k++) {
        struct ref_object ob;
        ref_vec c = rvec(-0.5, 0.5);
        if (k % 2)
            make_rotated_box(&ob, c, rvec(0.05, 0.6));
        else
            make_tetra(&ob, c, urand(0.1, 0.8));
        ref_vec p = ref_add(ref_v(0, 0, -2), rvec(-1, 1));
        ref_vec q1 = ref_add(ref_v(0, 0, 2), rvec(-2, 2)), q2 = ref_add(ref_v(0, 0, 2), rvec(-2, 2));
        if (seg_hits(&ob, p, p, 0) || ref_len(ref_sub(q1, q2)) < 0.1) {
            ref_object_free(&ob);
            continue;
        }
        double ta = urand(0, 0.3), tb = urand(0.7, 1);
        double lo, hi;
        int got = ref_occlusion(&ob, p, q1, q2, ta, tb, REF_EPS_CONTACT, &lo, &hi);
        ref_vec d = ref_sub(q2, q1);
        int nh = 0, runs = 0;
        for (int i = 0; i <= N; i++) {
            double t = ta + (tb - ta) * i / N;
            hit[i] = (char)seg_hits(&ob, p, ref_madd(q1, t, d), REF_EPS_CONTACT);
            nh += hit[i];
            if (hit[i] && (i == 0 || !hit[i - 1]))
                runs++;
        }
        assert_true(runs <= 1); /* one interval, as the convexity argument says */
        if (nh == 0) {
            /* nothing hit: the interval, if any, is narrower than a sample step */
            if (got)
                assert_true(hi - lo <= 2.0 * (tb - ta) / N);
        } else {
            assert_int_equal(got, 1);
            with_hits++;
            int first = 0, last = N;
            while (!hit[first])
                first++;
            while (!hit[last])
                last--;
            double elo = first == 0 ? ta : bisect(&ob, p, q1, q2, ta + (tb - ta) * first / N, ta + (tb - ta) * (first - 1) / N);
            double ehi = last == N ? tb : bisect(&ob, p, q1, q2, ta + (tb - ta) * last / N, ta + (tb - ta) * (last + 1) / N);
            double err = fmax(fabs(lo - elo), fabs(hi - ehi));
            worst = fmax(worst, err);
            if (err > 1e-9)
                fprintf(stderr, "interval [%.12f, %.12f] brute force [%.12f, %.12f]\n", lo, hi, elo, ehi);
            assert_true(err <= 1e-9);
        }
        cases++;
        ref_object_free(&ob);
    }
    fprintf(stderr, "occlusion interval vs bisection on sampled segment tests: %d cases (%d hidden), worst |dt| %.3g\n",
            cases, with_hits, worst);
}

static void test_ref_occluded_lux_matches_lamp_sampling(void **state)
{
    (void)state;
    enum { SAMPLES = 200000 };
    double worst = 0;
    int points = 0, shadowed = 0;
    for (int sc = 0; sc < 8; sc++) {
        struct ref_scene s;
        scene_init(&s, 8);
        make_aabox(&s.objects[0], ref_v(-4, -4, -0.1), ref_v(4, 4, 0)); /* floor */
        scene_done_object(&s);
        for (int k = 0; k < 5; k++) {
            ref_vec c = ref_add(rvec(-1.2, 1.2), ref_v(0, 0, 1.3));
            if (k % 2)
                make_rotated_box(&s.objects[s.nobjects], c, rvec(0.05, 0.4));
            else {
                ref_vec h = rvec(0.05, 0.4);
                make_aabox(&s.objects[s.nobjects], ref_sub(c, h), ref_add(c, h));
            }
            scene_done_object(&s);
        }
        /* and one resting on the floor (contact) */
        make_aabox(&s.objects[s.nobjects], ref_v(-0.3, -0.3, 0), ref_v(0.3, 0.3, 0.5));
        scene_done_object(&s);
        struct ref_lamp *l = &s.lamps[0];
        l->q1 = ref_add(ref_v(-1.5, 0, 3), rvec(-0.5, 0.5));
        l->q2 = ref_add(ref_v(1.5, 0, 3), rvec(-0.5, 0.5));
        l->intensity = urand(50, 500);
        s.nlamps = 1;
        for (int pi = 0; pi < 4; pi++) {
            ref_vec p = ref_v(urand(-2, 2), urand(-2, 2), 0);
            if (fabs(p.x) <= 0.3 && fabs(p.y) <= 0.3)
                continue; /* under the resting box */
            ref_vec n = ref_v(0, 0, 1);
            enum ref_state st;
            double e = ref_lamp_lux(&s, l, p, n, 0, 1, &st);
            double t0, t1;
            assert_int_equal(ref_lit_range(p, n, l->q1, l->q2, &t0, &t1), 1);
            ref_vec d = ref_sub(l->q2, l->q1);
            double len = ref_len(d) * (t1 - t0), dl = len / SAMPLES, sum = 0, fmax_ = 0;
            ref_vec L = ref_norm(d);
            int switches = 0, prev = -1, nvis = 0;
            for (int k = 0; k < SAMPLES; k++) {
                double t = t0 + (t1 - t0) * (k + 0.5) / SAMPLES;
                ref_vec q = ref_madd(l->q1, t, d);
                int vis = 1;
                for (int o = 1; o < s.nobjects && vis; o++)
                    if (seg_hits(&s.objects[o], p, q, REF_EPS_CONTACT))
                        vis = 0;
                double f = integrand(p, n, q, L, l->intensity);
                fmax_ = fmax(fmax_, f);
                if (vis)
                    sum += f * dl, nvis++;
                if (prev >= 0 && vis != prev)
                    switches++;
                prev = vis;
            }
            /* midpoint rule: O(dl^2) on smooth parts, <= dl fmax per switch */
            double bound = (switches + 1) * dl * fmax_ + 1e-9 * fmax_ * len;
            double err = fabs(e - sum);
            double rel = err / fmax(sum, 1e-12);
            if (switches)
                shadowed++;
            if (sum > 1e-6)
                worst = fmax(worst, rel);
            if (err > bound)
                fprintf(stderr, "shadowed lux %.12g sampled %.12g (switches %d, bound %.3g)\n", e, sum, switches, bound);
            assert_true(err <= bound);
            assert_int_equal(st, nvis == SAMPLES && switches == 0 ? REF_LIT : nvis == 0 ? REF_UMBRA : REF_PENUMBRA);
            points++;
        }
        ref_scene_free(&s);
    }
    fprintf(stderr, "shadowed lux vs %d-point lamp sampling: %d points (%d with shadow edges), worst relative error %.3g\n",
            SAMPLES, points, shadowed, worst);
}

static void test_ref_contact_does_not_shadow(void **state)
{
    (void)state;
    struct ref_scene s;
    scene_init(&s, 4);
    make_aabox(&s.objects[0], ref_v(-4, -4, -0.1), ref_v(4, 4, 0));
    scene_done_object(&s);
    make_aabox(&s.objects[1], ref_v(0, 0, 0), ref_v(1, 1, 1));
    scene_done_object(&s);
    struct ref_lamp *l = &s.lamps[0];
    l->q1 = ref_v(1.5, -1, 2);
    l->q2 = ref_v(1.5, 2, 2);
    l->intensity = 100;
    s.nlamps = 1;
    enum ref_state st;
    /* floor points on and just beside the box's face plane x = 1, lamp beyond */
    double e0 = ref_lamp_lux(&s, l, ref_v(1, 0.5, 0), ref_v(0, 0, 1), 0, 1, &st);
    assert_int_equal(st, REF_LIT);
    assert_true(fabs(e0 - ref_lamp_lux(&s, l, ref_v(1, 0.5, 0), ref_v(0, 0, 1), 0, 0, NULL)) == 0);
    ref_lamp_lux(&s, l, ref_v(1.000001, 0.5, 0), ref_v(0, 0, 1), 0, 1, &st);
    assert_int_equal(st, REF_LIT);
    /* the box's own top and side are not shadowed by the box */
    ref_lamp_lux(&s, l, ref_v(0.5, 0.5, 1), ref_v(0, 0, 1), 1, 1, &st);
    assert_int_equal(st, REF_LIT);
    ref_lamp_lux(&s, l, ref_v(1, 0.5, 0.5), ref_v(1, 0, 0), 1, 1, &st);
    assert_int_equal(st, REF_LIT);
    /* and as a probe (no object skipped) the same */
    ref_lamp_lux(&s, l, ref_v(0.5, 0.5, 1), ref_v(0, 0, 1), -1, 1, &st);
    assert_int_equal(st, REF_LIT);
    /* a floor point on the far side is shadowed */
    ref_lamp_lux(&s, l, ref_v(-0.3, 0.5, 0), ref_v(0, 0, 1), 0, 1, &st);
    assert_true(st == REF_PENUMBRA || st == REF_UMBRA);
    ref_scene_free(&s);
}

/* ---- ray casting ------------------------------------------------------------ */

/* Distance of x inside face k's polygon (negative outside). */
static double face_margin(const struct ref_object *ob, int k, ref_vec x)
{
    const struct ref_face *f = &ob->faces[k];
    double m = INFINITY;
    for (int a = 0; a < f->nverts; a++) {
        ref_vec v0 = ob->verts[f->v[a]], v1 = ob->verts[f->v[(a + 1) % f->nverts]];
        ref_vec e = ref_sub(v1, v0);
        m = fmin(m, -ref_dot(ref_cross(e, ref_sub(x, v0)), f->n) / ref_len(e));
    }
    return m;
}

static int brute_ray(const struct ref_scene *s, ref_vec o, ref_vec d, double *tbest, int *fbest, double *margin)
{
    *tbest = INFINITY;
    *fbest = -1;
    for (int i = 0; i < s->nobjects; i++) {
        const struct ref_object *ob = &s->objects[i];
        for (int k = 0; k < ob->nfaces; k++) {
            const struct ref_face *f = &ob->faces[k];
            double den = ref_dot(f->n, d);
            if (!(den < 0))
                continue;
            double t = (f->d - ref_dot(f->n, o)) / den;
            if (!(t > 0))
                continue;
            double m = face_margin(ob, k, ref_madd(o, t, d));
            if (m >= 0 && t < *tbest) {
                *tbest = t;
                *fbest = ob->first_face + k;
                *margin = m;
            }
        }
    }
    return *fbest >= 0;
}

static void test_ref_ray_cast_matches_point_in_polygon(void **state)
{
    (void)state;
    int rays = 0, hits = 0, near_edge = 0;
    double worst_t = 0;
    for (int sc = 0; sc < 10; sc++) {
        struct ref_scene s;
        scene_init(&s, 12);
        for (int k = 0; k < 12; k++) {
            ref_vec c = rvec(-2, 2);
            if (k % 3 == 0)
                make_tetra(&s.objects[k], c, urand(0.2, 1));
            else if (k % 3 == 1)
                make_rotated_box(&s.objects[k], c, rvec(0.1, 0.7));
            else {
                ref_vec h = rvec(0.1, 0.7);
                make_aabox(&s.objects[k], ref_sub(c, h), ref_add(c, h));
            }
            scene_done_object(&s);
        }
        for (int r = 0; r < 5000; r++) {
            ref_vec o = ref_scale(runit(), urand(4, 8));
            ref_vec aim = rvec(-2, 2);
            if (r % 4 == 0) { /* aim at a point on an edge of some object */
                const struct ref_object *eo = &s.objects[r / 4 % s.nobjects];
                const struct ref_face *ef = &eo->faces[r / 7 % eo->nfaces];
                int a = r / 3 % ef->nverts;
                aim = ref_madd(eo->verts[ef->v[a]], urand(0, 1),
                               ref_sub(eo->verts[ef->v[(a + 1) % ef->nverts]], eo->verts[ef->v[a]]));
            }
            ref_vec d = ref_sub(aim, o);
            double t1, t2, margin = 0;
            int ob, f1, f2;
            int h1 = ref_ray_scene(&s, o, d, &t1, &ob, &f1);
            int h2 = brute_ray(&s, o, d, &t2, &f2, &margin);
            rays++;
            if (h1 != h2 || (h1 && f1 != f2)) {
                /* allowed only where either hit is at a face's edge, or a tie */
                const double tol = 1e-9;
                double m1 = h1 ? face_margin(&s.objects[ob], f1 - s.objects[ob].first_face, ref_madd(o, t1, d)) : 1;
                int ok = (h2 && margin < tol) || (h1 && m1 < tol) || (h1 && h2 && fabs(t1 - t2) < 1e-9 * t2);
                if (!ok)
                    fprintf(stderr, "ray %d: cast %d face %d t %.15g, brute %d face %d t %.15g margin %.3g\n", r, h1,
                            f1, t1, h2, f2, t2, margin);
                assert_true(ok);
                near_edge++;
                continue;
            }
            if (h1) {
                hits++;
                worst_t = fmax(worst_t, fabs(t1 - t2) / t2);
                assert_true(fabs(t1 - t2) <= 1e-12 * t2);
            }
        }
        ref_scene_free(&s);
    }
    fprintf(stderr, "ray casting vs point-in-polygon: %d rays, %d hits agree (worst rel dt %.3g), %d at edges\n", rays,
            hits, worst_t, near_edge);
}

/* ---- scene reader ------------------------------------------------------------ */

static void test_ref_round_mm_on_decimal_digits(void **state)
{
    (void)state;
    static const struct {
        const char *s;
        long mm;
    } ok[] = {{"0.0005", 1},   {"-0.0005", -1}, {"0.00049999", 0}, {"1.2345", 1235}, {"-1.2345", -1235},
              {"2e-1", 200},   {"3", 3000},     {"32.767", 32767}, {"-32.7674", -32767}, {"0", 0},
              {".5", 500},     {"5.", 5000},    {"1.0015", 1002},  {"12.3456789e1", 123457},
              {"1E-3", 1},     {"+0.25", 250},  {"0.0004999999999999999999999", 0}, {"4.0005e-3", 4}};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        long mm = -99999;
        if (ok[i].mm > 32767) {
            assert_int_equal(ref_round_mm(ok[i].s, strlen(ok[i].s), &mm), -1);
            continue;
        }
        int rc = ref_round_mm(ok[i].s, strlen(ok[i].s), &mm);
        if (rc != 0 || mm != ok[i].mm)
            fprintf(stderr, "%s -> rc %d mm %ld, want %ld\n", ok[i].s, rc, mm, ok[i].mm);
        assert_int_equal(rc, 0);
        assert_int_equal(mm, ok[i].mm);
    }
    long mm;
    assert_int_equal(ref_round_mm("32.7675", 7, &mm), -1);
    assert_int_equal(ref_round_mm("1e9", 3, &mm), -1);
    assert_int_equal(ref_round_mm("1..2", 4, &mm), -1);
    assert_int_equal(ref_round_mm("e3", 2, &mm), -1);
    assert_int_equal(ref_round_mm("-", 1, &mm), -1);
}

static const char good_scene[] = "# a comment\n"
                                 "senko 1\n"
                                 "camera eye 3 -4 2 look 0 0 0.5 fov 50\n"
                                 "exposure 300\n"
                                 "gamma 2.2\n"
                                 "ambient 4\n"
                                 "background 1 2 3\n"
                                 "lamp tube from -1 0 2.5 to 1 0 2.5 intensity 200 color 1 0.9 0.8\n"
                                 "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\n"
                                 "box cube min 0.0005 -0.5 0 max 1.2345 0.5 1 color 0.5 0.2 0.1  # trailing\n"
                                 "polyhedron wedge color 0.2 0.3 0.4\n"
                                 "  v 0 0 0\n  v 1 0 0\n  v 1 1 0\n  v 0 1 0\n  v 0 0 1\n  v 1 0 1\n"
                                 "  f 1 2 3 4\n  f 1 5 6 2\n  f 2 6 3\n  f 1 4 5\n  f 4 3 6 5\n"
                                 "end\n";

static void test_ref_scene_reads_statements_and_boxes(void **state)
{
    (void)state;
    struct ref_scene s;
    char err[512];
    int rc = ref_scene_parse("t.scn", good_scene, strlen(good_scene), &s, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    assert_int_equal(s.nobjects, 3);
    assert_int_equal(s.nlamps, 1);
    assert_int_equal(s.nfaces, 17);
    /* held as the firmware holds them: Q16.16, colours Q4.12 */
    assert_true(s.fov == 50 && s.exposure == 300 && s.gamma == 144179 / 65536.0 && s.ambient == 4);
    assert_int_equal(s.background[2], 3);
    assert_true(s.lamps[0].rgb[1] == 3686 / 4096.0); /* 0.9 * 4096 = 3686.4 */
    const struct ref_object *cube = &s.objects[1];
    assert_string_equal(cube->name, "cube");
    assert_int_equal(cube->first_face, 6);
    assert_true(cube->bmin.x == 0.001 && cube->bmax.x == 1.235); /* millimetre rounding, ties away */
    /* each box face's plane holds its four corners, normals outward */
    for (int k = 0; k < 6; k++) {
        const struct ref_face *f = &cube->faces[k];
        for (int a = 0; a < 4; a++)
            assert_true(fabs(ref_dot(f->n, cube->verts[f->v[a]]) - f->d) < 1e-15);
        assert_true(ref_dot(f->n, cube->centre) - f->d < 0);
    }
    assert_int_equal(s.objects[2].nfaces, 5);
    ref_scene_free(&s);
    /* the polyhedron block may also end at the next statement (no 'end') */
    const char *noend = "senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                        "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\nbox b min 2 2 2 max 3 3 3 color 1 1 1\nend\n";
    rc = ref_scene_parse("t.scn", noend, strlen(noend), &s, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    assert_int_equal(s.nobjects, 2);
    ref_scene_free(&s);
}

static void expect_error(const char *text, const char *where, const char *words)
{
    struct ref_scene s;
    char err[512];
    int rc = ref_scene_parse("bad.scn", text, strlen(text), &s, err, sizeof err);
    if (rc != -1 || strstr(err, where) != err || !strstr(err, words))
        fprintf(stderr, "scene:\n%s\ngot rc %d: %s\nwant %s ... %s\n", text, rc, rc ? err : "", where, words);
    assert_int_equal(rc, -1);
    assert_true(strstr(err, where) == err);
    assert_non_null(strstr(err, words));
    assert_int_equal(s.nobjects, 0);
    assert_null(s.objects);
}

static void test_ref_scene_errors_name_line_and_column(void **state)
{
    (void)state;
    expect_error("", "bad.scn:1:1:", "senko 1");
    expect_error("camera eye 0 0 0 look 1 1 1\n", "bad.scn:1:1:", "first statement");
    expect_error("senko 2\n", "bad.scn:1:7:", "version");
    expect_error("senko 1\ncamera eye 0 0 x look 1 1 1\n", "bad.scn:2:16:", "number");
    expect_error("senko 1\ncamera eye 0 0 0 lock 1 1 1\n", "bad.scn:2:18:", "'look'");
    expect_error("senko 1\ncamera eye 0 0 0 look 1 1 1 fov 180\n", "bad.scn:2:33:", "out of range");
    expect_error("senko 1\nlamp 1tube from 0 0 0 to 1 0 0 intensity 5\n", "bad.scn:2:6:", "letter");
    expect_error("senko 1\nlamp t from 0 0 0 to 1 0 0\n", "bad.scn:2:27:", "'intensity'");
    expect_error("senko 1\nlamp t from 0 0 0 to 0 0 0 intensity 5\n", "bad.scn:2:1:", "zero length");
    expect_error("senko 1\nbox b min 0 0 0 max 1 1 1 color 1 1 2\n", "bad.scn:2:37:", "out of range");
    expect_error("senko 1\nbox b min 0 0 0 max 1 0.0004 1 color 1 1 1\n", "bad.scn:2:11:", "min must be below max");
    expect_error("senko 1\nbox b min 0 0 0 max 1 1 40 color 1 1 1\n", "bad.scn:2:25:", "out of range");
    expect_error("senko 1\nfrobnicate 3\n", "bad.scn:2:1:", "unknown statement");
    expect_error("senko 1\nexposure 3 4\n", "bad.scn:2:12:", "unexpected '4'");
    expect_error("senko 1\nexposure 3\xc3\xa9\n", "bad.scn:2:11:", "unexpected character");
    expect_error("senko 1\nbox b min 0 0 0 max 1 1 1 color 1 1 1\nend\nbox c min 0 0 0 max 1 1 1 color 1 1 1\n",
                 "bad.scn:4:1:", "after the scene's 'end'");
    /* polyhedra: counter-clockwise faces get the hint */
    expect_error("senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                 "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nend\n",
                 "bad.scn:2:1:", "counter-clockwise");
    /* one face reversed: named by its line */
    expect_error("senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                 "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 3 4\nend\n",
                 "bad.scn:10:1:", "counter-clockwise");
    /* not closed: a cube without its y = 0 face */
    expect_error("senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                 "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
                 "f 7 8 6 5\nf 1 2 4 3\nf 6 8 4 2\nf 1 3 7 5\nf 8 7 3 4\nend\n",
                 "bad.scn:", "not closed");
    /* not planar */
    expect_error("senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.1\n"
                 "v 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
                 "f 7 8 6 5\nf 1 2 4 3\nf 6 8 4 2\nf 1 3 7 5\nf 8 7 3 4\nf 2 1 5 6\nend\n",
                 "bad.scn:", "not planar");
    /* vertex number out of range, with its column */
    expect_error("senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "bad.scn:6:7:", "out of range");
    /* not convex: a bipyramid with its lower apex pushed up inside (an arrowhead) */
    expect_error("senko 1\npolyhedron t color 1 1 1\n"
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.333 0.333 1\nv 0.333 0.333 0.5\n"
                 "f 4 2 1\nf 4 3 2\nf 4 1 3\nf 5 1 2\nf 5 2 3\nf 5 3 1\nend\n",
                 "bad.scn:", "not convex");
}

/* The lamp's diameter: 26 mm by default, to the millimetre, either side of
 * the colour, 0 .. 1 m. */
/* The reference reads the scene as the firmware holds it: lamp ends at
 * 2^-16 mm, eye and look at 2^-16 m (scene.h), so the two render the same
 * lamp and camera; and a lamp whose ends the firmware holds as one point
 * (2^-16 m) is refused by both. */
static void test_ref_scene_holds_lamps_and_camera_as_the_firmware(void **state)
{
    (void)state;
    static const char *text = "senko 1\ncamera eye 2.52 -2.62 2.94 look 0.9 0.9 0 fov 50\n"
                              "lamp tube from -0.6 2.99998 1.8 to 0.6 2.99998 1.8 intensity 253.7\n"
                              "box b min 0 0 0 max 1 1 1 color 0.5 0.5 0.5\nend\n";
    struct ref_scene s;
    char err[512];
    assert_int_equal(ref_scene_parse("t.scn", text, strlen(text), &s, err, sizeof err), 0);
    assert_true(s.eye.x == 165151 / 65536.0);  /* 2.52 * 65536 = 165150.72 */
    assert_true(s.look.y == 58982 / 65536.0);  /* 0.9 * 65536 = 58982.4 */
    assert_true(s.lamps[0].q1.y == 196606689 / 65536000.0); /* 196606689.28 */
    assert_true(s.lamps[0].q2.x == 0.6);       /* 39321600 exactly */
    assert_true(s.lamps[0].intensity == 16626483 / 65536.0); /* 253.7 * 65536 = 16626483.2 */
    ref_scene_free(&s);
    static const char *tiny = "senko 1\nlamp t from 0 0 0 to 0.000007 0 0 intensity 5\nend\n";
    assert_int_not_equal(ref_scene_parse("t.scn", tiny, strlen(tiny), &s, err, sizeof err), 0);
    assert_non_null(strstr(err, "zero length"));
}

static void test_ref_scene_lamp_diameter(void **state)
{
    (void)state;
    struct ref_scene s;
    char err[512];
    const char *t = "senko 1\nlamp a from 0 0 3 to 1 0 3 intensity 5\n"
                    "lamp b from 0 0 3 to 1 0 3 intensity 5 diameter 0.0384 color 1 0 0\n"
                    "lamp c from 0 0 3 to 1 0 3 intensity 5 color 0 1 0 diameter 0\nend\n";
    int rc = ref_scene_parse("t.scn", t, strlen(t), &s, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);
    assert_true(s.lamps[0].diameter == 0.026);
    assert_true(s.lamps[1].diameter == 0.038 && s.lamps[1].rgb[1] == 0);
    assert_true(s.lamps[2].diameter == 0 && s.lamps[2].rgb[1] == 1);
    ref_scene_free(&s);
    expect_error("senko 1\nlamp a from 0 0 3 to 1 0 3 intensity 5 diameter 2\n", "bad.scn:2:49:", "out of range");
    expect_error("senko 1\nlamp a from 0 0 3 to 1 0 3 intensity 5 diameter -1\n", "bad.scn:2:49:", "out of range");
    expect_error("senko 1\nlamp a from 0 0 3 to 1 0 3 intensity 5 diameter 1 diameter 1\n", "bad.scn:2:51:",
                 "found 'diameter'");
    expect_error("senko 1\nlamp a from 0 0 3 to 1 0 3 intensity 5 width 1\n", "bad.scn:2:40:", "found 'width'");
}

/* ---- pictures ------------------------------------------------------------- */

static void test_ref_render_floor_pixel_matches_formula(void **state)
{
    (void)state;
    const char *text = "senko 1\ncamera eye 0 -3 3 look 0 0 0 fov 30\nexposure 200\nambient 5\nbackground 9 8 7\n"
                       "lamp t from -1 0 2 to 1 0 2 intensity 150 color 1 0.5 0.25\n"
                       "box floor min -1 -1 -0.1 max 1 0.9 0 color 0.8 0.6 0.4\n";
    struct ref_scene s;
    char err[512];
    assert_int_equal(ref_scene_parse("r.scn", text, strlen(text), &s, err, sizeof err), 0);
    unsigned char *rgb = malloc(3 * REF_W * REF_H), *edge = malloc(REF_W * REF_H);
    assert_non_null(rgb);
    assert_non_null(edge);
    struct ref_stats st;
    ref_render(&s, 1, rgb, edge, REF_EDGE_PX, &st);
    assert_int_equal(st.pixels_lit + st.pixels_penumbra + st.pixels_umbra + st.pixels_background, REF_W * REF_H);
    assert_int_equal(st.pixels_penumbra + st.pixels_umbra, 0);
    assert_memory_equal(rgb, "\x09\x08\x07", 3); /* top-left corner sees the sky */
    /* the centre pixel's ray (256.5 is the centre of pixel 256) hits the floor near the origin */
    struct ref_camera cam;
    ref_camera_init(&s, &cam);
    ref_vec d = ref_camera_dir(&cam, 256.5, 256.5);
    double t;
    int o, f;
    assert_int_equal(ref_ray_scene(&s, cam.eye, d, &t, &o, &f), 1);
    assert_int_equal(f, 0); /* the floor's top */
    ref_vec p = ref_madd(cam.eye, t, d);
    assert_true(fabs(p.z) < 1e-12);
    double e = ref_lum_segment(p, ref_v(0, 0, 1), s.lamps[0].q1, s.lamps[0].q2, 150);
    const double lc[3] = {1, 0.5, 0.25}, rho[3] = {0.8, 0.6, 0.4};
    for (int c = 0; c < 3; c++) {
        double v = rho[c] * (5 + e * lc[c]) / 200;
        v = v > 1 ? 1 : v;
        assert_int_equal(rgb[3 * (256 * REF_W + 256) + c], (int)floor(255 * v + 0.5));
    }
    /* the edge mask marks the floor's outline only */
    long marked = 0;
    for (long i = 0; i < REF_W * REF_H; i++)
        marked += edge[i] != 0;
    if (!(marked > 0 && marked < 400))
        fprintf(stderr, "edge mask: %ld pixels marked\n", marked);
    assert_true(marked > 0 && marked < 400);
    /* image files round-trip */
    char path[] = "/tmp/test_ref_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    char png[64], ppm[64];
    snprintf(png, sizeof png, "%s.png", path);
    snprintf(ppm, sizeof ppm, "%s.ppm", path);
    assert_int_equal(ref_img_write(png, REF_W, REF_H, 3, rgb), 0);
    assert_int_equal(ref_img_write(ppm, REF_W, REF_H, 3, rgb), 0);
    for (int k = 0; k < 2; k++) {
        int w, h;
        unsigned char *back;
        assert_int_equal(ref_img_read(k ? ppm : png, 3, &w, &h, &back, err, sizeof err), 0);
        assert_int_equal(w, REF_W);
        assert_int_equal(h, REF_H);
        assert_memory_equal(back, rgb, 3 * REF_W * REF_H);
        free(back);
    }
    remove(png);
    remove(ppm);
    remove(path);
    close(fd);
    free(rgb);
    free(edge);
    ref_scene_free(&s);
}

static void test_ref_edge_mask_marks_coplanar_ties(void **state)
{
    (void)state;
    /* two overlapping boxes share the front plane y = 0: a depth tie */
    const char *text = "senko 1\ncamera eye 0.75 -4 0.5 look 0.75 0 0.5 fov 30\n"
                       "lamp t from -1 -2 2 to 2 -2 2 intensity 100\n"
                       "box a min 0 0 0 max 1 1 1 color 1 0 0\n"
                       "box b min 0.5 0 0 max 1.5 1 1 color 0 1 0\n";
    struct ref_scene s;
    char err[512];
    assert_int_equal(ref_scene_parse("tie.scn", text, strlen(text), &s, err, sizeof err), 0);
    unsigned char *rgb = malloc(3 * REF_W * REF_H), *edge = malloc(REF_W * REF_H);
    assert_non_null(rgb);
    assert_non_null(edge);
    struct ref_stats st;
    ref_render(&s, 1, rgb, edge, REF_EDGE_PX, &st);
    struct ref_camera cam;
    ref_camera_init(&s, &cam);
    long tie = 0, single = 0;
    for (int j = 0; j < REF_H; j++)
        for (int i = 0; i < REF_W; i++) {
            ref_vec d = ref_camera_dir(&cam, i + 0.5, j + 0.5);
            double t;
            int o, f;
            if (!ref_ray_scene(&s, cam.eye, d, &t, &o, &f))
                continue;
            ref_vec p = ref_madd(cam.eye, t, d);
            if (p.x > 0.51 && p.x < 0.99 && p.z > 0.01 && p.z < 0.99) {
                tie++;
                assert_int_equal(edge[j * REF_W + i], 255);
            } else if ((p.x > 0.01 && p.x < 0.49) || (p.x > 1.01 && p.x < 1.49)) {
                if (p.z > 0.01 && p.z < 0.99) {
                    single++;
                    assert_int_equal(edge[j * REF_W + i], 0);
                }
            }
        }
    assert_true(tie > 1000 && single > 1000);
    free(rgb);
    free(edge);
    ref_scene_free(&s);
}

static void test_ref_edge_mask_marks_zero_width_penumbra(void **state)
{
    (void)state;
    /* a block whose top edge y = 1, z = 1 is parallel to the lamp: behind
     * it the floor goes from umbra to lit at once across y = 2 (the plane
     * through the lamp's line and that edge) */
    const char *text = "senko 1\ncamera eye 0.3 -1 4 look 0 2.2 0 fov 50\nexposure 20\n"
                       "lamp t from -1 0 2 to 1 0 2 intensity 100\n"
                       "box floor min -4 -2 -0.1 max 4 5 0 color 0.8 0.8 0.8\n"
                       "box block min -3 0.5 0 max 3 1 1 color 0.5 0.5 0.5\n";
    struct ref_scene s;
    char err[512];
    assert_int_equal(ref_scene_parse("pen.scn", text, strlen(text), &s, err, sizeof err), 0);
    enum ref_state st;
    double e0 = ref_lamp_lux(&s, &s.lamps[0], ref_v(0.2, 2 - 1e-7, 0), ref_v(0, 0, 1), 0, 1, &st);
    assert_int_equal(st, REF_UMBRA);
    assert_true(e0 == 0);
    double e1 = ref_lamp_lux(&s, &s.lamps[0], ref_v(0.2, 2 + 1e-7, 0), ref_v(0, 0, 1), 0, 1, &st);
    assert_int_equal(st, REF_LIT);
    assert_true(e1 > 5);
    unsigned char *rgb = malloc(3 * REF_W * REF_H), *edge = malloc(REF_W * REF_H);
    assert_non_null(rgb);
    assert_non_null(edge);
    struct ref_stats rs;
    ref_render(&s, 1, rgb, edge, 0.5, &rs);
    struct ref_camera cam;
    ref_camera_init(&s, &cam);
    int columns = 0;
    for (int i = 0; i < REF_W; i++) {
        double yprev = -1;
        for (int j = REF_H - 1; j >= 0; j--) {
            ref_vec d = ref_camera_dir(&cam, i + 0.5, j + 0.5);
            double t;
            int o, f;
            if (!ref_ray_scene(&s, cam.eye, d, &t, &o, &f) || o != 0)
                continue;
            double y = cam.eye.y + t * d.y, x = cam.eye.x + t * d.x;
            if (yprev >= 0 && yprev < 2 && y >= 2 && fabs(x) < 0.5) {
                /* pixels j (beyond) and j+1 (before) straddle the jump */
                assert_true(edge[j * REF_W + i] || edge[(j + 1) * REF_W + i]);
                assert_true(abs((int)rgb[3 * (j * REF_W + i)] - (int)rgb[3 * ((j + 1) * REF_W + i)]) > 8);
                columns++;
            }
            yprev = y;
        }
    }
    assert_true(columns > 20);
    /* without shadows there is nothing to mark there: the floor is open */
    ref_render(&s, 0, rgb, edge, 0.5, &rs);
    int near = 0;
    for (int j = 0; j < REF_H; j++)
        for (int i = 0; i < REF_W; i++) {
            ref_vec d = ref_camera_dir(&cam, i + 0.5, j + 0.5);
            double t;
            int o, f;
            if (!ref_ray_scene(&s, cam.eye, d, &t, &o, &f) || o != 0)
                continue;
            double y = cam.eye.y + t * d.y, x = cam.eye.x + t * d.x;
            if (fabs(y - 2) < 0.05 && fabs(x) < 0.5) {
                near++;
                assert_int_equal(edge[j * REF_W + i], 0);
            }
        }
    assert_true(near > 100);
    free(rgb);
    free(edge);
    ref_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ref_closed_form_matches_quadrature),
        cmocka_unit_test(test_ref_infinite_tube_limit),
        cmocka_unit_test(test_ref_perpendicular_normal_matches_eq13),
        cmocka_unit_test(test_ref_lit_range_clips_to_front),
        cmocka_unit_test(test_ref_occlusion_interval_matches_brute_force),
        cmocka_unit_test(test_ref_occluded_lux_matches_lamp_sampling),
        cmocka_unit_test(test_ref_contact_does_not_shadow),
        cmocka_unit_test(test_ref_ray_cast_matches_point_in_polygon),
        cmocka_unit_test(test_ref_round_mm_on_decimal_digits),
        cmocka_unit_test(test_ref_scene_reads_statements_and_boxes),
        cmocka_unit_test(test_ref_scene_errors_name_line_and_column),
        cmocka_unit_test(test_ref_scene_holds_lamps_and_camera_as_the_firmware),
        cmocka_unit_test(test_ref_scene_lamp_diameter),
        cmocka_unit_test(test_ref_render_floor_pixel_matches_formula),
        cmocka_unit_test(test_ref_edge_mask_marks_coplanar_ties),
        cmocka_unit_test(test_ref_edge_mask_marks_zero_width_penumbra),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
