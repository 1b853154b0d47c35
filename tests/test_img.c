/* test-objs: link/img */
/*
 * test_img.c -- link/img.c: PNG and PPM written through the callback into
 * memory and to files, read back equal; strides; bad input refused.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "img.h"

struct membuf {
    uint8_t *p;
    size_t len, cap;
    int fail_after; /* calls before the sink fails, -1: never */
};

static int mem_sink(void *ctx, const void *data, size_t len)
{
    struct membuf *b = ctx;
    if (b->fail_after == 0)
        return -1;
    if (b->fail_after > 0)
        b->fail_after--;
    if (b->len + len > b->cap) {
        b->cap = (b->len + len) * 2;
        b->p = realloc(b->p, b->cap);
    }
    memcpy(b->p + b->len, data, len);
    b->len += len;
    return 0;
}

static uint8_t *pattern(int w, int h, size_t stride)
{
    uint8_t *p = calloc((size_t)h, stride);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *q = p + (size_t)y * stride + (size_t)x * 3;
            q[0] = (uint8_t)(x * 7 + y);
            q[1] = (uint8_t)(y * 13);
            q[2] = (uint8_t)(x ^ y);
        }
    return p;
}

static void same(const uint8_t *a, size_t stride, const uint8_t *b, int w, int h)
{
    for (int y = 0; y < h; y++)
        assert_memory_equal(a + (size_t)y * stride, b + (size_t)y * w * 3, (size_t)w * 3);
}

static void test_img_png_round_trip_in_memory(void **state)
{
    (void)state;
    struct membuf b = {NULL, 0, 0, -1};
    uint8_t *src = pattern(37, 11, 37 * 3), *out;
    int w, h;
    assert_int_equal(img_write_png_to(mem_sink, &b, 37, 11, src, 0), 0);
    assert_true(b.len > 8);
    assert_memory_equal(b.p, "\x89PNG\r\n\x1a\n", 8);
    assert_int_equal(img_read_mem(b.p, b.len, &w, &h, &out), 0);
    assert_int_equal(w, 37);
    assert_int_equal(h, 11);
    same(src, 37 * 3, out, 37, 11);
    free(out);
    free(b.p);
    free(src);
}

/* Stored blocks by default; SENKO_PNG_LEVEL 1-9 compresses (a flat picture
 * then shrinks a hundredfold), anything else keeps the default; the pixels
 * come back the same every way. */
static void test_img_png_level_from_the_environment(void **state)
{
    (void)state;
    const int w = 256, h = 64;
    uint8_t *src = calloc((size_t)w * h, 3), *out;
    for (int k = 0; k < w * h * 3; k++)
        src[k] = (uint8_t)(k / (w * 3 * 8));
    static const char *const lv[] = {NULL, "2", "9", "x", "10", ""};
    size_t len[6];
    for (int t = 0; t < 6; t++) {
        struct membuf b = {NULL, 0, 0, -1};
        int rw, rh;
        if (lv[t])
            setenv("SENKO_PNG_LEVEL", lv[t], 1);
        else
            unsetenv("SENKO_PNG_LEVEL");
        assert_int_equal(img_write_png_to(mem_sink, &b, w, h, src, 0), 0);
        assert_int_equal(img_read_mem(b.p, b.len, &rw, &rh, &out), 0);
        assert_int_equal(rw, w);
        assert_int_equal(rh, h);
        same(src, (size_t)w * 3, out, w, h);
        len[t] = b.len;
        free(out);
        free(b.p);
    }
    unsetenv("SENKO_PNG_LEVEL");
    assert_true(len[0] > (size_t)w * h * 3);      /* stored: the raw rows and more */
    assert_true(len[1] * 100 < len[0]);          /* level 2 */
    assert_true(len[2] <= len[1]);               /* level 9 */
    assert_int_equal(len[3], len[0]);            /* not a level: the default */
    assert_int_equal(len[4], len[0]);
    assert_int_equal(len[5], len[0]);
    free(src);
}

