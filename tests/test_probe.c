/* test-objs: fw/probe fw/shadow fw/volume fw/loops fw/hsr fw/tube fw/display fw/sections fw/penumbra fw/classify fw/view fw/scene fw/lex fw/illum fw/core fw/io fw/fixed tests/hw_double emu/dev_display */
/*
 * test_probe.c -- the lux meter (probe.c): probe text in, one E a line out
 * (7 significant digits), against the closed form of PAPER.md 3.5.1 over
 * the visible parts computed exactly in double; comments, blank lines,
 * normals that are not unit, and errors with FILE:LINE:COL.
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
#include "probe.h"
#include "scene.h"
#include "shadow.h"
#include "view.h"

static struct fw F;

/* The firmware up to its probes, as fw_main runs it: read, view, classes,
 * shadows. */
static void t_prepare(void)
{
    memset(&F, 0, sizeof F);
    core_init(&F.core, hw_core(), hw_core_words(), hw_data_base());
    F.switches = hw_in(HW_PNL_SWITCHES);
    F.scene = scn_read(&F);
    vw_setup(&F);
    cls_prepare(&F);
    shd_prepare(&F);
}

static void t_run(void *arg)
{
    (void)arg;
    t_prepare();
    prb_run(&F);
}

static int t_probe(const char *scene, const char *probes)
{
    hwd_reset(49152, 4096);
    hwd_set_switches(HW_SW_PROBE);
    hwd_set_tape_text(0, "room.scn", scene);
    hwd_set_tape_text(1, "points.txt", probes);
    return hwd_run(t_run, NULL);
}

/* the closed form (PAPER.md 3.5.1) of the lamp part x1..x2 along the axis
 * from the foot F of P; h = N.(F - P), g = N.L, rho = |P - F| */
static double d_closed(double I, double rho, double h, double g, double x1, double x2)
{
    double a = 0, xs[2] = {x1, x2};
    for (int k = 0; k < 2; k++) {
        double x = xs[k];
        double v = (h / (2 * rho * rho)) * (rho * x / (x * x + rho * rho) + atan(x / rho)) -
                   g * rho / (2 * (x * x + rho * rho));
        a += k ? v : -v;
    }
    return I * a;
}

/* a length as the firmware holds it (Q16.16) */
static double q(double v)
{
    return llround(v * 65536) / 65536.0;
}

/* a lamp coordinate as the firmware holds it for the lux meter (2^-16 mm) */
static double qf(double v)
{
    return llround(v * 65536000) / 65536000.0;
}

static const char *t_room =
    "senko 1\n"
    "camera eye 3 -4 2 look 0 0 0.5\n"
    "lamp tube from -0.6 0 2 to 0.6 0 2 intensity 250\n"
    "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\n"
    "box block min 0.8 -0.2 0.4 max 1.2 0.2 0.8 color 0.5 0.5 0.5\n"
    "end\n";

static void test_probe_unshadowed_point_matches_closed_form(void **state)
{
    (void)state;
    assert_int_equal(t_probe(t_room, "0 0 0 0 0 1\n# a comment\n\n  0.3 -0.5 0  0 0 7\n"), -1);
    const char *out = hwd_printer();
    double e1, e2;
    assert_int_equal(sscanf(out, "%lf\n%lf\n", &e1, &e2), 2);
    /* directly under the middle: h = rho = 2, g = 0 */
    double x1 = d_closed(250, 2, 2, 0, qf(-0.6), qf(0.6));
    assert_true(fabs(e1 - x1) / x1 < 2e-6);
    /* (0.3, -0.5, 0), normal up (given as 0 0 7): F = (0.3, 0, 2) */
    double rho = sqrt(q(0.5) * q(0.5) + 4), h = 2;
    double x2 = d_closed(250, rho, h, 0, qf(-0.6) - q(0.3), qf(0.6) - q(0.3));
    assert_true(fabs(e2 - x2) / x2 < 2e-6);
    /* exactly 7 significant digits, one value a line */
    char buf[64];
    snprintf(buf, sizeof buf, "%.7g", e1);
    assert_non_null(strstr(out, buf));
    int lines = 0;
    for (const char *c = out; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, 2);
}

