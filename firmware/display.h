/*
 * display.h -- the display device (hw.h HW_DSP_*), as the renderer sees it:
 * whole scan lines moved between core and frame memory.  display.c is the
 * only firmware file that knows the device's registers.
 *
 * Frame memory holds, after pass 1, each pixel's visible face number + 1
 * (0 = background) in planes R (high byte) and G (low byte); after pass 2
 * the shaded colour in R, G, B.
 */
#ifndef SENKO_DISPLAY_H
#define SENKO_DISPLAY_H

#include <stdint.h>
#include "core.h"

/* Clear every plane of the whole frame to 0.  Who: pass 1, at its start. */
void dsp_erase(void);

/* Write / read row j's 512 face words (face + 1, 0 = background) from / to
 * core words [line, line + 512).  Planes R and G only. */
void dsp_write_faces(int j, core_ix line);
void dsp_read_faces(int j, core_ix line);

/* Write row j's colours from core words [line, line + 1024): per pixel
 * R<<8|G, then B (all planes). */
void dsp_write_rgb(int j, core_ix line);

#endif
