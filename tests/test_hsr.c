/* test-objs: fw/hsr fw/tube fw/view fw/display fw/fixed fw/core fw/io tests/hw_double emu/dev_display tests/render_fix fw/scene fw/lex */
/*
 * test_hsr.c -- pass 1 (firmware/hsr.c) on the hw_double machine: every
 * pixel's face number in frame memory against a double-precision ray cast
 * of the SPEC camera done here.  A pixel may differ only when its centre
 * lies within 1e-3 pixel of a face edge, or when the firmware's face is
 * hit at a depth equal to the nearest within 1e-6 (a tie: coplanar faces,
 * interpenetration lines).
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

#include "hsr.h"
#include "hw.h"
#include "hw_double.h"
#include "render_fix.h"
#include "scene.h"
#include "view.h"

#define NEAR (1.0 / 4096) /* view.h: 2^-12 m along f */

static struct fw FW;
static struct rf_scene S;
static struct rf_obj OBJ[300];

struct rfface {
    int n;
    double p[RF_MAX_V][3];
    double nrm[3];
    int front;
    int nseg;
    double seg[RF_MAX_V][4]; /* projected, near-clipped edges: x0 y0 x1 y1 */
};
static struct rfface *FACES;
static int NF;
static struct rf_cam CAM;

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void run_pass1(void *arg)
{
    (void)arg;
    rf_build(&FW, &S);
    hsr_pass1(&FW);
}

static int project(const double p[3], double *x, double *y)
{
    double q[3] = {p[0] - CAM.eye[0], p[1] - CAM.eye[1], p[2] - CAM.eye[2]};
    double z = dot(q, CAM.f);
    *x = 256 + 256 * dot(q, CAM.r) / (z * CAM.s);
    *y = 256 - 256 * dot(q, CAM.u) / (z * CAM.s);
    return 0;
}

static void prepare_reference(void)
{
    rf_camera(&FW, &CAM);
    NF = 0;
    for (int o = 0; o < S.nobj; o++)
        NF += OBJ[o].nf;
    free(FACES);
    FACES = calloc((size_t)NF, sizeof *FACES);
    int k = 0;
    for (int o = 0; o < S.nobj; o++)
        for (int f = 0; f < OBJ[o].nf; f++, k++) {
            struct rfface *F = &FACES[k];
            F->n = OBJ[o].fv[f][0];
            for (int v = 0; v < F->n; v++)
                for (int c = 0; c < 3; c++)
                    F->p[v][c] = OBJ[o].v[OBJ[o].fv[f][1 + v]][c] / 1000.0;
            double a[3], b[3];
            for (int c = 0; c < 3; c++) {
                a[c] = F->p[0][c] - F->p[1][c];
                b[c] = F->p[2][c] - F->p[1][c];
            }
            F->nrm[0] = a[1] * b[2] - a[2] * b[1];
            F->nrm[1] = a[2] * b[0] - a[0] * b[2];
            F->nrm[2] = a[0] * b[1] - a[1] * b[0];
            double l = sqrt(dot(F->nrm, F->nrm));
            for (int c = 0; c < 3; c++)
                F->nrm[c] /= l;
            double e[3] = {CAM.eye[0] - F->p[0][0], CAM.eye[1] - F->p[0][1], CAM.eye[2] - F->p[0][2]};
            F->front = dot(F->nrm, e) > 0;
            F->nseg = 0;
            for (int v = 0; v < F->n; v++) {
                double A[3], B[3];
                memcpy(A, F->p[v], sizeof A);
                memcpy(B, F->p[(v + 1) % F->n], sizeof B);
                double qa[3] = {A[0] - CAM.eye[0], A[1] - CAM.eye[1], A[2] - CAM.eye[2]};
                double qb[3] = {B[0] - CAM.eye[0], B[1] - CAM.eye[1], B[2] - CAM.eye[2]};
                double za = dot(qa, CAM.f) - NEAR, zb = dot(qb, CAM.f) - NEAR;
                if (za < 0 && zb < 0)
                    continue;
                if (za < 0 || zb < 0) {
                    double t = za / (za - zb);
                    double X[3];
                    for (int c = 0; c < 3; c++)
                        X[c] = A[c] + t * (B[c] - A[c]);
                    if (za < 0)
                        memcpy(A, X, sizeof A);
                    else
                        memcpy(B, X, sizeof B);
                }
                double *s = F->seg[F->nseg++];
                project(A, &s[0], &s[1]);
                project(B, &s[2], &s[3]);
            }
        }
}

