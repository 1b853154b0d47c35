/* test-objs: fw/view fw/fixed fw/core fw/io tests/hw_double emu/dev_display tests/render_fix fw/scene fw/lex */
/*
 * test_view.c -- the camera (firmware/view.c) against the SPEC.md picture
 * conventions computed in double precision.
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

#include "hw.h"
#include "hw_double.h"
#include "render_fix.h"
#include "scene.h"
#include "view.h"

static struct fw FW;
static struct rf_obj OBJ[1];

static double urand(double a, double b)
{
    return a + (b - a) * (rand() / (double)RAND_MAX);
}

struct cam_arg {
    double eye[3], look[3], fov;
};

static void build(void *arg)
{
    const struct cam_arg *c = arg;
    struct rf_scene s;
    rf_defaults(&s);
    memcpy(s.eye, c->eye, sizeof s.eye);
    memcpy(s.look, c->look, sizeof s.look);
    s.fov = c->fov;
    s.nobj = 0;
    s.obj = OBJ;
    rf_build(&FW, &s);
}

static void setup_cam(const struct cam_arg *c)
{
    hwd_reset(8192, 1024);
    int rc = hwd_run(build, (void *)c);
    if (rc != -1)
        fprintf(stderr, "%s", hwd_console()); /* the reader's message */
    assert_int_equal(rc, -1);
}

static void random_cam(struct cam_arg *c, int vertical)
{
    for (int k = 0; k < 3; k++) {
        c->eye[k] = urand(-20, 20);
        c->look[k] = urand(-20, 20);
    }
    if (vertical) {
        c->look[0] = c->eye[0];
        c->look[1] = c->eye[1];
        c->look[2] = c->eye[2] + (rand() & 1 ? 3 : -3);
    }
    c->fov = urand(5, 150);
}

static double angle(const double a[3], const double b[3])
{
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double aa = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double bb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double c = ab / (aa * bb);
    double cr[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    return atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) / (aa * bb), c);
}

static void check_rays(int vertical)
{
    for (int t = 0; t < 40; t++) {
        struct cam_arg c;
        random_cam(&c, vertical);
        setup_cam(&c);
        struct rf_cam rc;
        rf_camera(&FW, &rc);
        const struct vw_view *v = vw_get(&FW);
        /* one pixel is 2 s / 512 in tangent units; angle per pixel >= that * cos^2 */
        double pix = 2 * rc.s / 512 * pow(cos(atan(rc.s * M_SQRT2)), 2);
        for (int n = 0; n < 200; n++) {
            int i = rand() % 512, j = rand() % 512;
            if (n == 0) i = 0, j = 0;
            if (n == 1) i = 511, j = 511;
            int64_t d[3];
            vw_ray(v, i, j, d);
            double df[3] = {(double)d[0], (double)d[1], (double)d[2]}, dr[3];
            rf_ray(&rc, i, j, dr);
            double err = angle(df, dr) / pix;
            if (err > 1e-4) {
                fprintf(stderr, "cam %d pixel %d %d: %g pixel\n", t, i, j, err);
                fail();
            }
        }
    }
}

static void test_view_rays_match_spec(void **state)
{
    (void)state;
    srand(1);
    check_rays(0);
}

static void test_view_rays_match_spec_vertical(void **state)
{
    (void)state;
    srand(2);
    check_rays(1);
}

static void test_view_vertical_up_is_y(void **state)
{
    (void)state;
    struct cam_arg c = {{1, 2, 5}, {1, 2, 0}, 40};
    setup_cam(&c);
    const struct vw_view *v = vw_get(&FW);
    /* f = (0,0,-1); r = f x (0,1,0) = (1,0,0); u = r x f = (0,1,0) */
    assert_true(llabs((long long)v->f.z + FX_UNIT_ONE) <= 2);
    assert_true(llabs((long long)v->r.x - FX_UNIT_ONE) <= 2);
    assert_true(llabs((long long)v->u.y - FX_UNIT_ONE) <= 2);
}

