/*
 * test_sink.c -- senko-host's sinks: picture files (names, atomic writes,
 * pixels read back), the progress line (arithmetic, terminal-only drawing),
 * and the window (SDL's dummy video driver: no display needed).
 */
/* test-objs: host/sink_png host/sink_progress host/sink_window link/img */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <png.h>

#include "sink.h"

static uint8_t *test_frame(unsigned seed)
{
    uint8_t *fb = malloc(SINK_H * SINK_STRIDE);
    assert_non_null(fb);
    for (size_t i = 0; i < (size_t)SINK_H * SINK_STRIDE; i++)
        fb[i] = (uint8_t)(i * 2654435761u >> 13 ^ seed);
    return fb;
}

static char tmpdir[64];

static int dir_setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/test_sink.XXXXXX");
    assert_non_null(mkdtemp(tmpdir));
    return 0;
}

static int dir_teardown(void **state)
{
    (void)state;
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    char p[512];
    while (d && (e = readdir(d)))
        if (e->d_name[0] != '.') {
            snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
            remove(p);
        }
    if (d)
        closedir(d);
    rmdir(tmpdir);
    return 0;
}

static int dir_count(void)
{
    int n = 0;
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    while (d && (e = readdir(d)))
        n += e->d_name[0] != '.';
    if (d)
        closedir(d);
    return n;
}

/* Read an 8-bit RGB PNG back; returns malloc'ed pixels or NULL. */
static uint8_t *read_png(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    uint8_t *px = malloc(SINK_H * SINK_STRIDE);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        fclose(f);
        free(px);
        return NULL;
    }
    png_init_io(png, f);
    png_read_info(png, info);
    assert_int_equal(png_get_image_width(png, info), SINK_W);
    assert_int_equal(png_get_image_height(png, info), SINK_H);
    assert_int_equal(png_get_color_type(png, info), PNG_COLOR_TYPE_RGB);
    assert_int_equal(png_get_bit_depth(png, info), 8);
    for (int y = 0; y < SINK_H; y++)
        png_read_row(png, px + (size_t)y * SINK_STRIDE, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
    return px;
}

/* ---- file names ------------------------------------------------------------ */

static void test_sink_png_name_patterns(void **state)
{
    (void)state;
    char out[64];
    assert_int_equal(sink_png_name("out/a.png", 7, out, sizeof out), 0);
    assert_string_equal(out, "out/a.png");
    assert_int_equal(sink_png_name("f%d.png", 12, out, sizeof out), 0);
    assert_string_equal(out, "f12.png");
    assert_int_equal(sink_png_name("f%04d.ppm", 3, out, sizeof out), 0);
    assert_string_equal(out, "f0003.ppm");
    assert_int_equal(sink_png_name("100%%-%d.png", 1, out, sizeof out), 0);
    assert_string_equal(out, "100%-1.png");
    assert_int_equal(sink_png_name("a-very-long-name-%d.png", 1, out, 10), -1);
}

static void test_sink_png_rejects_bad_patterns(void **state)
{
    (void)state;
    static const char *bad[] = { "a.jpg", "png", "f%d%d.png", "f%s.png", "f%.png", "f%x.png" };
    char err[256];
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = 0;
        assert_null(sink_png_new(bad[i], err, sizeof err));
        assert_true(strlen(err) > 10);
    }
    struct sink *s = sink_png_new("ok%%.PNG", err, sizeof err);
    assert_non_null(s);
    s->close(s);
}

/* ---- picture files ------------------------------------------------------------ */

