/* test-objs: fw/scene fw/lex fw/core fw/io fw/fixed tests/hw_double emu/dev_display */
/*
 * test_scene.c -- the scene reader (firmware/scene.c): every error SPEC
 * names (message, line:col, exit code 2), defaults, box expansion, planes,
 * core usage, and a few hundred generated scenes read back field by field.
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

#include "core.h"
#include "fw.h"
#include "hw.h"
#include "hw_double.h"
#include "scene.h"

static struct fw FW;

static void read_scene(void *arg)
{
    (void)arg;
    memset(&FW, 0, sizeof FW);
    core_init(&FW.core, hw_core(), hw_core_words(), hw_data_base());
    scn_read(&FW);
}

static int parse_core(const char *text, uint32_t core_words)
{
    hwd_reset(core_words, 2048);
    hwd_set_tape_text(0, "t.scn", text);
    return hwd_run(read_scene, NULL);
}

static int parse(const char *text)
{
    return parse_core(text, 49152);
}

/* A valid scene must parse, with nothing on the console. */
static void parse_ok(const char *text)
{
    int rc = parse(text);
    if (rc != -1 || hwd_console()[0]) {
        fprintf(stderr, "scene:\n%s\nrc %d, console: %s\n", text, rc, hwd_console());
        fail();
    }
    assert_int_equal(core_check(&FW.core), 0);
}

/* The scene must fail with exit code 2 and exactly one console line
 * "t.scn:LINE:COL: ..." containing `msg`. */
static void expect_err_at(const char *text, int line, int col, const char *msg)
{
    int rc = parse(text);
    char want[64];
    snprintf(want, sizeof want, "t.scn:%d:%d: ", line, col);
    const char *c = hwd_console();
    const char *nl = strchr(c, '\n');
    if (rc != HW_HALT_SCENE || strncmp(c, want, strlen(want)) != 0 || !strstr(c, msg) || !nl ||
        nl[1] != 0) {
        fprintf(stderr, "scene:\n%s\nrc %d\n  got:  %s\n  want: %s... %s\n", text, rc, c, want, msg);
        fail();
    }
}

#define HDR "senko 1\n"
#define LAMP "lamp L from 0 0 3 to 1 0 3 intensity 100\n"
#define BOX "box b min 0 0 0 max 1 1 1 color 0.5 0.5 0.5\n"
#define TETRA                                                                        \
    "polyhedron t color 1 1 1\n"                                                     \
    "  v 0 0 0\n  v 1 0 0\n  v 0 1 0\n  v 0 0 1\n"                                   \
    "  f 1 2 3\n  f 1 4 2\n  f 1 3 4\n  f 2 4 3\n"

/* --- valid scenes -------------------------------------------------------------- */

static void test_scene_defaults(void **state)
{
    (void)state;
    parse_ok(HDR "end\n");
    struct scn_scene *sc = scn_get(&FW);
    assert_int_equal(sc->fov, 40 << 16);
    assert_int_equal(sc->exposure, 1000 << 16);
    assert_int_equal(sc->gamma, 1 << 16);
    assert_int_equal(sc->ambient, 0);
    assert_int_equal(sc->background[0] | sc->background[1] | sc->background[2], 0);
    assert_int_equal(sc->nlamps + sc->nobjects + sc->nfaces, 0);
    assert_false(sc->flags & SCN_F_CAMERA);
    assert_int_equal(sc->lamps, CORE_NIL);
    assert_int_equal(sc->objects, CORE_NIL);
    parse_ok("# comment first\n\n  senko 1   # version\n" LAMP "end");
    struct scn_lamp *la = scn_lamp(&FW, 0);
    assert_int_equal(la->rgb[0], 4096);
    assert_int_equal(la->rgb[1], 4096);
    assert_int_equal(la->rgb[2], 4096);
    assert_int_equal(la->intensity, 100 << 16);
    assert_int_equal(la->q1.z, 3 << 16);
    assert_int_equal(la->q2.x, 1 << 16);
    assert_int_equal(hwd_measure(HW_MK_LAMPS), 1);
    assert_int_equal(hwd_measure(HW_MK_OBJECTS), 0);
    assert_true(hwd_measured(HW_MK_FACES));
}

static void test_scene_all_statements(void **state)
{
    (void)state;
    parse_ok(HDR "camera eye 1 -2 1.5 look 0 0 0.5 fov 48\nexposure 260\ngamma 2.2\nambient 6\n"
                 "background 10 12 24\n" LAMP
                 "lamp L2 from 0 0 3 to 0 1 3 intensity 30000 color 15.99 0 0.5\n" BOX TETRA "end\n");
    struct scn_scene *sc = scn_get(&FW);
    assert_true(sc->flags & SCN_F_CAMERA);
    assert_int_equal(sc->eye.x, 1 << 16);
    assert_int_equal(sc->eye.y, -2 * 65536);
    assert_int_equal(sc->eye.z, 3 << 15);
    assert_int_equal(sc->look.z, 1 << 15);
    assert_int_equal(sc->fov, 48 << 16);
    assert_int_equal(sc->exposure, 260 << 16);
    assert_int_equal(sc->gamma, 144179); /* 2.2 * 65536 = 144179.2 */
    assert_int_equal(sc->ambient, 6 << 16);
    assert_int_equal(sc->background[0], 10);
    assert_int_equal(sc->background[2], 24);
    assert_int_equal(sc->nlamps, 2);
    assert_int_equal(sc->nobjects, 2);
    assert_int_equal(sc->nfaces, 10);
    struct scn_lamp *l2 = scn_lamp(&FW, 1);
    assert_int_equal(l2->intensity, 30000 << 16);
    assert_int_equal(l2->rgb[0], 65495);
    assert_int_equal(l2->rgb[1], 0);
    assert_int_equal(l2->rgb[2], 2048);
    assert_int_equal(hwd_measure(HW_MK_OBJECTS), 2);
    assert_int_equal(hwd_measure(HW_MK_FACES), 10);
    assert_int_equal(hwd_measure(HW_MK_LAMPS), 2);
    /* camera without fov keeps the default */
    parse_ok(HDR "camera eye 1 1 1 look 0 0 0\nend\n");
    assert_int_equal(scn_get(&FW)->fov, 40 << 16);
}

/* The lamp's optional diameter: 26 mm by default, held to the millimetre,
 * 0 to 1 m, before or after the colour, once. */
static void test_scene_lamp_diameter(void **state)
{
    (void)state;
    parse_ok(HDR LAMP "end\n");
    assert_int_equal(scn_lamp(&FW, 0)->diam_mm, SCN_LAMP_DIAM_MM);
    assert_int_equal(SCN_LAMP_DIAM_MM, 26);
    parse_ok(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 diameter 0.0384\n"
                 "lamp b from 0 0 3 to 1 0 3 intensity 100 color 1 0.5 0 diameter 0\n"
                 "lamp c from 0 0 3 to 1 0 3 intensity 100 diameter 1 color 0 1 0\nend\n");
    assert_int_equal(scn_lamp(&FW, 0)->diam_mm, 38);
    assert_int_equal(scn_lamp(&FW, 1)->diam_mm, 0);
    assert_int_equal(scn_lamp(&FW, 1)->rgb[1], 2048);
    assert_int_equal(scn_lamp(&FW, 2)->diam_mm, 1000);
    assert_int_equal(scn_lamp(&FW, 2)->rgb[0], 0);
    expect_err_at(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 diameter 1.001\nend\n", 2, 51,
                  "diameter must be 0 to 1 m");
    expect_err_at(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 diameter -0.01\nend\n", 2, 51,
                  "diameter must be 0 to 1 m");
    expect_err_at(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 diameter\nend\n", 2, 50,
                  "expected a diameter");
    expect_err_at(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 diameter 0.02 diameter 0.03\nend\n", 2,
                  56, "expected the end of the 'lamp' statement, found 'diameter'");
    expect_err_at(HDR "lamp a from 0 0 3 to 1 0 3 intensity 100 color 1 1 1 color 1 1 1\nend\n", 2, 54,
                  "expected the end of the 'lamp' statement, found 'color'");
}

