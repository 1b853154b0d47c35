/*
 * img.c -- PNG and PPM writers and readers (see img.h).
 *
 * Invariants: writers emit whole files or report failure (the caller then
 * discards what was written); readers never return a partial picture;
 * pictures are at most IMG_MAX_SIDE on a side, so sizes never overflow.
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <strings.h>

#include <png.h>

#include "img.h"

#define IMG_MAX_SIDE 16384

static char img_msg[256];

static int img_fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int img_fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(img_msg, sizeof img_msg, fmt, ap);
    va_end(ap);
    return -1;
}

const char *img_error(void)
{
    return img_msg;
}

static int img_check_size(int w, int h)
{
    if (w < 1 || h < 1 || w > IMG_MAX_SIDE || h > IMG_MAX_SIDE)
        return img_fail("picture size %dx%d out of range", w, h);
    return 0;
}

/* --- writers --------------------------------------------------------------- */

struct img_png_out {
    img_sink_fn fn;
    void *ctx;
    int failed;
};

static void img_png_write(png_structp png, png_bytep data, size_t len)
{
    struct img_png_out *o = png_get_io_ptr(png);
    if (!o->failed && o->fn(o->ctx, data, len) != 0)
        o->failed = 1;
    if (o->failed)
        png_error(png, "write failed");
}

static void img_png_flush(png_structp png)
{
    (void)png;
}

static void img_png_error(png_structp png, png_const_charp msg)
{
    img_fail("png: %s", msg);
    png_longjmp(png, 1);
}

static void img_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* How frames are compressed (docs/benchmarks.md, "PNG writing"): no row
 * filter and zlib's stored blocks (level 0) unless SENKO_PNG_LEVEL (1-9)
 * asks for compression, then with memLevel 7.  Measured on 512x512 frames
 * in a fresh senko-emu process, where a run writes one picture: stored,
 * 2.7 ms for fig7d's frame (791 KB, the pixels and 4 bytes a row); level
 * 2, 4.4 ms (72 KB; 2.5 ms when the same process encodes again and again,
 * its caches warm); libpng's default (every filter tried on every row,
 * level 6) 20 ms (51 KB).  A row filter (SUB, UP, Paeth) costs more time
 * in libpng than it saves in zlib on these frames, and zlib's run-length
 * and Huffman-only strategies are slower than its level 1-2 matcher.
 * Lossless whatever the setting. */
#define IMG_PNG_FILTER PNG_FILTER_NONE
#define IMG_PNG_MEMLEVEL 7
#define IMG_PNG_STORED_WBITS 10

static int img_png_level(void)
{
    const char *e = getenv("SENKO_PNG_LEVEL");
    if (e && e[0] >= '0' && e[0] <= '9' && !e[1])
        return e[0] - '0';
    return 0;
}

/* The part under setjmp: nothing it changes is read after a longjmp. */
static int img_png_body(png_structp png, png_infop info, int w, int h, const uint8_t *rgb,
                        size_t stride)
{
    int y;
    if (setjmp(png_jmpbuf(png)))
        return -1;
    int level = img_png_level();
    png_set_filter(png, PNG_FILTER_TYPE_BASE, IMG_PNG_FILTER);
    png_set_compression_level(png, level);
    /* stored blocks (level 0) find no matches: zlib's smallest window and
     * memory level keep its state to a few KB instead of ~130 KB touched
     * page by page (35 page faults fewer a run, 0.98x of the whole fig7d
     * run; the blocks get smaller, the file 0.3% larger) */
    png_set_compression_mem_level(png, level == 0 ? 1 : IMG_PNG_MEMLEVEL);
    if (level == 0)
        png_set_compression_window_bits(png, IMG_PNG_STORED_WBITS);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (y = 0; y < h; y++)
        png_write_row(png, rgb + (size_t)y * stride);
    png_write_end(png, NULL);
    return 0;
}

int img_write_png_to(img_sink_fn fn, void *ctx, int w, int h, const uint8_t *rgb,
                     size_t stride)
{
    struct img_png_out o = {fn, ctx, 0};
    png_structp png;
    png_infop info;
    int rc;
    if (img_check_size(w, h) != 0)
        return -1;
    if (!stride)
        stride = (size_t)w * 3;
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, img_png_error, img_png_warning);
    if (!png)
        return img_fail("png: out of memory");
    info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return img_fail("png: out of memory");
    }
    png_set_write_fn(png, &o, img_png_write, img_png_flush);
    rc = img_png_body(png, info, w, h, rgb, stride);
    png_destroy_write_struct(&png, &info);
    if (rc != 0 && o.failed)
        img_fail("write failed");
    return rc;
}

