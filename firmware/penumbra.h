/*
 * penumbra.h -- illuminance in penumbra (PAPER.md 3.5.3, appendix 2-4): the
 * visible parts of a lamp seen from a point P.
 *
 * Per object V whose penumbra holds P, the part of the lamp hidden by V is
 * one interval of the lamp (the shadow volume of V from P is convex).  It is
 * found from the silhouette of V seen from P: each silhouette edge P_i P_i+1
 * spans the plane S_t = [P, P_i, P_i+1]; the lamp crosses it at
 * t = F_St(Q1) / (F_St(Q1) - F_St(Q2)) (app. 3-4), and the sign of the
 * denominator says which side stays visible.  The faces of V front to P
 * close the volume on the lamp's side (they matter only when the lamp runs
 * into V, case B).  The crossings of all objects, sorted from Q1, give the
 * invisibility count along the lamp; count zero = visible (Fig. 6).
 */
#ifndef SENKO_PENUMBRA_H
#define SENKO_PENUMBRA_H

#include <stdint.h>
#include "fixed.h"
#include "shadow.h"

struct fw;

/* The lamp as penumbra.c sees it: ends (metres Q16.16) and length (metres
 * Q8.24, fixed.h's lamp parameter, as every s here); s is measured from
 * q1, Q(s) = q1 + (s / len) (q2 - q1).  chunks, tables, pofs: the scene
 * tables (pen_lamp_of) when the caller has them in core, else 0
 * (pen_lamp_init); they only make the same answers faster.  A native
 * pointer into core: a pen_lamp lives on the stack only. */
struct pen_lamp {
    struct fx_vec q1, q2;  /* metres Q16.16 (the box test, the length) */
    struct fx_vec f1, f2;  /* the same ends in Q16.16 mm: the plane values
                              (a scene's lamp: as read, to 2^-16 mm) */
    int32_t len;
    const int16_t *chunks;
    const uint16_t *tables, *pofs; /* the tables, their object offsets (or 0) */
};

/* Tolerance: P within PEN_EPS (Q16.16, 0.24 mm) of V is taken as on its
 * surface (contact: a floor point at the foot of a box); V then hides what
 * lies inside its tangent cone at P.  A silhouette edge whose line passes
 * within PEN_EPS of P gives no plane (its neighbours bound the volume). */
#define PEN_EPS 16

/* Most objects one call of pen_visible takes; the crossings of more are
 * folded as it goes (see penumbra.c). */
#define PEN_MAX_CROSS 64

void pen_lamp_init(struct pen_lamp *pl, const struct fx_vec *q1, const struct fx_vec *q2);
/* pen_lamp_init of a scene's lamp, with its ends as read for the planes
 * and its length as the scene holds it (scene.h len) */
struct scn_lamp;
void pen_lamp_scene(struct pen_lamp *pl, const struct scn_lamp *la);

/* The point P is given in Q16.16 mm (2^-16 mm, the unit of the lamp's
 * ends f1, f2 and of illum.h: pass 2's ray point is held that finely; a
 * Q16.16-metre point is exactly 1000 times itself there), within the
 * scene's limits.
 *
 * The part of [lo, hi] of the lamp hidden from p by object obj: returns 1
 * and [*h0, *h1] (h0 < h1) when some is hidden, else 0.  Exact up to
 * rounding of the planes: the crossings' ratios are taken to 2^-30 (a
 * unit of Q8.24 per 64 m of lamp) and rounded to the unit, 60 nm. */
int pen_hidden(struct fw *fw, unsigned obj, const struct pen_lamp *pl, const struct fx_vec *p,
               int32_t lo, int32_t hi, int32_t *h0, int32_t *h1);

/* Visible parts of [lo, hi] seen from p, against the objects objs[0..n)
 * (object skip, if < nobjects, is left out: the receiver's own object).
 * Returns SHD_LIT (parts = the whole range), SHD_PENUMBRA or SHD_UMBRA.
 * When more than SHD_MAX_PARTS parts are visible, the smallest hidden gaps
 * are filled (documented approximation; never seen outside stress tests). */
enum shd_state pen_visible(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                           int32_t lo, int32_t hi, const uint16_t *objs, unsigned n,
                           unsigned skip, struct shd_part *parts, int *nparts);

/* The same against every object of the scene whose bounding box meets the
 * bounding box of the triangle p-q1-q2 (the lux meter's 3D test). */
enum shd_state pen_visible_all(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                               int32_t lo, int32_t hi, unsigned skip, struct shd_part *parts,
                               int *nparts);

/* The same, leaving out also the objects for which keep(ctx, obj) is 0
 * (the caller knows they hide nothing from p: eq. 7); keep = 0 keeps all.
 * Objects are visited in the same order, so the answer is that of
 * pen_visible_all whenever the left-out objects hide nothing. */
typedef int (*pen_keep_fn)(void *ctx, unsigned obj);
enum shd_state pen_visible_some(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                                int32_t lo, int32_t hi, unsigned skip, pen_keep_fn keep,
                                void *ctx, struct shd_part *parts, int *nparts);

/* The scene tables, a block the caller keeps in core (scene data: no eye;
 * valid while the scene is): each lamp's length (as pen_lamp_init finds
 * it); the chunk boxes: for each PEN_CHUNK consecutive objects (by
 * number), the union of their bounding boxes (millimetres); and, when
 * there is room, the plane of every polyhedron face as pen_hidden
 * evaluates it (normal and centroid, 12 words a face) and the faces across
 * its edges (a word an edge).  A chunk whose box
 * misses the triangle's box holds no object that pen_box_may_hide keeps,
 * so pen_visible_some steps over it: the same objects, in the same order.
 * pen_tables_words: the words the block takes given avail words to spare
 * (0: none; the face planes only within a quarter of avail); fill it with
 * that count.  It starts on an even word. */
#define PEN_CHUNK 16
uint32_t pen_tables_words(struct fw *fw, uint32_t avail);
void pen_tables_fill(struct fw *fw, void *blk, uint32_t words);
/* Lamp l of the scene as pen_lamp_init makes it from its ends, the length
 * taken from the tables blk of `words` words (filled by pen_tables_fill
 * with that count), and the tables set. */
void pen_lamp_of(struct fw *fw, const void *blk, uint32_t words, unsigned l, struct pen_lamp *pl);

/* Whether object obj's bounding box meets the bounding box of the triangle
 * p-q1-q2 (else it cannot hide any of the lamp from p). */
int pen_box_may_hide(struct fw *fw, unsigned obj, const struct pen_lamp *pl,
                     const struct fx_vec *p);

#endif
