/* test-objs: fw/shadow fw/volume fw/loops fw/sections fw/penumbra fw/classify fw/illum fw/view fw/hsr fw/tube fw/display fw/scene fw/lex fw/core fw/io fw/fixed tests/hw_double emu/dev_display */
/*
 * test_shadow.c -- the accelerations of shadow.c (polyhedra, per-face
 * occluder lists, loops and sections) never change the answer: on real
 * scenes (the shipped ones and the hard cases) every object left out of a
 * face's list hides nothing from any point of the face, every pixel that
 * the sections put in umbra sees none of the lamp, and shd_visible agrees
 * with the exact 3D test at points of every visible face.  Core words of
 * the polyhedra and loops are reported.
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
#include "fw.h"
#include "hw.h"
#include "hw_double.h"
#include "loops.h"
#include "penumbra.h"
#include "scene.h"
#include "sections.h"
#include "shadow.h"
#include "view.h"
#include "volume.h"

/* a Q16.16-metre point in Q16.16 mm (exact): shd_visible's pf, penumbra.h's P */
#define T_FINE(p) (&(const struct fx_vec){(p).x * 1000, (p).y * 1000, (p).z * 1000})

static struct fw F;

static void t_boot(void *arg)
{
    (void)arg;
    memset(&F, 0, sizeof F);
    core_init(&F.core, hw_core(), hw_core_words(), hw_data_base());
    F.switches = hw_in(HW_PNL_SWITCHES);
    F.scene = scn_read(&F);
    vw_setup(&F);
    cls_prepare(&F);
    shd_prepare(&F);
}

static int t_load_text(const char *name, const char *text)
{
    hwd_reset(49152, 4096);
    hwd_set_tape_text(0, name, text);
    return hwd_run(t_boot, NULL);
}

static char *t_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = 0;
    fclose(f);
    return s;
}

/* A random point of face f (convex combination of its vertices). */
static void t_face_point(unsigned f, struct fx_vec *p)
{
    struct scn_face *fc = scn_face(&F, f);
    struct scn_object *o = scn_object(&F, fc->object);
    const uint16_t *v = scn_face_verts(fc);
    double w[SCN_MAX_FACE_VERTS], sum = 0, x = 0, y = 0, z = 0;
    for (unsigned k = 0; k < fc->nverts; k++) {
        w[k] = (rand() % 1000 + 1) / 1000.0;
        w[k] = w[k] * w[k] * w[k];
        sum += w[k];
    }
    for (unsigned k = 0; k < fc->nverts; k++) {
        struct fx_vec a;
        scn_vertex_m(&F, o, v[k], &a);
        x += a.x * w[k] / sum;
        y += a.y * w[k] / sum;
        z += a.z * w[k] / sum;
    }
    p->x = (int32_t)x;
    p->y = (int32_t)y;
    p->z = (int32_t)z;
}

/* lamp l's polyhedra block: after shadow.c's state header */
static core_ix t_vol(unsigned l)
{
    return shd_polyhedra(&F, l);
}

/* Whether p (on face f's plane) is on the face: inside its object's other
 * face planes (to 0.1 mm). */
static int t_on_face(unsigned f, const struct fx_vec *p)
{
    struct scn_object *o = scn_object(&F, scn_face(&F, f)->object);
    for (unsigned k = 0; k < o->nfaces; k++) {
        struct scn_plane pl;
        scn_plane(&F, o->first_face + k, &pl);
        double g = ((double)pl.n.x * p->x + (double)pl.n.y * p->y + (double)pl.n.z * p->z) /
                       1073741824.0 / 65536.0 - pl.d / 65536.0;
        if (o->first_face + k != f && g > -1e-4)
            return 0;
    }
    return 1;
}

/* Entries of the band lists over the whole frame, band by band (an entry
 * on several bands counts on each): all, with an umbra loop, and whether
 * object `obj` is in face f0's list for lamp 0. */