static void test_scene_box_expansion(void **state)
{
    (void)state;
    parse_ok(HDR "box b min -1 2 0.25 max 1.5 3 2 color 0.25 1 0\nend\n");
    struct scn_scene *sc = scn_get(&FW);
    assert_int_equal(sc->nobjects, 1);
    assert_int_equal(sc->nfaces, 6);
    struct scn_object *o = scn_object(&FW, 0);
    assert_int_equal(o->nverts, 8);
    assert_int_equal(o->nfaces, 6);
    assert_int_equal(o->first_face, 0);
    assert_int_equal(o->rgb[0], 1024);
    assert_int_equal(o->rgb[1], 4096);
    assert_int_equal(o->rgb[2], 0);
    assert_int_equal(o->bmin.x, -1000);
    assert_int_equal(o->bmin.z, 250);
    assert_int_equal(o->bmax.x, 1500);
    assert_int_equal(o->bmax.y, 3000);
    for (unsigned b = 0; b < 8; b++) {
        struct scn_vtx *v = scn_vertex(&FW, o, b);
        assert_int_equal(v->x, b & 1 ? 1500 : -1000);
        assert_int_equal(v->y, b & 2 ? 3000 : 2000);
        assert_int_equal(v->z, b & 4 ? 2000 : 250);
    }
    /* every face: 4 corners on its plane, the box behind it, normal outward
     * and as PAPER 3.1 computes it from the first three vertices */
    for (unsigned f = 0; f < 6; f++) {
        struct scn_face *fc = scn_face(&FW, f);
        assert_int_equal(fc->object, 0);
        assert_int_equal(fc->nverts, 4);
        uint16_t *vn = scn_face_verts(fc);
        struct scn_plane pl;
        scn_plane(&FW, f, &pl);
        struct scn_vtx *p1 = scn_vertex(&FW, o, vn[0]), *p2 = scn_vertex(&FW, o, vn[1]),
                       *p3 = scn_vertex(&FW, o, vn[2]);
        double ax = p1->x - p2->x, ay = p1->y - p2->y, az = p1->z - p2->z;
        double bx = p3->x - p2->x, by = p3->y - p2->y, bz = p3->z - p2->z;
        double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
        double l = sqrt(nx * nx + ny * ny + nz * nz);
        assert_true(fabs(nx / l * (1 << 30) - pl.n.x) < 2);
        assert_true(fabs(ny / l * (1 << 30) - pl.n.y) < 2);
        assert_true(fabs(nz / l * (1 << 30) - pl.n.z) < 2);
        for (unsigned b = 0; b < 8; b++) {
            struct fx_vec m;
            scn_vertex_m(&FW, o, b, &m);
            double off = ((double)pl.n.x * m.x + (double)pl.n.y * m.y + (double)pl.n.z * m.z) /
                             (1 << 30) -
                         pl.d;
            int on = 0;
            for (unsigned i = 0; i < 4; i++)
                on |= vn[i] == b;
            if (on)
                assert_true(fabs(off) < 2);
            else
                assert_true(off < -100);
        }
    }
}

static void test_scene_polyhedron_planes(void **state)
{
    (void)state;
    parse_ok(HDR TETRA "end\n");
    struct scn_object *o = scn_object(&FW, 0);
    assert_int_equal(o->nverts, 4);
    assert_int_equal(o->nfaces, 4);
    assert_int_equal(o->flags & SCN_OBJ_BOX, 0);
    assert_int_equal(o->bmax.z, 1000);
    struct scn_plane pl;
    scn_plane(&FW, 0, &pl); /* f 1 2 3: the z = 0 face, outward -z */
    assert_int_equal(pl.n.x, 0);
    assert_int_equal(pl.n.y, 0);
    assert_int_equal(pl.n.z, -(1 << 30));
    assert_int_equal(pl.d, 0);
    scn_plane(&FW, 3, &pl); /* f 2 4 3: x + y + z = 1, outward */
    int32_t c = (int32_t)llround((1 << 30) / sqrt(3.0));
    assert_true(abs(pl.n.x - c) <= 2 && abs(pl.n.y - c) <= 2 && abs(pl.n.z - c) <= 2);
    assert_true(abs(pl.d - (int32_t)llround(65536 / sqrt(3.0))) <= 1);
    uint16_t *vn = scn_face_verts(scn_face(&FW, 3));
    assert_int_equal(vn[0], 1);
    assert_int_equal(vn[1], 3);
    assert_int_equal(vn[2], 2);
}

static void test_scene_rounding_note_once(void **state)
{
    (void)state;
    int rc = parse(HDR "box a min 0.0004 0 0 max 1 1 1 color 1 1 1\n"
                       "box b min 0.0006 0 0 max 1 1 1.0001 color 1 1 1\nend\n");
    assert_int_equal(rc, -1);
    assert_string_equal(hwd_console(),
                        "t.scn:2:11: note: object coordinates rounded to whole millimetres "
                        "(vertices are stored in mm)\n");
    assert_int_equal(scn_object(&FW, 0)->bmin.x, 0);
    assert_int_equal(scn_object(&FW, 1)->bmin.x, 1);
    /* lamps keep their resolution: no note (nor a warning: the lamp lies
     * in two planes of the box, but exactly so: y and z are given exactly) */
    parse_ok(HDR "lamp l from 0.0004 0 0 to 1 0 0 intensity 1\n" BOX "end\n");
    assert_int_equal(scn_lamp(&FW, 0)->q1.x, 26); /* 0.0004 * 65536 = 26.2 */
}

/* Lamp ends at 2^-16 mm (scene.h), and the warning where one lies within
 * that resolution of a face's plane. */
static void test_scene_lamp_fine_and_near_plane_warning(void **state)
{
    (void)state;
    /* 2.99998 m = 2999.98 mm: 196606689.28 units of 2^-16 mm; its Q16.16
     * metres 196606.69 */
    parse_ok(HDR "lamp tube from -0.6 2.99998 1.8 to 0.6 2.99998 1.8 intensity 253\n"
                 "box wall min -2 3 0 max 2 3.1 2.6 color 0.8 0.8 0.8\nend\n");
    assert_int_equal(scn_lamp(&FW, 0)->f1.y, 196606689);
    assert_int_equal(scn_lamp(&FW, 0)->q1.y, 196607);
    assert_int_equal(scn_lamp(&FW, 0)->f2.x, -scn_lamp(&FW, 0)->f1.x);
    assert_int_equal(scn_lamp(&FW, 0)->rounded, 2 | 16); /* y of both ends */
    /* its length 1.2 m: 78643200 units of 2^-16 mm, 20132659.2 units of
     * Q8.24 m: len 20132659, lenr the 0.2 unit left in 2^-47 m: 0.2 2^23 =
     * 1677721.6 */
    assert_int_equal(scn_lamp(&FW, 0)->len, 20132659);
    assert_int_equal(scn_lamp(&FW, 0)->lenr, 1677722);
    /* 1 nm from the wall: held on its plane, given off it: warned, naming
     * the lamp (at its statement), the face and the object */
    int rc = parse(HDR "lamp tube from -0.6 2.999999999 1.8 to 0.6 2.99999 1.8 intensity 253\n"
                       "lamp other from 0 1 2 to 1 1 2 intensity 100\n"
                       "box floor min -2 -1 -0.05 max 2 2.9 0 color 0.7 0.7 0.7\n"
                       "box wall min -2 3 0 max 2 3.1 2.6 color 0.8 0.8 0.8\nend\n");
    assert_int_equal(rc, -1);
    assert_string_equal(hwd_console(),
                        "t.scn:2:6: warning: lamp 'tube' lies within 2^-16 mm (15 nm) of the plane "
                        "of face 6 of 'wall' (line 5): below the resolution lamps are held to, the "
                        "light it gives there is uncertain\n");
    /* 10 nm from two faces' planes, given exactly (a height below one unit
     * that is not zero): warned, with the count of further faces */
    rc = parse(HDR "lamp l from 0 0 0.00000001 to 1 0 0.00000001 intensity 1\n"
                   "box a min 0 -1 -1 max 1 0 0 color 1 1 1\n"
                   "box b min 2 -1 -1 max 3 0 0 color 1 1 1\nend\n");
    assert_int_equal(rc, -1);
    assert_non_null(strstr(hwd_console(), "t.scn:2:6: warning: lamp 'l' lies within 2^-16 mm"));
    assert_non_null(strstr(hwd_console(), "of face 1 of 'a' (line 3) and of 1 more face:"));
    /* exactly in a plane, or 20 um from it: no warning */
    parse_ok(HDR "lamp l from 0 0 0 to 1 0 0 intensity 1\n" BOX "end\n");
    parse_ok(HDR "lamp l from 0 -0.00002 0.5 to 1 -0.00002 0.5 intensity 1\n" BOX "end\n");
    /* the limits hold at the finer resolution */
    expect_err_at(HDR "lamp l from 0 0 32.7671 to 1 0 0 intensity 1\nend\n", 2, 17,
                  "within +-32.767 m");
}

