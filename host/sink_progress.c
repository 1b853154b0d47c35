/*
 * sink_progress.c -- the progress line on a terminal.
 *
 * Invariants: draws only on a terminal (or when forced); at most one redraw
 * every 100 ms, always with "\r" + the line + erase-to-end, so it never
 * scrolls; finish() ends the line with a newline exactly once if anything
 * was drawn.  Counts rows as distinct rows touched since the frame began.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "sink.h"

struct prog {
    struct sink s;
    int fd, drawn;
    prog_counts_fn counts;
    void *ctx;
    uint32_t frame;
    int rows;
    uint8_t seen[SINK_H];
    uint64_t t0, last_draw, bytes0;
};

static uint64_t prog_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

void sink_progress_format(char *out, size_t n, uint32_t frame, int rows_done,
                          uint64_t bytes, uint64_t elapsed_ms,
                          const struct prog_counts *c)
{
    char rate[32], eta[32];
    if (elapsed_ms >= 200) {
        double bps = (double)bytes * 1000.0 / (double)elapsed_ms;
        if (bps >= 1e6)
            snprintf(rate, sizeof rate, "%.1f MB/s", bps / 1e6);
        else if (bps >= 1e3)
            snprintf(rate, sizeof rate, "%.1f kB/s", bps / 1e3);
        else
            snprintf(rate, sizeof rate, "%.0f B/s", bps);
    } else {
        snprintf(rate, sizeof rate, "- B/s");
    }
    if (rows_done >= SINK_H) {
        snprintf(eta, sizeof eta, "ETA 0:00");
    } else if (rows_done > 0 && elapsed_ms >= 200) {
        uint64_t left = elapsed_ms * (uint64_t)(SINK_H - rows_done) / (uint64_t)rows_done / 1000u;
        if (left >= 3600)
            snprintf(eta, sizeof eta, "ETA %u:%02u:%02u", (unsigned)(left / 3600),
                     (unsigned)(left / 60 % 60), (unsigned)(left % 60));
        else
            snprintf(eta, sizeof eta, "ETA %u:%02u", (unsigned)(left / 60), (unsigned)(left % 60));
    } else {
        snprintf(eta, sizeof eta, "ETA -");
    }
    if (frame == 0 && rows_done == 0) {
        snprintf(out, n, "senko-host: waiting for the machine  %llu bytes in",
                 (unsigned long long)bytes);
        return;
    }
    snprintf(out, n, "senko-host: frame %u  rows %d/%d  %s  retx %llu  bad %llu  %s",
             (unsigned)frame, rows_done, SINK_H, rate,
             (unsigned long long)c->retransmits, (unsigned long long)c->bad, eta);
}

static void prog_draw(struct prog *p, int force)
{
    uint64_t now = prog_now_ms();
    if (!force && now - p->last_draw < 100)
        return;
    p->last_draw = now;
    struct prog_counts c = {0, 0, 0};
    if (p->counts)
        p->counts(p->ctx, &c);
    char line[160], buf[200];
    sink_progress_format(line, sizeof line, p->frame, p->rows, c.bytes_in - p->bytes0,
                         now - p->t0, &c);
    int k = snprintf(buf, sizeof buf, "\r%s\033[K", line);
    if (k > 0 && write(p->fd, buf, (size_t)k) == k)
        p->drawn = 1;
}

static void prog_begin(struct sink *s, uint32_t frame)
{
    struct prog *p = (struct prog *)s;
    struct prog_counts c = {0, 0, 0};
    if (p->counts)
        p->counts(p->ctx, &c);
    p->frame = frame;
    p->rows = 0;
    memset(p->seen, 0, sizeof p->seen);
    p->t0 = prog_now_ms();
    p->bytes0 = c.bytes_in;
}

static void prog_line(struct sink *s, int y, int x0, int n, const uint8_t *fb)
{
    struct prog *p = (struct prog *)s;
    (void)x0;
    (void)n;
    (void)fb;
    if (y >= 0 && y < SINK_H && !p->seen[y]) {
        p->seen[y] = 1;
        p->rows++;
    }
    prog_draw(p, 0);
}

static int prog_end(struct sink *s, uint32_t frame, const uint8_t *fb)
{
    struct prog *p = (struct prog *)s;
    (void)fb;
    p->frame = frame;
    p->rows = SINK_H;
    prog_draw(p, 1);
    return 0;
}

static int prog_poll(struct sink *s)
{
    prog_draw((struct prog *)s, 0);
    return 0;
}

static void prog_finish(struct sink *s, int ok)
{
    struct prog *p = (struct prog *)s;
    (void)ok;
    if (p->drawn && write(p->fd, "\n", 1) == 1)
        p->drawn = 0;
}

static void prog_close(struct sink *s)
{
    prog_finish(s, 0);
    free(s);
}

struct sink *sink_progress_new(int fd, int force, prog_counts_fn counts, void *ctx)
{
    if (!force && !isatty(fd))
        return NULL;
    struct prog *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->s.name = "progress";
    p->s.frame_begin = prog_begin;
    p->s.line = prog_line;
    p->s.frame_end = prog_end;
    p->s.poll = prog_poll;
    p->s.finish = prog_finish;
    p->s.close = prog_close;
    p->fd = fd;
    p->counts = counts;
    p->ctx = ctx;
    p->t0 = prog_now_ms();
    return &p->s;
}