static void t_count_entries(long *all, long *umb, unsigned f0, unsigned obj, int *found)
{
    struct scn_scene *sc = scn_get(&F);
    *all = *umb = 0;
    *found = 0;
    if (shd_loops(&F) == CORE_NIL)
        return;
    for (int j = 0; j < 512;) {
        shd_line(&F, j);
        core_ix bb = loop_band_of(&F, shd_loops(&F));
        const struct loop_band *bh = bb ? core_ptr(&F.core, bb) : 0;
        int j1 = bh && bh->j0 <= j && j < bh->j1 ? bh->j1 : j + 1;
        for (unsigned l = 0; bh && l < sc->nlamps; l++)
            for (unsigned f = 0; f < sc->nfaces; f++) {
                unsigned n;
                const struct loop_entry *e = loop_list(&F, shd_loops(&F), l, f, &n);
                for (unsigned k = 0; e && k < n; k++) {
                    (*all)++;
                    if (!(e[k].flags & LOOP_NO_UMBRA))
                        (*umb)++;
                    if (l == 0 && f == f0 && e[k].obj == obj)
                        *found = 1;
                }
            }
        core_release(&F.core, CORE_LINE);
        j = j1;
    }
}

struct t_stats {
    long points, pen, umb, checked_pairs;
    long fine; /* penumbra points where P's 2^-16 mm (pf) moved the parts */
};

static double t_visible(const struct shd_part *pa, int n)
{
    double v = 0;
    for (int k = 0; k < n; k++)
        v += (pa[k].s1 - pa[k].s0) / (double)(1 << FX_LAMP_FRAC);
    return v;
}

/* Lists are conservative; shd_visible == exact at sampled points.  The
 * exact test takes pass 2's point at 2^-16 mm (shd_visible's pf, here the
 * double ray point rounded so), the lists its Q16.16 p. */