/* ray parameter t of the hit of face k along d, or -1 */
static double hit(int k, const double d[3])
{
    const struct rfface *F = &FACES[k];
    if (!F->front)
        return -1;
    double den = dot(F->nrm, d);
    if (den >= 0)
        return -1;
    double q[3] = {F->p[0][0] - CAM.eye[0], F->p[0][1] - CAM.eye[1], F->p[0][2] - CAM.eye[2]};
    double t = dot(F->nrm, q) / den;
    if (t * dot(d, CAM.f) < NEAR)
        return -1;
    double X[3] = {CAM.eye[0] + t * d[0], CAM.eye[1] + t * d[1], CAM.eye[2] + t * d[2]};
    for (int v = 0; v < F->n; v++) {
        const double *a = F->p[v], *b = F->p[(v + 1) % F->n];
        double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {X[0] - a[0], X[1] - a[1], X[2] - a[2]};
        double c[3] = {e[1] * w[2] - e[2] * w[1], e[2] * w[0] - e[0] * w[2], e[0] * w[1] - e[1] * w[0]};
        if (dot(c, F->nrm) > 0)
            return -1;
    }
    return t;
}

static double edge_dist(int k, double x, double y)
{
    double best = 1e30;
    const struct rfface *F = &FACES[k];
    for (int s = 0; s < F->nseg; s++) {
        const double *g = F->seg[s];
        double dx = g[2] - g[0], dy = g[3] - g[1];
        double l2 = dx * dx + dy * dy;
        double t = l2 > 0 ? ((x - g[0]) * dx + (y - g[1]) * dy) / l2 : 0;
        if (t < 0) t = 0;
        if (t > 1) t = 1;
        double ex = g[0] + t * dx - x, ey = g[1] + t * dy - y;
        double dd = sqrt(ex * ex + ey * ey);
        if (dd < best)
            best = dd;
    }
    return best;
}

/* Render and compare; every `step`-th pixel.  Returns the bad count. */
static int check_scene(const char *name, int step)
{
    hwd_reset(49152, 2048);
    int rc = hwd_run(run_pass1, NULL);
    if (rc != -1) {
        fprintf(stderr, "%s: halted %d: %s\n", name, rc, hwd_console());
        return 1 << 30;
    }
    prepare_reference();
    const uint8_t *fb = hwd_frame();
    const char *dump = getenv("HSR_PPM_DIR"); /* debugging: face pictures */
    if (dump) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s.ppm", dump, name);
        FILE *o = fopen(path, "wb");
        if (o) {
            fprintf(o, "P6 512 512 255\n");
            for (int p = 0; p < 512 * 512; p++) {
                unsigned fn = (unsigned)(fb[3 * p] << 8 | fb[3 * p + 1]);
                unsigned char c[3] = {(unsigned char)(fn * 67), (unsigned char)(fn * 139),
                                      (unsigned char)(fn * 29 + (fn ? 60 : 0))};
                fwrite(c, 1, 3, o);
            }
            fclose(o);
        }
    }
    int bad = 0, differ = 0, covered = 0;
    for (int j = 0; j < 512; j++)
        for (int i = (j * 7) % step; i < 512; i += step) {
            int got = fb[(j * 512 + i) * 3] << 8 | fb[(j * 512 + i) * 3 + 1];
            double d[3];
            rf_ray(&CAM, i, j, d);
            int want = 0;
            double tb = 1e300;
            for (int k = 0; k < NF; k++) {
                double t = hit(k, d);
                if (t > 0 && t < tb) {
                    tb = t;
                    want = k + 1;
                }
            }
            if (want)
                covered++;
            if (got == want)
                continue;
            differ++;
            double x = i + 0.5, y = j + 0.5;
            int ok = 0;
            if (want && edge_dist(want - 1, x, y) < 1e-3)
                ok = 1;
            if (got && got <= NF && edge_dist(got - 1, x, y) < 1e-3)
                ok = 1;
            if (got && got <= NF) {
                double t = hit(got - 1, d);
                if (t > 0 && fabs(t - tb) <= 1e-6 * tb)
                    ok = 1;
            }
            if (!ok) {
                if (bad < 10)
                    fprintf(stderr, "%s: pixel %d %d: face %d, want %d\n", name, i, j, got, want);
                bad++;
            }
        }
    fprintf(stderr, "%s: %d pixels on faces, %d differ (at edges/ties), %d bad\n", name, covered,
            differ, bad);
    return bad;
}