static void test_scene_shipped_scenes_parse(void **state)
{
    (void)state;
    static const char *const files[] = {"scenes/fig7a.scn", "scenes/fig7b.scn", "scenes/fig7c.scn",
                                        "scenes/fig7d.scn", "scenes/fig7e.scn", "scenes/office30.scn"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        FILE *fp = fopen(files[i], "rb");
        if (!fp)
            continue;
        static char buf[1 << 20];
        size_t n = fread(buf, 1, sizeof buf - 1, fp);
        fclose(fp);
        buf[n] = 0;
        int rc = parse(buf);
        if (rc != -1)
            fprintf(stderr, "%s: %s", files[i], hwd_console());
        assert_int_equal(rc, -1);
        printf("    %-22s %3u objects %4u faces %2u lamps: scene %u core words\n", files[i],
               scn_get(&FW)->nobjects, scn_get(&FW)->nfaces, scn_get(&FW)->nlamps,
               FW.core.top - FW.core.base);
    }
}

/* --- core usage ------------------------------------------------------------------ */

static char *grid_scene(int n)
{
    size_t cap = 200 + (size_t)n * 100;
    char *s = malloc(cap), *p = s;
    p += sprintf(p, HDR "camera eye 10 -20 15 look 0 0 0\n" LAMP);
    int side = (int)ceil(sqrt(n));
    for (int i = 0; i < n; i++)
        p += sprintf(p, "box g%d min %.1f %.1f 0 max %.1f %.1f %.2f color 0.7 0.7 0.7\n", i,
                     (i % side) * 1.0, (i / side) * 1.0, (i % side) * 1.0 + 0.5,
                     (i / side) * 1.0 + 0.5, 0.25 + 0.01 * (i % 7));
    sprintf(p, "end\n");
    return s;
}

static uint32_t scene_words(void)
{
    return FW.core.top - FW.core.base;
}

static void test_scene_core_usage_256_box_grid(void **state)
{
    (void)state;
    static const int sizes[] = {1, 4, 16, 30, 64, 256};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        char *s = grid_scene(sizes[i]);
        parse_ok(s);
        free(s);
        assert_int_equal(scn_get(&FW)->nobjects, sizes[i]);
        printf("    grid of %3d boxes: scene %5u core words (read peak %5u)\n", sizes[i], scene_words(),
               FW.core.peak);
        if (sizes[i] == 256) {
            assert_true(scene_words() < 15000);
            assert_true(FW.core.peak < 18000);
        }
    }
}

static void test_scene_core_exhaustion_halts_3(void **state)
{
    (void)state;
    char *s = grid_scene(256);
    int rc = parse_core(s, 12000);
    free(s);
    assert_int_equal(rc, HW_HALT_CORE);
    assert_non_null(strstr(hwd_console(), "core exhausted: scene needs "));
    assert_non_null(strstr(hwd_console(), "(core 12000 words)\n"));
}

/* --- errors: the header, order, end ------------------------------------------------ */

static void test_scene_err_header(void **state)
{
    (void)state;
    expect_err_at("", 1, 1, "empty scene: the first statement must be 'senko 1'");
    expect_err_at("\n# c\n", 3, 1, "empty scene");
    expect_err_at("camera eye 0 0 0 look 1 1 1\nsenko 1\nend\n", 1, 1,
                  "the first statement must be 'senko 1', found 'camera'");
    expect_err_at("senko 2\nend\n", 1, 7, "unsupported format version (this reader knows 'senko 1')");
    expect_err_at("senko 1.5\nend\n", 1, 7, "unsupported format version");
    expect_err_at("senko\nend\n", 1, 6, "expected the format version 1 (a number), found end of line");
    expect_err_at("senko 1 2\nend\n", 1, 9, "expected the end of the 'senko' statement, found a number");
    expect_err_at(HDR "senko 1\nend\n", 2, 1, "second 'senko' header");
}

static void test_scene_err_end(void **state)
{
    (void)state;
    expect_err_at(HDR BOX, 3, 1, "missing 'end'");
    expect_err_at(HDR BOX "\n\n", 5, 1, "missing 'end'");
    expect_err_at(HDR "end\n" BOX, 3, 1, "'box' after 'end': nothing may follow the scene's 'end'");
    expect_err_at(HDR "end\n\n  7\n", 4, 3, "a number after 'end'");
    expect_err_at(HDR "end now\n", 2, 5, "expected the end of the 'end' statement, found 'now'");
    parse_ok(HDR "end\n\n# trailing comments are fine\n\n");
}

/* SPEC's listing puts 'end' under the polyhedron's v/f lines: a scene may
 * close each polyhedron with its own 'end' as well as the scene. */
static void test_scene_end_closing_a_polyhedron(void **state)
{
    (void)state;
    parse_ok(HDR LAMP TETRA "end\n" BOX "end\n");
    assert_int_equal(scn_get(&FW)->nobjects, 2);
    parse_ok(HDR LAMP BOX TETRA "end\n" "box c min 2 0 0 max 3 1 1 color 1 1 1\n" "end\n");
    assert_int_equal(scn_get(&FW)->nobjects, 3);
    parse_ok(HDR LAMP TETRA "end\n\nend\n"); /* the polyhedron's, then the scene's */
    parse_ok(HDR LAMP TETRA "end\n");          /* one 'end' closing both */
    assert_int_equal(scn_get(&FW)->nfaces, 4);
    expect_err_at(HDR LAMP BOX "end\n" BOX "end\n", 5, 1,
                  "'box' after 'end': nothing may follow the scene's 'end'");
    expect_err_at(HDR LAMP TETRA "end\n" "  v 0 0 2\n", 13, 3, "'v' outside a polyhedron");
}

static void test_scene_err_order(void **state)
{
    (void)state;
    expect_err_at(HDR LAMP "gamma 2\nend\n", 3, 1,
                  "'gamma' cannot come after 'lamp': statements go in the order senko, camera, "
                  "exposure, gamma, ambient, background, lamp, box/polyhedron, end");
    expect_err_at(HDR "exposure 10\nexposure 20\nend\n", 3, 1,
                  "second 'exposure' statement (it may be given once)");
    expect_err_at(HDR "ambient 1\ncamera eye 0 0 0 look 1 0 0\nend\n", 3, 1,
                  "'camera' cannot come after 'ambient'");
    expect_err_at(HDR BOX LAMP "end\n", 3, 1, "'lamp' cannot come after 'box'");
    expect_err_at(HDR TETRA "background 1 2 3\nend\n", 11, 1,
                  "'background' cannot come after 'polyhedron'");
    expect_err_at(HDR "frobnicate 3\nend\n", 2, 1, "unknown statement 'frobnicate'");
    expect_err_at(HDR "3 4\nend\n", 2, 1, "expected a statement, found a number");
    expect_err_at(HDR "v 0 0 0\nend\n", 2, 1, "'v' outside a polyhedron");
    expect_err_at(HDR BOX "f 1 2 3\nend\n", 3, 1, "'f' outside a polyhedron");
    /* keywords within a line in order */
    expect_err_at(HDR "camera look 0 0 0 eye 1 1 1\nend\n", 2, 8, "expected 'eye', found 'look'");
    expect_err_at(HDR "lamp L to 1 0 3 from 0 0 3 intensity 100\nend\n", 2, 8,
                  "expected 'from', found 'to'");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 3 color 1 1 1 intensity 100\nend\n", 2, 28,
                  "expected 'intensity', found 'color'");
    expect_err_at(HDR "box b max 1 1 1 min 0 0 0 color 1 1 1\nend\n", 2, 7, "expected 'min', found 'max'");
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1\nend\n", 2, 26, "expected 'color', found end of line");
    expect_err_at(HDR "polyhedron p\nend\n", 2, 13, "expected 'color', found end of line");
    expect_err_at(HDR "camera eye 1 1 1 look 0 0 0 fov 30 40\nend\n", 2, 36,
                  "expected the end of the 'camera' statement, found a number");
}