int img_write_ppm_to(img_sink_fn fn, void *ctx, int w, int h, const uint8_t *rgb,
                     size_t stride)
{
    char head[64];
    int n, y;
    if (img_check_size(w, h) != 0)
        return -1;
    if (!stride)
        stride = (size_t)w * 3;
    n = snprintf(head, sizeof head, "P6\n%d %d\n255\n", w, h);
    if (fn(ctx, head, (size_t)n) != 0)
        return img_fail("write failed");
    for (y = 0; y < h; y++)
        if (fn(ctx, rgb + (size_t)y * stride, (size_t)w * 3) != 0)
            return img_fail("write failed");
    return 0;
}

static int img_file_sink(void *ctx, const void *data, size_t len)
{
    return fwrite(data, 1, len, ctx) == len ? 0 : -1;
}

typedef int (*img_writer)(img_sink_fn, void *, int, int, const uint8_t *, size_t);

static int img_write_file(img_writer wr, const char *path, int w, int h, const uint8_t *rgb,
                          size_t stride)
{
    FILE *f = fopen(path, "wb");
    int rc;
    if (!f)
        return img_fail("%s: %s", path, strerror(errno));
    /* 64 KiB writes instead of stdio's 4 KiB (a 512x512 PNG: 13 system
     * calls instead of 193; 1.2% of a fig7d run, farm-bench).  The buffer
     * lives until the fclose below, on this thread's stack. */
    char buf[1 << 16];
    setvbuf(f, buf, _IOFBF, sizeof buf);
    errno = 0;
    rc = wr(img_file_sink, f, w, h, rgb, stride);
    if (rc != 0) {
        int e = errno;
        fclose(f);
        return img_fail("%s: %s", path, e ? strerror(e) : img_msg);
    }
    if (fclose(f) != 0)
        return img_fail("%s: %s", path, strerror(errno));
    return 0;
}

int img_write_png(const char *path, int w, int h, const uint8_t *rgb, size_t stride)
{
    return img_write_file(img_write_png_to, path, w, h, rgb, stride);
}

int img_write_ppm(const char *path, int w, int h, const uint8_t *rgb, size_t stride)
{
    return img_write_file(img_write_ppm_to, path, w, h, rgb, stride);
}

enum img_kind img_kind_of(const char *path)
{
    size_t n = strlen(path);
    if (n > 4 && strcasecmp(path + n - 4, ".png") == 0)
        return IMG_PNG;
    if (n > 4 && strcasecmp(path + n - 4, ".ppm") == 0)
        return IMG_PPM;
    return IMG_NONE;
}

int img_write(const char *path, int w, int h, const uint8_t *rgb, size_t stride)
{
    switch (img_kind_of(path)) {
    case IMG_PNG: return img_write_png(path, w, h, rgb, stride);
    case IMG_PPM: return img_write_ppm(path, w, h, rgb, stride);
    default: return img_fail("%s: the name must end in .png or .ppm", path);
    }
}

/* --- readers --------------------------------------------------------------- */

static int img_read_png_mem(const void *data, size_t len, int *w, int *h, uint8_t **rgb)
{
    png_image im;
    uint8_t *buf;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&im, data, len))
        return img_fail("png: %s", im.message);
    if (img_check_size((int)im.width, (int)im.height) != 0 || im.width > IMG_MAX_SIDE ||
        im.height > IMG_MAX_SIDE) {
        png_image_free(&im);
        return img_fail("png: picture size %ux%u out of range", im.width, im.height);
    }
    im.format = PNG_FORMAT_RGB;
    buf = malloc(PNG_IMAGE_SIZE(im));
    if (!buf) {
        png_image_free(&im);
        return img_fail("png: out of memory");
    }
    if (!png_image_finish_read(&im, NULL, buf, 0, NULL)) {
        free(buf);
        png_image_free(&im);
        return img_fail("png: %s", im.message);
    }
    *w = (int)im.width;
    *h = (int)im.height;
    *rgb = buf;
    return 0;
}

