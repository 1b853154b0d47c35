/* test-objs: fw/shade fw/falsecolor fw/hsr fw/tube fw/classify fw/illum fw/view fw/display fw/fixed fw/core fw/io tests/stub_shadow tests/hw_double emu/dev_display tests/render_fix fw/scene fw/lex */
/*
 * test_shade.c -- pass 2 (firmware/shade.c) without shadows: every pixel's
 * colour against the SPEC formula computed here in double precision (the
 * point on the face along the pixel-centre ray, the lamp clipped to the
 * front of the face, PAPER.md's closed form, lamp colours, ambient,
 * exposure, gamma, background), and the level function against the
 * formula on its own; the span interpolation of fully lit pixels against
 * the per-pixel evaluation (HW_SW_PER_PIXEL): byte-identical frames.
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
#include "hsr.h"
#include "hw.h"
#include "hw_double.h"
#include "render_fix.h"
#include "scene.h"
#include "shade.h"
#include "shadow.h"
#include "view.h"

static struct fw FW;
static struct rf_scene S;
static struct rf_obj OBJ[8];
static uint16_t FACE[512 * 512];

static double urand(double a, double b)
{
    return a + (b - a) * (rand() / (double)RAND_MAX);
}

static void run_pass1(void *arg)
{
    (void)arg;
    rf_build(&FW, &S);
    FW.switches = hw_in(HW_PNL_SWITCHES);
    cls_prepare(&FW);
    shd_prepare(&FW);
    hsr_pass1(&FW);
}

static void run_pass2(void *arg)
{
    (void)arg;
    shade_pass2(&FW);
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* PAPER.md closed form, E at P (normal N) from the lamp part in front */
static double lux(const double P[3], const double N[3], const double q1[3], const double q2[3],
                  double I)
{
    double L[3] = {q2[0] - q1[0], q2[1] - q1[1], q2[2] - q1[2]};
    double len = sqrt(dot(L, L));
    for (int c = 0; c < 3; c++)
        L[c] /= len;
    /* clip to the front of P's plane */
    double f1 = N[0] * (q1[0] - P[0]) + N[1] * (q1[1] - P[1]) + N[2] * (q1[2] - P[2]);
    double f2 = N[0] * (q2[0] - P[0]) + N[1] * (q2[1] - P[1]) + N[2] * (q2[2] - P[2]);
    double s0 = 0, s1 = len;
    if (f1 <= 0 && f2 <= 0)
        return 0;
    if (f1 < 0)
        s0 = len * f1 / (f1 - f2);
    if (f2 < 0)
        s1 = len * f1 / (f1 - f2);
    double d[3] = {P[0] - q1[0], P[1] - q1[1], P[2] - q1[2]};
    double t0 = dot(d, L);
    double F[3] = {q1[0] + t0 * L[0], q1[1] + t0 * L[1], q1[2] + t0 * L[2]};
    double pf[3] = {P[0] - F[0], P[1] - F[1], P[2] - F[2]};
    double rho = sqrt(dot(pf, pf));
    double h = -dot(N, pf), g = dot(N, L);
    double x1 = s0 - t0, x2 = s1 - t0;
    double r1 = x1 * x1 + rho * rho, r2 = x2 * x2 + rho * rho;
    double a2 = h / (2 * rho * rho) * (rho * x2 / r2 + atan(x2 / rho)) - g * rho / (2 * r2);
    double a1 = h / (2 * rho * rho) * (rho * x1 / r1 + atan(x1 / rho)) - g * rho / (2 * r1);
    return I * (a2 - a1);
}

static int level(double rho, double e, double exposure, double gamma)
{
    double x = rho * e / exposure;
    if (x < 0) x = 0;
    if (x > 1) x = 1;
    return (int)floor(255 * pow(x, 1 / gamma) + 0.5);
}

/* Render S; compare every pixel.  Returns the count off by more than 1;
 * *exact gets the share of channels exactly equal. */