/* --- errors: names and numbers ------------------------------------------------------- */

static void test_scene_err_names(void **state)
{
    (void)state;
    expect_err_at(HDR "lamp 7 from 0 0 3 to 1 0 3 intensity 100\nend\n", 2, 6,
                  "expected a lamp name (1 to 31 letters, digits, '_' or '-', starting with a letter), "
                  "found a number");
    expect_err_at(HDR "box 2nd min 0 0 0 max 1 1 1 color 1 1 1\nend\n", 2, 5,
                  "malformed number: unexpected 'n' (a name starts with a letter)");
    expect_err_at(HDR "box a.b min 0 0 0 max 1 1 1 color 1 1 1\nend\n", 2, 6,
                  "a name has only letters, digits, '_' and '-': unexpected '.'");
    expect_err_at(HDR "box abcdefghijabcdefghijabcdefghijXY min 0 0 0 max 1 1 1 color 1 1 1\nend\n", 2,
                  5, "name too long (at most 31 characters)");
    expect_err_at(HDR "box\nend\n", 2, 4, "expected a box name");
    expect_err_at(HDR LAMP BOX "box b min 2 2 2 max 3 3 3 color 1 1 1\nend\n", 4, 5,
                  "name 'b' is already used (line 3)");
    expect_err_at(HDR LAMP "box L min 2 2 2 max 3 3 3 color 1 1 1\nend\n", 3, 5,
                  "name 'L' is already used (line 2)");
    expect_err_at(HDR LAMP TETRA "polyhedron L color 1 1 1\nend\n", 12, 12, "name 'L' is already used");
    parse_ok(HDR "box A min 0 0 0 max 1 1 1 color 1 1 1\nbox a min 2 2 2 max 3 3 3 color 1 1 1\n"
                 "box a-b_9 min 4 4 4 max 5 5 5 color 1 1 1\nend\n");
}

static void test_scene_err_numbers(void **state)
{
    (void)state;
    expect_err_at(HDR "exposure 1.2.3\nend\n", 2, 10, "malformed number: unexpected '.'");
    expect_err_at(HDR "exposure 1e\nend\n", 2, 10, "malformed number: no digits in the exponent");
    expect_err_at(HDR "exposure lots\nend\n", 2, 10, "expected exposure (a number), found 'lots'");
    expect_err_at(HDR "exposure 0\nend\n", 2, 10, "exposure must be > 0 and below 32768 lux");
    expect_err_at(HDR "exposure 1e9\nend\n", 2, 10, "exposure must be > 0 and below 32768 lux");
    expect_err_at(HDR "gamma 0.05\nend\n", 2, 7, "gamma must be between 0.1 and 10");
    expect_err_at(HDR "gamma 10.01\nend\n", 2, 7, "gamma must be between 0.1 and 10");
    parse_ok(HDR "gamma 0.1\nend\n");
    parse_ok(HDR "gamma 10\nend\n");
    expect_err_at(HDR "ambient -1\nend\n", 2, 9, "ambient must be >= 0 and below 32768 lux");
    expect_err_at(HDR "background 0 256 0\nend\n", 2, 14, "a background level must be a whole number 0 to 255");
    expect_err_at(HDR "background 0 1.5 0\nend\n", 2, 14, "a background level must be a whole number");
    expect_err_at(HDR "background 0 -1 0\nend\n", 2, 14, "a background level must be a whole number");
    expect_err_at(HDR "background 0 0\nend\n", 2, 15, "expected a background level (a number), found end of line");
    expect_err_at(HDR "camera eye 1 1 1 look 0 0 0 fov 0\nend\n", 2, 33, "fov must be between 0 and 180");
    expect_err_at(HDR "camera eye 1 1 1 look 0 0 0 fov 180\nend\n", 2, 33, "fov must be between 0 and 180");
    parse_ok(HDR "camera eye 1 1 1 look 0 0 0 fov 179.9\nend\n");
    expect_err_at(HDR "camera eye 1 1 1 look 1 1 1\nend\n", 2, 1, "camera: eye and look are the same point");
    expect_err_at(HDR "camera eye 40 1 1 look 0 0 0\nend\n", 2, 12, "an eye coordinate must be within +-32.767 m");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 -33 intensity 100\nend\n", 2, 26,
                  "a lamp coordinate must be within +-32.767 m");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 3 intensity 0\nend\n", 2, 38,
                  "intensity must be > 0 and at most 30000 (candela per metre)");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 3 intensity 30000.1\nend\n", 2, 38, "intensity must be > 0");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 3 intensity 1 color 1 16 1\nend\n", 2, 48,
                  "a lamp colour must be between 0 and 15.99");
    expect_err_at(HDR "lamp L from 0 0 3 to 0 0 3 intensity 100\nend\n", 2, 1,
                  "lamp 'L' has zero length ('from' and 'to' are the same point)");
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1 color 0.5 1.01 0\nend\n", 2, 37,
                  "a reflectance must be between 0 and 1");
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1 color 0.5 -0.1 0\nend\n", 2, 37,
                  "a reflectance must be between 0 and 1");
    /* the bounds hold for the number as written, not as rounded to 1/4096:
     * -0.0001 and 1.0001 round to 0 and 1 but are refused (they passed) */
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1 color -0.0001 0.5 0.5\nend\n", 2, 33,
                  "a reflectance must be between 0 and 1");
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1 color 0.5 1.0001 0.5\nend\n", 2, 37,
                  "a reflectance must be between 0 and 1");
    expect_err_at(HDR "box b min 0 0 0 max 1 1 1 color 1 1 1.0000000000000000000000001\nend\n", 2, 37,
                  "a reflectance must be between 0 and 1");
    expect_err_at(HDR "polyhedron p color 1 -1e-30 1\n" "  v 0 0 0\n  v 1 0 0\n  v 0 1 0\n  v 0 0 1\n"
                  "  f 1 2 3\n  f 1 4 2\n  f 1 3 4\n  f 2 4 3\nend\n", 2, 22,
                  "a reflectance must be between 0 and 1");
    expect_err_at(HDR "lamp L from 0 0 3 to 1 0 3 intensity 1 color 1 -0.00001 1\nend\n", 2, 48,
                  "a lamp colour must be between 0 and 15.99");
    parse_ok(HDR "box b min 0 0 0 max 1 1 1 color -0 0.99999 1.000\nend\n");
    parse_ok(HDR "box b min 0 0 0 max 1 1 1 color 1e-40 1e0 0.0000\nend\n");
    parse_ok(HDR "lamp L from 0 0 3 to 1 0 3 intensity 1 color -0.0 15.99 1\nend\n");
    expect_err_at(HDR "box b min 0 0 -32.768 max 1 1 1 color 1 1 1\nend\n", 2, 15,
                  "a box coordinate must be within +-32.767 m (vertices are whole millimetres in 16 bits)");
    parse_ok(HDR "box b min -32.767 0 0 max 32.767 1 1 color 1 1 1\nend\n");
    expect_err_at(HDR "polyhedron p color 1 1 1\n v 0 0 1e3\nend\n", 3, 8, "a vertex coordinate must be within");
}

static void test_scene_err_box(void **state)
{
    (void)state;
    expect_err_at(HDR "box b min 0 0 0 max 1 0 1 color 1 1 1\nend\n", 2, 13,
                  "box 'b': min must be below max on every axis (after rounding to mm); y is not");
    expect_err_at(HDR "box b min 0 0 2 max 1 1 1 color 1 1 1\nend\n", 2, 15, "z is not");
    expect_err_at(HDR "box b min 0.0001 0 0 max 0.0004 1 1 color 1 1 1\nend\n", 2, 11, "x is not");
}

/* --- errors: polyhedra ------------------------------------------------------------------ */

