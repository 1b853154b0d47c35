/*
 * sections.h -- shadow sections on a scan line (PAPER.md 3.5.2).
 *
 * Per scan line, for every entry of the current band (loops.h) whose loops
 * reach the line: the penumbra section (the band of the pixel row cut with
 * the convex penumbra loop, widened by SEC_MARGIN) and the umbra section
 * (the x where the whole band is inside the convex umbra loop, narrowed by
 * SEC_MARGIN).
 *
 * One CORE_LINE block per line: npairs x 4 int16 (p0, p1, u0, u1; empty as
 * p0 > p1, u0 > u1), then a candidate scratch list of maxlist words.
 */
#ifndef SENKO_SECTIONS_H
#define SENKO_SECTIONS_H

#include <stdint.h>
#include "core.h"

struct fw;

#define SEC_MARGIN 8   /* 1 pixel, in 1/8 px: loop rounding is < 1/8 px */
#define SEC_BAND 2     /* the band: pixel centre +- 2/8 px */

/* Who: shd_line, after loop_band made the band holding row j.  Builds line
 * j's sections from the band of the lists block. */
core_ix sec_line(struct fw *fw, core_ix lists, int j);

/* Sections of entry `pair` in line block sb: returns 1 when pixel column i
 * is in (or near) its penumbra section, and sets *umbra when it is well
 * inside its umbra section. */
int sec_pixel(struct fw *fw, core_ix sb, unsigned pair, int i, int *umbra);

/* The scratch list of line block sb (room for the longest band list). */
uint16_t *sec_scratch(struct fw *fw, core_ix sb, core_ix lists);

#endif
