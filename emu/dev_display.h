/*
 * dev_display.h -- the display device (dev_display.c) as observers outside
 * the machine see it (the serial line, senko-emu's -o, tests): its frame
 * memory and its change notifications.  The device's registers are in
 * firmware/hw.h and docs/display.md; its routines are the machine's
 * (struct mach_dev dev_display).  Prefix dpy_ (the firmware's display
 * module, firmware/display.c, is dsp_).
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
 *  - dpy_frame() may be read at any time from the machine's thread, and after
 *    the run; the memory stays put until mach_destroy.
 */
#ifndef SENKO_DEV_DISPLAY_H
#define SENKO_DEV_DISPLAY_H

#include <stdint.h>

struct machine;

struct dpy_listener {
    void *ctx;
    void (*line)(void *ctx, int y);                          /* may be NULL */
    void (*frame_begin)(void *ctx, unsigned n);              /* may be NULL */
    void (*frame_end)(void *ctx, unsigned n, int complete);  /* may be NULL */
};

/* Frame memory: HW_DSP_HEIGHT rows of HW_DSP_WIDTH pixels of R, G, B bytes,
 * row 0 at the top (3 * 512 bytes a row). */
#define DPY_STRIDE (3 * 512)
const uint8_t *dpy_frame(const struct machine *m);

/* The same memory, writable: for a test (or a loader) to set it before the
 * run.  A change made through it is no change the observers hear of. */
uint8_t *dpy_frame_memory(struct machine *m);

/* Add an observer (up to DPY_LISTENERS).  Returns 0, or -1 when the list is full. */
#define DPY_LISTENERS 4
int dpy_listen(struct machine *m, const struct dpy_listener *l);

/* Frames begun so far, and whether one is open (between PASS1 and DONE). */
unsigned dpy_frames(const struct machine *m);
int dpy_frame_open(const struct machine *m);

/* Send the pending line notification now (if any). */
void dpy_flush(struct machine *m);

/* The device, for mach_state (machine.c lists it among the standard ones). */
struct mach_dev;
extern const struct mach_dev dev_display;

#endif
