/*
 * sink_png.c -- verified frames to picture files (.png or .ppm), through
 * link/img.h's writer.
 *
 * Invariants: only frame_end writes, so only a frame whose CRC-32 matched the
 * machine's ever reaches a file; each file is written under a temporary name
 * in the same directory and renamed over the target, so a reader (or a kill)
 * never sees half a picture; the pattern holds at most one %d / %0Nd (a
 * literal % is %%), checked once in sink_png_new.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "img.h"
#include "sink.h"

struct pngs {
    struct sink s;
    char pattern[1024];
    int ppm;
    unsigned written;
};

/* Check the pattern: 0 ok (*numbered set), -1 bad. */
static int pattern_check(const char *p, int *numbered)
{
    *numbered = 0;
    for (; *p; p++) {
        if (*p != '%')
            continue;
        p++;
        if (*p == '%')
            continue;
        while (*p >= '0' && *p <= '9')
            p++;
        if (*p != 'd' || *numbered)
            return -1;
        *numbered = 1;
    }
    return 0;
}

int sink_png_name(const char *pattern, uint32_t frame, char *out, size_t n)
{
    size_t o = 0;
    for (const char *p = pattern; *p; p++) {
        char tmp[32];
        const char *piece = tmp;
        size_t len;
        if (*p != '%') {
            tmp[0] = *p;
            len = 1;
        } else if (p[1] == '%') {
            tmp[0] = '%';
            len = 1;
            p++;
        } else {
            int width = 0, zero = 0;
            p++;
            if (*p == '0') {
                zero = 1;
                p++;
            }
            while (*p >= '0' && *p <= '9' && width < 20)
                width = width * 10 + (*p++ - '0');
            if (*p != 'd')
                return -1;
            int k = zero ? snprintf(tmp, sizeof tmp, "%0*u", width, (unsigned)frame)
                         : snprintf(tmp, sizeof tmp, "%*u", width, (unsigned)frame);
            if (k < 0 || (size_t)k >= sizeof tmp)
                return -1;
            len = (size_t)k;
        }
        if (o + len >= n)
            return -1;
        memcpy(out + o, piece, len);
        o += len;
    }
    if (o >= n)
        return -1;
    out[o] = 0;
    return 0;
}

static int png_end(struct sink *s, uint32_t frame, const uint8_t *fb)
{
    struct pngs *p = (struct pngs *)s;
    char name[1100], tmp[1200];
    if (sink_png_name(p->pattern, frame, name, sizeof name) < 0) {
        fprintf(stderr, "senko-host: -o %s: file name too long\n", p->pattern);
        return -1;
    }
    if (img_temp_name(name, tmp, sizeof tmp) != 0) {
        fprintf(stderr, "senko-host: -o %s: file name too long\n", name);
        return -1;
    }
    int rc = p->ppm ? img_write_ppm(tmp, SINK_W, SINK_H, fb, SINK_STRIDE)
                    : img_write_png(tmp, SINK_W, SINK_H, fb, SINK_STRIDE);
    if (rc != 0) {
        fprintf(stderr, "senko-host: -o %s: cannot write the picture: %s\n", name, img_error());
        img_discard(tmp, name);
        return -1;
    }
    if (img_commit(tmp, name) != 0) {
        fprintf(stderr, "senko-host: -o %s: %s\n", name, strerror(errno));
        img_discard(tmp, name);
        return -1;
    }
    p->written++;
    return 0;
}

unsigned sink_png_written(const struct sink *s)
{
    return ((const struct pngs *)s)->written;
}

static void png_close(struct sink *s)
{
    free(s);
}

struct sink *sink_png_new(const char *pattern, char *err, size_t errlen)
{
    int numbered;
    size_t len = strlen(pattern);
    int ppm = len > 4 && strcasecmp(pattern + len - 4, ".ppm") == 0;
    int png = len > 4 && strcasecmp(pattern + len - 4, ".png") == 0;
    if (!ppm && !png) {
        snprintf(err, errlen, "-o %s: the file name must end in .png or .ppm", pattern);
        return NULL;
    }
    if (len >= sizeof ((struct pngs *)0)->pattern || pattern_check(pattern, &numbered) < 0) {
        snprintf(err, errlen, "-o %s: at most one %%d (or %%0Nd) in the name; "
                 "write %%%% for a literal %%", pattern);
        return NULL;
    }
    struct pngs *p = calloc(1, sizeof *p);
    if (!p) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    p->s.name = "file";
    p->s.frame_end = png_end;
    p->s.close = png_close;
    memcpy(p->pattern, pattern, len + 1);
    p->ppm = ppm;
    return &p->s;
}
