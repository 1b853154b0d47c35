/* test-objs: fw/tube fw/hsr fw/scene fw/lex fw/view fw/display fw/fixed fw/core fw/io tests/hw_double emu/dev_display host/ref_scene host/ref_geom host/ref_render */
/*
 * test_tube.c -- the lamps drawn as luminous cylinders (firmware/tube.c,
 * pass 1): on scenes read by the firmware's reader, every pixel's "tube or
 * not" in frame memory against senko-ref's definition (ref_ray_view: the
 * ray's entry into the cylinder, nearer than the nearest face), computed in
 * double, with the lamps and camera held to 2^-16 m as the machine holds
 * them.  A pixel may differ only where the reference itself changes its
 * answer within 1e-3 pixel of the pixel centre (a silhouette through it).
 * Cases: tubes under a ceiling seen from below, end-on with a wide tube
 * (the flat ends), a tube half sunk into a box, tubes crossing the eye's
 * plane beside and behind the camera (the whole-row path), diameter 0, and
 * random scenes.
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
#include "hsr.h"
#include "hw.h"
#include "hw_double.h"
#include "ref.h"
#include "scene.h"
#include "tube.h"
#include "view.h"

static struct fw FW;

static void run_pass1(void *arg)
{
    (void)arg;
    memset(&FW, 0, sizeof FW);
    core_init(&FW.core, hw_core(), hw_core_words(), hw_data_base());
    FW.scene = scn_read(&FW);
    vw_setup(&FW);
    hsr_pass1(&FW);
}

static int is_tube(const struct ref_scene *s, const struct ref_camera *c, double x, double y)
{
    double t;
    int obj, face;
    ref_vec d = ref_camera_dir(c, x, y);
    return ref_ray_view(s, c->eye, d, &t, &obj, &face) && face <= REF_FACE_LAMP;
}

static ref_vec q16v(ref_vec p)
{
    return ref_v(round(p.x * 65536) / 65536, round(p.y * 65536) / 65536, round(p.z * 65536) / 65536);
}

/* Pass 1 on the scene text; returns the count of pixels that disagree
 * with the reference away from a silhouette; *tubes the firmware's tube
 * pixels. */
static int check(const char *name, const char *text, int *tubes)
{
    hwd_reset(49152, 4096);
    hwd_set_tape_text(0, "t.scn", text);
    int rc = hwd_run(run_pass1, NULL);
    if (rc != -1) {
        fprintf(stderr, "%s: halted %d: %s\n", name, rc, hwd_console());
        return 1 << 30;
    }
    struct ref_scene s;
    char err[512];
    if (ref_scene_parse("t.scn", text, strlen(text), &s, err, sizeof err) != 0) {
        fprintf(stderr, "%s: %s\n", name, err);
        return 1 << 30;
    }
    /* the reference with the lamps and the camera as the machine holds
     * them (2^-16 m): so what is compared is the drawing's arithmetic */
    for (int l = 0; l < s.nlamps; l++) {
        s.lamps[l].q1 = q16v(s.lamps[l].q1);
        s.lamps[l].q2 = q16v(s.lamps[l].q2);
    }
    s.eye = q16v(s.eye);
    s.look = q16v(s.look);
    struct ref_camera cam;
    ref_camera_init(&s, &cam);
    const uint8_t *fb = hwd_frame();
    int bad = 0, near = 0;
    *tubes = 0;
    for (int j = 0; j < 512; j++)
        for (int i = 0; i < 512; i++) {
            int got = (fb[(j * 512 + i) * 3] << 8 | fb[(j * 512 + i) * 3 + 1]) == TUBE_PIXEL;
            *tubes += got;
            double x = i + 0.5, y = j + 0.5, e = 1e-3;
            int want = is_tube(&s, &cam, x, y);
            if (got == want)
                continue;
            if (is_tube(&s, &cam, x + e, y) != want || is_tube(&s, &cam, x - e, y) != want ||
                is_tube(&s, &cam, x, y + e) != want || is_tube(&s, &cam, x, y - e) != want) {
                near++;
                continue;
            }
            if (bad++ < 5)
                fprintf(stderr, "%s: pixel (%d, %d): firmware %s, reference %s\n", name, i, j,
                        got ? "tube" : "no tube", want ? "tube" : "no tube");
        }
    fprintf(stderr, "    %-22s %6d tube pixels, %d on a silhouette, %d bad\n", name, *tubes, near, bad);
    if (bad)
        fprintf(stderr, "%s", text);
    ref_scene_free(&s);
    return bad;
}

#define ROOM "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\n" \
             "box ceiling min -3 -3 2.8 max 3 3 2.9 color 0.8 0.8 0.8\n"

static void test_tube_room_from_below(void **state)
{
    (void)state;
    int n;
    assert_int_equal(check("room", "senko 1\ncamera eye 2.5 -2.5 1.6 look 0 0 2 fov 60\n"
                                    "lamp a from -0.6 0 2.6 to 0.6 0 2.6 intensity 253\n"
                                    "lamp b from 0 -1.5 2.6 to 0 -0.3 2.6 intensity 253 diameter 0.038\n"
                                    "lamp c from 1 1 2.6 to 2 2 2.6 intensity 253 diameter 0\n" ROOM "end\n",
                           &n),
                     0);
    assert_true(n > 500);
}