/* One header number of a PPM, after whitespace and # comments. */
static int img_ppm_num(const uint8_t *p, size_t len, size_t *at, long *v)
{
    long n = 0;
    int digits = 0;
    for (;;) {
        while (*at < len && (p[*at] == ' ' || p[*at] == '\t' || p[*at] == '\n' ||
                             p[*at] == '\r'))
            (*at)++;
        if (*at < len && p[*at] == '#') {
            while (*at < len && p[*at] != '\n')
                (*at)++;
            continue;
        }
        break;
    }
    while (*at < len && p[*at] >= '0' && p[*at] <= '9' && n < 1000000) {
        n = n * 10 + (p[*at] - '0');
        (*at)++;
        digits++;
    }
    if (!digits)
        return -1;
    *v = n;
    return 0;
}

static int img_read_ppm_mem(const uint8_t *p, size_t len, int *w, int *h, uint8_t **rgb)
{
    size_t at = 2, need;
    long pw, ph, maxv;
    uint8_t *buf;
    if (img_ppm_num(p, len, &at, &pw) || img_ppm_num(p, len, &at, &ph) ||
        img_ppm_num(p, len, &at, &maxv))
        return img_fail("ppm: bad header");
    if (maxv != 255)
        return img_fail("ppm: maxval %ld (only 255 is read)", maxv);
    if (img_check_size((int)pw, (int)ph) != 0)
        return -1;
    if (at >= len)
        return img_fail("ppm: no pixel data");
    at++; /* the one whitespace byte after maxval */
    need = (size_t)pw * (size_t)ph * 3;
    if (len - at < need)
        return img_fail("ppm: truncated (%zu of %zu pixel bytes)", len - at, need);
    buf = malloc(need);
    if (!buf)
        return img_fail("ppm: out of memory");
    memcpy(buf, p + at, need);
    *w = (int)pw;
    *h = (int)ph;
    *rgb = buf;
    return 0;
}

int img_read_mem(const void *data, size_t len, int *w, int *h, uint8_t **rgb)
{
    const uint8_t *p = data;
    if (len >= 8 && png_sig_cmp(p, 0, 8) == 0)
        return img_read_png_mem(data, len, w, h, rgb);
    if (len >= 2 && p[0] == 'P' && p[1] == '6')
        return img_read_ppm_mem(p, len, w, h, rgb);
    return img_fail("not a PNG or P6 PPM picture");
}

int img_read(const char *path, int *w, int *h, uint8_t **rgb)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf = NULL;
    size_t len = 0, cap = 0;
    int rc;
    if (!f)
        return img_fail("%s: %s", path, strerror(errno));
    for (;;) {
        size_t n;
        if (len == cap) {
            uint8_t *nb = realloc(buf, cap ? cap * 2 : 1 << 20);
            if (!nb) {
                free(buf);
                fclose(f);
                return img_fail("%s: out of memory", path);
            }
            buf = nb;
            cap = cap ? cap * 2 : 1 << 20;
        }
        n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
    }
    if (ferror(f)) {
        int e = errno;
        free(buf);
        fclose(f);
        return img_fail("%s: %s", path, strerror(e));
    }
    fclose(f);
    rc = img_read_mem(buf, len, w, h, rgb);
    free(buf);
    if (rc != 0) {
        char m[256];
        snprintf(m, sizeof m, "%s", img_msg);
        return img_fail("%s: %s", path, m);
    }
    return 0;
}

int img_temp_name(const char *path, char *tmp, size_t n)
{
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
        return snprintf(tmp, n, "%s", path) < (int)n ? 0 : -1;
    const char *slash = strrchr(path, '/'), *ext = strrchr(path, '.');
    if (!ext || (slash && ext < slash))
        ext = path + strlen(path);
    int k = snprintf(tmp, n, "%.*s.part%ld%s", (int)(ext - path), path, (long)getpid(), ext);
    return k >= 0 && k < (int)n ? 0 : -1;
}

int img_commit(const char *tmp, const char *path)
{
    return strcmp(tmp, path) == 0 ? 0 : rename(tmp, path);
}

void img_discard(const char *tmp, const char *path)
{
    if (strcmp(tmp, path) != 0)
        remove(tmp);
}
