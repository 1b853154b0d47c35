/*
 * dev_display.h -- the display device's frame memory and change
 * notifications, for observers outside the machine (the serial line,
 * screenshots).  The device's registers are in firmware/hw.h and
 * docs/display.md; this header is the host side of the device.
 *
 * Rules for observers:
 *  - Callbacks run on the machine's thread, synchronously, inside the port
 *    access that caused them, on the machine's own device stack (1 MiB, not
 *    the firmware's core stack): they may do I/O and may block (a throttled
 *    line), but must not call hw_* or mach_run.
 *  - line(ctx, y): row y's pixels changed since the last line(.., y).  Batched:
 *    sent when the write address leaves a row that was changed, when the
 *    firmware enters a phase, at erase (every changed row) and at halt -- never
 *    once per pixel.  A write that leaves a pixel as it was is no change.
 *  - frame_begin(ctx, n): the firmware entered HW_PH_PASS1 (frame n, from 1).
 *    frame_end(ctx, n, complete): it entered HW_PH_DONE (complete = 1), or
 *    halted with the frame still open (complete = 0: a failed run).  Pending
 *    line notifications are sent before either.
 *  - dsp_frame() may be read at any time from the machine's thread, and after
 *    the run; the memory stays put until mach_destroy.
 */
#ifndef SENKO_DEV_DISPLAY_H
#define SENKO_DEV_DISPLAY_H

#include <stdint.h>

struct machine;

struct dsp_listener {
    void *ctx;
    void (*line)(void *ctx, int y);                          /* may be NULL */
    void (*frame_begin)(void *ctx, unsigned n);              /* may be NULL */
    void (*frame_end)(void *ctx, unsigned n, int complete);  /* may be NULL */
};

/* Frame memory: HW_DSP_HEIGHT rows of HW_DSP_WIDTH pixels of R, G, B bytes,
 * row 0 at the top (3 * 512 bytes a row). */
#define DSP_STRIDE (3 * 512)
const uint8_t *dsp_frame(const struct machine *m);

/* Add an observer (up to 4).  Returns 0, or -1 when the list is full. */
int dsp_listen(struct machine *m, const struct dsp_listener *l);

/* Frames begun so far, and whether one is open (between PASS1 and DONE). */
unsigned dsp_frames(const struct machine *m);
int dsp_frame_open(const struct machine *m);

/* Send the pending line notification now (if any). */
void dsp_flush(struct machine *m);

#endif