static void test_probe_shadow_and_penumbra(void **state)
{
    (void)state;
    /* on the block's top (normal up): unshadowed by the block itself; on
     * the floor beyond it at (2, 0, 0): the segment to the lamp point
     * (qx, 0, 2) crosses the block's top z = 0.8 at x = 2 + 0.4 (qx - 2),
     * inside the block (x <= 1.2) exactly for qx <= 0: penumbra, the lamp
     * visible for qx in [0, 0.6]; just under the block: umbra */
    assert_int_equal(t_probe(t_room, "1 0 0.8 0 0 1\n2 0 0 0 0 1\n1.0 0 0.39 0 0 1\n"), -1);
    double top, pen, umb;
    assert_int_equal(sscanf(hwd_printer(), "%lf\n%lf\n%lf\n", &top, &pen, &umb), 3);
    double rho = q(2) - q(0.8), x = d_closed(250, rho, rho, 0, qf(-0.6) - 1, qf(0.6) - 1);
    assert_true(fabs(top - x) / x < 2e-6);
    double vis = d_closed(250, 2, 2, 0, 0 - 2, qf(0.6) - 2);
    assert_true(fabs(pen - vis) / vis < 1e-5);
    double whole = d_closed(250, 2, 2, 0, qf(-0.6) - 2, qf(0.6) - 2);
    assert_true(pen < 0.9 * whole);
    assert_true(umb == 0);
    assert_non_null(strstr(hwd_printer(), "\n0\n"));
}

static void test_probe_two_lamps_add(void **state)
{
    (void)state;
    static const char *two =
        "senko 1\ncamera eye 3 -4 2 look 0 0 0.5\n"
        "lamp a from -0.6 0 2 to 0.6 0 2 intensity 250\n"
        "lamp b from 0 -0.6 2 to 0 0.6 2 intensity 250 color 0.2 0.4 1\n"
        "box floor min -3 -3 -0.05 max 3 3 0 color 0.7 0.7 0.7\nend\n";
    assert_int_equal(t_probe(two, "0 0 0 0 0 1\n"), -1);
    double e;
    assert_int_equal(sscanf(hwd_printer(), "%lf", &e), 1);
    double x = 2 * d_closed(250, 2, 2, 0, qf(-0.6), qf(0.6)); /* colours do not count */
    assert_true(fabs(e - x) / x < 2e-6);
}

static void test_probe_errors_name_file_line_column(void **state)
{
    (void)state;
    assert_int_equal(t_probe(t_room, "0 0 0 0 0 1\n1 2 3 4 5\n"), HW_HALT_SCENE);
    assert_non_null(strstr(hwd_console(), "points.txt:2:"));
    assert_int_equal(t_probe(t_room, "0 0 0 0 0 0\n"), HW_HALT_SCENE);
    assert_non_null(strstr(hwd_console(), "points.txt:1:7: the normal is zero"));
    assert_int_equal(t_probe(t_room, "0 0 0 0 0 1 9\n"), HW_HALT_SCENE);
    assert_non_null(strstr(hwd_console(), "points.txt:1:13:"));
    assert_int_equal(t_probe(t_room, "0 x 0 0 0 1\n"), HW_HALT_SCENE);
    assert_non_null(strstr(hwd_console(), "points.txt:1:3:"));
    assert_int_equal(t_probe(t_room, "40 0 0 0 0 1\n"), HW_HALT_SCENE);
    assert_non_null(strstr(hwd_console(), "out of range"));
}

static void test_probe_empty_list_prints_nothing(void **state)
{
    (void)state;
    assert_int_equal(t_probe(t_room, "# nothing\n\n"), -1);
    assert_string_equal(hwd_printer(), "");
}

/* ---- the work-plane grid ---------------------------------------------- */

static void g_run(void *arg)
{
    (void)arg;
    t_prepare();
    prb_grid(&F);
}

/* x0 y0 x1 y1 z step in millimetres */
static int t_grid(const char *scene, int x0, int y0, int x1, int y1, int z, int step)
{
    hwd_reset(49152, 4096);
    hwd_set_switches(HW_SW_GRID);
    hwd_set_tape_text(0, "room.scn", scene);
    int g[6] = {x0, y0, x1, y1, z, step};
    for (int k = 0; k < 6; k++)
        hwd_set_dial(HW_DIAL_GRID_X0 + (unsigned)k, (uint16_t)g[k]);
    return hwd_run(g_run, NULL);
}

static double g_lux(uint16_t lo)
{
    uint64_t v = (uint64_t)hwd_measure((uint16_t)(lo + 1)) << 32 | hwd_measure(lo);
    return (double)(int64_t)v / 16777216.0;
}

/* The CSV: header, then y outer and x inner, coordinates with 3 decimals
 * (negative ones too), E exactly as the lux meter prints it at the same
 * point (normal up); the summary on the console and the panel. */
