/*
 * tube.h -- the lamps as the picture shows them: each tube a luminous
 * cylinder of its diameter (scn_lamp.diam_mm) around the segment between
 * its ends, flat at the ends, drawn by pass 1 where it stands in front of
 * every face.  Only the picture sees it: shadows and illuminance keep the
 * lamp a line.
 *
 * Definition (senko-ref draws the same): pixel (i, j) shows lamp l when its
 * pixel-centre ray enters the solid {X : |X - A - ((X - A).a) a| <= D/2,
 * 0 <= (X - A).a <= L} (A the lamp's "from" end, a its unit axis, L its
 * length, D its diameter) at a distance t > 0 from the eye, nearer than
 * the visible face (a face at the same depth key wins).  An eye inside
 * the solid sees nothing of it.  A lamp of diameter 0 is not drawn.
 *
 * Fixed point: eye-relative Q8.24 metres, the ray and axis as Q2.30 unit
 * vectors; the distance of the ray from the axis to ~1e-7 m (silhouettes
 * to ~1e-5 pixel at room distances), depth as pass 1's key of 1/z.
 *
 * Core: one CORE_FRAME block of TUBE_W words a lamp (tube_setup); nothing
 * per row.
 */
#ifndef SENKO_TUBE_H
#define SENKO_TUBE_H

#include <stdint.h>
#include "core.h"

struct fw;
struct vw_view;

/* The frame-memory code (face number + 1) of a lamp's pixel; above every
 * face number + 1 (SCN_MAX_FACES). */
#define TUBE_PIXEL 0xFFFFu

/* Who: pass 1, once per frame, before its rows.  Returns the block
 * (CORE_FRAME) pass 1 hands to tube_row, or CORE_NIL when no lamp is
 * drawn (no lamps, or every diameter 0). */
core_ix tube_setup(struct fw *fw, const struct vw_view *v);

/* Who: pass 1, per row j after its faces: write TUBE_PIXEL into fline[i]
 * (and the tube's depth key into depth[i]) where a tube is nearer than
 * depth[i] (hsr.h's key of 1/z; 0 = nothing there). */
void tube_row(struct fw *fw, const struct vw_view *v, core_ix tubes, int j, uint16_t *fline,
              uint32_t *depth);

#endif