static void test_sink_png_writes_only_verified_frames(void **state)
{
    (void)state;
    char pat[128], name[160], err[256];
    snprintf(pat, sizeof pat, "%s/f.png", tmpdir);
    struct sink *s = sink_png_new(pat, err, sizeof err);
    assert_non_null(s);
    assert_null(s->frame_begin);               /* files only care about frame ends */
    assert_null(s->line);
    assert_int_equal(dir_count(), 0);
    uint8_t *fb = test_frame(1);
    assert_int_equal(s->frame_end(s, 1, fb), 0);
    assert_int_equal(sink_png_written(s), 1);
    assert_int_equal(dir_count(), 1);          /* no temporary left beside it */
    snprintf(name, sizeof name, "%s/f.png", tmpdir);
    uint8_t *back = read_png(name);
    assert_non_null(back);
    assert_memory_equal(back, fb, SINK_H * SINK_STRIDE);
    free(back);
    /* a second frame replaces the file */
    uint8_t *fb2 = test_frame(2);
    assert_int_equal(s->frame_end(s, 2, fb2), 0);
    assert_int_equal(dir_count(), 1);
    back = read_png(name);
    assert_memory_equal(back, fb2, SINK_H * SINK_STRIDE);
    free(back);
    free(fb);
    free(fb2);
    s->close(s);
}

static void test_sink_png_numbered_frames_and_ppm(void **state)
{
    (void)state;
    char pat[128], name[160], err[256];
    snprintf(pat, sizeof pat, "%s/f%%03d.ppm", tmpdir);
    struct sink *s = sink_png_new(pat, err, sizeof err);
    assert_non_null(s);
    uint8_t *fb = test_frame(3);
    assert_int_equal(s->frame_end(s, 1, fb), 0);
    assert_int_equal(s->frame_end(s, 2, fb), 0);
    assert_int_equal(dir_count(), 2);
    snprintf(name, sizeof name, "%s/f002.ppm", tmpdir);
    FILE *f = fopen(name, "rb");
    assert_non_null(f);
    char hdr[16] = "";
    assert_non_null(fgets(hdr, sizeof hdr, f));
    assert_string_equal(hdr, "P6\n");
    int w = 0, h = 0, mx = 0;
    assert_int_equal(fscanf(f, "%d %d %d", &w, &h, &mx), 3);
    fgetc(f);
    assert_int_equal(w, SINK_W);
    assert_int_equal(h, SINK_H);
    assert_int_equal(mx, 255);
    uint8_t *back = malloc(SINK_H * SINK_STRIDE);
    assert_int_equal(fread(back, 1, SINK_H * SINK_STRIDE, f), SINK_H * SINK_STRIDE);
    assert_memory_equal(back, fb, SINK_H * SINK_STRIDE);
    fclose(f);
    free(back);
    free(fb);
    s->close(s);
}

static void test_sink_png_unwritable_directory_fails(void **state)
{
    (void)state;
    char err[256];
    struct sink *s = sink_png_new("/nonexistent-dir/x.png", err, sizeof err);
    assert_non_null(s);
    uint8_t *fb = test_frame(4);
    assert_int_equal(s->frame_end(s, 1, fb), -1);
    assert_int_equal(sink_png_written(s), 0);
    free(fb);
    s->close(s);
}

/* ---- progress ---------------------------------------------------------------- */

static void test_sink_progress_format_rate_and_eta(void **state)
{
    (void)state;
    char line[160];
    struct prog_counts c = { 0, 3, 1 };
    /* 128 rows in 4 s: 384 left take 12 s; 41200 bytes in 1 s... */
    sink_progress_format(line, sizeof line, 1, 128, 164800, 4000, &c);
    assert_string_equal(line, "senko-host: frame 1  rows 128/512  41.2 kB/s  retx 3  bad 1  ETA 0:12");
    sink_progress_format(line, sizeof line, 2, 1, 5000000, 1000, &c);
    assert_non_null(strstr(line, "5.0 MB/s"));
    assert_non_null(strstr(line, "ETA 8:31"));
    sink_progress_format(line, sizeof line, 2, 0, 0, 10, &c);
    assert_non_null(strstr(line, "ETA -"));
    assert_non_null(strstr(line, "- B/s"));
    sink_progress_format(line, sizeof line, 2, 512, 900, 1000, &c);
    assert_non_null(strstr(line, "900 B/s"));
    assert_non_null(strstr(line, "ETA 0:00"));
}

