/*
 * falsecolor.h -- pass 2's false-colour view (HW_SW_FALSECOLOR): each face
 * pixel shows its illuminance E (ambient + the sum of the lamps' direct
 * illuminance, lamp colours and reflectance left out) on a perceptual ramp
 * from 0 to the scale S, with N isolux lines and a legend.
 *
 * The ramp: FC_RAMP_N sRGB colours (CIELAB L* from 17 to 90 in equal
 * steps, hue from 300 to 100 degrees: navy, blue, teal, green, yellow);
 * E in [k S / N, (k + 1) S / N) shows colour k, E >= S the last.  Each
 * colour's luminance is above the one before (test_falsecolor), so the
 * picture's luminance never falls as E rises.
 *
 * Isolux lines: with N > 0, a pixel's band is floor(N E / S), at most N;
 * a face pixel whose left or upper neighbour is a pixel of the same face in
 * another band is drawn black (FC_LINE): the lines E = k S / N, k = 1..N,
 * one pixel wide on the side right of / below the crossing.  Lines do not
 * follow the edges between faces.
 *
 * The legend fills the box of columns 0..FC_LEGEND_W-1, rows
 * 0..FC_LEGEND_H-1 (over whatever the scene has there; nothing outside
 * it): dark grey, "lux" at the top, the ramp as a bar (rows FC_BAR_TOP ..
 * FC_BAR_TOP + FC_BAR_H - 1, E = S at the top) with its own isolux lines,
 * and the values k S / N beside the lines (0 and S with N = 0), in a 5 x 7
 * font held as a table here.
 *
 * Core: one CORE_FRAME block (fc_setup): two rows of (face, band).
 */
#ifndef SENKO_FALSECOLOR_H
#define SENKO_FALSECOLOR_H

#include <stdint.h>
#include "core.h"
#include "fixed.h"

struct fw;

#define FC_RAMP_N 64
#define FC_LEGEND_W 64
#define FC_LEGEND_H 228
#define FC_BAR_TOP 20
#define FC_BAR_H 200
#define FC_CONTOURS_MAX 20
#define FC_FACE_NONE 0xFFFFu /* no face (background, tube) */

/* Who: pass 2, once, before its rows, when HW_SW_FALSECOLOR is set.  Reads
 * the dials (HW_DIAL_FC_*: S, 0 meaning the scene's exposure; N, at most
 * FC_CONTOURS_MAX: above is a usage halt). */
core_ix fc_setup(struct fw *fw);

/* Who: pass 2, per pixel, left to right, rows top to bottom (row j).
 * Pixel i of face f (FC_FACE_NONE for a pixel of no face: nothing is
 * written, but it breaks lines) with illuminance e (lux Q40.24): its
 * colour into out[0] (R<<8|G) and out[1] (B). */
void fc_pixel(struct fw *fw, core_ix st, int j, int i, unsigned f, fx_lux e, uint16_t *out);

/* Who: pass 2, per row j, after its pixels: draw the legend's part of row
 * j over line (1024 words: R<<8|G, B per pixel). */
void fc_legend_row(struct fw *fw, core_ix st, int j, uint16_t *line);

/* The ramp's colour at E / S = t (Q20, 0 .. 2^20), into rgb[3].  For
 * tests. */
void fc_ramp(int64_t t, uint8_t *rgb);

/* The text of the legend's value v (lux Q16.16) with d decimals (0..3),
 * trailing zeros dropped: "62.5", "125", "0.125".  Returns its length. */
int fc_label(int32_t v, int d, char *buf);

#endif