static void test_probe_grid_csv_matches_probe_and_summary(void **state)
{
    (void)state;
    /* x -1.2 .. 1.2 by 0.6 (the last point short of x1 = 1.25), y -0.6 ..
     * 0.6, on the floor: some points in the block's shadow */
    assert_int_equal(t_grid(t_room, -1200, -600, 1250, 600, 0, 600), -1);
    char *csv = strdup(hwd_printer());
    char con[256];
    snprintf(con, sizeof con, "%s", hwd_console());
    assert_true(strncmp(csv, "x,y,z,lux\n", 10) == 0);
    char probes[2048] = "", *w = probes, text[64][32];
    double sum = 0, lo = 1e99, hi = -1;
    int n = 0;
    for (char *line = strchr(csv, '\n') + 1; *line && n < 64; line = strchr(line, '\n') + 1) {
        double x, y, z, e;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lf", &x, &y, &z, &e), 4);
        assert_int_equal(sscanf(line, "%*[^,],%*[^,],%*[^,],%31s", text[n]), 1);
        assert_true(fabs(x - (-1.2 + 0.6 * (n % 5))) < 1e-9);
        assert_true(fabs(y - (-0.6 + 0.6 * (n / 5))) < 1e-9);
        assert_true(z == 0);
        w += sprintf(w, "%.3f %.3f %.3f 0 0 1\n", x, y, z);
        n++;
        sum += e;
        lo = e < lo ? e : lo;
        hi = e > hi ? e : hi;
    }
    assert_int_equal(n, 15);
    assert_non_null(strstr(csv, "\n-1.200,-0.600,0.000,"));
    assert_non_null(strstr(csv, "\n1.200,0.600,0.000,"));
    assert_true(lo < 0.9 * hi); /* the shadow is on it */
    /* the summary */
    assert_int_equal(hwd_measure(HW_MK_GRID_POINTS), 15);
    double em = g_lux(HW_MK_GRID_EM_LO);
    assert_true(fabs(em - sum / 15) < 1e-5 * em);
    assert_true(fabs(g_lux(HW_MK_GRID_EMIN_LO) - lo) <= 1e-6 * lo);
    assert_true(fabs(g_lux(HW_MK_GRID_EMAX_LO) - hi) <= 1e-6 * hi);
    assert_non_null(strstr(con, "grid: 15 points (5 x 3), Em "));
    const char *u = strstr(con, ", U0 ");
    assert_non_null(u);
    assert_true(fabs(atof(u + 5) - g_lux(HW_MK_GRID_EMIN_LO) / em) < 1e-6);
    assert_true(strchr(con, '\n') == con + strlen(con) - 1); /* one line */
    /* the lux meter at the same points: the same text */
    assert_int_equal(t_probe(t_room, probes), -1);
    const char *pr = hwd_printer();
    for (int k = 0; k < n; k++) {
        char v[32];
        assert_int_equal(sscanf(pr, "%31s", v), 1);
        assert_string_equal(v, text[k]);
        pr = strchr(pr, '\n') + 1;
    }
    assert_string_equal(pr, "");
    free(csv);
}

static void test_probe_grid_single_point_and_zero(void **state)
{
    (void)state;
    /* x0 = x1, y0 = y1: one point; under the block: E = 0, U0 = 0 */
    assert_int_equal(t_grid(t_room, 1000, 0, 1000, 0, 390, 5), -1);
    assert_string_equal(hwd_printer(), "x,y,z,lux\n1.000,0.000,0.390,0\n");
    assert_int_equal(hwd_measure(HW_MK_GRID_POINTS), 1);
    assert_non_null(strstr(hwd_console(), "Em 0 lx, Emin 0 lx, Emax 0 lx, U0 0\n"));
}

static void test_probe_grid_bad_dials_halt_usage(void **state)
{
    (void)state;
    assert_int_equal(t_grid(t_room, 0, 0, 1000, 1000, 750, 0), HW_HALT_USAGE);
    assert_non_null(strstr(hwd_console(), "grid: the dials make no grid"));
    assert_string_equal(hwd_printer(), "");
    assert_int_equal(t_grid(t_room, 0, 0, 1000, 1000, 750, -5), HW_HALT_USAGE);
    assert_int_equal(t_grid(t_room, 1000, 0, 0, 1000, 750, 100), HW_HALT_USAGE);
    assert_int_equal(t_grid(t_room, 0, 1000, 1000, 0, 750, 100), HW_HALT_USAGE);
    /* 334 x 334 = 111556 points (316 x 316 = 99856 with a 19 mm step fit) */
    assert_int_equal(t_grid(t_room, -3000, -3000, 3000, 3000, 0, 18), HW_HALT_USAGE);
    assert_non_null(strstr(hwd_console(), "at most 100000 points"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_probe_unshadowed_point_matches_closed_form),
        cmocka_unit_test(test_probe_shadow_and_penumbra),
        cmocka_unit_test(test_probe_two_lamps_add),
        cmocka_unit_test(test_probe_errors_name_file_line_column),
        cmocka_unit_test(test_probe_empty_list_prints_nothing),
        cmocka_unit_test(test_probe_grid_csv_matches_probe_and_summary),
        cmocka_unit_test(test_probe_grid_single_point_and_zero),
        cmocka_unit_test(test_probe_grid_bad_dials_halt_usage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
