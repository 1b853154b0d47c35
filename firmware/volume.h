/*
 * volume.h -- penumbra and umbra polyhedra (PAPER.md 3.4.1, appendix 2) per
 * lamp and object, and the cylindrical angle spans of eq. 7.
 *
 * C1, C2: the silhouettes of object V seen from the lamp ends Q1, Q2
 * (clockwise seen from the end).  Case A (the lamp's line misses V): the
 * critical vertices P_L (eq. 4: V on the positive side of [Q1, Q2, P_L]) and
 * P_R (eq. 5) lie on both; the penumbra polyhedron is bounded by the planes
 * [Q1, C1 edges from P_L to P_R], [Q2, C2 edges from P_R to P_L], the planes
 * [Q2, Q1, P_L] and [Q1, Q2, P_R], and V's class-a faces; the umbra
 * polyhedron by [Q1, C1 edges from P_R to P_L], [Q2, C2 edges from P_L to
 * P_R] and V's class-a/b faces.  Case B (the line meets V beyond the lamp):
 * after the swap of eq. 6 (Q1 the end nearer V), the penumbra polyhedron is
 * the shadow volume from Q1 ([Q1, C1 edges] and V's faces front to Q1), the
 * umbra polyhedron that from Q2.  When the lamp segment itself meets V (or a
 * silhouette is degenerate) V is VOL_THROUGH: every point may be in its
 * penumbra and none is known in umbra; the exact test decides.
 *
 * Storage ("or better" than appendix 2's two vertex-number lists, which
 * repeat every vertex): C1 and C2 once each, with the positions of P_L and
 * P_R in both -- the penumbra list of appendix 2 is C1[iL1..iR1] +
 * C2[iR2..iL2], the umbra list C1[iR1..iL1] + C2[iL2..iR2].  Vertex numbers
 * are bytes when the object has at most 256 vertices.  One block of
 * lifetime CORE_LAMP per lamp: an offset table (one word per object), then
 * the records.
 */
#ifndef SENKO_VOLUME_H
#define SENKO_VOLUME_H

#include <stdint.h>
#include "core.h"
#include "fixed.h"

struct fw;

enum vol_case {
    VOL_NONE = 0,    /* V casts no shadow (no face front to either end) */
    VOL_A = 1,       /* the lamp's line misses V */
    VOL_B = 2,       /* the line meets V beyond the lamp (eq. 6 swap applied) */
    VOL_THROUGH = 3  /* the segment meets V, or a degenerate silhouette */
};

/* Record header (words); vertex numbers follow. */
struct vol_rec {
    uint8_t vcase;      /* enum vol_case */
    uint8_t swap;       /* 1: Q1 and Q2 exchanged (case B, eq. 6) */
    uint8_t wide;       /* 1: vertex numbers are words, else bytes */
    uint8_t pad;
    uint16_t n1, n2;    /* vertices of C1, C2 */
    uint16_t il1, ir1;  /* positions of P_L, P_R in C1 (case A) */
    uint16_t il2, ir2;  /* ... in C2 */
    uint16_t gl, gw;    /* eq. 7 span: start angle and width around the lamp
                           axis, binary angle (65536 = 2 pi); gw = 0xFFFF:
                           all around (case B / through) */
};

/* Who: shd_prepare, once per lamp, after cls_prepare.  Builds lamp l's
 * block and returns its index; *words gets its size. */
core_ix vol_build(struct fw *fw, unsigned l, uint32_t *words);

/* The record of object o in lamp block blk. */
const struct vol_rec *vol_get(struct fw *fw, core_ix blk, unsigned o);

/* Vertex k (0 <= k < n1 + n2; C1 first) of a record. */
unsigned vol_vertex(const struct vol_rec *r, unsigned k);

/* Whether point p is inside (by at least -tol: tol > 0 widens, tol < 0
 * shrinks; Q16.16 metres) the penumbra (umbra = 0) or umbra (umbra = 1)
 * polyhedron of object o for lamp l.  VOL_THROUGH: penumbra always,
 * umbra never; VOL_NONE: neither. */
