/*
 * sink.h -- where senko-host puts the frames it receives: picture files
 * (sink_png.c), a live SDL2 window (sink_window.c), and the progress line
 * on a terminal (sink_progress.c).
 *
 * senko-host calls, on its one thread, in link order:
 *   frame_begin(frame)           the machine began frame `frame` (or, after
 *                                attaching, the frame it is on)
 *   line(y, x0, n, fb)           pixels x0..x0+n-1 of row y changed in fb
 *   frame_end(frame, fb)         fb holds frame `frame`, verified against the
 *                                machine's CRC-32; returns 0 or -1 (message
 *                                printed: a file could not be written)
 *   poll()                       often (at least every 50 ms); returns 1 when
 *                                the user asked to quit (window closed)
 *   finish(ok)                   the run is over (ok: every frame wanted is
 *                                in); a window may stay up (hold)
 *   close()                      free everything
 * fb is always the receiver's whole mirror: SINK_H rows of SINK_W R,G,B
 * pixels, row 0 at the top.  Every member but close may be NULL.
 */
#ifndef SENKO_SINK_H
#define SENKO_SINK_H

#include <stddef.h>
#include <stdint.h>

#define SINK_W 512
#define SINK_H 512
#define SINK_STRIDE (3 * SINK_W)

struct sink {
    const char *name;
    void (*frame_begin)(struct sink *s, uint32_t frame);
    void (*line)(struct sink *s, int y, int x0, int n, const uint8_t *fb);
    int (*frame_end)(struct sink *s, uint32_t frame, const uint8_t *fb);
    int (*poll)(struct sink *s);
    void (*finish)(struct sink *s, int ok);
    void (*close)(struct sink *s);
};

/* ---- picture files (sink_png.c) -------------------------------------------
 * pattern ends in .png or .ppm.  With one %d (or %0Nd) in it, every verified
 * frame goes to its own file, numbered by the machine's frame number; without,
 * each verified frame replaces the file.  A file appears only whole: written
 * to a temporary name beside it, then renamed; nothing is written for a frame
 * that never verified.  NULL, with a message in err, for a bad pattern. */
struct sink *sink_png_new(const char *pattern, char *err, size_t errlen);

/* The file name for `frame` (pattern expanded).  Returns 0, or -1 if it
 * does not fit in n.  Exposed for the tests. */
int sink_png_name(const char *pattern, uint32_t frame, char *out, size_t n);

/* Files written so far. */
unsigned sink_png_written(const struct sink *s);

/* ---- the live window (sink_window.c) --------------------------------------
 * A 512x512 SDL2 window titled "senko-host", scan lines drawn as they arrive
 * (presented at most every 16 ms).  After finish(): hold_ms < 0 keeps the
 * window until it is closed (q, Esc, the close button); hold_ms >= 0 keeps it
 * that long.  NULL, with a message in err, when there is no display. */
struct sink *sink_window_new(int hold_ms, char *err, size_t errlen);

/* Read the window's pixels back as RGB (SINK_H * SINK_STRIDE bytes), after
 * presenting what is pending.  0, or -1.  For the tests. */
int sink_window_snapshot(struct sink *s, uint8_t *rgb);

/* ---- the progress line (sink_progress.c) ----------------------------------
 * One line on a terminal, rewritten in place at most 10 times a second:
 *   senko-host: frame 1  rows 312/512  41.2 kB/s  retx 3  bad 1  ETA 0:12
 * Nothing when the stream is not a terminal (unless forced). */
struct prog_counts {
    uint64_t bytes_in;       /* wire bytes received so far */
    uint64_t retransmits;    /* packets the machine had to send again */
    uint64_t bad;            /* packets that failed the FCS / were malformed */
};
typedef void (*prog_counts_fn)(void *ctx, struct prog_counts *c);

/* fd: where to draw (2).  force: draw even when fd is not a terminal. */
struct sink *sink_progress_new(int fd, int force, prog_counts_fn counts, void *ctx);

/* Format the line for the given state into out (no \r, no newline); the
 * arithmetic behind the display, exposed for the tests.  elapsed_ms: since
 * this frame began; rows_done: distinct rows received this frame. */
void sink_progress_format(char *out, size_t n, uint32_t frame, int rows_done,
                          uint64_t bytes, uint64_t elapsed_ms,
                          const struct prog_counts *c);

#endif
