/* test-objs: fw/penumbra fw/fixed fw/core fw/io tests/hw_double */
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
    enum shd_state st = pen_visible_all(&T_fw, &pl, &p, 0, pl.len, skip, parts, &np);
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
        cmocka_unit_test(test_penumbra_far_coordinates),
        cmocka_unit_test(test_penumbra_many_faced_objects),
        cmocka_unit_test(test_penumbra_many_overlapping_penumbrae),
        cmocka_unit_test(test_penumbra_too_many_parts_degrade_gracefully),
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
    double L = t_q(pl.len);
    for (unsigned o = 0; o < T_sc.nobjects; o++) {
        int32_t h0, h1;
        struct d_iv iv;
        int a = pen_hidden(&T_fw, o, &pl, &p, 0, pl.len, &h0, &h1);
        int b = d_hidden(o, P, Q1, Q2, L, &iv);
        if (a || b)
            fprintf(stderr, "obj %u (nv %d): fw %d [%.6f %.6f]  exact %d [%.6f %.6f]\n", o,
                    T_obj[o].nverts, a, a ? t_q(h0) : 0, a ? t_q(h1) : 0, b, iv.a, iv.b);
    }
}