static void test_view_project_round_trip(void **state)
{
    (void)state;
    srand(3);
    for (int t = 0; t < 40; t++) {
        struct cam_arg c;
        random_cam(&c, t % 5 == 0);
        setup_cam(&c);
        struct rf_cam rc;
        rf_camera(&FW, &rc);
        const struct vw_view *v = vw_get(&FW);
        for (int n = 0; n < 100; n++) {
            double pi = urand(-50, 560), pj = urand(-50, 560), dist = urand(0.2, 20);
            double d[3];
            rf_ray(&rc, pi, pj, d);
            /* point at distance dist along f */
            struct fx_vec p = {(int32_t)llround((rc.eye[0] + dist * d[0]) * 65536),
                               (int32_t)llround((rc.eye[1] + dist * d[1]) * 65536),
                               (int32_t)llround((rc.eye[2] + dist * d[2]) * 65536)};
            /* exact projection of the rounded point, double */
            double q[3] = {p.x / 65536.0 - rc.eye[0], p.y / 65536.0 - rc.eye[1],
                           p.z / 65536.0 - rc.eye[2]};
            double qf = q[0] * rc.f[0] + q[1] * rc.f[1] + q[2] * rc.f[2];
            double qr = q[0] * rc.r[0] + q[1] * rc.r[1] + q[2] * rc.r[2];
            double qu = q[0] * rc.u[0] + q[1] * rc.u[1] + q[2] * rc.u[2];
            double X = 256 + 256 * qr / (qf * rc.s), Y = 256 - 256 * qu / (qf * rc.s);
            int32_t x, y;
            assert_int_equal(vw_project(v, &p, &x, &y), 0);
            double ex = fabs(x / 65536.0 - X), ey = fabs(y / 65536.0 - Y);
            if (ex > 1e-3 || ey > 1e-3) {
                fprintf(stderr, "cam %d: (%g,%g) -> (%g,%g) want (%g,%g)\n", t, pi, pj,
                        x / 65536.0, y / 65536.0, X, Y);
                fail();
            }
            /* and the pixel we started from, up to the point's rounding */
            assert_true(fabs(X - (pi + 0.5)) < 0.05 * (1 + 1 / dist));
        }
        /* a point behind the eye is refused */
        struct fx_vec b = {(int32_t)llround((rc.eye[0] - rc.f[0]) * 65536),
                           (int32_t)llround((rc.eye[1] - rc.f[1]) * 65536),
                           (int32_t)llround((rc.eye[2] - rc.f[2]) * 65536)};
        int32_t x, y;
        assert_int_equal(vw_project(v, &b, &x, &y), -1);
    }
}

static void test_view_scan_plane_holds_the_row(void **state)
{
    (void)state;
    srand(4);
    for (int t = 0; t < 30; t++) {
        struct cam_arg c;
        random_cam(&c, t % 4 == 0);
        setup_cam(&c);
        struct rf_cam rc;
        rf_camera(&FW, &rc);
        const struct vw_view *v = vw_get(&FW);
        double pix = 2 * rc.s / 512 * pow(cos(atan(rc.s * M_SQRT2)), 2);
        for (int n = 0; n < 20; n++) {
            int j = rand() % 512;
            struct fx_vec nn;
            vw_scan_plane(v, j, &nn);
            double nd[3] = {rf_q30(nn.x), rf_q30(nn.y), rf_q30(nn.z)};
            for (int i = 0; i < 512; i += 73) {
                double d[3];
                rf_ray(&rc, i, j, d);
                double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                double off = (d[0] * nd[0] + d[1] * nd[1] + d[2] * nd[2]) / l;
                assert_true(fabs(off) / pix < 1e-4);
                rf_ray(&rc, i, j - 0.5, d); /* half a row above: positive */
                assert_true(d[0] * nd[0] + d[1] * nd[1] + d[2] * nd[2] > 0);
            }
        }
    }
}

static void test_view_mul_div_helpers(void **state)
{
    (void)state;
    srand(5);
    for (int n = 0; n < 100000; n++) {
        int64_t a = ((int64_t)rand() << 31 ^ rand()) >> (rand() % 40);
        int64_t b = ((int64_t)rand() << 31 ^ rand()) >> (rand() % 40);
        if (rand() & 1) a = -a;
        if (rand() & 1) b = -b;
        int s = rand() % 64;
        long double want = (long double)a * (long double)b / powl(2, s);
        if (fabsl(want) < 9e18) {
            int64_t got = vw_mul_shr(a, b, s);
            assert_true(fabsl((long double)got - want) <= 0.5000001L);
        }
        if (b != 0) {
            int sh = rand() % 63;
            long double q = (long double)a * powl(2, sh) / (long double)b;
            if (fabsl(q) < 4e18) {
                int64_t got = fx_div_shl(a, b, sh);
                assert_true(fabsl((long double)got - q) <= 0.5000001L);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_view_rays_match_spec),
        cmocka_unit_test(test_view_rays_match_spec_vertical),
        cmocka_unit_test(test_view_vertical_up_is_y),
        cmocka_unit_test(test_view_project_round_trip),
        cmocka_unit_test(test_view_scan_plane_holds_the_row),
        cmocka_unit_test(test_view_mul_div_helpers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