static void scene_reset(void)
{
    rf_defaults(&S);
    S.obj = OBJ;
    S.nobj = 0;
}

static void cam(double ex, double ey, double ez, double lx, double ly, double lz, double fov)
{
    S.eye[0] = ex, S.eye[1] = ey, S.eye[2] = ez;
    S.look[0] = lx, S.look[1] = ly, S.look[2] = lz;
    S.fov = fov;
}

static void box(double x0, double y0, double z0, double x1, double y1, double z1)
{
    rf_box(&OBJ[S.nobj++], x0, y0, z0, x1, y1, z1);
}

/* Ownership decided exactly (hsr.c): pairs of solids whose front faces (y
 * = 0.512 m) share an edge, seen from the origin along +y with fov 90 (the
 * solids are frusta of the pyramid from the eye, back face at y = 1.024 m
 * twice as large, so their sides lie in planes through the eye and are not
 * drawn: a front face alone meets the shared line): the
 * vertical edge x = K mm holds the sample rays of the column with k = 2i -
 * 511 = K, the horizontal edge z = M mm those of the row with m = 511 - 2j
 * = M (to the rounding of the ray basis).  Each box is drawn alone: every
 * pixel on the shared edge's line belongs to exactly one of the two, the
 * one the sign of the edge function D . (A x (B - A)) (here in __int128
 * from vw_ray's exact ray) or, on a tie, the top-left rule gives it. */
static int shared_owner(int vertical, int K, int b, int *own)
{
    double c = K / 1000.0;
    scene_reset();
    cam(0, 0, 0, 0, 1, 0, 90);
    if (vertical)
        box(b ? c : -0.2, 0.512, -0.2, b ? 0.2 : c, 1.024, 0.2);
    else
        box(-0.2, 0.512, b ? c : -0.2, 0.2, 1.024, b ? 0.2 : c);
    struct rf_obj *o = &OBJ[S.nobj - 1];
    for (int k = 0; k < o->nv; k++)
        if (o->v[k][1] == 1024) {
            o->v[k][0] = (int16_t)(2 * o->v[k][0]);
            o->v[k][2] = (int16_t)(2 * o->v[k][2]);
        }
    hwd_reset(49152, 2048);
    if (hwd_run(run_pass1, NULL) != -1)
        return -1;
    const uint8_t *fb = hwd_frame();
    for (int t = 0; t < 512; t++) {
        int i = vertical ? (K + 511) / 2 : t, j = vertical ? t : (511 - K) / 2;
        own[t] = (fb[(j * 512 + i) * 3] << 8 | fb[(j * 512 + i) * 3 + 1]) != 0;
    }
    return 0;
}