static void t_check_scene(const char *name, int per_face, struct t_stats *st)
{
    struct scn_scene *sc = scn_get(&F);
    struct vw_view *v = vw_get(&F);
    for (unsigned l = 0; l < sc->nlamps; l++) {
        struct scn_lamp *la = scn_lamp(&F, l);
        struct pen_lamp pl;
        pen_lamp_scene(&pl, la);
        for (unsigned f = 0; f < sc->nfaces; f++) {
            int32_t s0, s1;
            if (cls_face(&F, l, f, &s0, &s1) == CLS_C || s1 <= s0)
                continue;
            unsigned own = scn_face(&F, f)->object;
            for (int t = 0; t < per_face; t++) {
                struct fx_vec p, pf;
                t_face_point(f, &p);
                int32_t X, Y;
                if (vw_project(v, &p, &X, &Y) != 0)
                    continue;
                int i = X >> 16, j = Y >> 16;
                if (i < 0 || i > 511 || j < 0 || j > 511)
                    continue;
                /* pass 2's point: the face's plane on pixel (i, j)'s centre ray */
                {
                    int64_t d[3];
                    struct scn_plane fp;
                    vw_ray(v, i, j, d);
                    scn_plane(&F, f, &fp);
                    double nx = fp.n.x / 1073741824.0, ny = fp.n.y / 1073741824.0,
                           nz = fp.n.z / 1073741824.0;
                    double ex = v->eye.x / 65536.0, ey = v->eye.y / 65536.0,
                           ez = v->eye.z / 65536.0;
                    double den = nx * d[0] + ny * d[1] + nz * d[2];
                    if (fabs(den) < 1e-9)
                        continue;
                    double tt = (fp.d / 65536.0 - (nx * ex + ny * ey + nz * ez)) / den;
                    p.x = (int32_t)llround((ex + tt * d[0]) * 65536);
                    p.y = (int32_t)llround((ey + tt * d[1]) * 65536);
                    p.z = (int32_t)llround((ez + tt * d[2]) * 65536);
                    pf.x = (int32_t)llround((ex + tt * d[0]) * 65536000);
                    pf.y = (int32_t)llround((ey + tt * d[1]) * 65536000);
                    pf.z = (int32_t)llround((ez + tt * d[2]) * 65536000);
                }
                if (!t_on_face(f, &p))
                    continue; /* the centre ray meets the plane off the face */
                /* the line's sections, as pass 2 would have them */
                core_ix mark = 0;
                (void)mark;
                shd_line(&F, j);
                struct shd_part pa[SHD_MAX_PARTS], pb[SHD_MAX_PARTS];
                int na = 0, nb = 0;
                enum shd_state sa = shd_visible(&F, l, f, i, &p, &pf, pa, &na);
                int32_t e0 = s0, e1 = s1 > pl.len ? pl.len : s1;
                enum shd_state sb = pen_visible_all(&F, &pl, &pf, e0, e1, own, pb, &nb);
                core_release(&F.core, CORE_LINE);
                double la_ = t_visible(pa, na), lb = t_visible(pb, nb);
                if (sb == SHD_PENUMBRA) {
                    /* the same at p (7.6 um of P): the ends move */
                    struct shd_part pc[SHD_MAX_PARTS];
                    int nc = 0;
                    pen_visible_all(&F, &pl, T_FINE(p), e0, e1, own, pc, &nc);
                    st->fine += fabs(t_visible(pc, nc) - lb) > 1e-7 && fabs(la_ - lb) <= 1e-7;
                }
                if (fabs(la_ - lb) > 2e-4) {
                    fprintf(stderr,
                            "%s: lamp %u face %u (obj %u) pixel %d,%d P %.5f %.5f %.5f: "
                            "shd_visible %d (%.5f m visible) exact %d (%.5f m)\n",
                            name, l, f, own, i, j, p.x / 65536.0, p.y / 65536.0, p.z / 65536.0,
                            sa, la_, sb, lb);
                    {
                        unsigned ne;
                        const struct loop_entry *le = loop_list(&F, shd_loops(&F), l, f, &ne);
                        for (unsigned q = 0; le && q < ne; q++) {
                            fprintf(stderr, "  entry obj %u flags %x pair %d\n", le[q].obj,
                                    le[q].flags, le[q].pair);
                            const uint16_t *lbk =
                                core_ptr(&F.core, loop_band_of(&F, shd_loops(&F)));
                            const struct loop_head *h = (const void *)(lbk + le[q].data);
                            const int16_t *pt = (const int16_t *)(h + 1);
                            fprintf(stderr, "   np %u nu %u y %d..%d:", h->np, h->nu, h->ymin,
                                    h->ymax);
                            for (unsigned z = 0; z < h->np + h->nu; z++)
                                fprintf(stderr, " (%.2f,%.2f)", pt[2 * z] / 8.0,
                                        pt[2 * z + 1] / 8.0);
                            fprintf(stderr, "\n");
                        }
                        fprintf(stderr, "  pixel centre in 1/8: %d %d; P at X %.3f Y %.3f\n",
                                8 * i + 4, 8 * j + 4, X / 65536.0, Y / 65536.0);
                    }
                    /* which object was missed? */
                    for (unsigned o = 0; o < sc->nobjects; o++) {
                        int32_t h0, h1;
                        if (o != own && pen_hidden(&F, o, &pl, T_FINE(p), e0, e1, &h0, &h1)) {
                            const struct vol_rec *ro = vol_get(&F, t_vol(l), o),
                                                 *rf = vol_get(&F, t_vol(l), own);
                            fprintf(stderr,
                                    "  hidden by obj %u: %.5f..%.5f (cases %d/%d, spans %d "
                                    "[%u+%u] [%u+%u], meet %d)\n",
                                    o, h0 / (double)(1 << FX_LAMP_FRAC),
                                    h1 / (double)(1 << FX_LAMP_FRAC), ro->vcase, rf->vcase,
                                    vol_spans_overlap(ro, rf), ro->gl, ro->gw, rf->gl, rf->gw,
                                    vol_face_may_meet(&F, l, t_vol(l), o, f));
                        }
                    }
                }
                assert_true(fabs(la_ - lb) <= 2e-4);
                st->points++;
                st->pen += sb == SHD_PENUMBRA;
                st->umb += sb == SHD_UMBRA;
            }
        }
    }
}

static void t_scene_file(const char *path, int per_face)
{
    char *text = t_slurp(path);
    if (!text)
        fail_msg("%s: not found (the tests run from the source tree's top)", path);
    int rc = t_load_text(path, text);
    free(text);
    assert_int_equal(rc, -1);
    struct t_stats st = {0, 0, 0, 0, 0};
    srand(77);
    t_check_scene(path, per_face, &st);
    fprintf(stderr, "%s: %ld points (%ld penumbra, %ld umbra) agree; polyhedra %u words, loops %u words"
                    "; pf moved the parts at %ld\n",
            path, st.points, st.pen, st.umb, hwd_measure(HW_MK_CORE_POLY),
            hwd_measure(HW_MK_CORE_LOOPS), st.fine);
    /* pass 2's fine point reaches the exact test (the test can fail) */
    assert_true(st.pen == 0 || st.fine > 0);
}

