/*
 * shadow.h -- shadows from linear sources (PAPER.md 3.4-3.5.3), as pass 2
 * and the lux meter use them.
 *
 * For each lamp and receiving point the question is: which parts of the
 * lamp's lit range (classify.h) can the point see?  Fully lit: the whole
 * range; umbra: none; penumbra: the parts left after quantitative
 * invisibility against the silhouettes of the objects whose penumbra holds
 * the point.
 */
#ifndef SENKO_SHADOW_H
#define SENKO_SHADOW_H

#include <stdint.h>
#include "fixed.h"

struct fw;

enum shd_state {
    SHD_LIT = 0,      /* whole lit range visible */
    SHD_PENUMBRA = 1, /* part of it visible */
    SHD_UMBRA = 2,    /* none of it visible (hidden by objects) */
    SHD_DARK = 3      /* no lit range at all (class c) */
};

struct shd_part {
    int32_t s0, s1;   /* metres Q8.24 (fixed.h's lamp parameter) from the
                         lamp's q1 end, s0 < s1 */
};
#define SHD_MAX_PARTS 16

/* Who: fw_main, once, after cls_prepare and the view set-up, before pass 1.
 * Builds the per-lamp shadow polyhedra (CORE_LAMP) and per-face loops
 * (CORE_FRAME). */
void shd_prepare(struct fw *fw);

/* Who: pass 2, at the start of scan line j, before it takes its own
 * CORE_LINE blocks (the caller releases CORE_LINE after the line).  Makes
 * the band of loops holding row j when the last one does not (which needs
 * no CORE_LINE block held and the band the newest block: otherwise the
 * line gets no sections, and every pixel the exact test), then the line's
 * sections and run state. */
void shd_line(struct fw *fw, int j);

/* Who: pass 2, when a run of pixels i0..i1 of face f starts on the current
 * line (a hint: the queries about f that follow concern those pixels, until
 * the next call; a query outside them is answered as well, only slower). */
void shd_run_range(struct fw *fw, unsigned f, int i0, int i1);

/* Who: pass 2, per pixel i of the current line whose visible face is f and
 * whose point on it is p (metres Q16.16: the candidate objects, eq. 7's
 * angle) and pf (the same point in Q16.16 mm, to 2^-16 mm: the exact test,
 * whose visible parts' ends move with P by the lamp-to-object
 * magnification): the visible parts of lamp l. */
enum shd_state shd_visible(struct fw *fw, unsigned l, unsigned f, int i, const struct fx_vec *p,
                           const struct fx_vec *pf, struct shd_part *parts, int *nparts);

/* Who: pass 2, after shd_line(j).  The largest i_end >= i such that every
 * pixel i..i_end of the current line whose visible face is f is certainly
 * SHD_LIT for lamp l with the whole lit range as its one part (no penumbra
 * or umbra section of the face's band list on the line covers it); i - 1
 * when pixel i itself needs shd_visible.  Conservative: from the line's
 * sections alone (no point needed). */
int shd_lit_until(struct fw *fw, unsigned l, unsigned f, int i);

/* The same bound, with two hints: *nosec = 1 when no pixel of face f on
 * this line can be cleared (no sections for it: no list in the band, no
 * run state, no lit range), else 0; *resume: the first pixel worth asking
 * again when i is not cleared (past the section holding it). */
int shd_lit_sections(struct fw *fw, unsigned l, unsigned f, int i, int *nosec, int *resume);

/* Who: the lux meter.  The same for any point p with unit normal n (Q2.30),
 * with no per-line state (3D tests against every object). */
enum shd_state shd_visible_point(struct fw *fw, unsigned l, const struct fx_vec *p,
                                 const struct fx_vec *n, struct shd_part *parts, int *nparts);

/* Diagnostics and tests: lamp l's polyhedra block (volume.h) and the loop
 * block (loops.h), CORE_NIL when not built. */
#include "core.h"
core_ix shd_polyhedra(struct fw *fw, unsigned l);
core_ix shd_loops(struct fw *fw);

#endif