static void test_tube_end_on_and_wide(void **state)
{
    (void)state;
    int n;
    /* looking nearly along the axis of a 0.3 m tube: its flat end */
    assert_int_equal(check("end-on", "senko 1\ncamera eye 0.05 -3 1.52 look 0 0 1.5 fov 40\n"
                                      "lamp a from 0 -1 1.5 to 0 1 1.5 intensity 50 diameter 0.3\n" ROOM
                                      "end\n",
                           &n),
                     0);
    assert_true(n > 5000);
    /* exactly along the axis (the parallel case) */
    assert_int_equal(check("along the axis", "senko 1\ncamera eye 0 -3 1.5 look 0 0 1.5 fov 40\n"
                                             "lamp a from 0 -1 1.5 to 0 1 1.5 intensity 50 diameter 0.3\n" ROOM
                                             "end\n",
                           &n),
                     0);
    assert_true(n > 5000);
    /* across it at right angles, wide */
    assert_int_equal(check("broadside", "senko 1\ncamera eye 0 -2 1.5 look 0 0 1.5 fov 40\n"
                                        "lamp a from -0.6 0 1.5 to 0.6 0 1.5 intensity 50 diameter 0.2\n" ROOM
                                        "end\n",
                           &n),
                     0);
    assert_true(n > 5000);
}

static void test_tube_hidden_and_sunk(void **state)
{
    (void)state;
    int n;
    /* half sunk into the ceiling, one end behind a column */
    assert_int_equal(check("sunk", "senko 1\ncamera eye 2.5 -2.5 1.4 look 0 0 2.4 fov 50\n"
                                    "lamp a from -1 0 2.8 to 1 0 2.8 intensity 253 diameter 0.1\n"
                                    "box column min 0.3 -0.6 0 max 0.6 -0.3 2.8 color 0.5 0.5 0.5\n" ROOM
                                    "end\n",
                           &n),
                     0);
    assert_true(n > 200);
}

static void test_tube_near_and_behind_the_eye(void **state)
{
    (void)state;
    int n;
    /* a tube through the eye's plane, beside the camera at its height:
     * every scan plane holds part of it near the eye (whole rows) */
    assert_int_equal(check("beside", "senko 1\ncamera eye 0 0 1.5 look 0 5 1.5 fov 60\n"
                                      "lamp a from 0.5 -1 1.5 to 0.5 2 1.5 intensity 50 diameter 0.05\n" ROOM
                                      "end\n",
                           &n),
                     0);
    assert_true(n > 1000);
    /* overhead, from behind the camera to in front of it */
    assert_int_equal(check("overhead", "senko 1\ncamera eye 0 0 1.5 look 0 5 2 fov 60\n"
                                        "lamp a from 0 -2 2.6 to 0 2 2.6 intensity 50\n" ROOM "end\n",
                           &n),
                     0);
    assert_true(n > 100);
    /* wholly behind the camera: nothing */
    assert_int_equal(check("behind", "senko 1\ncamera eye 0 0 1.5 look 0 5 1.5 fov 60\n"
                                      "lamp a from -1 -1 1.5 to 1 -1 1.5 intensity 50\n" ROOM "end\n",
                           &n),
                     0);
    assert_int_equal(n, 0);
}

static uint64_t rng = 0x243f6a8885a308d3ull;
static double urand(double lo, double hi)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return lo + (hi - lo) * ((double)(rng >> 11) / 9007199254740992.0);
}

static void test_tube_random_scenes(void **state)
{
    (void)state;
    int total = 0;
    for (int k = 0; k < 12; k++) {
        char text[2048], *w = text, name[32];
        w += sprintf(w, "senko 1\ncamera eye %.3f %.3f %.3f look %.3f %.3f %.3f fov %.0f\n", urand(-2.5, 2.5),
                     urand(-2.5, 2.5), urand(0.3, 2.5), urand(-1, 1), urand(-1, 1), urand(0.5, 2.5), urand(20, 100));
        for (int l = 0; l < 4; l++)
            w += sprintf(w, "lamp l%d from %.3f %.3f %.3f to %.3f %.3f %.3f intensity 100 diameter %.3f\n", l,
                         urand(-2, 2), urand(-2, 2), urand(0.2, 2.7), urand(-2, 2), urand(-2, 2), urand(0.2, 2.7),
                         urand(0.005, 0.25));
        w += sprintf(w, "box block min -0.5 -0.5 0 max 0.5 0.5 %.3f color 0.5 0.5 0.5\n" ROOM "end\n",
                     urand(0.3, 2));
        snprintf(name, sizeof name, "random %d", k);
        int n;
        assert_int_equal(check(name, text, &n), 0);
        total += n;
    }
    assert_true(total > 10000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tube_room_from_below),
        cmocka_unit_test(test_tube_end_on_and_wide),
        cmocka_unit_test(test_tube_hidden_and_sunk),
        cmocka_unit_test(test_tube_near_and_behind_the_eye),
        cmocka_unit_test(test_tube_random_scenes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
