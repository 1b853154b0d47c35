/* test-objs: fw/volume fw/penumbra fw/fixed fw/core fw/io tests/hw_double emu/dev_display fw/scene fw/lex */
/*
 * test_volume.c -- penumbra and umbra polyhedra (volume.c, PAPER.md 3.4.1):
 * cases A and B, critical vertices, storage, and the polyhedra against the
 * exact computation: every point the object hides part of the lamp from is
 * inside its penumbra polyhedron; every point inside its umbra polyhedron
 * sees none of the lamp; a polygon cut down to the widened penumbra
 * polyhedron (vol_clip) keeps every point vol_inside holds, one cut down
 * to the narrowed umbra polyhedron only points vol_inside holds; an
 * object left out by eq. 7 at a point (vol_span_holds)
 * hides nothing from it.  Eq. 7 spans never separate an object from one
 * that shadows it.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "hw.h"
#include "hw_double.h"
#include "shd_scene.h"
#include "volume.h"

static core_ix t_build(unsigned l, uint32_t *words)
{
    return vol_build(t_load(), l, words); /* a fresh machine, the scene read */
}

/* exact: 0 lit, 1 penumbra, 2 umbra, as far as object o alone goes */
static int t_exact_state(unsigned o, unsigned l, const double P[3])
{
    struct scn_lamp *la = &T_lamp[l];
    double Q1[3] = {t_q(la->q1.x), t_q(la->q1.y), t_q(la->q1.z)};
    double Q2[3] = {t_q(la->q2.x), t_q(la->q2.y), t_q(la->q2.z)};
    double L = sqrt((Q2[0] - Q1[0]) * (Q2[0] - Q1[0]) + (Q2[1] - Q1[1]) * (Q2[1] - Q1[1]) +
                    (Q2[2] - Q1[2]) * (Q2[2] - Q1[2]));
    struct d_iv iv;
    if (!d_hidden(o, P, Q1, Q2, L, &iv) || iv.b - iv.a < 1e-3)
        return 0;
    return iv.a < 1e-3 && iv.b > L - 1e-3 ? 2 : 1;
}

/* inside the object itself (or within 1 mm of it): not a receiver */
static int t_in_object(unsigned o, const double P[3])
{
    struct scn_object *ob = &T_obj[o];
    for (unsigned k = 0; k < ob->nfaces; k++) {
        struct scn_plane *pl = &T_plane[ob->first_face + k];
        double f = (pl->n.x * P[0] + pl->n.y * P[1] + pl->n.z * P[2]) / (1 << 30) -
                   pl->d / 65536.0;
        if (f > 0.001)
            return 0;
    }
    return 1;
}

/* vol_clip (loops.c's use, tol 128): a small random triangle around p,
 * cut down to the penumbra polyhedron widened by 2 mm, still holds p when
 * vol_inside(p, 0, 64) does; every vertex of it cut down to the umbra
 * polyhedron narrowed by 2 mm is inside the umbra polyhedron narrowed by
 * 1 mm. */
