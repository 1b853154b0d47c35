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
    int32_t s0, s1;   /* metres Q16.16 from the lamp's q1 end, s0 < s1 */
};
#define SHD_MAX_PARTS 16

/* Who: fw_main, once, after cls_prepare and the view set-up, before pass 1.
 * Builds the per-lamp shadow polyhedra (CORE_LAMP) and per-face loops
 * (CORE_FRAME). */
void shd_prepare(struct fw *fw);

/* Who: pass 2, at the start of scan line j (after the caller took its own
 * CORE_LINE blocks; the caller releases CORE_LINE after the line). */
void shd_line(struct fw *fw, int j);

/* Who: pass 2, per pixel i of the current line whose visible face is f and
 * whose point on it is p (metres Q16.16): the visible parts of lamp l. */
enum shd_state shd_visible(struct fw *fw, unsigned l, unsigned f, int i, const struct fx_vec *p,
                           struct shd_part *parts, int *nparts);

/* Who: pass 2, after shd_line(j).  The largest i_end >= i such that every
 * pixel i..i_end of the current line whose visible face is f is certainly
 * SHD_LIT for lamp l with the whole lit range as its one part (no penumbra
 * or umbra section of the face's list on the line covers it, and the list
 * has no 3D entry); i - 1 when pixel i itself needs shd_visible.
 * Conservative: from the line's sections alone (no point needed). */
int shd_lit_until(struct fw *fw, unsigned l, unsigned f, int i);

/* The same bound from the sections alone, the 3D entries left aside:
 * *n3d is their number in face f's list (0: the bound is shd_lit_until's),
 * -1 when no pixel of face f on this line can be cleared (no sections for
 * it: no list, no run state, no lit range).  *resume (a hint only): the
 * first pixel worth asking again when i is not cleared (past the section
 * holding it). */
int shd_lit_sections(struct fw *fw, unsigned l, unsigned f, int i, int *n3d, int *resume);

/* Who: pass 2, after shd_lit_sections(l, f, ...) on this line.  1 when no
 * 3D entry of face f's list (lamp l) can hold a point of pass 2 between
 * pixels a and b of the current line (a <= b, neither ray grazing the face,
 * pa and pb their points as pass 2 computes them, eye the view's eye): then
 * the pixels a..b that shd_lit_sections clears are certainly SHD_LIT with
 * the whole range.  Conservative: pass 2's points lie within 1 unit per
 * coordinate of one segment, in order (shade.c, shade_graze), and the
 * polyhedra are intersections of half-spaces; an entry is cleared by a
 * plane that both ends are outside of by the tolerance plus twice that
 * rounding (ends farther than 32 m from the eye on an axis: not cleared). */
int shd_lit_segment(struct fw *fw, unsigned l, unsigned f, const struct fx_vec *eye,
                    const struct fx_vec *pa, const struct fx_vec *pb);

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