static void test_hsr_shared_edge_owned_once(void **state)
{
    (void)state;
    int rows = 0, ties = 0, bad = 0;
    for (int vertical = 0; vertical < 2; vertical++)
        for (int K = -61; K <= 61; K += 2) {
            int own[2][512];
            assert_int_equal(shared_owner(vertical, K, 0, own[0]), 0);
            assert_int_equal(shared_owner(vertical, K, 1, own[1]), 0);
            const struct vw_view *v = vw_get(&FW);
            /* the edge, as box 1 (right of, or above, the edge) has it on its
             * front face: upwards at x = K (inside to the right), or
             * leftwards at z = K (inside above) */
            __int128 A[3], e[3];
            if (vertical) {
                A[0] = (__int128)K * 65536, A[1] = 512 * 65536, A[2] = -200 * 65536;
                e[0] = 0, e[1] = 0, e[2] = 400;
            } else {
                A[0] = 200 * 65536, A[1] = 512 * 65536, A[2] = (__int128)K * 65536;
                e[0] = -400, e[1] = 0, e[2] = 0;
            }
            __int128 n[3] = {A[1] * e[2] - A[2] * e[1], A[2] * e[0] - A[0] * e[2],
                             A[0] * e[1] - A[1] * e[0]};
            for (int t = 0; t < 512; t++) {
                if (!own[0][t] && !own[1][t])
                    continue;
                rows++;
                int i = vertical ? (K + 511) / 2 : t, j = vertical ? t : (511 - K) / 2;
                int64_t d[3];
                vw_ray(v, i, j, d);
                __int128 E = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
                __int128 gr = v->rs.x * n[0] + v->rs.y * n[1] + v->rs.z * n[2];
                __int128 gu = v->us.x * n[0] + v->us.y * n[1] + v->us.z * n[2];
                ties += E == 0;
                int one = E > 0 || (E == 0 && (gr > 0 || (gr == 0 && gu < 0)));
                if (own[0][t] == own[1][t] || own[1][t] != one) {
                    if (bad < 5)
                        print_message("%s edge %d, pixel %d: owners %d %d, want box %d\n",
                                      vertical ? "vertical" : "horizontal", K, t, own[0][t],
                                      own[1][t], one);
                    bad++;
                }
            }
        }
    print_message("shared edges: %d pixels, %d ties, %d wrong\n", rows, ties, bad);
    assert_true(rows > 10000);
    assert_int_equal(bad, 0);
}

static void test_hsr_box_behind_box(void **state)
{
    (void)state;
    scene_reset();
    cam(3.1, -4.3, 2.2, 0.2, 0.3, 0.4, 40);
    box(-0.5, -0.5, 0, 0.5, 0.5, 1);
    box(-0.2, 1.0, 0, 1.3, 2.1, 1.7);
    box(-3, -3, -0.1, 3, 3, 0);
    assert_int_equal(check_scene("behind", 1), 0);
}

static void test_hsr_touching_boxes(void **state)
{
    (void)state;
    scene_reset();
    cam(2.3, -3.1, 1.9, 0.5, 0.5, 0.5, 45);
    box(0, 0, 0, 1, 1, 1);
    box(1, 0, 0, 2, 1, 0.6);      /* side by side, sharing x = 1 */
    box(0, 0, 1, 1, 1, 1.4);      /* stacked on the first */
    box(0.3, -0.4, 0, 0.7, 0, 0.5); /* against its front face */
    assert_int_equal(check_scene("touching", 1), 0);
}

static void test_hsr_interpenetrating_boxes(void **state)
{
    (void)state;
    scene_reset();
    cam(-2.7, -3.3, 2.6, 0.4, 0.4, 0.4, 40);
    box(0, 0, 0, 1, 1, 1);
    box(0.5, 0.3, 0.2, 1.6, 0.8, 1.3);
    static struct rf_obj tilt;
    /* a tilted slab through both: an octahedron-like polyhedron (prism) */
    box(-0.3, 0.45, -0.2, 1.9, 0.55, 1.5);
    (void)tilt;
    assert_int_equal(check_scene("interpenetrating", 1), 0);
}

