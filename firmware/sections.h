/*
 * sections.h -- shadow sections on a scan line (PAPER.md 3.5.2).
 *
 * Per scan line, for every loop entry (loops.h) whose loops reach the line:
 * the penumbra section (the band of the pixel row cut with the convex
 * penumbra loop, widened by SEC_MARGIN) and the umbra section (the virtual
 * umbra loop with the left side of every crossing segment cut away, on the
 * whole band, narrowed by SEC_MARGIN).  Entries without loops (LOOP_3D) are
 * the 3D fallback: at each pixel the point itself is tested against the
 * penumbra and umbra polyhedra (the paper clips the scan plane's segment on
 * the face by them; per pixel that is the same test).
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

/* Who: shd_line.  Builds line j's sections from the loop block. */
core_ix sec_line(struct fw *fw, core_ix loops, int j);

/* Sections of entry `pair` in line block sb: returns 1 when pixel column i
 * is in (or near) its penumbra section, and sets *umbra when it is well
 * inside its umbra section. */
int sec_pixel(struct fw *fw, core_ix sb, unsigned pair, int i, int *umbra);

/* The scratch list of line block sb (room for the longest list). */
uint16_t *sec_scratch(struct fw *fw, core_ix sb, core_ix loops);

#endif