/* Pass 2's point of pixel (i, j) on face f's plane (its centre ray, in
 * double, rounded to Q16.16: within 1 unit of pass 2's); 0 when the ray
 * does not meet the plane in front of the eye. */
static int t_pixel_point(unsigned f, int i, int j, struct fx_vec *p)
{
    struct vw_view *v = vw_get(&F);
    int64_t d[3];
    struct scn_plane fp;
    vw_ray(v, i, j, d);
    scn_plane(&F, f, &fp);
    double nx = fp.n.x / 1073741824.0, ny = fp.n.y / 1073741824.0, nz = fp.n.z / 1073741824.0;
    double ex = v->eye.x / 65536.0, ey = v->eye.y / 65536.0, ez = v->eye.z / 65536.0;
    double den = nx * d[0] + ny * d[1] + nz * d[2];
    if (fabs(den) < 1e-9)
        return 0;
    double tt = (fp.d / 65536.0 - (nx * ex + ny * ey + nz * ez)) / den;
    if (tt <= 0)
        return 0;
    p->x = (int32_t)llround((ex + tt * d[0]) * 65536);
    p->y = (int32_t)llround((ey + tt * d[1]) * 65536);
    p->z = (int32_t)llround((ez + tt * d[2]) * 65536);
    return 1;
}

/* Face f's pixel box (all of it when a vertex is behind the eye). */
static void t_face_box(unsigned f, int *i0, int *i1, int *j0, int *j1)
{
    struct scn_face *fc = scn_face(&F, f);
    struct scn_object *o = scn_object(&F, fc->object);
    const uint16_t *vx = scn_face_verts(fc);
    *i0 = *j0 = 511;
    *i1 = *j1 = 0;
    for (unsigned k = 0; k < fc->nverts; k++) {
        struct fx_vec a;
        int32_t X, Y;
        scn_vertex_m(&F, o, vx[k], &a);
        if (vw_project(vw_get(&F), &a, &X, &Y) != 0) {
            *i0 = *j0 = 0;
            *i1 = *j1 = 511;
            return;
        }
        int x = (X >> 16), y = (Y >> 16);
        if (x - 1 < *i0)
            *i0 = x - 1;
        if (x + 1 > *i1)
            *i1 = x + 1;
        if (y - 1 < *j0)
            *j0 = y - 1;
        if (y + 1 > *j1)
            *j1 = y + 1;
    }
    *i0 = *i0 < 0 ? 0 : *i0;
    *j0 = *j0 < 0 ? 0 : *j0;
    *i1 = *i1 > 511 ? 511 : *i1;
    *j1 = *j1 > 511 ? 511 : *j1;
}

/* Pixels i..e of face f, row j, lamp l (range s0..s1): every one whose
 * point is on the face must be SHD_LIT with the whole range. */
static long t_lit_claim(const char *name, unsigned l, unsigned f, int j, int i, int e,
                        int32_t s0, int32_t s1, const char *who)
{
    long n = 0;
    for (int k = i; k <= e && k <= 511; k++) {
        struct fx_vec p;
        if (!t_pixel_point(f, k, j, &p) || !t_on_face(f, &p))
            continue;
        struct shd_part pa[SHD_MAX_PARTS];
        int na = 0;
        enum shd_state sa = shd_visible(&F, l, f, k, &p, T_FINE(p), pa, &na);
        int whole = sa == SHD_LIT && na == 1 && pa[0].s0 == s0 && pa[0].s1 == s1;
        if (!whole)
            fprintf(stderr, "%s: %s claims lamp %u face %u pixel %d,%d (from %d) lit: "
                            "shd_visible %d, %d parts\n",
                    name, who, l, f, k, j, i, sa, na);
        assert_true(whole);
        n++;
    }
    return n;
}

/* shd_lit_until (and shd_lit_sections, pass 2's use) never claim a pixel
 * of a face that shd_visible does not find wholly lit: every pixel of every
 * face of the scene, every line, every lamp; with hint, each face's pixel
 * box told as runs of 16 pixels, as pass 2 tells its runs (shd_run_range):
 * no claim goes past the run told. */