static void test_hsr_eye_close_to_face(void **state)
{
    (void)state;
    scene_reset();
    /* 5 mm in front of a wall, looking along it at 30 degrees */
    cam(0.3, -0.005, 0.8, 2.0, 0.98, 0.8, 60);
    box(-2, 0, 0, 3, 0.2, 2.5);
    box(1.0, -1.0, 0, 1.3, -0.3, 1.1);
    box(-2, -3, -0.1, 3, 0, 0);
    assert_int_equal(check_scene("close", 1), 0);
    /* 0.1 mm from the wall's plane, looking along it: the wall passes
     * through the near cut (2^-12 m) inside the view */
    scene_reset();
    cam(0.3, -0.0001, 0.8, 2.0, 0.3, 0.9, 90);
    box(-2, 0, 0, 3, 0.2, 2.5);
    box(1.0, -1.0, 0, 1.3, -0.3, 1.1);
    assert_int_equal(check_scene("near cut", 1), 0);
    /* and head-on, 2 mm away */
    scene_reset();
    cam(0.5, -0.002, 0.5, 0.5, 1, 0.5, 90);
    box(0, 0, 0, 1, 1, 1);
    assert_int_equal(check_scene("close head-on", 1), 0);
}

static void test_hsr_face_partly_behind_eye(void **state)
{
    (void)state;
    scene_reset();
    /* standing on a floor that runs far behind; a wall beside and behind */
    cam(0, 0, 1.6, 0.2, 5, 1.0, 70);
    box(-10, -10, -0.1, 10, 10, 0);
    box(-1.5, -8, 0, -1.4, 8, 2.5);
    box(0.4, 2, 0, 0.9, 2.5, 0.7);
    assert_int_equal(check_scene("behind eye", 1), 0);
}

static void test_hsr_vertical_view(void **state)
{
    (void)state;
    scene_reset();
    cam(0.5, 0.5, 4, 0.5, 0.5, 0, 50);
    box(0, 0, 0, 1, 1, 1);
    box(-0.6, 0.2, 0, -0.1, 0.9, 2);
    box(-3, -3, -0.1, 3, 3, 0);
    assert_int_equal(check_scene("vertical", 1), 0);
}

static void test_hsr_grid_of_256_boxes(void **state)
{
    (void)state;
    scene_reset();
    cam(9, -7, 6, 3.2, 3.2, 0, 50);
    for (int a = 0; a < 16; a++)
        for (int b = 0; b < 16; b++)
            box(a * 0.4, b * 0.4, 0, a * 0.4 + 0.25, b * 0.4 + 0.25, 0.2 + 0.05 * ((a * 7 + b * 3) % 5));
    assert_int_equal(check_scene("grid256", 13), 0);
}

static double urand(double a, double b)
{
    return a + (b - a) * (rand() / (double)RAND_MAX);
}

static void test_hsr_random_scenes(void **state)
{
    (void)state;
    srand(31);
    for (int t = 0; t < 24; t++) {
        scene_reset();
        cam(urand(-4, 4), urand(-4, 4), urand(0.1, 4), urand(-1, 1), urand(-1, 1), urand(0, 1),
            urand(20, 140));
        if (t % 6 == 0)
            S.look[0] = S.eye[0], S.look[1] = S.eye[1], S.look[2] = S.eye[2] - 1;
        box(-5, -5, -0.1, 5, 5, 0);
        for (int b = 0; b < 7; b++) {
            double x = urand(-2, 2), y = urand(-2, 2), z = urand(0, 1.5);
            box(x, y, z, x + urand(0.05, 1.5), y + urand(0.05, 1.5), z + urand(0.05, 1.5));
        }
        char name[32];
        snprintf(name, sizeof name, "random %d", t);
        assert_int_equal(check_scene(name, 3), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hsr_shared_edge_owned_once),
        cmocka_unit_test(test_hsr_box_behind_box),
        cmocka_unit_test(test_hsr_touching_boxes),
        cmocka_unit_test(test_hsr_interpenetrating_boxes),
        cmocka_unit_test(test_hsr_eye_close_to_face),
        cmocka_unit_test(test_hsr_face_partly_behind_eye),
        cmocka_unit_test(test_hsr_vertical_view),
        cmocka_unit_test(test_hsr_grid_of_256_boxes),
        cmocka_unit_test(test_hsr_random_scenes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
