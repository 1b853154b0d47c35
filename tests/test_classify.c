/* test-objs: fw/classify fw/illum fw/view fw/fixed fw/core fw/io tests/hw_double emu/dev_display tests/render_fix fw/scene fw/lex */
/*
 * test_classify.c -- face classes against lamps (firmware/classify.c,
 * PAPER.md 3.3) against the same computation in double precision: classes
 * a/b/c, the lit part of the lamp for class b, exact zeros (a lamp end on
 * a face's plane), and cls_clip for arbitrary planes.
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

#include "classify.h"
#include "hw.h"
#include "hw_double.h"
#include "render_fix.h"
#include "scene.h"
#include "view.h"

static struct fw FW;
static struct rf_scene S;
static struct rf_obj OBJ[16];

static double urand(double a, double b)
{
    return a + (b - a) * (rand() / (double)RAND_MAX);
}

static void run_prepare(void *arg)
{
    (void)arg;
    rf_build(&FW, &S);
    cls_prepare(&FW);
}

static void build(void)
{
    hwd_reset(16384, 1024);
    assert_int_equal(hwd_run(run_prepare, NULL), -1);
}

/* class and lit range of plane (n, d) (doubles) for lamp l, as the header
 * defines them; returns -1 when too close to call */
static int want_class(const struct scn_lamp *la, const double n[3], double d, double *s0, double *s1)
{
    /* the ends as classify.c takes them: 2^-16 mm (scene.h) */
    double q1[3] = {la->f1.x / 65536000.0, la->f1.y / 65536000.0, la->f1.z / 65536000.0};
    double q2[3] = {la->f2.x / 65536000.0, la->f2.y / 65536000.0, la->f2.z / 65536000.0};
    double f1 = n[0] * q1[0] + n[1] * q1[1] + n[2] * q1[2] - d;
    double f2 = n[0] * q2[0] + n[1] * q2[1] + n[2] * q2[2] - d;
    double len = sqrt(pow(q2[0] - q1[0], 2) + pow(q2[1] - q1[1], 2) + pow(q2[2] - q1[2], 2));
    if ((f1 != 0 && fabs(f1) < 1e-7) || (f2 != 0 && fabs(f2) < 1e-7))
        return -1;
    if (f1 >= 0 && f2 >= 0 && (f1 != 0 || f2 != 0)) {
        *s0 = 0;
        *s1 = len;
        return CLS_A;
    }
    if (f1 * f2 < 0) {
        double s = len * f1 / (f1 - f2);
        *s0 = f1 > 0 ? 0 : s;
        *s1 = f1 > 0 ? s : len;
        return CLS_B;
    }
    *s0 = *s1 = 0;
    return CLS_C;
}

static void check_all_faces(int *counts)
{
    struct scn_scene *sc = scn_get(&FW);
    for (unsigned l = 0; l < sc->nlamps; l++)
        for (unsigned f = 0; f < sc->nfaces; f++) {
            struct scn_plane pl;
            scn_plane(&FW, f, &pl);
            double n[3] = {rf_q30(pl.n.x), rf_q30(pl.n.y), rf_q30(pl.n.z)};
            double s0, s1;
            /* the plane through the face's first vertex, exactly */
            struct fx_vec v0;
            scn_plane_point(&FW, f, &v0);
            double d = (n[0] * v0.x + n[1] * v0.y + n[2] * v0.z) / 65536000.0;
            int want = want_class(scn_lamp(&FW, l), n, d, &s0, &s1);
            int32_t g0, g1;
            int got = cls_face(&FW, l, f, &g0, &g1);
            if (want < 0)
                continue;
            counts[want]++;
            if (got != want || fabs(rf_lamp_m(g0) - s0) > 1e-7 || fabs(rf_lamp_m(g1) - s1) > 1e-7) {
                fprintf(stderr, "lamp %u face %u: class %d [%g %g], want %d [%g %g]\n", l, f, got,
                        rf_lamp_m(g0), rf_lamp_m(g1), want, s0, s1);
                fail();
            }
        }
}

static void test_classify_faces_match_double(void **state)
{
    (void)state;
    srand(11);
    int counts[3] = {0, 0, 0};
    for (int t = 0; t < 30; t++) {
        rf_defaults(&S);
        S.obj = OBJ;
        S.eye[1] = -10;
        S.nobj = 6;
        for (int o = 0; o < S.nobj; o++) {
            double x = urand(-3, 3), y = urand(-3, 3), z = urand(0, 2);
            rf_box(&OBJ[o], x, y, z, x + urand(0.1, 2), y + urand(0.1, 2), z + urand(0.1, 2));
        }
        S.nlamps = 3;
        for (int l = 0; l < S.nlamps; l++)
            for (int c = 0; c < 3; c++) {
                S.lamp[l].q1[c] = urand(-4, 4);
                S.lamp[l].q2[c] = urand(-4, 4);
                S.lamp[l].intensity = 100;
            }
        build();
        check_all_faces(counts);
    }
    fprintf(stderr, "classes a %d, b %d, c %d\n", counts[0], counts[1], counts[2]);
    assert_true(counts[0] > 50 && counts[1] > 50 && counts[2] > 50);
}

