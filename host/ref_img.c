/*
 * ref_img.c -- image files for the reference tools: PNG through libpng,
 * binary PNM (P5 gray, P6 RGB, maxval 255).  The format is chosen by the
 * file name's extension when writing, by the file's magic when reading.
 * A file is written to a temporary name and renamed, so a failed write
 * never leaves a partial picture under the requested name.
 */
#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "ref.h"

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcasecmp(s + a - b, suf) == 0;
}

static int write_png(FILE *fp, int w, int h, int ch, const unsigned char *px)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    if (!png)
        return -1;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, ch == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h; y++)
        png_write_row(png, (png_const_bytep)(px + (size_t)y * (size_t)w * (size_t)ch));
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int ref_img_write(const char *path, int w, int h, int ch, const unsigned char *px)
{
    size_t n = strlen(path);
    char *tmp = malloc(n + 16);
    if (!tmp)
        return -1;
    snprintf(tmp, n + 16, "%s.tmp%ld", path, (long)(rand() & 0xffff));
    FILE *fp = fopen(tmp, "wb");
    if (!fp) {
        fprintf(stderr, "%s: cannot create: %s\n", path, strerror(errno));
        free(tmp);
        return -1;
    }
    int rc;
    if (ends_with(path, ".png")) {
        rc = write_png(fp, w, h, ch, px);
    } else {
        fprintf(fp, "P%d\n%d %d\n255\n", ch == 1 ? 5 : 6, w, h);
        rc = fwrite(px, (size_t)w * (size_t)h * (size_t)ch, 1, fp) == 1 ? 0 : -1;
    }
    if (fclose(fp) != 0)
        rc = -1;
    if (rc == 0 && rename(tmp, path) != 0)
        rc = -1;
    if (rc != 0) {
        fprintf(stderr, "%s: write failed\n", path);
        remove(tmp);
    }
    free(tmp);
    return rc;
}

static int pnm_int(FILE *fp, int *v)
{
    int c;
    do {
        c = getc(fp);
        if (c == '#')
            while (c != '\n' && c != EOF)
                c = getc(fp);
    } while (c == ' ' || c == '\t' || c == '\n' || c == '\r');
    if (c < '0' || c > '9')
        return -1;
    long x = 0;
    while (c >= '0' && c <= '9') {
        x = x * 10 + (c - '0');
        if (x > 1000000)
            return -1;
        c = getc(fp);
    }
    *v = (int)x;
    return 0; /* the one whitespace after the number is consumed */
}

static void convert(const unsigned char *src, int sch, unsigned char *dst, int dch, size_t npx)
{
    for (size_t i = 0; i < npx; i++) {
        if (sch == dch)
            memcpy(dst + i * (size_t)dch, src + i * (size_t)sch, (size_t)dch);
        else if (dch == 3)
            dst[3 * i] = dst[3 * i + 1] = dst[3 * i + 2] = src[i];
        else
            dst[i] = (unsigned char)((src[3 * i] * 299 + src[3 * i + 1] * 587 + src[3 * i + 2] * 114 + 500) / 1000);
    }
}

int ref_img_read(const char *path, int ch, int *w, int *h, unsigned char **px, char *err, size_t errsz)
{
    *px = NULL;
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        snprintf(err, errsz, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    unsigned char magic[8] = {0};
    size_t got = fread(magic, 1, 8, fp);
    unsigned char *raw = NULL;
    int sch = 0;
    if (got == 8 && png_sig_cmp(magic, 0, 8) == 0) {
        png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
        png_infop info = png ? png_create_info_struct(png) : NULL;
        if (!info) {
            png_destroy_read_struct(&png, NULL, NULL);
            fclose(fp);
            snprintf(err, errsz, "%s: out of memory", path);
            return -1;
        }
        png_bytep *rows = NULL;
        if (setjmp(png_jmpbuf(png))) {
            png_destroy_read_struct(&png, &info, NULL);
            free(rows);
            free(raw);
            fclose(fp);
            snprintf(err, errsz, "%s: bad PNG", path);
            return -1;
        }
        png_init_io(png, fp);
        png_set_sig_bytes(png, 8);
        png_read_info(png, info);
        png_set_expand(png);
        png_set_strip_16(png);
        png_set_strip_alpha(png);
        png_read_update_info(png, info);
        *w = (int)png_get_image_width(png, info);
        *h = (int)png_get_image_height(png, info);
        sch = png_get_channels(png, info);
        if ((sch != 1 && sch != 3) || *w <= 0 || *h <= 0 || *w > 16384 || *h > 16384)
            png_error(png, "unsupported");
        raw = malloc((size_t)*w * (size_t)*h * (size_t)sch);
        rows = malloc(sizeof *rows * (size_t)*h);
        if (!raw || !rows)
            png_error(png, "out of memory");
        for (int y = 0; y < *h; y++)
            rows[y] = raw + (size_t)y * (size_t)*w * (size_t)sch;
        png_read_image(png, rows);
        png_read_end(png, NULL);
        png_destroy_read_struct(&png, &info, NULL);
        free(rows);
    } else if (got >= 2 && magic[0] == 'P' && (magic[1] == '5' || magic[1] == '6')) {
        sch = magic[1] == '5' ? 1 : 3;
        int maxv;
        if (fseek(fp, 2, SEEK_SET) != 0 || pnm_int(fp, w) || pnm_int(fp, h) || pnm_int(fp, &maxv) || maxv != 255 ||
            *w <= 0 || *h <= 0 || *w > 16384 || *h > 16384) {
            fclose(fp);
            snprintf(err, errsz, "%s: unsupported PNM header (need P5/P6, maxval 255)", path);
            return -1;
        }
        size_t n = (size_t)*w * (size_t)*h * (size_t)sch;
        raw = malloc(n);
        if (!raw || fread(raw, 1, n, fp) != n) {
            free(raw);
            fclose(fp);
            snprintf(err, errsz, "%s: truncated PNM", path);
            return -1;
        }
    } else {
        fclose(fp);
        snprintf(err, errsz, "%s: neither PNG nor binary PNM", path);
        return -1;
    }
    fclose(fp);
    size_t npx = (size_t)*w * (size_t)*h;
    *px = malloc(npx * (size_t)ch);
    if (!*px) {
        free(raw);
        snprintf(err, errsz, "%s: out of memory", path);
        return -1;
    }
    convert(raw, sch, *px, ch, npx);
    free(raw);
    return 0;
}