static void t_check_lit_until(const char *name, int hint)
{
    struct scn_scene *sc = scn_get(&F);
    long claimed = 0, queries = 0;
    for (int j = 0; j < 512; j++) {
        shd_line(&F, j);
        for (unsigned l = 0; l < sc->nlamps; l++)
            for (unsigned f = 0; f < sc->nfaces; f++) {
                int32_t s0, s1;
                if (cls_face(&F, l, f, &s0, &s1) == CLS_C || s1 <= s0)
                    continue;
                int i0, i1, j0, j1;
                t_face_box(f, &i0, &i1, &j0, &j1);
                if (j < j0 || j > j1)
                    continue;
                int wend = -1;
                for (int i = i0; i <= i1;) {
                    if (hint && i > wend) {
                        wend = i + 15 < i1 ? i + 15 : i1;
                        shd_run_range(&F, f, i, wend);
                    }
                    queries++;
                    int e = shd_lit_until(&F, l, f, i), nosec, resume;
                    assert_true(e >= i - 1);
                    if (hint)
                        assert_true(e <= wend);
                    if (e >= i) {
                        claimed += t_lit_claim(name, l, f, j, i, e, s0, s1, "shd_lit_until");
                        i = e + 1;
                        continue;
                    }
                    e = shd_lit_sections(&F, l, f, i, &nosec, &resume);
                    assert_true(e == i - 1);
                    assert_true(nosec || resume > i);
                    i++;
                }
            }
        core_release(&F.core, CORE_LINE);
    }
    fprintf(stderr, "%s%s: %ld queries; %ld face pixels claimed lit by shd_lit_until, all "
                    "SHD_LIT\n",
            name, hint ? " (runs told)" : "", queries, claimed);
}

static void test_shadow_lit_until_is_conservative(void **state)
{
    (void)state;
    static const char *scenes[] = {"scenes/fig7a.scn", "scenes/fig7b.scn", "scenes/fig7c.scn",
                                   "scenes/fig7d.scn", "scenes/fig7e.scn", "scenes/office30.scn"};
    for (unsigned k = 0; k < sizeof scenes / sizeof scenes[0]; k++) {
        char *text = t_slurp(scenes[k]);
        if (!text)
            fail_msg("%s: not found (the tests run from the source tree's top)", scenes[k]);
        int rc = t_load_text(scenes[k], text);
        free(text);
        assert_int_equal(rc, -1);
        t_check_lit_until(scenes[k], 0);
        t_check_lit_until(scenes[k], 1);
    }
}

static void test_shadow_shipped_scenes_agree_with_exact(void **state)
{
    (void)state;
    static const char *scenes[] = {"scenes/fig7a.scn", "scenes/fig7b.scn", "scenes/fig7c.scn",
                                   "scenes/fig7d.scn", "scenes/fig7e.scn", "scenes/office30.scn"};
    for (unsigned k = 0; k < sizeof scenes / sizeof scenes[0]; k++)
        t_scene_file(scenes[k], 60);
}

