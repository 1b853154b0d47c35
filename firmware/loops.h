/*
 * loops.h -- shadows on faces (PAPER.md 3.4.2): per lamp and face, the
 * objects that may shadow it, and for each its penumbra loop and umbra
 * loop in picture-plane coordinates, kept for a band of scan lines.
 *
 * Per frame (loop_build, once): for each face pass 1 draws that is of
 * class a or b for a lamp, the list of the objects V that may shadow it:
 * eq. 7 spans first, then the penumbra test (V must reach in front of the
 * face's plane and not be separated from the face by a plane of its
 * penumbra polyhedron).  An entry is one word of object number and state
 * and one word of the rows its loops cover, learnt the first time they
 * are made.
 *
 * Per band of scan lines (loop_band, as pass 2 comes to it): for every
 * face on the band's rows and each of its entries whose loops reach them,
 * the loops themselves.  The penumbra loop is the face cut down to V's
 * penumbra polyhedron widened by LOOP_TOL, the umbra loop the face cut
 * down to V's umbra polyhedron narrowed by LOOP_TOL (vol_clip), both then
 * cut to the view (in front of the eye, within two picture widths of its
 * axis) and projected, as their convex hulls.  This is the 3D section of
 * 3.5.2 done once per band instead of per line, for every face: it needs no
 * projection from a lamp end, so a class b face (the lamp crosses its
 * plane) and a lamp end nearer the face than V are no special case.  A
 * face whose loops cannot be made (too many vertices, a point that will
 * not project) gets no list in the band: the exact test at every pixel.
 *
 * Loop coordinates are int16 in 1/8 pixel (LOOP_SUB), pixel (i, j)'s
 * centre at (8i + 4, 8j + 4).  The lists are a CORE_FRAME block; the band
 * is the newest CORE_FRAME block, remade for each band (pass 2 holds no
 * CORE_LINE block then).  A band is as tall as its loops fit in the core
 * left after what pass 2's lines need (down to one row); when core runs
 * short for the lists, faces get none (the exact test against every
 * object): only speed is lost, never the picture.
 */
#ifndef SENKO_LOOPS_H
#define SENKO_LOOPS_H

#include <stdint.h>
#include "core.h"

struct fw;

#define LOOP_SUB 8          /* loop coordinates: 1/8 pixel */
/* Words the candidate lists leave free for passes 1 and 2 (shadow.c,
 * shd_keep_words adds 2048 + 32 a lamp; pass 1's own need, 3 a face + 3
 * lines, when larger).  2048, not 4096: every gate scene's smallest core
 * and its fit at every size from there to 3,000 words above are the same
 * at both, and the frames too; at 4096 office30 beside the 68020 image
 * (10,968 words of heap) got no lists at all. */
#define LOOP_RESERVE 2048
#define LOOP_TOL 128        /* Q16.16 (2 mm): the polyhedra widened / narrowed */

#define LOOP_NO_UMBRA 0x0002 /* penumbra loop only */
#define LOOP_CCW 0x0004     /* the penumbra loop runs counterclockwise on screen */
#define LOOP_UCCW 0x0008    /* the umbra loop does */

/* An entry of a band list. */
struct loop_entry {
    uint16_t obj;       /* the occluder */
    uint16_t flags;     /* LOOP_* */
    uint16_t pair;      /* index of this entry among the band's entries (its
                           slot in the per-line sections) */
    uint16_t data;      /* word offset of its loop data in the band block */
};

/* Loop data: np, nu, ymin, ymax (1/8 px, over both loops), then np points
 * (x, y) of the penumbra loop and nu of the umbra loop. */
struct loop_head {
    uint16_t np, nu;
    int16_t ymin, ymax;
};

/* The band block's header; face records follow (loops.c). */
struct loop_band {
    int16_t j0, j1;     /* rows j0 <= j < j1 */
    uint16_t npairs;    /* entries in the band */
    uint16_t maxlist;   /* longest band list */
    uint16_t nrec;      /* face records */
    uint16_t pad[3];
};

/* Who: shd_prepare, after the polyhedra (vol_blk[l] for each lamp), with
 * `keep` words to leave free (what passes 1 and 2 need beyond the band).
 * Returns the lists block; *words its size. */
core_ix loop_build(struct fw *fw, const core_ix *vol_blk, uint32_t keep, uint32_t *words);

/* Who: the shadow code at the start of scan line j, when its band does not
 * hold j and no CORE_LINE block is held: makes the band block for rows j..
 * (replacing *band, which must be CORE_NIL or the newest block), leaving
 * `reserve` words plus what the band's per-line sections and run state
 * need free.  Returns the band block (CORE_NIL: none could be made; then
 * every face takes the exact test). */
core_ix loop_band(struct fw *fw, core_ix lists, const core_ix *vol_blk, core_ix band, int j,
                  uint32_t reserve);

/* Words the per-line sections and the shadow run state take per band entry
 * and per list entry (for loop_band's reserve). */
#define LOOP_LINE_WORDS_PAIR 4u

/* The band list of lamp l and face f: *n entries, or NULL when the face has
 * none in the current band (not prepared, or not on the band's rows, or its
 * loops could not be made): the caller then uses the exact test against
 * every object. */
const struct loop_entry *loop_list(struct fw *fw, core_ix lists, unsigned l, unsigned f,
                                   unsigned *n);

/* The current band block of the lists (CORE_NIL: none). */
core_ix loop_band_of(struct fw *fw, core_ix lists);

/* The section of a loop on the horizontal band y0..y1 (1/8 px):
 * outer = 1: every x where the band meets the loop's inside (penumbra, a
 * superset); outer = 0: the x where the whole band is inside (umbra).
 * Returns 0 and [*x0, *x1] or -1 when empty. */
int loop_section(const int16_t *pts, unsigned n, int ccw, int y0, int y1, int outer, int32_t *x0,
                 int32_t *x1);

#endif
