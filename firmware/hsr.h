/*
 * hsr.h -- pass 1: scan-line hidden-surface removal into frame memory.
 *
 * For every pixel (i, j) the frame memory's R and G planes get the number
 * + 1 of the front face (eye on its outer side) nearest along the
 * pixel-centre ray, 0 where none is hit.  Rows are done top to bottom.
 *
 * Per scan line, each face whose row range (computed once per frame) holds
 * the line is cut by the scan plane (through the eye and the row's pixel
 * centres) in 3D: the cut is a segment, clipped at the near distance
 * (2^-12 m along f, view.h) and to the sides of the view; the pixel centres
 * whose rays cross it form its span.  Depth is the inverse distance along
 * f, 1/z, linear along the row for a plane: it is computed exactly at the
 * span's ends and stepped per pixel (error < 2^-40 relative), and compared
 * as exact integers, kept per pixel as a monotone 32-bit key (relative
 * resolution 2^-26).  Ties (equal keys: coplanar faces, or depths within
 * 1.5e-8 of each other) go to the lower face number; only front faces
 * are drawn, so a coplanar back face never competes.
 *
 * After the faces of a row, the lamps' tubes (tube.h) where they are
 * nearer: those pixels hold TUBE_PIXEL.
 *
 * Core: one CORE_FRAME block of 3 words per front face in view (face
 * number, first and last row), the tubes' CORE_FRAME block (tube.h), two
 * CORE_LINE blocks for the pass (the 512-word face line and the 1024-word
 * depth line of 32-bit keys), released at its end; the row list's words
 * are given back then too (it is the newest block: core_shrink), so pass 2
 * has them.
 */
#ifndef SENKO_HSR_H
#define SENKO_HSR_H
#include "depthkey.h"

#include <stdint.h>

struct fw;

/* Who: fw_main, in phase HW_PH_PASS1, after vw_setup and shd_prepare. */
void hsr_pass1(struct fw *fw);

/* Who: the shadow code (loops.c), any time after vw_setup.  The rows face f
 * may cover, as pass 1 finds them (one row of margin): 0 and [*y0, *y1],
 * or -1 when pass 1 draws none of it (a back face, or out of view). */
int hsr_face_rows(struct fw *fw, unsigned f, int *y0, int *y1);

#endif