static int check_scene(const char *name, double *exact)
{
    hwd_reset(49152, 2048);
    hwd_set_switches(HW_SW_NO_SHADOWS);
    assert_int_equal(hwd_run(run_pass1, NULL), -1);
    const uint8_t *fb = hwd_frame();
    for (int p = 0; p < 512 * 512; p++)
        FACE[p] = (uint16_t)(fb[3 * p] << 8 | fb[3 * p + 1]);
    assert_int_equal(hwd_run(run_pass2, NULL), -1);
    struct scn_scene *sc = scn_get(&FW);
    struct rf_cam cam;
    rf_camera(&FW, &cam);
    double exposure = rf_q16(sc->exposure), gamma = rf_q16(sc->gamma), amb = rf_q16(sc->ambient);
    long same = 0, total = 0;
    int bad = 0;
    uint32_t lit = 0;
    for (int j = 0; j < 512; j++)
        for (int i = 0; i < 512; i++) {
            const uint8_t *px = &fb[(j * 512 + i) * 3];
            unsigned fn = FACE[j * 512 + i];
            int want[3];
            if (fn == 0) {
                for (int c = 0; c < 3; c++)
                    want[c] = sc->background[c];
            } else {
                lit++;
                unsigned f = fn - 1;
                struct scn_plane pl;
                scn_plane(&FW, f, &pl);
                double n[3] = {rf_q30(pl.n.x), rf_q30(pl.n.y), rf_q30(pl.n.z)};
                struct scn_face *fc = scn_face(&FW, f);
                struct scn_object *o = scn_object(&FW, fc->object);
                struct scn_vtx *v0 = scn_vertex(&FW, o, scn_face_verts(fc)[0]);
                double p0[3] = {v0->x / 1000.0, v0->y / 1000.0, v0->z / 1000.0};
                double d[3];
                rf_ray(&cam, i, j, d);
                double q[3] = {p0[0] - cam.eye[0], p0[1] - cam.eye[1], p0[2] - cam.eye[2]};
                double t = dot(n, q) / dot(n, d);
                double P[3] = {cam.eye[0] + t * d[0], cam.eye[1] + t * d[1], cam.eye[2] + t * d[2]};
                double e[3] = {amb, amb, amb};
                for (unsigned l = 0; l < sc->nlamps; l++) {
                    struct scn_lamp *la = scn_lamp(&FW, l);
                    double q1[3] = {rf_q16(la->q1.x), rf_q16(la->q1.y), rf_q16(la->q1.z)};
                    double q2[3] = {rf_q16(la->q2.x), rf_q16(la->q2.y), rf_q16(la->q2.z)};
                    double el = lux(P, n, q1, q2, rf_q16(la->intensity));
                    for (int c = 0; c < 3; c++)
                        e[c] += el * la->rgb[c] / 4096.0;
                }
                for (int c = 0; c < 3; c++)
                    want[c] = level(o->rgb[c] / 4096.0, e[c], exposure, gamma);
            }
            for (int c = 0; c < 3; c++) {
                total++;
                int diff = abs(px[c] - want[c]);
                same += diff == 0;
                if (diff > 1) {
                    if (bad < 10)
                        fprintf(stderr, "%s: pixel %d %d face %u channel %d: %d want %d\n", name, i,
                                j, fn, c, px[c], want[c]);
                    bad++;
                }
            }
        }
    *exact = (double)same / total;
    fprintf(stderr, "%s: %u face pixels, %.4f%% channels exact, %d off by more than 1\n", name, lit,
            100 * *exact, bad);
    /* with shadows off every face pixel is lit */
    assert_int_equal(FW.pixels_lit, lit);
    assert_int_equal(FW.pixels_penumbra + FW.pixels_umbra, 0);
    return bad;
}

