/* test-objs: fw/falsecolor fw/view fw/core fw/io fw/fixed tests/hw_double emu/dev_display tests/render_fix fw/scene fw/lex host/ref_fc host/ref_scene host/ref_geom host/ref_render host/ref_img link/img */
/*
 * test_falsecolor.c -- the false-colour view's parts (firmware/falsecolor.c):
 * the ramp (its ends, luminance rising with E at every step), the legend's
 * labels, the isolux rule of fc_pixel (a band change against the left or
 * upper neighbour on the same face, not across faces or pixels of no
 * face), the legend drawn inside its box only, and the dials (scale 0 is
 * the exposure; more than 20 lines halts with a usage error).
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

#include "falsecolor.h"
#include "fw.h"
#include "hw.h"
#include "hw_double.h"
#include "ref.h"
#include "render_fix.h"

static struct fw FW;
static struct rf_scene S;
static core_ix ST;

static double lin(int v)
{
    double c = v / 255.0;
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static double lum(const uint8_t *c)
{
    return 0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2]);
}

static void test_falsecolor_ramp_rises_from_navy_to_yellow(void **state)
{
    (void)state;
    uint8_t c[3], p[3];
    fc_ramp(0, c);
    assert_true(c[0] == 28 && c[1] == 32 && c[2] == 105);
    fc_ramp(-5, p);
    assert_memory_equal(c, p, 3);
    fc_ramp((int64_t)1 << 20, c);
    assert_true(c[0] == 242 && c[1] == 231 && c[2] == 2);
    fc_ramp((int64_t)3 << 20, p);
    assert_memory_equal(c, p, 3);
    /* E in [k S / 64, (k + 1) S / 64) is colour k; luminance never falls
     * and rises at each of the 63 steps */
    double last = -1, first = 0;
    int steps = 0;
    for (int64_t t = 0; t <= ((int64_t)1 << 20); t += 16) {
        fc_ramp(t, c);
        double y = lum(c);
        assert_true(y >= last);
        if (t == 0)
            first = y;
        steps += y > last;
        last = y;
    }
    assert_true(last > 30 * first); /* from dark to bright */
    assert_int_equal(steps, FC_RAMP_N);
    fc_ramp(((int64_t)1 << 20) / 64 - 1, c);
    fc_ramp(((int64_t)1 << 20) / 64, p);
    assert_memory_not_equal(c, p, 3);
}

/* The reference (host/ref_fc.c) keeps its own copy of the ramp, since it
 * links no firmware: the two must be the same colour for colour. */
static void test_falsecolor_ramp_is_the_reference_ramp(void **state)
{
    (void)state;
    for (int k = 0; k < FC_RAMP_N; k++) {
        uint8_t c[3];
        unsigned char r[3];
        fc_ramp((((int64_t)k << 20) + ((int64_t)1 << 19)) / FC_RAMP_N, c);
        ref_ramp((k + 0.5) / FC_RAMP_N, r);
        assert_memory_equal(c, r, 3);
    }
}

static void test_falsecolor_labels(void **state)
{
    (void)state;
    char b[24];
    assert_int_equal(fc_label(0, 0, b), 1);
    assert_string_equal(b, "0");
    fc_label(125 << 16, 0, b);
    assert_string_equal(b, "125");
    fc_label((int32_t)(62.5 * 65536), 1, b);
    assert_string_equal(b, "62.5");
    fc_label(125 << 16, 1, b);
    assert_string_equal(b, "125");
    fc_label(8192, 3, b); /* 0.125 */
    assert_string_equal(b, "0.125");
    fc_label(3277, 2, b); /* 0.05 */
    assert_string_equal(b, "0.05");
    fc_label((int32_t)(131.25 * 65536), 1, b); /* rounds half up */
    assert_string_equal(b, "131.3");
    fc_label(32767 << 16, 0, b);
    assert_string_equal(b, "32767");
}

static void setup_fc(void *arg)
{
    (void)arg;
    rf_build(&FW, &S);
    ST = fc_setup(&FW);
}

static int start(uint16_t scale_lux, uint16_t lines)
{
    rf_defaults(&S);
    S.eye[1] = -10; /* a camera the reader takes (eye != look) */
    S.exposure = 400;
    hwd_reset(49152, 4096);
    hwd_set_dial(HW_DIAL_FC_SCALE_HI, scale_lux);
    hwd_set_dial(HW_DIAL_FC_SCALE_LO, 0);
    hwd_set_dial(HW_DIAL_FC_CONTOURS, lines);
    return hwd_run(setup_fc, NULL);
}

#define LUX(x) ((fx_lux)((x) * 16777216.0))

static int black(const uint16_t *o)
{
    return o[0] == 0 && o[1] == 0;
}