static void test_img_ppm_round_trip_with_stride(void **state)
{
    (void)state;
    struct membuf b = {NULL, 0, 0, -1};
    size_t stride = 512 * 3 + 5;
    uint8_t *src = pattern(512, 4, stride), *out;
    int w, h;
    assert_int_equal(img_write_ppm_to(mem_sink, &b, 512, 4, src, stride), 0);
    assert_int_equal(b.len, strlen("P6\n512 4\n255\n") + 512 * 4 * 3);
    assert_memory_equal(b.p, "P6\n512 4\n255\n", 13);
    assert_int_equal(img_read_mem(b.p, b.len, &w, &h, &out), 0);
    assert_int_equal(w, 512);
    same(src, stride, out, 512, 4);
    free(out);
    free(b.p);
    free(src);
}

static void test_img_files_round_trip_by_name(void **state)
{
    (void)state;
    const char *names[] = {"/tmp/test_img_rt.png", "/tmp/test_img_rt.PPM"};
    uint8_t *src = pattern(512, 512, 512 * 3), *out;
    int w, h;
    for (int i = 0; i < 2; i++) {
        assert_int_equal(img_write(names[i], 512, 512, src, 0), 0);
        assert_int_equal(img_read(names[i], &w, &h, &out), 0);
        assert_int_equal(w, 512);
        assert_int_equal(h, 512);
        same(src, 512 * 3, out, 512, 512);
        free(out);
        unlink(names[i]);
    }
    assert_int_equal(img_kind_of("a.png"), IMG_PNG);
    assert_int_equal(img_kind_of("a.Ppm"), IMG_PPM);
    assert_int_equal(img_kind_of("a.jpg"), IMG_NONE);
    assert_int_equal(img_kind_of(".png"), IMG_NONE);
    assert_int_equal(img_write("/tmp/x.jpg", 1, 1, src, 0), -1);
    assert_non_null(strstr(img_error(), ".png or .ppm"));
    free(src);
}

static void test_img_ppm_header_comments_read(void **state)
{
    (void)state;
    const char ppm[] = "P6\n# made by hand\n2 1\n# max\n255\n\x01\x02\x03\x04\x05\x06";
    uint8_t *out;
    int w, h;
    assert_int_equal(img_read_mem(ppm, sizeof ppm - 1, &w, &h, &out), 0);
    assert_int_equal(w, 2);
    assert_int_equal(h, 1);
    assert_memory_equal(out, "\x01\x02\x03\x04\x05\x06", 6);
    free(out);
}

static void test_img_bad_input_refused(void **state)
{
    (void)state;
    uint8_t *out = NULL;
    int w, h;
    assert_int_equal(img_read_mem("P6\n2 2\n255\n\x01", 12, &w, &h, &out), -1);
    assert_non_null(strstr(img_error(), "truncated"));
    assert_int_equal(img_read_mem("P6\n2 2\n65535\n", 13, &w, &h, &out), -1);
    assert_int_equal(img_read_mem("GIF89a", 6, &w, &h, &out), -1);
    assert_int_equal(img_read_mem("\x89PNG\r\n\x1a\n\0\0\0\0", 12, &w, &h, &out), -1);
    assert_int_equal(img_read("/nonexistent/x.png", &w, &h, &out), -1);
    assert_non_null(strstr(img_error(), "/nonexistent/x.png"));
    assert_null(out);
    uint8_t px[3] = {0};
    assert_int_equal(img_write_png_to(NULL, NULL, 0, 1, px, 0), -1);
    assert_int_equal(img_write_png("/nonexistent/dir/x.png", 1, 1, px, 0), -1);
}

static void test_img_sink_failure_reported(void **state)
{
    (void)state;
    uint8_t *src = pattern(64, 64, 64 * 3);
    struct membuf b = {NULL, 0, 0, 1};
    assert_int_equal(img_write_png_to(mem_sink, &b, 64, 64, src, 0), -1);
    b.fail_after = 2;
    assert_int_equal(img_write_ppm_to(mem_sink, &b, 64, 64, src, 0), -1);
    free(b.p);
    free(src);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_img_png_round_trip_in_memory),
        cmocka_unit_test(test_img_png_level_from_the_environment),
        cmocka_unit_test(test_img_ppm_round_trip_with_stride),
        cmocka_unit_test(test_img_files_round_trip_by_name),
        cmocka_unit_test(test_img_ppm_header_comments_read),
        cmocka_unit_test(test_img_bad_input_refused),
        cmocka_unit_test(test_img_sink_failure_reported),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