#define CUBE_V                                                                          \
    "polyhedron c color 1 1 1\n"                                                        \
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
/* lines: 1 senko, 2 polyhedron, 3-10 vertices, faces from line 11 */
#define CUBE_F "f 7 8 6 5\nf 1 2 4 3\nf 6 8 4 2\nf 1 3 7 5\nf 8 7 3 4\nf 2 1 5 6\n"

static void test_scene_err_polyhedron_counts(void **state)
{
    (void)state;
    parse_ok(HDR CUBE_V CUBE_F "end\n");
    assert_int_equal(scn_get(&FW)->nfaces, 6);
    expect_err_at(HDR "polyhedron p color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\nend\n", 2, 1,
                  "polyhedron 'p': 3 vertices: a solid needs at least 4");
    expect_err_at(HDR "polyhedron p color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\n"
                      "f 1 3 4\nend\n",
                  2, 1, "polyhedron 'p': 3 faces: a closed solid needs at least 4");
    expect_err_at(HDR CUBE_V "f 1 2\n" CUBE_F "end\n", 11, 1, "a face needs at least 3 vertex numbers (has 2)");
    expect_err_at(HDR CUBE_V "f 1 2 9\nend\n", 11, 7, "vertex number out of range (the polyhedron has 8 vertices so far)");
    expect_err_at(HDR CUBE_V "f 1 2 0\nend\n", 11, 7, "vertex number out of range");
    expect_err_at(HDR CUBE_V "f 1 2 2.5\nend\n", 11, 7, "a vertex number is a whole number");
    expect_err_at(HDR CUBE_V "f 1 2 x\nend\n", 11, 7, "expected a vertex number (a number), found 'x'");
    expect_err_at(HDR CUBE_V "f 1 2 3 2\nend\n", 11, 9, "the face repeats vertex 2");
    expect_err_at(HDR CUBE_V "f 1 2 3\nv 2 2 2\nend\n", 12, 1,
                  "'v' after the faces: a polyhedron lists all its vertices before its faces");
    expect_err_at(HDR "polyhedron p color 1 1 1\nf 1 2 3\nend\n", 3, 3, "(the polyhedron has 0 vertices so far)");
}

static void test_scene_err_polyhedron_limits(void **state)
{
    (void)state;
    size_t cap = 1 << 16;
    char *s = malloc(cap), *p = s;
    p += sprintf(p, HDR "polyhedron big color 1 1 1\n");
    for (int i = 0; i < 1025; i++)
        p += sprintf(p, "v %de-3 0 0\n", i);
    sprintf(p, "end\n");
    expect_err_at(s, 1027, 1, "too many vertices in one polyhedron (at most 1024)");
    p = s;
    p += sprintf(p, HDR "polyhedron big color 1 1 1\n");
    for (int i = 0; i < 70; i++)
        p += sprintf(p, "v %de-3 %de-3 0\n", i, i * i);
    p += sprintf(p, "f");
    for (int i = 1; i <= 65; i++)
        p += sprintf(p, " %d", i);
    sprintf(p, "\nend\n");
    expect_err_at(s, 73, 186, "too many vertices on one face (at most 64)");
    p = s;
    p += sprintf(p, HDR);
    for (int i = 0; i < 65; i++)
        p += sprintf(p, "lamp l%d from 0 0 %d to 1 0 %d intensity 1\n", i, i % 30, i % 30);
    sprintf(p, "end\n");
    expect_err_at(s, 66, 1, "too many lamps (at most 64)");
    free(s);
}

static void test_scene_err_not_closed(void **state)
{
    (void)state;
    /* the cube without its last face */
    expect_err_at(HDR CUBE_V "f 7 8 6 5\nf 1 2 4 3\nf 6 8 4 2\nf 1 3 7 5\nf 8 7 3 4\nend\n", 12, 1,
                  "polyhedron 'c': not closed: edge 1-2 of face 2 belongs to no other face");
    /* two faces on the same directed edge: a face given twice */
    expect_err_at(HDR CUBE_V CUBE_F "f 1 2 4 3\nend\n", 17, 1,
                  "polyhedron 'c': faces 2 and 7 both run along edge 1-2 in the same direction");
}

static void test_scene_err_counter_clockwise(void **state)
{
    (void)state;
    /* one face reversed */
    expect_err_at(HDR CUBE_V "f 7 8 6 5\nf 3 4 2 1\nf 6 8 4 2\nf 1 3 7 5\nf 8 7 3 4\nf 2 1 5 6\nend\n", 12, 1,
                  "polyhedron 'c': face 2 seems listed counter-clockwise seen from outside");
    /* all faces reversed: the hint */
    expect_err_at(HDR "box a min 5 5 5 max 6 6 6 color 1 1 1\n"
                      "polyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                      "f 3 2 1\nf 2 4 1\nf 4 3 1\nf 3 4 2\nend\n",
                  3, 1,
                  "polyhedron 't': the faces seem listed counter-clockwise seen from outside; list them "
                  "clockwise (reverse each face's vertex order)");
}