static void test_falsecolor_lines_follow_band_changes_on_a_face(void **state)
{
    (void)state;
    assert_int_equal(start(100, 4), -1); /* S = 100, lines at 25, 50, 75, 100 */
    uint16_t o[2], prev[2];
    /* row 0: face 7 with E rising 0, 10, ... 190: black where the band
     * floor(E / 25) (at most 4) changes from the left neighbour */
    for (int i = 0; i < 20; i++) {
        fc_pixel(&FW, ST, 0, i, 7, LUX(10 * i), o);
        int want = i > 0 && ((i * 10) / 25 > 4 ? 4 : (i * 10) / 25) != (((i - 1) * 10) / 25 > 4 ? 4 : ((i - 1) * 10) / 25);
        assert_int_equal(black(o), want);
    }
    /* the ramp elsewhere: E = 10 gives ramp(0.1); E >= S the top */
    fc_pixel(&FW, ST, 0, 30, 7, LUX(10), o);
    uint8_t c[3];
    fc_ramp((int64_t)1 << 20, c);
    fc_pixel(&FW, ST, 0, 31, 7, LUX(150), o);
    assert_true(black(o)); /* 10 -> 150 crosses lines */
    fc_pixel(&FW, ST, 0, 32, 7, LUX(180), o);
    assert_true(o[0] == (c[0] << 8 | c[1]) && o[1] == c[2]);
    /* another face: no line at the edge, though E jumps */
    fc_pixel(&FW, ST, 0, 33, 8, LUX(5), o);
    assert_false(black(o));
    /* no face between: the next pixel starts afresh */
    fc_pixel(&FW, ST, 0, 34, FC_FACE_NONE, 0, o);
    fc_pixel(&FW, ST, 0, 35, 8, LUX(60), o);
    assert_false(black(o));
    /* row 1 under row 0: the upper neighbour counts */
    fc_pixel(&FW, ST, 1, 0, 7, LUX(30), o); /* above: 0 (band 0), here band 1 */
    assert_true(black(o));
    fc_pixel(&FW, ST, 1, 1, 7, LUX(30), o); /* left band 1; above: 10 (band 0) */
    assert_true(black(o));
    fc_pixel(&FW, ST, 1, 3, 7, LUX(30), o); /* above 30: same band; left (2) unset */
    memcpy(prev, o, sizeof o);
    assert_false(black(prev));
    fc_pixel(&FW, ST, 1, 33, 7, LUX(5), o); /* above is face 8: not the same face */
    assert_false(black(o));
}

static void test_falsecolor_no_lines_with_zero(void **state)
{
    (void)state;
    assert_int_equal(start(100, 0), -1);
    uint16_t o[2];
    for (int i = 0; i < 40; i++) {
        fc_pixel(&FW, ST, 0, i, 3, LUX(10 * i), o);
        assert_false(black(o));
    }
}

static void test_falsecolor_legend_stays_in_its_box(void **state)
{
    (void)state;
    assert_int_equal(start(300, 6), -1);
    static uint16_t line[1024];
    int ink_rows = 0, bar_black = 0;
    for (int j = 0; j < 512; j++) {
        for (int k = 0; k < 1024; k++)
            line[k] = 0x1234;
        fc_legend_row(&FW, ST, j, line);
        int touched = 0, ink = 0;
        for (int i = 0; i < 512; i++) {
            int t = line[2 * i] != 0x1234 || line[2 * i + 1] != 0x1234;
            if (t && (i >= FC_LEGEND_W || j >= FC_LEGEND_H))
                fail_msg("legend pixel (%d, %d) outside its box", i, j);
            touched += t;
            ink += line[2 * i] == 0xF0F0;
            if (i >= 6 && i < 18 && line[2 * i] == 0 && line[2 * i + 1] == 0)
                bar_black++;
        }
        if (j < FC_LEGEND_H)
            assert_int_equal(touched, FC_LEGEND_W); /* the whole box row */
        ink_rows += ink > 0;
    }
    /* "lux" and 7 labels of 7 rows, ticks: text on many rows; 5 lines on the
     * bar (k = 1..5; k = 6 is its top) */
    assert_true(ink_rows >= 7 * 7);
    assert_int_equal(bar_black, 5 * 12);
}

static void test_falsecolor_dials(void **state)
{
    (void)state;
    /* scale 0: the scene's exposure (400): E = 400 is the top colour */
    assert_int_equal(start(0, 0), -1);
    uint16_t o[2];
    uint8_t c[3];
    fc_ramp((int64_t)1 << 20, c);
    fc_pixel(&FW, ST, 0, 0, 1, LUX(400), o);
    assert_true(o[0] == (c[0] << 8 | c[1]) && o[1] == c[2]);
    fc_pixel(&FW, ST, 0, 1, 1, LUX(393), o); /* 393 / 400 of the way: colour 62 */
    assert_false(o[0] == (c[0] << 8 | c[1]) && o[1] == c[2]);
    /* 21 lines: a usage halt with a message */
    assert_int_equal(start(100, 21), HW_HALT_USAGE);
    assert_non_null(strstr(hwd_console(), "at most 20 isolux lines"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_falsecolor_ramp_rises_from_navy_to_yellow),
        cmocka_unit_test(test_falsecolor_ramp_is_the_reference_ramp),
        cmocka_unit_test(test_falsecolor_labels),
        cmocka_unit_test(test_falsecolor_lines_follow_band_changes_on_a_face),
        cmocka_unit_test(test_falsecolor_no_lines_with_zero),
        cmocka_unit_test(test_falsecolor_legend_stays_in_its_box),
        cmocka_unit_test(test_falsecolor_dials),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
