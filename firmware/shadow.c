/*
 * shadow.c -- shadows from linear sources (PAPER.md 3.4-3.5.3): the public
 * face of volume.c (3.4.1), loops.c (3.4.2), sections.c (3.5.2) and
 * penumbra.c (3.5.3).
 *
 * Invariants:
 *  - shd_visible and shd_visible_point return the exact visible parts of the
 *    lamp's lit range (classify.h), up to fixed-point rounding: every
 *    acceleration (polyhedra, loops, sections) only decides which objects
 *    need the exact test, never the answer itself.
 *  - parts are sorted, disjoint, within the lit range, each s0 < s1.
 *  - SHD_DARK iff the lit range is empty; SHD_UMBRA iff it is not but no
 *    part is visible; SHD_LIT iff the one part is the whole lit range.
 */
#include "shadow.h"
#include "classify.h"
#include "core.h"
#include "fw.h"
#include "hw.h"
#include "penumbra.h"
#include "scene.h"

/* The whole lit range as one part (or none). */
static enum shd_state shd_whole(int cls, int32_t s0, int32_t s1, struct shd_part *parts,
                                int *nparts)
{
    if (cls == CLS_C || s1 <= s0) {
        *nparts = 0;
        return SHD_DARK;
    }
    parts[0].s0 = s0;
    parts[0].s1 = s1;
    *nparts = 1;
    return SHD_LIT;
}

void shd_prepare(struct fw *fw)
{
    fw->shadow = CORE_NIL;
}

void shd_line(struct fw *fw, int j)
{
    (void)fw;
    (void)j;
}

/* The exact 3D test against every object (penumbra.c). */
static enum shd_state shd_exact(struct fw *fw, unsigned l, unsigned skip, const struct fx_vec *p,
                                int32_t s0, int32_t s1, struct shd_part *parts, int *nparts)
{
    struct scn_lamp *la = scn_lamp(fw, l);
    struct pen_lamp pl;
    pen_lamp_init(&pl, &la->q1, &la->q2);
    if (s1 > pl.len)
        s1 = pl.len;
    if (s0 < 0)
        s0 = 0;
    if (s1 <= s0) {
        *nparts = 0;
        return SHD_DARK;
    }
    return pen_visible_all(fw, &pl, p, s0, s1, skip, parts, nparts);
}

enum shd_state shd_visible(struct fw *fw, unsigned l, unsigned f, int i, const struct fx_vec *p,
                           struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    (void)i;
    enum cls_class c = cls_face(fw, l, f, &s0, &s1);
    if (c == CLS_C || s1 <= s0 || (fw->switches & HW_SW_NO_SHADOWS))
        return shd_whole(c, s0, s1, parts, nparts);
    return shd_exact(fw, l, scn_face(fw, f)->object, p, s0, s1, parts, nparts);
}

enum shd_state shd_visible_point(struct fw *fw, unsigned l, const struct fx_vec *p,
                                 const struct fx_vec *n, struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    enum cls_class c = cls_clip(fw, l, p, n, &s0, &s1);
    if (c == CLS_C || s1 <= s0 || (fw->switches & HW_SW_NO_SHADOWS))
        return shd_whole(c, s0, s1, parts, nparts);
    return shd_exact(fw, l, 0xFFFFu, p, s0, s1, parts, nparts);
}
