/*
 * loops.h -- shadows on faces (PAPER.md 3.4.2): per lamp and face, the
 * objects that may shadow it, and for each its penumbra loop and virtual
 * umbra loop in picture-plane coordinates.
 *
 * For each face front to the eye and of class a or b, and each object V
 * (not the face's own): eq. 7 spans first, then the penumbra test (V must
 * reach in front of the face's plane and not be separated from the face by
 * a plane of its penumbra polyhedron).  A surviving V is an entry of the
 * face's list.  Its loops are the polyhedra's vertices projected onto the
 * face's plane from the matching lamp end (app. 3-4) and then onto the
 * picture: case A penumbra loop C1'[P_L..P_R] + C2'[P_R..P_L] -- stored as
 * the convex hull of C1' and C2', which is that loop when the face lies
 * beyond V and stays a superset of the shadow when V reaches behind the
 * face's plane --, virtual umbra loop C1'[P_R..P_L] + C2'[P_L..P_R]
 * (possibly twisted); case B C1' and C2'.  When a lamp end is not farther from the plane than a vertex to
 * project (or a point falls behind the eye or off the int16 range), the
 * entry keeps only the object's number: LOOP_3D, tested in 3D at scan time
 * (3.5.2).  When V reaches behind the face's plane the umbra loop is not
 * used (the projection would claim shadow from parts of V behind the face).
 *
 * Loop coordinates are int16 in 1/8 pixel (LOOP_SUB), pixel (i, j)'s centre
 * at (8i + 4, 8j + 4).  Lifetime CORE_FRAME, one block.  When core runs
 * short (less than LOOP_RESERVE + 3 words a face, for passes 1 and 2, plus
 * the per-line sections would stay free) entries are stored as LOOP_3D,
 * then faces get no list (the exact test against every object), then no
 * block is built at all: only speed is lost, never the picture.
 */
#ifndef SENKO_LOOPS_H
#define SENKO_LOOPS_H

#include <stdint.h>
#include "core.h"

struct fw;

#define LOOP_SUB 8          /* loop coordinates: 1/8 pixel */
#define LOOP_RESERVE 4096   /* words left free for passes 1 and 2 (+3 a face) */

#define LOOP_3D 0x0001      /* no loops: 3D test at scan time */
#define LOOP_NO_UMBRA 0x0002 /* penumbra loop only */
#define LOOP_CCW 0x0004     /* the penumbra loop runs counterclockwise on screen */
#define LOOP_UCCW 0x0008    /* the umbra loop does (as C1' does) */

struct loop_entry {
    uint16_t obj;       /* the occluder */
    uint16_t flags;     /* LOOP_* */
    uint16_t pair;      /* index of this entry among all entries with loops
                           (its slot in the per-line sections) */
    uint16_t data;      /* word offset of its loop data in the block */
};

/* Loop data: np, nu, ymin, ymax (1/8 px, over both loops), then np points
 * (x, y) of the penumbra loop and nu of the umbra loop. */
struct loop_head {
    uint16_t np, nu;
    int16_t ymin, ymax;
};

/* The block: header, then nlamps x nfaces list offsets (0: no list; the
 * face was not prepared, see loop_list), then lists (count, entries). */
struct loop_block {
    uint16_t nlamps, nfaces;
    uint16_t npairs;    /* entries with loops */
    uint16_t maxlist;   /* longest list */
    uint16_t ntable;    /* 1 */
    uint16_t pad[3];
};

/* Who: shd_prepare, after the polyhedra (vol_blk[l] for each lamp).
 * Returns the block; *words its size. */
core_ix loop_build(struct fw *fw, const core_ix *vol_blk, uint32_t *words);

/* The list of lamp l and face f: *n entries, or NULL when the face was not
 * prepared (not front to the eye, or class c): the caller then uses the
 * exact test against every object. */
const struct loop_entry *loop_list(struct fw *fw, core_ix blk, unsigned l, unsigned f,
                                   unsigned *n);

/* The section of a loop on the horizontal band y0..y1 (1/8 px):
 * outer = 1: every x where the band meets the loop's inside (penumbra, a
 * superset); outer = 0: the x where the whole band is inside (umbra, the
 * paper's cut: for every segment crossing the line, the part to its left is
 * cut away).  Returns 0 and [*x0, *x1] or -1 when empty. */
int loop_section(const int16_t *pts, unsigned n, int ccw, int y0, int y1, int outer, int32_t *x0,
                 int32_t *x1);

#endif
