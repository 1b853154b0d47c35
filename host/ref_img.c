/*
 * ref_img.c -- image files for the reference tools: RGB PNG and PPM (P6)
 * through img.h, gray masks as binary PGM (P5, maxval 255) here.  The
 * format is chosen by the file name's extension when writing, by the
 * file's first bytes when reading.
 * A file is written to a temporary name and renamed, so a failed write
 * never leaves a partial picture under the requested name.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "img.h"
#include "ref.h"

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcasecmp(s + a - b, suf) == 0;
}

int ref_img_write(const char *path, int w, int h, int ch, const unsigned char *px)
{
    size_t n = strlen(path);
    char *tmp = malloc(n + 32);
    unsigned char *rgb = NULL;
    if (!tmp)
        return -1;
    if (img_temp_name(path, tmp, n + 32) != 0) {
        free(tmp);
        return -1;
    }
    int rc;
    if (ends_with(path, ".pgm") || (ch == 1 && !ends_with(path, ".png") && !ends_with(path, ".ppm"))) {
        /* gray: binary PGM, our own (img.h is RGB only) */
        FILE *fp = fopen(tmp, "wb");
        if (!fp) {
            fprintf(stderr, "%s: cannot create: %s\n", path, strerror(errno));
            free(tmp);
            return -1;
        }
        size_t npx = (size_t)w * (size_t)h;
        rc = 0;
        fprintf(fp, "P5\n%d %d\n255\n", w, h);
        for (size_t i = 0; i < npx && rc == 0; i++)
            if (putc(ch == 1 ? px[i] : (px[3 * i] * 299 + px[3 * i + 1] * 587 + px[3 * i + 2] * 114 + 500) / 1000,
                     fp) == EOF)
                rc = -1;
        if (fclose(fp) != 0)
            rc = -1;
    } else {
        if (ch == 1) {
            size_t npx = (size_t)w * (size_t)h;
            rgb = malloc(3 * npx);
            if (!rgb) {
                free(tmp);
                return -1;
            }
            for (size_t i = 0; i < npx; i++)
                rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = px[i];
            px = rgb;
        }
        rc = ends_with(path, ".png") ? img_write_png(tmp, w, h, px, 0) : img_write_ppm(tmp, w, h, px, 0);
        if (rc != 0)
            fprintf(stderr, "%s: %s\n", path, img_error());
    }
    if (rc == 0 && img_commit(tmp, path) != 0)
        rc = -1;
    if (rc != 0) {
        fprintf(stderr, "%s: write failed\n", path);
        img_discard(tmp, path);
    }
    free(rgb);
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
    if (!(got >= 2 && magic[0] == 'P' && magic[1] == '5')) {
        /* PNG or P6: img.h's reader, RGB */
        fclose(fp);
        if (img_read(path, w, h, &raw) != 0) {
            snprintf(err, errsz, "%s: %s", path, img_error());
            return -1;
        }
        sch = 3;
        fp = NULL;
    } else {
        sch = 1;
        int maxv;
        if (fseek(fp, 2, SEEK_SET) != 0 || pnm_int(fp, w) || pnm_int(fp, h) || pnm_int(fp, &maxv) || maxv != 255 ||
            *w <= 0 || *h <= 0 || *w > 16384 || *h > 16384) {
            fclose(fp);
            snprintf(err, errsz, "%s: unsupported PGM header (need P5, maxval 255)", path);
            return -1;
        }
        size_t n = (size_t)*w * (size_t)*h * (size_t)sch;
        raw = malloc(n);
        if (!raw || fread(raw, 1, n, fp) != n) {
            free(raw);
            fclose(fp);
            snprintf(err, errsz, "%s: truncated PGM", path);
            return -1;
        }
        fclose(fp);
    }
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