static void test_scene_err_planar_degenerate_convex_flat(void **state)
{
    (void)state;
    /* vertex 8 lifted 10 mm: the faces through it twist by +-2.5 mm */
    expect_err_at(HDR "polyhedron c color 1 1 1\n"
                      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1.010\n" CUBE_F
                      "end\n",
                  11, 1, "polyhedron 'c': face 1 is not planar (vertex 7 is 2.5 mm off its plane; the tolerance is 1.5 mm)");
    /* 1 mm is within the tolerance */
    parse_ok(HDR "polyhedron c color 1 1 1\n"
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1.001\n" CUBE_F "end\n");
    /* a face with collinear vertices */
    expect_err_at(HDR "polyhedron p color 1 1 1\nv 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 0 0 1\n"
                      "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\nf 1 5 4\nend\n",
                  8, 1, "polyhedron 'p': face 1 is degenerate (no area: its vertices are collinear)");
    /* a dented cube: vertex 8 pushed in makes it non-convex (each face
     * through 8 is a triangle pair, so planar) */
    expect_err_at(HDR "polyhedron d color 1 1 1\n"
                      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 0.5 0.5 0.5\n"
                      "f 7 8 5\nf 8 6 5\nf 1 2 4 3\nf 6 8 2\nf 8 4 2\nf 1 3 7 5\nf 8 7 3\nf 8 3 4\nf 2 1 5 6\nend\n",
                  11, 1, "polyhedron 'd': not convex: vertex 6 is 707.1 mm in front of face 1 (the tolerance is 1.5 mm)");
    /* flat: a doubly covered triangle pair */
    expect_err_at(HDR "polyhedron f color 1 1 1\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                      "f 1 2 3\nf 1 3 4\nf 3 2 1\nf 4 3 1\nend\n",
                  2, 1, "polyhedron 'f': flat: all its vertices lie in one plane");
}

/* --- round trip of generated scenes --------------------------------------------------------- */

#define GEN_MAXV 64
#define GEN_MAXF 64
#define GEN_MAXO 12

struct gen_obj {
    int box;
    int v[GEN_MAXV][3]; /* mm */
    int nv;
    int f[GEN_MAXF][16];
    int fn[GEN_MAXF];
    int nf;
    int rgb[3]; /* thousandths */
};

struct gen_scene {
    int camera;
    long eye[3], look[3]; /* 1e-4 m */
    int fov10;             /* tenths of a degree */
    int nl;
    long q1[8][3], q2[8][3];
    long inten;           /* tenths */
    int lrgb[8][3], lcolor[8];
    int no;
    struct gen_obj o[GEN_MAXO];
};

static int rnd(int lo, int hi)
{
    return lo + rand() % (hi - lo + 1);
}

/* round(k * num / den), ties away from zero */
static long long rdiv(long long k, long long num, long long den)
{
    long long v = k * num;
    return v >= 0 ? (v + den / 2) / den : -((-v + den / 2) / den);
}

static void gen_polygon_prism_or_pyramid(struct gen_obj *o)
{
    int n = rnd(3, 12);
    int cx = rnd(-20000, 20000), cy = rnd(-20000, 20000), z0 = rnd(-5000, 5000);
    double r = rnd(100, 3000), ph = rnd(0, 359) * M_PI / 180;
    for (int i = 0; i < n; i++) {
        double a = ph + 2 * M_PI * i / n;
        o->v[i][0] = cx + (int)lround(r * cos(a));
        o->v[i][1] = cy + (int)lround(r * sin(a));
        o->v[i][2] = z0;
    }
    o->nf = 0;
    /* bottom: counter-clockwise from above = clockwise from below */
    o->fn[o->nf] = n;
    for (int i = 0; i < n; i++)
        o->f[o->nf][i] = i;
    o->nf++;
    int h = rnd(50, 4000);
    if (rand() % 2) { /* prism, its top shifted */
        int dx = rnd(-500, 500), dy = rnd(-500, 500);
        for (int i = 0; i < n; i++) {
            o->v[n + i][0] = o->v[i][0] + dx;
            o->v[n + i][1] = o->v[i][1] + dy;
            o->v[n + i][2] = z0 + h;
        }
        o->nv = 2 * n;
        o->fn[o->nf] = n;
        for (int i = 0; i < n; i++)
            o->f[o->nf][i] = 2 * n - 1 - i;
        o->nf++;
        for (int i = 0; i < n; i++) {
            int j = (i + 1) % n;
            o->fn[o->nf] = 4;
            o->f[o->nf][0] = i;
            o->f[o->nf][1] = n + i;
            o->f[o->nf][2] = n + j;
            o->f[o->nf][3] = j;
            o->nf++;
        }
    } else { /* pyramid, apex anywhere above the base */
        o->v[n][0] = cx + rnd(-(int)r, (int)r);
        o->v[n][1] = cy + rnd(-(int)r, (int)r);
        o->v[n][2] = z0 + h;
        o->nv = n + 1;
        for (int i = 0; i < n; i++) {
            o->fn[o->nf] = 3;
            o->f[o->nf][0] = i;
            o->f[o->nf][1] = n;
            o->f[o->nf][2] = (i + 1) % n;
            o->nf++;
        }
    }
    /* start each face at a random vertex (same cyclic order) */
    for (int k = 0; k < o->nf; k++) {
        int s = rand() % o->fn[k], tmp[16];
        for (int i = 0; i < o->fn[k]; i++)
            tmp[i] = o->f[k][(i + s) % o->fn[k]];
        memcpy(o->f[k], tmp, sizeof tmp);
    }
}

static void gen_tetra(struct gen_obj *o)
{
    for (;;) {
        for (int i = 0; i < 4; i++)
            for (int a = 0; a < 3; a++)
                o->v[i][a] = rnd(-3000, 3000);
        double e1[3], e2[3], e3[3];
        for (int a = 0; a < 3; a++) {
            e1[a] = o->v[1][a] - o->v[0][a];
            e2[a] = o->v[2][a] - o->v[0][a];
            e3[a] = o->v[3][a] - o->v[0][a];
        }
        double vol = e1[0] * (e2[1] * e3[2] - e2[2] * e3[1]) - e1[1] * (e2[0] * e3[2] - e2[2] * e3[0]) +
                     e1[2] * (e2[0] * e3[1] - e2[1] * e3[0]);
        if (fabs(vol) < 1e9) /* keep it well away from flat */
            continue;
        static const int faces[4][3] = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
        o->nv = 4;
        o->nf = 4;
        for (int k = 0; k < 4; k++) {
            o->fn[k] = 3;
            for (int i = 0; i < 3; i++)
                o->f[k][i] = faces[k][vol > 0 ? i : 2 - i];
        }
        return;
    }
}

/* The convex hull of random points on a sphere, by brute force: triangle
 * (i, j, k) is a face when every other point is strictly behind it.
 * Returns 0 when the points are degenerate (a hull face not a triangle). */
static int gen_hull_try(struct gen_obj *o)
{
    int n = rnd(5, 14), r = rnd(200, 3000);
    int c[3] = {rnd(-20000, 20000), rnd(-20000, 20000), rnd(-20000, 20000)};
    for (int i = 0; i < n; i++) {
        double z = rnd(-1000, 1000) / 1000.0, t = rnd(0, 3599) * M_PI / 1800;
        double q = sqrt(1 - z * z);
        o->v[i][0] = c[0] + (int)lround(r * q * cos(t));
        o->v[i][1] = c[1] + (int)lround(r * q * sin(t));
        o->v[i][2] = c[2] + (int)lround(r * z);
    }
    o->nv = n;
    o->nf = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            for (int k = j + 1; k < n; k++) {
                long long a[3], b[3], nn[3];
                for (int x = 0; x < 3; x++) {
                    a[x] = o->v[i][x] - o->v[j][x];
                    b[x] = o->v[k][x] - o->v[j][x];
                }
                nn[0] = a[1] * b[2] - a[2] * b[1];
                nn[1] = a[2] * b[0] - a[0] * b[2];
                nn[2] = a[0] * b[1] - a[1] * b[0];
                int pos = 0, neg = 0, zero = 0;
                for (int m = 0; m < n; m++) {
                    if (m == i || m == j || m == k)
                        continue;
                    long long d = 0;
                    for (int x = 0; x < 3; x++)
                        d += nn[x] * (o->v[m][x] - o->v[j][x]);
                    pos += d > 0, neg += d < 0, zero += d == 0;
                }
                if (zero)
                    return 0;
                if (pos && neg)
                    continue;
                if (o->nf == GEN_MAXF)
                    return 0;
                o->fn[o->nf] = 3;
                /* (P1 - P2) x (P3 - P2) outward: the others behind */
                o->f[o->nf][0] = neg ? i : k;
                o->f[o->nf][1] = j;
                o->f[o->nf][2] = neg ? k : i;
                o->nf++;
            }
    if (o->nf != 2 * n - 4)
        return 0;
    /* skip slivers: every face's area well above the mm grid */
    for (int f = 0; f < o->nf; f++) {
        const int *p1 = o->v[o->f[f][0]], *p2 = o->v[o->f[f][1]], *p3 = o->v[o->f[f][2]];
        double a[3], b[3];
        for (int x = 0; x < 3; x++)
            a[x] = p1[x] - p2[x], b[x] = p3[x] - p2[x];
        double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
        if (sqrt(cx * cx + cy * cy + cz * cz) < 2000)
            return 0;
    }
    return 1;
}

static void gen_hull(struct gen_obj *o)
{
    while (!gen_hull_try(o))
        ;
}

static void gen_scene(struct gen_scene *g)
{
    memset(g, 0, sizeof *g);
    g->camera = rand() % 4 != 0;
    for (int a = 0; a < 3; a++) {
        g->eye[a] = rnd(-300000, 300000);
        g->look[a] = rnd(-300000, 300000);
    }
    g->fov10 = rnd(1, 1799);
    g->nl = rnd(0, 8);
    g->inten = rnd(1, 300000);
    for (int l = 0; l < g->nl; l++) {
        for (int a = 0; a < 3; a++) {
            g->q1[l][a] = rnd(-300000, 300000);
            g->q2[l][a] = g->q1[l][a] + rnd(-20000, 20000);
        }
        g->q2[l][2] += 1; /* never zero length */
        g->lcolor[l] = rand() % 2;
        for (int c = 0; c < 3; c++)
            g->lrgb[l][c] = g->lcolor[l] ? rnd(0, 15990) : 1000;
    }
    g->no = rnd(1, GEN_MAXO);
    for (int i = 0; i < g->no; i++) {
        struct gen_obj *o = &g->o[i];
        for (int c = 0; c < 3; c++)
            o->rgb[c] = rnd(0, 1000);
        int kind = rand() % 4;
        if (kind == 0) {
            o->box = 1;
            int lo[3], hi[3];
            for (int a = 0; a < 3; a++) {
                lo[a] = rnd(-32767, 32000);
                hi[a] = lo[a] + rnd(1, 32767 - lo[a] < 5000 ? 32767 - lo[a] : 5000);
            }
            o->nv = 8;
            for (int b = 0; b < 8; b++)
                for (int a = 0; a < 3; a++)
                    o->v[b][a] = b >> a & 1 ? hi[a] : lo[a];
        } else if (kind == 1) {
            gen_polygon_prism_or_pyramid(o);
        } else if (kind == 2) {
            gen_tetra(o);
        } else {
            gen_hull(o);
        }
    }
}

/* A decimal for k * 10^-places, in one of several spellings. */
static char *put_dec(char *p, long long k, int places)
{
    long long div = 1;
    for (int i = 0; i < places; i++)
        div *= 10;
    int style = rand() % 4;
    const char *sign = k < 0 ? "-" : "";
    long long a = llabs(k);
    if (style == 0 && a % div == 0)
        return p + sprintf(p, "%s%lld", sign, a / div);
    if (style == 1) /* scientific: digits e-places */
        return p + sprintf(p, "%s%llde-%d", sign, a, places);
    if (style == 2 && a / div == 0 && a)
        return p + sprintf(p, "%s.%0*lld", sign, places, a % div);
    return p + sprintf(p, "%s%lld.%0*lld", sign, a / div, places, a % div);
}

static int gen_submm; /* write vertices with a sub-millimetre digit 1-4 */

static char *gen_text(const struct gen_scene *g, char *p)
{
    p += sprintf(p, "# generated\nsenko 1\n");
    if (g->camera) {
        p += sprintf(p, "camera eye");
        for (int a = 0; a < 3; a++)
            *p++ = ' ', p = put_dec(p, g->eye[a], 4);
        p += sprintf(p, " look");
        for (int a = 0; a < 3; a++)
            *p++ = ' ', p = put_dec(p, g->look[a], 4);
        p += sprintf(p, "  fov ");
        p = put_dec(p, g->fov10, 1);
        p += sprintf(p, "   # the view\n");
    }
    for (int l = 0; l < g->nl; l++) {
        p += sprintf(p, "lamp lamp_%d from", l);
        for (int a = 0; a < 3; a++)
            *p++ = ' ', p = put_dec(p, g->q1[l][a], 4);
        p += sprintf(p, "\tto");
        for (int a = 0; a < 3; a++)
            *p++ = ' ', p = put_dec(p, g->q2[l][a], 4);
        p += sprintf(p, " intensity ");
        p = put_dec(p, g->inten, 1);
        if (g->lcolor[l]) {
            p += sprintf(p, " color");
            for (int c = 0; c < 3; c++)
                *p++ = ' ', p = put_dec(p, g->lrgb[l][c], 3);
        }
        *p++ = '\n';
    }
    for (int i = 0; i < g->no; i++) {
        const struct gen_obj *o = &g->o[i];
        if (o->box) {
            p += sprintf(p, "box Obj-%d min", i);
            for (int a = 0; a < 3; a++)
                *p++ = ' ', p = put_dec(p, o->v[0][a], 3);
            p += sprintf(p, " max");
            for (int a = 0; a < 3; a++)
                *p++ = ' ', p = put_dec(p, o->v[7][a], 3);
        } else {
            p += sprintf(p, "polyhedron Obj-%d", i);
        }
        p += sprintf(p, " color");
        for (int c = 0; c < 3; c++)
            *p++ = ' ', p = put_dec(p, o->rgb[c], 3);
        *p++ = '\n';
        if (o->box)
            continue;
        for (int v = 0; v < o->nv; v++) {
            p += sprintf(p, "  v");
            for (int a = 0; a < 3; a++)
                if (gen_submm)
                    p += sprintf(p, " %s%d.%03d%d", o->v[v][a] < 0 ? "-" : "", abs(o->v[v][a]) / 1000,
                                 abs(o->v[v][a]) % 1000, rnd(1, 4));
                else
                    *p++ = ' ', p = put_dec(p, o->v[v][a], 3);
            *p++ = '\n';
        }
        for (int k = 0; k < o->nf; k++) {
            p += sprintf(p, "  f");
            for (int j = 0; j < o->fn[k]; j++)
                p += sprintf(p, " %d", o->f[k][j] + 1);
            *p++ = '\n';
        }
    }
    p += sprintf(p, "end\n");
    *p = 0;
    return p;
}

static void check_plane(const struct scn_object *so, unsigned f, const struct gen_obj *o, int k)
{
    struct scn_plane pl;
    scn_plane(&FW, f, &pl);
    /* Newell in double, reversed for clockwise faces */
    double n[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    int m = o->fn[k];
    for (int i = 0; i < m; i++) {
        const int *a = o->v[o->f[k][i]], *b = o->v[o->f[k][(i + 1) % m]];
        n[0] -= (double)(a[1] - b[1]) * (a[2] + b[2]);
        n[1] -= (double)(a[2] - b[2]) * (a[0] + b[0]);
        n[2] -= (double)(a[0] - b[0]) * (a[1] + b[1]);
        for (int j = 0; j < 3; j++)
            c[j] += a[j] / (double)m;
    }
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    double d = (n[0] * c[0] + n[1] * c[1] + n[2] * c[2]) / l / 1000 * 65536;
    if (fabs(n[0] / l * (1 << 30) - pl.n.x) > 3 || fabs(n[1] / l * (1 << 30) - pl.n.y) > 3 ||
        fabs(n[2] / l * (1 << 30) - pl.n.z) > 3 || fabs(d - pl.d) > 1.5) {
        fprintf(stderr, "face %u: plane %d %d %d %d, want %.1f %.1f %.1f %.2f\n", f, pl.n.x, pl.n.y,
                pl.n.z, pl.d, n[0] / l * (1 << 30), n[1] / l * (1 << 30), n[2] / l * (1 << 30), d);
        fail();
    }
    (void)so;
}

static void test_scene_round_trip_generated(void **state)
{
    (void)state;
    srand(1982);
    static char text[1 << 18];
    static struct gen_scene g;
    for (int it = 0; it < 300; it++) {
        gen_scene(&g);
        gen_submm = it % 10 == 9;
        int any_poly = 0;
        for (int i = 0; i < g.no; i++)
            any_poly |= !g.o[i].box;
        gen_text(&g, text);
        gen_submm = 0;
        int rc = parse(text);
        const char *con = hwd_console();
        if (rc != -1 || (it % 10 == 9 && any_poly ? !strstr(con, ": note: object coordinates rounded") : con[0] != 0)) {
            fprintf(stderr, "scene:\n%s\nrc %d, console: %s\n", text, rc, con);
            fail();
        }
        assert_int_equal(core_check(&FW.core), 0);
        struct scn_scene *sc = scn_get(&FW);
        assert_int_equal(!!(sc->flags & SCN_F_CAMERA), g.camera);
        if (g.camera) {
            assert_int_equal(sc->eye.x, rdiv(g.eye[0], 65536, 10000));
            assert_int_equal(sc->eye.y, rdiv(g.eye[1], 65536, 10000));
            assert_int_equal(sc->eye.z, rdiv(g.eye[2], 65536, 10000));
            assert_int_equal(sc->look.x, rdiv(g.look[0], 65536, 10000));
            assert_int_equal(sc->look.z, rdiv(g.look[2], 65536, 10000));
            assert_int_equal(sc->fov, rdiv(g.fov10, 65536, 10));
        }
        assert_int_equal(sc->nlamps, g.nl);
        for (int l = 0; l < g.nl; l++) {
            struct scn_lamp *la = scn_lamp(&FW, (unsigned)l);
            assert_int_equal(la->q1.x, rdiv(g.q1[l][0], 65536, 10000));
            assert_int_equal(la->q1.y, rdiv(g.q1[l][1], 65536, 10000));
            assert_int_equal(la->q1.z, rdiv(g.q1[l][2], 65536, 10000));
            assert_int_equal(la->q2.x, rdiv(g.q2[l][0], 65536, 10000));
            assert_int_equal(la->q2.y, rdiv(g.q2[l][1], 65536, 10000));
            assert_int_equal(la->q2.z, rdiv(g.q2[l][2], 65536, 10000));
            assert_int_equal(la->intensity, rdiv(g.inten, 65536, 10));
            for (int c = 0; c < 3; c++)
                assert_int_equal(la->rgb[c], rdiv(g.lrgb[l][c], 4096, 1000));
        }
        assert_int_equal(sc->nobjects, g.no);
        unsigned face = 0;
        for (int i = 0; i < g.no; i++) {
            const struct gen_obj *o = &g.o[i];
            struct scn_object *so = scn_object(&FW, (unsigned)i);
            assert_int_equal(!!(so->flags & SCN_OBJ_BOX), o->box);
            assert_int_equal(so->nverts, o->nv);
            assert_int_equal(so->first_face, face);
            for (int c = 0; c < 3; c++)
                assert_int_equal(so->rgb[c], rdiv(o->rgb[c], 4096, 1000));
            int lo[3] = {32767, 32767, 32767}, hi[3] = {-32767, -32767, -32767};
            for (int v = 0; v < o->nv; v++) {
                struct scn_vtx *sv = scn_vertex(&FW, so, (unsigned)v);
                assert_int_equal(sv->x, o->v[v][0]);
                assert_int_equal(sv->y, o->v[v][1]);
                assert_int_equal(sv->z, o->v[v][2]);
                for (int a = 0; a < 3; a++) {
                    lo[a] = o->v[v][a] < lo[a] ? o->v[v][a] : lo[a];
                    hi[a] = o->v[v][a] > hi[a] ? o->v[v][a] : hi[a];
                }
            }
            assert_int_equal(so->bmin.x, lo[0]);
            assert_int_equal(so->bmin.y, lo[1]);
            assert_int_equal(so->bmin.z, lo[2]);
            assert_int_equal(so->bmax.x, hi[0]);
            assert_int_equal(so->bmax.y, hi[1]);
            assert_int_equal(so->bmax.z, hi[2]);
            if (o->box) {
                assert_int_equal(so->nfaces, 6);
                for (int k = 0; k < 6; k++) {
                    struct gen_obj bo = *o;
                    bo.nf = 6;
                    /* the box's faces as stored, checked against Newell */
                    struct scn_face *fc = scn_face(&FW, face + (unsigned)k);
                    assert_int_equal(fc->object, i);
                    assert_int_equal(fc->nverts, 4);
                    bo.fn[k] = 4;
                    for (int j = 0; j < 4; j++)
                        bo.f[k][j] = scn_face_verts(fc)[j];
                    check_plane(so, face + (unsigned)k, &bo, k);
                }
                face += 6;
                continue;
            }
            assert_int_equal(so->nfaces, o->nf);
            for (int k = 0; k < o->nf; k++, face++) {
                struct scn_face *fc = scn_face(&FW, face);
                assert_int_equal(fc->object, i);
                assert_int_equal(fc->nverts, o->fn[k]);
                uint16_t *vn = scn_face_verts(fc);
                for (int j = 0; j < o->fn[k]; j++)
                    assert_int_equal(vn[j], o->f[k][j]);
                check_plane(so, face, o, k);
            }
        }
        assert_int_equal(sc->nfaces, face);
        assert_int_equal(hwd_measure(HW_MK_FACES), face);
    }
}

/* Generated scenes with one defect each must fail with code 2, one line. */
static void test_scene_generated_defects_rejected(void **state)
{
    (void)state;
    srand(4242);
    static char text[1 << 18];
    static struct gen_scene g;
    int done = 0;
    for (int it = 0; it < 200; it++) {
        gen_scene(&g);
        int i = rand() % g.no;
        struct gen_obj *o = &g.o[i];
        if (o->box)
            continue;
        int k = rand() % o->nf, defect = it % 3;
        if (defect == 0) { /* reverse one face */
            for (int a = 0, b = o->fn[k] - 1; a < b; a++, b--) {
                int t = o->f[k][a];
                o->f[k][a] = o->f[k][b];
                o->f[k][b] = t;
            }
        } else if (defect == 1) { /* drop a face */
            o->f[k][0] = o->f[o->nf - 1][0];
            memmove(o->f[k], o->f[o->nf - 1], sizeof o->f[k]);
            o->fn[k] = o->fn[o->nf - 1];
            o->nf--;
            if (o->nf < 4)
                continue;
        } else { /* a prism's base vertex pushed out: its side faces bend */
            if (o->nv < 6 || o->nv % 2 || o->nf != o->nv / 2 + 2)
                continue;
            double c[3] = {0, 0, 0};
            for (int v = 0; v < o->nv; v++)
                for (int a = 0; a < 3; a++)
                    c[a] += o->v[v][a] / (double)o->nv;
            for (int a = 0; a < 3; a++)
                o->v[0][a] += (int)lround(0.5 * (o->v[0][a] - c[a]));
        }
        gen_text(&g, text);
        int rc = parse(text);
        const char *c = hwd_console();
        if (rc != HW_HALT_SCENE || strncmp(c, "t.scn:", 6) != 0 || strchr(c, '\n')[1] != 0) {
            fprintf(stderr, "defect %d (object %d) not rejected cleanly: rc %d: %s\n%s\n", defect, i, rc, c, text);
            fail();
        }
        if (defect == 0 && !strstr(c, "counter-clockwise")) {
            fprintf(stderr, "reversed face, but: %s", c);
            fail();
        }
        done++;
    }
    assert_true(done > 50);
}

/* Random damage to generated scenes: never a crash, a hang or a partial
 * success -- either a good scene or exit 2 with one "t.scn:L:C: " line. */
static void test_scene_mutated_scenes_fail_cleanly(void **state)
{
    (void)state;
    srand(5040);
    static char text[1 << 18];
    static struct gen_scene g;
    static const char alphabet[] = "0123456789.-+eE #\n\tvfxyz_abc";
    int good = 0, bad = 0;
    for (int it = 0; it < 1500; it++) {
        gen_scene(&g);
        if (g.no > 4)
            g.no = 4;
        char *end = gen_text(&g, text);
        size_t len = (size_t)(end - text);
        int n = 1 + rand() % 3;
        for (int m = 0; m < n && len > 0; m++) {
            size_t at = (size_t)rand() % len;
            switch (rand() % 4) {
            case 0:
                text[at] = alphabet[rand() % (int)(sizeof alphabet - 1)];
                break;
            case 1:
                memmove(text + at, text + at + 1, len - at);
                len--;
                break;
            case 2:
                text[at] = (char)(rand() % 256);
                if (!text[at])
                    text[at] = 1;
                break;
            default:
                len = at;
                text[len] = 0;
                break;
            }
        }
        int rc = parse(text);
        const char *c = hwd_console();
        const char *nl = strchr(c, '\n');
        if (rc == -1) {
            good++;
            assert_int_equal(core_check(&FW.core), 0);
            assert_true(!c[0] || (strstr(c, ": note: ") && nl && !nl[1]));
        } else {
            bad++;
            if (rc != HW_HALT_SCENE || strncmp(c, "t.scn:", 6) != 0 || !nl || nl[1]) {
                fprintf(stderr, "rc %d, console: %s\n--- scene:\n%s\n", rc, c, text);
                fail();
            }
        }
    }
    printf("    mutated scenes: %d still good, %d rejected\n", good, bad);
    assert_true(bad > 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_defaults),
        cmocka_unit_test(test_scene_all_statements),
        cmocka_unit_test(test_scene_lamp_diameter),
        cmocka_unit_test(test_scene_box_expansion),
        cmocka_unit_test(test_scene_polyhedron_planes),
        cmocka_unit_test(test_scene_rounding_note_once),
        cmocka_unit_test(test_scene_lamp_fine_and_near_plane_warning),
        cmocka_unit_test(test_scene_shipped_scenes_parse),
        cmocka_unit_test(test_scene_core_usage_256_box_grid),
        cmocka_unit_test(test_scene_core_exhaustion_halts_3),
        cmocka_unit_test(test_scene_err_header),
        cmocka_unit_test(test_scene_err_end),
        cmocka_unit_test(test_scene_end_closing_a_polyhedron),
        cmocka_unit_test(test_scene_err_order),
        cmocka_unit_test(test_scene_err_names),
        cmocka_unit_test(test_scene_err_numbers),
        cmocka_unit_test(test_scene_err_box),
        cmocka_unit_test(test_scene_err_polyhedron_counts),
        cmocka_unit_test(test_scene_err_polyhedron_limits),
        cmocka_unit_test(test_scene_err_not_closed),
        cmocka_unit_test(test_scene_err_counter_clockwise),
        cmocka_unit_test(test_scene_err_planar_degenerate_convex_flat),
        cmocka_unit_test(test_scene_round_trip_generated),
        cmocka_unit_test(test_scene_generated_defects_rejected),
        cmocka_unit_test(test_scene_mutated_scenes_fail_cleanly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