/* the hard cases, each as a scene */
static const char *const t_hard[] = {
    /* lamp line through an object (case B and segment through) */
    "senko 1\ncamera eye 3 -4 2 look 0 0 0.5\nlamp a from -1 0 1.5 to 1 0 1.5 intensity 200\n"
    "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\nbox pierced min -0.2 -0.2 1.3 max 0.2 0.2 1.7 color 0.7 0.7 0.7\n"
    "box beyond min 1.4 -0.2 1.3 max 1.8 0.2 1.7 color 0.7 0.7 0.7\nend\n",
    /* lamp parallel to an edge, coplanar with a face, touching an object */
    "senko 1\ncamera eye 3 -4 2 look 0 0 0.5\nlamp a from -1 0 1.2 to 1 0 1.2 intensity 200\n"
    "lamp b from -1 0.5 0.8 to 1 0.5 0.8 intensity 150 color 1 0.5 0.2\n"
    "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\nbox slab min -0.3 -0.3 0.5 max 0.3 0.3 0.8 color 0.7 0.7 0.7\n"
    "box touch min 0.5 -0.2 0.9 max 0.8 0.2 1.2 color 0.7 0.7 0.7\nend\n",
    /* lamp end closer to a face than the occluder's vertices; object between
     * lamp and wall; objects resting on the floor */
    "senko 1\ncamera eye 2.5 -3 1.5 look 0 0.5 0.6\nlamp a from 0 0.9 0.3 to 0 0.9 1.8 intensity 200\n"
    "box floor min -3 -1 -0.05 max 3 1.2 0 color 0.7 0.7 0.7\nbox wall min -3 1.2 0 max 3 1.3 2.5 color 0.7 0.7 0.7\n"
    "box mid min -0.2 0.95 0.4 max 0.2 1.1 1.0 color 0.7 0.7 0.7\nbox foot min 0.4 0.2 0 max 0.8 0.6 0.5 color 0.7 0.7 0.7\n"
    "box foot2 min -0.9 0.1 0 max -0.5 0.5 0.3 color 0.7 0.7 0.7\nend\n",
    /* many overlapping penumbrae; two lamps crossing each other's shadows */
    "senko 1\ncamera eye 0 -4 3 look 0 0 0\nlamp a from -1 -1 2 to 1 1 2 intensity 150\n"
    "lamp b from -1 1 2.1 to 1 -1 2.1 intensity 150 color 0.3 0.6 1\n"
    "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\n"
    "box p1 min -0.5 -0.5 0.6 max -0.3 -0.3 1.2 color 0.7 0.7 0.7\nbox p2 min -0.1 -0.4 0.7 max 0.1 -0.2 1.0 color 0.7 0.7 0.7\n"
    "box p3 min 0.3 -0.1 0.5 max 0.5 0.1 1.3 color 0.7 0.7 0.7\nbox p4 min -0.2 0.2 0.9 max 0.2 0.4 1.1 color 0.7 0.7 0.7\n"
    "box p5 min 0.1 0.4 0.2 max 0.3 0.6 0.9 color 0.7 0.7 0.7\nbox p6 min -0.6 0.3 0.3 max -0.4 0.5 0.6 color 0.7 0.7 0.7\nend\n",
    /* a class-b face (the lamp crosses its plane) also in penumbra */
    "senko 1\ncamera eye -2.5 -3 1.5 look 0 0.6 0.7\nlamp a from -1 0 1 to 1 0 1 intensity 200\n"
    "box floor min -3 -1 -0.05 max 3 3 0 color 0.7 0.7 0.7\n"
    "box post min 0 0.5 0 max 0.3 0.8 1.5 color 0.7 0.7 0.7\n"
    "box blocker min -0.45 0.2 0.75 max -0.3 0.3 1.05 color 0.7 0.7 0.7\nend\n",
};

static void test_shadow_hard_cases_agree_with_exact(void **state)
{
    (void)state;
    for (unsigned k = 0; k < sizeof t_hard / sizeof t_hard[0]; k++) {
        char name[32];
        snprintf(name, sizeof name, "hard%u.scn", k);
        int rc = t_load_text(name, t_hard[k]);
        if (rc != -1)
            fprintf(stderr, "%s", hwd_console());
        assert_int_equal(rc, -1);
        struct t_stats st = {0, 0, 0, 0, 0};
        srand(100 + k);
        t_check_scene(name, 300, &st);
        long na, nu;
        int found;
        /* hard2: the lamp's lower end is nearer the floor than "mid" (object
         * 2) is; its loop on the floor's top (face 0) is made all the same */
        t_count_entries(&na, &nu, 0, 2, &found);
        fprintf(stderr, "%s: %ld points (%ld penumbra, %ld umbra) agree; band entries %ld "
                        "(%ld with umbra loops)\n",
                name, st.points, st.pen, st.umb, na, nu);
        if (k == 2)
            assert_true(found);
        assert_true(st.points > 100);
    }
}

static void test_shadow_lit_until_is_conservative_on_hard_cases(void **state)
{
    (void)state;
    for (unsigned k = 0; k < sizeof t_hard / sizeof t_hard[0]; k++) {
        char name[32];
        snprintf(name, sizeof name, "hard%u.scn", k);
        assert_int_equal(t_load_text(name, t_hard[k]), -1);
        t_check_lit_until(name, 0);
        t_check_lit_until(name, 1);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shadow_shipped_scenes_agree_with_exact),
        cmocka_unit_test(test_shadow_hard_cases_agree_with_exact),
        cmocka_unit_test(test_shadow_lit_until_is_conservative),
        cmocka_unit_test(test_shadow_lit_until_is_conservative_on_hard_cases),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