int vol_inside(struct fw *fw, unsigned l, core_ix blk, unsigned o, const struct fx_vec *p,
               int umbra, int32_t tol);

/* The convex polygon pts[0..n) (metres Q16.16, on one plane) cut down to
 * the penumbra (umbra = 0) or umbra (umbra = 1) polyhedron of object o for
 * lamp l, widened (tol > 0) or narrowed (tol < 0, Q16.16) by the planes
 * vol_inside uses with that tolerance, in place (tmp: scratch of max
 * points).  Returns the vertex count left (0: nothing), or -1 when the
 * polygon would have more than max vertices.  VOL_THROUGH: the whole
 * polygon (penumbra), nothing (umbra); VOL_NONE: nothing.  A cut point is
 * within 1 unit per coordinate of the exact one, so after k cuts the
 * polygon's boundary is within about 2k units of the exact cut's: the
 * caller's tolerance covers it (loops.c, LOOP_TOL). */
int vol_clip(struct fw *fw, unsigned l, core_ix blk, unsigned o, int umbra, int32_t tol,
             struct fx_vec *pts, int n, struct fx_vec *tmp, int max);

/* One cut of the convex polygon pts[0..n): keep where the plane's value
 * (g[k] at vertex k, linear along the polygon's plane) is >= h.  Returns
 * the count left (0 when fewer than 3), -1 when more than max (tmp:
 * scratch of max points).  Cut points are within 1 unit per coordinate of
 * the exact ones (plus 2^-30 of the edge). */
int vol_clip_plane(struct fx_vec *pts, int n, const int64_t *g, int64_t h, struct fx_vec *tmp,
                   int max);

/* Whether face f (global) may meet object o's penumbra polyhedron (a
 * conservative separating-plane test: 0 means certainly not). */
int vol_face_may_meet(struct fw *fw, unsigned l, core_ix blk, unsigned o, unsigned f);

/* Eq. 7 at a point (3.4.2, Fig. 3): light from the lamp to p travels in
 * the half-plane through the lamp's axis and p, so an object whose span
 * does not hold p's angle hides nothing of the lamp from p.
 * vol_frame_of_lamp: the reference directions the spans are measured from
 * (those of vol_build).  vol_point_gamma: p's binary angle, or 0 when p is within VOL_PT_NEAR of
 * the axis (there the angle is not to be trusted: no test).
 * vol_span_holds: 0 when o's span, widened by VOL_PT_MARGIN, does not hold
 * angle g (always 1 for objects not of case A).  The margin (64/65536 of a
 * turn, 6.1 mrad) covers the millimetre-to-Q16.16 rounding of the span's
 * vertices (7.6 um) for vertices from 1.3 mm of the axis on, and the
 * contact tolerance of penumbra.c (0.24 mm) at 4 cm from the axis. */
#define VOL_PT_NEAR 3277   /* Q16.16: 5 cm, on either reference direction */
#define VOL_PT_MARGIN 64
struct vol_frame {
    struct fx_vec ev, eh; /* unit vectors (Q2.30) normal to the axis: angle 0, pi/2 */
};
void vol_frame_of_lamp(struct fw *fw, unsigned l, struct vol_frame *fr);
int vol_point_gamma(struct fw *fw, unsigned l, const struct vol_frame *fr, const struct fx_vec *p,
                    uint16_t *g);
int vol_span_holds(struct fw *fw, core_ix blk, unsigned o, uint16_t g);
/* The same on a record (vol_get). */
static inline int vol_rec_span_holds(const struct vol_rec *r, uint16_t g)
{
    if (r->vcase != VOL_A || r->gw == 0xFFFF)
        return 1;
    uint32_t w = (uint32_t)r->gw + 2u * VOL_PT_MARGIN;
    if (w >= 0x10000u)
        return 1;
    return (uint16_t)(g - (uint16_t)(r->gl - VOL_PT_MARGIN)) <= w;
}

/* Eq. 7: 0 when the angle spans of objects a and b around lamp l's axis do
 * not overlap (then neither can shadow the other). */
int vol_spans_overlap(const struct vol_rec *a, const struct vol_rec *b);

#endif