static void room(void)
{
    rf_defaults(&S);
    S.obj = OBJ;
    S.eye[0] = 3.2, S.eye[1] = -2.5, S.eye[2] = 1.9;
    S.look[0] = 1.0, S.look[1] = 1.2, S.look[2] = 0.5;
    S.fov = 55;
    S.nobj = 4;
    rf_box(&OBJ[0], -1, -1, -0.05, 4, 4, 0);
    rf_box(&OBJ[1], -1.1, -1, 0, -1, 4, 2.5);
    rf_box(&OBJ[2], 0.6, 0.7, 0, 1.4, 1.3, 0.75);
    rf_box(&OBJ[3], 1.8, 0.2, 0, 2.1, 0.5, 1.6);
    OBJ[0].rgb[0] = 0.7, OBJ[0].rgb[1] = 0.65, OBJ[0].rgb[2] = 0.5;
    OBJ[1].rgb[0] = 0.3, OBJ[1].rgb[1] = 0.8, OBJ[1].rgb[2] = 0.9;
    OBJ[2].rgb[0] = 0.9, OBJ[2].rgb[1] = 0.2, OBJ[2].rgb[2] = 0.1;
    OBJ[3].rgb[0] = 1.0, OBJ[3].rgb[1] = 1.0, OBJ[3].rgb[2] = 1.0;
    S.nlamps = 1;
    /* a tilted tube: no face is parallel or perpendicular to it */
    S.lamp[0] = (struct rf_lamp){{0.3, 0.4, 2.3}, {1.5, 1.1, 2.6}, 250, {0, 0, 0}};
    S.exposure = 300;
    S.bg[0] = 10, S.bg[1] = 20, S.bg[2] = 30;
}

static void test_shade_unshadowed_matches_closed_form(void **state)
{
    (void)state;
    room();
    double ex;
    assert_int_equal(check_scene("room", &ex), 0);
    assert_true(ex > 0.99);
}

static void test_shade_gamma_colours_ambient(void **state)
{
    (void)state;
    room();
    S.gamma = 2.2;
    S.ambient = 7.5;
    S.exposure = 180;
    S.nlamps = 2;
    S.lamp[0].rgb[0] = 1.0, S.lamp[0].rgb[1] = 0.9, S.lamp[0].rgb[2] = 0.6;
    S.lamp[1] = (struct rf_lamp){{2.5, -0.5, 1.2}, {2.6, 1.5, 2.2}, 120, {0.4, 0.6, 1.2}};
    double ex;
    assert_int_equal(check_scene("gamma", &ex), 0);
    assert_true(ex > 0.98);
}

static void test_shade_lamp_parallel_to_faces(void **state)
{
    (void)state;
    room();
    /* horizontal, along x: parallel to the floor and box tops, perpendicular
     * to the x faces (PAPER.md eq. 12, 13 cases) */
    S.lamp[0] = (struct rf_lamp){{0.2, 1.0, 2.4}, {1.6, 1.0, 2.4}, 250, {0, 0, 0}};
    double ex;
    assert_int_equal(check_scene("parallel", &ex), 0);
    assert_true(ex > 0.98);
}