static long t_clip_pen, t_clip_umb;
static void t_clip_check(unsigned l, core_ix blk, unsigned o, const struct fx_vec *p, int inpen)
{
    struct fx_vec tri[3], a[32], tmp[32];
    for (int k = 0; k < 3; k++) {
        double ang = 2.0944 * k + (rand() % 1000) / 1000.0, r = 0.01 + (rand() % 100) / 1000.0;
        double dz = (rand() % 200 - 100) / 2000.0;
        tri[k].x = p->x + (int32_t)llround(r * cos(ang) * 65536);
        tri[k].y = p->y + (int32_t)llround(r * sin(ang) * 65536);
        tri[k].z = p->z + (int32_t)llround(dz * 65536);
    }
    /* p itself is the centroid, up to rounding: move it there */
    struct fx_vec c = {(tri[0].x + tri[1].x + tri[2].x) / 3, (tri[0].y + tri[1].y + tri[2].y) / 3,
                       (tri[0].z + tri[1].z + tri[2].z) / 3};
    for (int u = 0; u < 2; u++) {
        for (int k = 0; k < 3; k++)
            a[k] = tri[k];
        int n = vol_clip(t_fw(), l, blk, o, u, u ? -128 : 128, a, 3, tmp, 32);
        assert_true(n >= 0);
        if (!u) {
            if (!vol_inside(t_fw(), l, blk, o, &c, 0, 64))
                continue;
            assert_true(n >= 3);
            /* c inside the cut polygon: on the inner side of each edge, in
             * the triangle's plane (normal from the triangle) */
            double e1[3] = {t_q(tri[1].x - tri[0].x), t_q(tri[1].y - tri[0].y), t_q(tri[1].z - tri[0].z)};
            double e2[3] = {t_q(tri[2].x - tri[0].x), t_q(tri[2].y - tri[0].y), t_q(tri[2].z - tri[0].z)};
            double nv[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
            int sign = 0, ok = 1;
            for (int k = 0; k < n; k++) {
                const struct fx_vec *pa = &a[k], *pb = &a[k + 1 == n ? 0 : k + 1];
                double d[3] = {t_q(pb->x - pa->x), t_q(pb->y - pa->y), t_q(pb->z - pa->z)};
                double w[3] = {t_q(c.x - pa->x), t_q(c.y - pa->y), t_q(c.z - pa->z)};
                double cr[3] = {d[1] * w[2] - d[2] * w[1], d[2] * w[0] - d[0] * w[2],
                                d[0] * w[1] - d[1] * w[0]};
                double s = cr[0] * nv[0] + cr[1] * nv[1] + cr[2] * nv[2];
                double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (len < 1e-9)
                    continue;
                int sg = s > 0 ? 1 : -1;
                if (fabs(s) < 1e-12)
                    continue;
                if (sign == 0)
                    sign = sg;
                else if (sg != sign)
                    ok = 0;
            }
            if (!ok)
                fprintf(stderr, "vol_clip: obj %u lost the point (n %d)\n", o, n);
            assert_true(ok);
            t_clip_pen++;
        } else {
            for (int k = 0; k < n; k++)
                assert_true(vol_inside(t_fw(), l, blk, o, &a[k], 1, -64));
            t_clip_umb += n > 0;
        }
    }
    (void)inpen;
}

static int t_exact_umbra;
static int t_span_dropped;

static void t_vol_against_exact(unsigned l, core_ix blk, int npts, unsigned seed, double span,
                                int *pen_seen, int *umb_seen)
{
    struct vol_frame fr;
    vol_frame_of_lamp(t_fw(), l, &fr);
    srand(seed);
    for (int t = 0; t < npts; t++) {
        double P[3] = {(rand() % 20001 - 10000) / 10000.0 * span,
                       (rand() % 20001 - 10000) / 10000.0 * span, (rand() % 2001) / 1000.0 - 0.3};
        struct fx_vec p;
        p.x = (int32_t)llround(P[0] * 65536);
        p.y = (int32_t)llround(P[1] * 65536);
        p.z = (int32_t)llround(P[2] * 65536);
        P[0] = t_q(p.x);
        P[1] = t_q(p.y);
        P[2] = t_q(p.z);
        for (unsigned o = 0; o < T_sc.nobjects; o++) {
            if (t_in_object(o, P))
                continue;
            int ex = t_exact_state(o, l, P);
            /* eq. 7 at the point: an object left out hides nothing, to the
             * exact firmware test (pen_hidden) and to the double clip */
            uint16_t g;
            if (vol_point_gamma(t_fw(), l, &fr, &p, &g) && !vol_span_holds(t_fw(), blk, o, g)) {
                struct pen_lamp pl;
                int32_t h0, h1;
                pen_lamp_scene(&pl, &T_lamp[l]);
                assert_int_equal(pen_hidden(t_fw(), o, &pl, T_FINE(p), 0, pl.len, &h0, &h1), 0);
                assert_int_equal(ex, 0);
                t_span_dropped++;
            }
            int inpen = vol_inside(t_fw(), l, blk, o, &p, 0, 64);
            int inumb = vol_inside(t_fw(), l, blk, o, &p, 1, -64);
            t_clip_check(l, blk, o, &p, inpen);
            if (ex > 0 && !inpen)
                fprintf(stderr, "P %.4f %.4f %.4f obj %u: exact %d, not in penumbra poly (case %d)\n",
                        P[0], P[1], P[2], o, ex, vol_get(t_fw(), blk, o)->vcase);
            if (inumb && ex != 2)
                fprintf(stderr, "P %.4f %.4f %.4f obj %u: in umbra poly, exact %d (case %d)\n",
                        P[0], P[1], P[2], o, ex, vol_get(t_fw(), blk, o)->vcase);
            assert_true(ex == 0 || inpen);
            assert_true(!inumb || ex == 2);
            *pen_seen += ex == 1;
            *umb_seen += inumb;
            t_exact_umbra += ex == 2;
        }
    }
}

static void test_volume_case_a_critical_vertices(void **state)
{
    (void)state;
    t_reset();
    t_box(-200, -300, 500, 300, 200, 900);
    t_lamp(-1, 0.4, 2, 1, 0.6, 2.1);
    uint32_t words;
    core_ix blk = t_build(0, &words);
    const struct vol_rec *r = vol_get(t_fw(), blk, 0);
    assert_int_equal(r->vcase, VOL_A);
    assert_true(r->n1 >= 4 && r->n1 <= 6 && r->n2 >= 4 && r->n2 <= 6);
    /* P_L and P_R are the same vertices on both silhouettes */
    assert_int_equal(vol_vertex(r, r->il1), vol_vertex(r, r->n1 + r->il2));
    assert_int_equal(vol_vertex(r, r->ir1), vol_vertex(r, r->n1 + r->ir2));
    assert_true(vol_vertex(r, r->il1) != vol_vertex(r, r->ir1));
    /* compact: a box costs at most 16 words a lamp, table included */
    assert_true(words <= 2 + 16);
    int pen = 0, umb = 0;
    t_exact_umbra = 0;
    t_clip_pen = t_clip_umb = 0;
    t_vol_against_exact(0, blk, 3000, 7, 1.0, &pen, &umb);
    fprintf(stderr, "case A: %d penumbra points, %d in the umbra polyhedron of %d in umbra; "
                    "vol_clip kept %ld penumbra points, made %ld umbra polygons\n",
            pen, umb, t_exact_umbra, t_clip_pen, t_clip_umb);
    assert_true(pen > 50 && umb >= t_exact_umbra / 2);
    assert_true(t_clip_pen > 50 && t_clip_umb > 10);
}

static void test_volume_case_b_swap(void **state)
{
    (void)state;
    t_reset();
    t_box(1500, -200, 1800, 1900, 200, 2200); /* on the lamp's line, beyond q2 */
    t_box(-1900, -200, 1800, -1500, 200, 2200); /* beyond q1 */
    t_lamp(-1, 0, 2, 1, 0, 2);
    uint32_t words;
    core_ix blk = t_build(0, &words);
    const struct vol_rec *r0 = vol_get(t_fw(), blk, 0), *r1 = vol_get(t_fw(), blk, 1);
    assert_int_equal(r0->vcase, VOL_B);
    assert_int_equal(r0->swap, 1);
    assert_int_equal(r1->vcase, VOL_B);
    assert_int_equal(r1->swap, 0);
    int pen = 0, umb = 0;
    t_vol_against_exact(0, blk, 3000, 8, 3.0, &pen, &umb);
    assert_true(pen > 10);
}

static void test_volume_lamp_through_object(void **state)
{
    (void)state;
    t_reset();
    t_box(-200, -200, 1800, 200, 200, 2200);
    t_lamp(-1, 0, 2, 1, 0, 2);
    uint32_t words;
    core_ix blk = t_build(0, &words);
    assert_int_equal(vol_get(t_fw(), blk, 0)->vcase, VOL_THROUGH);
    struct fx_vec p = {0, 3 << 16, 0};
    assert_true(vol_inside(t_fw(), 0, blk, 0, &p, 0, 0));
    assert_false(vol_inside(t_fw(), 0, blk, 0, &p, 1, 0));
}

/* lamp parallel to an edge (several critical vertices), coplanar with a
 * face, touching */
static void test_volume_hard_lamps(void **state)
{
    (void)state;
    static const double lamps[][6] = {
        {-1, 0, 1.5, 1, 0, 1.5},       /* parallel to the top edges, above */
        {-1, 0.2, 1.0, 1, 0.2, 1.0},   /* in the plane of the top face */
        {-1, 0.2, 1.0001, 1, 0.2, 1.0001},
        {-1, 0.3, 0.6, 1, 0.3, 0.6},   /* in the plane y = 0.3 of a side face */
        {0.3, 0.35, 0.2, 0.3, 0.35, 2}, /* vertical, close to an edge */
        {-1, -1, 2, 1, 1, 0.5},         /* oblique */
    };
    for (unsigned k = 0; k < sizeof lamps / sizeof lamps[0]; k++) {
        t_reset();
        t_box(-300, -300, 500, 300, 300, 1000);
        t_box(500, 500, 0, 900, 800, 300);
        t_lamp(lamps[k][0], lamps[k][1], lamps[k][2], lamps[k][3], lamps[k][4], lamps[k][5]);
        uint32_t words;
        core_ix blk = t_build(0, &words);
        int pen = 0, umb = 0;
        t_vol_against_exact(0, blk, 1500, 100 + k, 2.5, &pen, &umb);
    }
}

static void test_volume_random_objects_against_exact(void **state)
{
    (void)state;
    srand(4242);
    int pen = 0, umb = 0;
    t_exact_umbra = 0;
    for (int sc = 0; sc < 12; sc++) {
        t_reset();
        for (int k = 0; k < 6; k++) {
            int cx = rand() % 2000 - 1000, cy = rand() % 2000 - 1000, cz = 300 + rand() % 900;
            if (k % 3 == 0) {
                t_box(cx, cy, cz, cx + 50 + rand() % 500, cy + 50 + rand() % 500,
                      cz + 20 + rand() % 400);
            } else if (k % 3 == 1) {
                t_prism(cx, cy, 40 + rand() % 300, cz, cz + 40 + rand() % 400);
            } else {
                int v[4][3] = {{cx, cy, cz}, {cx + 400, cy + 50, cz + 30},
                               {cx + 100, cy + 380, cz + 60}, {cx + 120, cy + 90, cz + 420}};
                t_tet(v);
            }
        }
        double a = (rand() % 2000 - 1000) / 1e3, b = (rand() % 2000 - 1000) / 1e3;
        t_lamp(a, b, 1.8 + (rand() % 500) / 1e3, a + (rand() % 2000 - 1000) / 1e3,
               b + (rand() % 2000 - 1000) / 1e3, 1.8 + (rand() % 500) / 1e3);
        uint32_t words;
        core_ix blk = t_build(0, &words);
        t_vol_against_exact(0, blk, 600, 900 + (unsigned)sc, 2.5, &pen, &umb);
    }
    fprintf(stderr, "random: %d penumbra and %d umbra-polyhedron points checked (%d in umbra), "
            "%d left out by eq. 7 at the point\n", pen, umb, t_exact_umbra, t_span_dropped);
}

/* eq. 7: when the spans of two case-A objects do not overlap, neither
 * shadows the other */
static void test_volume_spans_separate_only_unshadowing_pairs(void **state)
{
    (void)state;
    t_reset();
    t_box(-300, 500, 0, 300, 900, 800);   /* one side of the lamp */
    t_box(-300, -900, 0, 300, -500, 800); /* the other side */
    t_box(-200, 300, 1000, 200, 400, 1200); /* between lamp and object 0 */
    t_lamp(-1, 0, 2, 1, 0, 2);
    uint32_t words;
    core_ix blk = t_build(0, &words);
    const struct vol_rec *r0 = vol_get(t_fw(), blk, 0), *r1 = vol_get(t_fw(), blk, 1),
                         *r2 = vol_get(t_fw(), blk, 2);
    assert_int_equal(r0->vcase, VOL_A);
    assert_int_equal(r1->vcase, VOL_A);
    assert_false(vol_spans_overlap(r0, r1));
    assert_true(vol_spans_overlap(r0, r2));
    assert_false(vol_spans_overlap(r1, r2));
}

/* eq. 7 on random pairs: spans that do not overlap never belong to a pair
 * where one object hides part of the lamp from a point of the other */
static void test_volume_spans_are_conservative(void **state)
{
    (void)state;
    srand(31337);
    int separated = 0;
    for (int sc = 0; sc < 30; sc++) {
        t_reset();
        for (int k = 0; k < 5; k++) {
            int cx = rand() % 3000 - 1500, cy = rand() % 3000 - 1500, cz = rand() % 1500;
            t_box(cx, cy, cz, cx + 50 + rand() % 500, cy + 50 + rand() % 500,
                  cz + 20 + rand() % 400);
        }
        double a = (rand() % 2000 - 1000) / 1e3, b = (rand() % 2000 - 1000) / 1e3;
        t_lamp(a, b, 1.9 + (rand() % 500) / 1e3, a + (rand() % 2000 - 1000) / 1e3,
               b + (rand() % 2000 - 1000) / 1e3, 1.9 + (rand() % 500) / 1e3);
        uint32_t words;
        core_ix blk = t_build(0, &words);
        struct pen_lamp pl;
        pen_lamp_scene(&pl, &T_lamp[0]);
        for (unsigned i = 0; i < T_sc.nobjects; i++)
            for (unsigned j = 0; j < T_sc.nobjects; j++) {
                const struct vol_rec *ri = vol_get(t_fw(), blk, i), *rj = vol_get(t_fw(), blk, j);
                if (i == j || ri->vcase != VOL_A || rj->vcase != VOL_A ||
                    vol_spans_overlap(ri, rj))
                    continue;
                separated++;
                /* points on i's surface: random vertex mixes of each face */
                struct scn_object *o = &T_obj[i];
                for (unsigned f = 0; f < o->nfaces; f++) {
                    struct scn_face *fc = T_face[o->first_face + f];
                    uint16_t *iv = scn_face_verts(fc);
                    for (int s = 0; s < 20; s++) {
                        double w[4], sum = 0, x[3] = {0, 0, 0};
                        for (int q = 0; q < 4; q++)
                            sum += (w[q] = rand() % 100 + 1);
                        for (int q = 0; q < 4; q++) {
                            struct fx_vec v;
                            scn_vertex_m(t_fw(), scn_object(t_fw(), i), iv[q], &v);
                            x[0] += v.x * w[q] / sum;
                            x[1] += v.y * w[q] / sum;
                            x[2] += v.z * w[q] / sum;
                        }
                        struct fx_vec p = {(int32_t)x[0], (int32_t)x[1], (int32_t)x[2]};
                        int32_t h0, h1;
                        assert_false(pen_hidden(t_fw(), j, &pl, T_FINE(p), 0, pl.len, &h0, &h1));
                    }
                }
            }
    }
    fprintf(stderr, "eq. 7: %d separated pairs checked\n", separated);
    assert_true(separated > 20);
}

/* more than 256 vertices: vertex numbers stored as words */
static void test_volume_wide_object(void **state)
{
    (void)state;
    t_reset();
    t_barrel(0, 0, 3000, 300, 150, 5, 60); /* 300 vertices, 242 faces */
    t_lamp(-1, 0.3, 2.2, 1, 0.6, 2.3);
    uint32_t words;
    core_ix blk = t_build(0, &words);
    const struct vol_rec *r = vol_get(t_fw(), blk, 0);
    assert_int_equal(r->wide, 1);
    assert_int_equal(r->vcase, VOL_A);
    assert_true(r->n1 >= 60 && r->n2 >= 60);
    int pen = 0, umb = 0;
    t_exact_umbra = 0;
    t_vol_against_exact(0, blk, 400, 5, 4.5, &pen, &umb);
    fprintf(stderr, "wide: %u + %u silhouette vertices, %u words; %d penumbra, %d umbra points\n",
            r->n1, r->n2, words, pen, umb);
}

/* A lamp in the plane of a side face, above the object (a shelf under a
 * tube in the plane of its end): the vertices of that face tie as critical
 * vertices; one on both silhouettes is taken, so the object is case A (it
 * was VOL_THROUGH: a candidate at every pixel), and the polyhedra hold. */
static void test_volume_lamp_in_face_plane_ties(void **state)
{
    (void)state;
    static const double lamps[][6] = {
        {1.0, 0.3, 2.7, 2.2, 0.3, 2.7}, /* y = 0.3: the box's face y max */
        {2.2, 0.3, 2.7, 1.0, 0.3, 2.7}, /* the other way */
        {1.0, -0.3, 2.0, 2.2, -0.3, 2.0}, /* y = -0.3: face y min */
    };
    for (unsigned k = 0; k < sizeof lamps / sizeof lamps[0]; k++) {
        t_reset();
        t_box(-300, -300, 500, 300, 300, 1000);
        t_box(500, 500, 0, 900, 800, 300);
        t_lamp(lamps[k][0], lamps[k][1], lamps[k][2], lamps[k][3], lamps[k][4], lamps[k][5]);
        uint32_t words;
        core_ix blk = t_build(0, &words);
        assert_int_equal(vol_get(t_fw(), blk, 0)->vcase, VOL_A);
        int pen = 0, umb = 0;
        t_vol_against_exact(0, blk, 1500, 300 + k, 2.5, &pen, &umb);
        assert_true(pen > 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_volume_case_a_critical_vertices),
        cmocka_unit_test(test_volume_case_b_swap),
        cmocka_unit_test(test_volume_lamp_through_object),
        cmocka_unit_test(test_volume_hard_lamps),
        cmocka_unit_test(test_volume_random_objects_against_exact),
        cmocka_unit_test(test_volume_spans_separate_only_unshadowing_pairs),
        cmocka_unit_test(test_volume_spans_are_conservative),
        cmocka_unit_test(test_volume_wide_object),
        cmocka_unit_test(test_volume_lamp_in_face_plane_ties),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