static void counts_fn(void *ctx, struct prog_counts *c)
{
    c->bytes_in = *(uint64_t *)ctx;
    c->retransmits = 0;
    c->bad = 0;
}

static void test_sink_progress_only_on_a_terminal(void **state)
{
    (void)state;
    int p[2];
    assert_int_equal(pipe(p), 0);
    uint64_t bytes = 0;
    assert_null(sink_progress_new(p[1], 0, counts_fn, &bytes));   /* a pipe: quiet */
    struct sink *s = sink_progress_new(p[1], 1, counts_fn, &bytes);
    assert_non_null(s);
    uint8_t *fb = test_frame(5);
    s->frame_begin(s, 1);
    for (int y = 0; y < 10; y++)
        s->line(s, y, 0, SINK_W, fb);
    bytes = 1000;
    assert_int_equal(s->frame_end(s, 1, fb), 0);
    s->finish(s, 1);
    s->close(s);                               /* finish already ended the line */
    close(p[1]);
    char buf[4096];
    ssize_t n = read(p[0], buf, sizeof buf - 1);
    close(p[0]);
    assert_true(n > 0);
    buf[n] = 0;
    assert_int_equal(buf[0], '\r');
    assert_non_null(strstr(buf, "rows 512/512"));
    assert_int_equal(buf[n - 1], '\n');
    int newlines = 0;
    for (ssize_t i = 0; i < n; i++)
        newlines += buf[i] == '\n';
    assert_int_equal(newlines, 1);             /* drawn in place, ended once */
    free(fb);
}

/* ---- window ------------------------------------------------------------------ */

static void test_sink_window_shows_lines_as_they_arrive(void **state)
{
    (void)state;
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    char err[256];
    struct sink *s = sink_window_new(0, err, sizeof err);
    if (!s) {
        fail_msg("SDL's dummy video driver is unavailable: %s", err);
    }
    uint8_t *fb = test_frame(6), *snap = malloc(SINK_H * SINK_STRIDE);
    s->frame_begin(s, 1);
    assert_int_equal(sink_window_snapshot(s, snap), 0);
    uint8_t zero[SINK_STRIDE] = {0};
    assert_memory_equal(snap, zero, SINK_STRIDE);   /* black before any line */
    s->line(s, 5, 0, SINK_W, fb);
    s->line(s, 6, 100, 10, fb);                     /* a partial row */
    assert_int_equal(s->poll(s), 0);
    assert_int_equal(sink_window_snapshot(s, snap), 0);
    assert_memory_equal(snap + 5 * SINK_STRIDE, fb + 5 * SINK_STRIDE, SINK_STRIDE);
    assert_memory_equal(snap + 6 * SINK_STRIDE + 300, fb + 6 * SINK_STRIDE + 300, 30);
    assert_memory_equal(snap + 6 * SINK_STRIDE, zero, 300);
    assert_memory_equal(snap + 4 * SINK_STRIDE, zero, SINK_STRIDE);
    /* the verified frame replaces everything */
    assert_int_equal(s->frame_end(s, 1, fb), 0);
    assert_int_equal(sink_window_snapshot(s, snap), 0);
    assert_memory_equal(snap, fb, SINK_H * SINK_STRIDE);
    s->finish(s, 1);                                /* hold 0: returns at once */
    s->close(s);
    free(fb);
    free(snap);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sink_png_name_patterns),
        cmocka_unit_test(test_sink_png_rejects_bad_patterns),
        cmocka_unit_test_setup_teardown(test_sink_png_writes_only_verified_frames, dir_setup, dir_teardown),
        cmocka_unit_test_setup_teardown(test_sink_png_numbered_frames_and_ppm, dir_setup, dir_teardown),
        cmocka_unit_test(test_sink_png_unwritable_directory_fails),
        cmocka_unit_test(test_sink_progress_format_rate_and_eta),
        cmocka_unit_test(test_sink_progress_only_on_a_terminal),
        cmocka_unit_test(test_sink_window_shows_lines_as_they_arrive),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