static void test_classify_lamp_end_on_the_plane(void **state)
{
    (void)state;
    rf_defaults(&S);
    S.obj = OBJ;
    S.eye[1] = -10;
    S.nobj = 1;
    rf_box(&OBJ[0], 0, 0, 0, 1, 1, 1);
    S.nlamps = 4;
    /* crossing the top's plane half way: class b, [0, len / 2] */
    S.lamp[3] = (struct rf_lamp){{0.2, 0.5, 1.5}, {0.8, 0.5, 0.5}, 100, {0, 0, 0}};
    /* q1 on the top face's plane, q2 above: class a for the top */
    S.lamp[0] = (struct rf_lamp){{0.2, 0.5, 1}, {0.8, 0.5, 2}, 100, {0, 0, 0}};
    /* q1 on the plane, q2 below: class c for the top */
    S.lamp[1] = (struct rf_lamp){{0.2, 0.5, 1}, {0.8, 0.5, 0.5}, 100, {0, 0, 0}};
    /* lying in the plane: class c */
    S.lamp[2] = (struct rf_lamp){{-1, 0.5, 1}, {2, 0.5, 1}, 100, {0, 0, 0}};
    build();
    int32_t s0, s1;
    /* rf_box face 0 is the top (z max) */
    assert_int_equal(cls_face(&FW, 0, 0, &s0, &s1), CLS_A);
    assert_int_equal(s0, 0);
    assert_true(fabs(rf_lamp_m(s1) - sqrt(0.36 + 1)) < 1e-7);
    assert_int_equal(cls_face(&FW, 1, 0, &s0, &s1), CLS_C);
    assert_int_equal(s0, s1);
    assert_int_equal(cls_face(&FW, 2, 0, &s0, &s1), CLS_C);
    assert_int_equal(cls_face(&FW, 3, 0, &s0, &s1), CLS_B);
    assert_int_equal(s0, 0);
    assert_true(fabs(rf_lamp_m(s1) - sqrt(0.36 + 1) / 2) < 1e-7);
    /* the bottom (face 1) is behind every end of lamp 1: class c */
    assert_int_equal(cls_face(&FW, 1, 1, &s0, &s1), CLS_C);
    int counts[3] = {0, 0, 0};
    check_all_faces(counts);
}

static void test_classify_clip_arbitrary_planes(void **state)
{
    (void)state;
    srand(12);
    rf_defaults(&S);
    S.obj = OBJ;
    S.eye[1] = -10;
    S.nobj = 0;
    S.nlamps = 1;
    S.lamp[0] = (struct rf_lamp){{-1, 0.3, 2.5}, {1.5, -0.4, 2.1}, 200, {0, 0, 0}};
    build();
    int nb = 0;
    for (int t = 0; t < 20000; t++) {
        double p[3] = {urand(-3, 3), urand(-3, 3), urand(0, 3)};
        double n[3] = {urand(-1, 1), urand(-1, 1), urand(-1, 1)};
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        struct fx_vec pf = {(int32_t)llround(p[0] * 65536), (int32_t)llround(p[1] * 65536),
                            (int32_t)llround(p[2] * 65536)};
        struct fx_vec nf = {(int32_t)llround(n[0] / l * 1073741824.0),
                            (int32_t)llround(n[1] / l * 1073741824.0),
                            (int32_t)llround(n[2] / l * 1073741824.0)};
        double nd[3] = {rf_q30(nf.x), rf_q30(nf.y), rf_q30(nf.z)};
        double d = nd[0] * rf_q16(pf.x) + nd[1] * rf_q16(pf.y) + nd[2] * rf_q16(pf.z);
        double s0, s1;
        int want = want_class(scn_lamp(&FW, 0), nd, d, &s0, &s1);
        int32_t g0, g1;
        int got = cls_clip(&FW, 0, &pf, &nf, &g0, &g1);
        if (want < 0)
            continue;
        nb += want == CLS_B;
        assert_int_equal(got, want);
        assert_true(fabs(rf_lamp_m(g0) - s0) <= 1e-7);
        assert_true(fabs(rf_lamp_m(g1) - s1) <= 1e-7);
    }
    assert_true(nb > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_classify_faces_match_double),
        cmocka_unit_test(test_classify_lamp_end_on_the_plane),
        cmocka_unit_test(test_classify_clip_arbitrary_planes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