static void test_shade_level_formula(void **state)
{
    (void)state;
    srand(21);
    static int64_t tab[SHADE_TAB_LEN];
    for (int t = 0; t < 40; t++) {
        double g = t == 0 ? 1 : urand(0.1, 10);
        int32_t gq = (int32_t)llround(g * 65536);
        int32_t xq = (int32_t)llround(urand(1, 30000) * 65536);
        shade_thresholds(gq, xq, tab);
        double gamma = gq / 65536.0, exposure = xq / 65536.0;
        int mism = 0;
        for (int n = 0; n < 20000; n++) {
            uint32_t rho = (uint32_t)(rand() % 4097);
            fx_lux e = (fx_lux)(urand(0, 1.5) * exposure * 4096 / (rho ? rho : 1) * 16777216.0);
            int got = shade_level(rho, e, xq, gq == 65536 ? NULL : tab);
            long double x = (long double)rho * e / ((long double)xq * 1048576.0L);
            if (x > 1) x = 1;
            long double v = 255 * powl(x, 1 / (long double)gamma) + 0.5L;
            int want = (int)floorl(v);
            if (got != want) {
                /* only allowed right at a rounding tie */
                if (fabsl(v - floorl(v + 0.5L)) > 1e-9L) {
                    fprintf(stderr, "gamma %g exposure %g rho %u e %lld: %d want %d\n", gamma,
                            exposure, rho, (long long)e, got, want);
                    fail();
                }
                mism++;
            }
        }
        assert_true(mism < 3);
    }
    /* gamma 1 exactly at the ties: v = round half up */
    int32_t xq = 255 << 16; /* exposure 255 lux: level = rho * e */
    assert_int_equal(shade_level(4096, (fx_lux)1 << 23, xq, NULL), 1);       /* 0.5 -> 1 */
    assert_int_equal(shade_level(4096, ((fx_lux)1 << 23) - 1, xq, NULL), 0);
    assert_int_equal(shade_level(4096, (fx_lux)254 << 24, xq, NULL), 254);
    assert_int_equal(shade_level(4096, (fx_lux)300 << 24, xq, NULL), 255);
    assert_int_equal(shade_level(0, (fx_lux)300 << 24, xq, NULL), 0);
}


/* The frame and pixel counts of S rendered with the given switches */
static uint8_t FRAME_A[512 * 512 * 3];
static uint32_t render_frame(uint16_t sw, uint8_t *out)
{
    hwd_reset(49152, 2048);
    hwd_set_switches(sw);
    assert_int_equal(hwd_run(run_pass1, NULL), -1);
    assert_int_equal(hwd_run(run_pass2, NULL), -1);
    memcpy(out, hwd_frame(), sizeof FRAME_A);
    return FW.pixels_lit;
}

static void span_vs_per_pixel(const char *name, uint16_t sw)
{
    static uint8_t pp[512 * 512 * 3];
    uint32_t la = render_frame(sw, FRAME_A);
    uint32_t lb = render_frame((uint16_t)(sw | HW_SW_PER_PIXEL), pp);
    assert_int_equal(la, lb);
    long diff = 0;
    for (int k = 0; k < 512 * 512 * 3; k++)
        diff += FRAME_A[k] != pp[k];
    fprintf(stderr, "%s: %ld channels differ between span and per-pixel\n", name, diff);
    assert_int_equal(diff, 0);
}

static void test_shade_span_equals_per_pixel(void **state)
{
    (void)state;
    room();
    span_vs_per_pixel("room", HW_SW_NO_SHADOWS);
    span_vs_per_pixel("room paper", HW_SW_NO_SHADOWS | HW_SW_SHADING_PAPER);
    S.gamma = 2.2;
    S.ambient = 7.5;
    S.exposure = 180;
    S.nlamps = 2;
    S.lamp[0].rgb[0] = 1.0, S.lamp[0].rgb[1] = 0.9, S.lamp[0].rgb[2] = 0.6;
    S.lamp[1] = (struct rf_lamp){{2.5, -0.5, 1.2}, {2.6, 1.5, 2.2}, 120, {0.4, 0.6, 1.2}};
    span_vs_per_pixel("gamma, two lamps", HW_SW_NO_SHADOWS);
    /* a lamp end pointing at a wall: E dips sharply around the lamp's axis
     * (interpolation must refine or fall back there) */
    room();
    S.gamma = 0.6;
    S.lamp[0] = (struct rf_lamp){{-0.6, 1.0, 1.5}, {0.6, 1.0, 1.5}, 250, {0, 0, 0}};
    span_vs_per_pixel("lamp axis on a wall, gamma 0.6", HW_SW_NO_SHADOWS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shade_level_formula),
        cmocka_unit_test(test_shade_unshadowed_matches_closed_form),
        cmocka_unit_test(test_shade_gamma_colours_ambient),
        cmocka_unit_test(test_shade_lamp_parallel_to_faces),
        cmocka_unit_test(test_shade_span_equals_per_pixel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
