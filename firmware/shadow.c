/*
 * shadow.c -- shadows from linear sources (PAPER.md 3.4-3.5.3): the public
 * face of volume.c (3.4.1), loops.c (3.4.2), sections.c (3.5.2) and
 * penumbra.c (3.5.3).
 *
 * Invariants:
 *  - shd_visible and shd_visible_point return the exact visible parts of the
 *    lamp's lit range (classify.h), up to fixed-point rounding: the
 *    polyhedra, loops and sections only decide which objects need the exact
 *    test of penumbra.c (and, for a pixel well inside an umbra section or
 *    umbra polyhedron, that none of the lamp is visible -- exact, as the
 *    umbra is V1 ∩ V2);
 *  - parts are sorted, disjoint, within the lit range, each s0 < s1;
 *  - SHD_DARK iff the lit range is empty; SHD_UMBRA iff it is not but no
 *    part is visible; SHD_LIT iff the one part is the whole lit range.
 *
 * Core: the state block and the polyhedra are CORE_LAMP, the loops
 * CORE_FRAME, the sections CORE_LINE (taken by shd_line after the caller's
 * own line blocks; the caller releases CORE_LINE after the line).
 */
#include "shadow.h"
#include "classify.h"
#include "core.h"
#include "fw.h"
#include "hw.h"
#include "io.h"
#include "loops.h"
#include "penumbra.h"
#include "scene.h"
#include "sections.h"
#include "volume.h"

/* The state block (fw->shadow), then nlamps polyhedra block indices. */
struct shd_ctl {
    uint16_t nlamps;
    core_ix loops;     /* CORE_FRAME loop block, or CORE_NIL */
    core_ix line;      /* this line's sections (CORE_LINE), or CORE_NIL */
    int16_t j;         /* the line they are for */
    uint32_t poly_words, loop_words;
};

static struct shd_ctl *shd_get(struct fw *fw)
{
    return (struct shd_ctl *)core_ptr(&fw->core, fw->shadow);
}

static core_ix *shd_vol(struct fw *fw)
{
    return (core_ix *)(shd_get(fw) + 1);
}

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
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps;
    uint32_t w = (uint32_t)(sizeof(struct shd_ctl) / 2) + nl;
    fw->shadow = core_alloc(&fw->core, CORE_LAMP, (w + 1) & ~1u, "shadow state");
    struct shd_ctl *st = shd_get(fw);
    st->nlamps = (uint16_t)nl;
    st->loops = CORE_NIL;
    st->line = CORE_NIL;
    st->j = -1;
    uint32_t poly = (w + 1) & ~1u;
    if (fw->switches & HW_SW_NO_SHADOWS) {
        io_measure(HW_MK_CORE_POLY, 0);
        io_measure(HW_MK_CORE_LOOPS, 0);
        return;
    }
    for (unsigned l = 0; l < nl; l++) {
        uint32_t vw;
        core_ix b = vol_build(fw, l, &vw);
        shd_vol(fw)[l] = b;
        poly += vw;
    }
    st = shd_get(fw);
    st->poly_words = poly;
    uint32_t lw = 0;
    if (!(fw->switches & HW_SW_PROBE) && fw->view != CORE_NIL) {
        core_ix lb = loop_build(fw, shd_vol(fw), &lw);
        st = shd_get(fw);
        st->loops = lb;
    }
    st->loop_words = lw;
    io_measure(HW_MK_CORE_POLY, poly);
    io_measure(HW_MK_CORE_LOOPS, lw);
}

void shd_line(struct fw *fw, int j)
{
    if (fw->shadow == CORE_NIL)
        return;
    struct shd_ctl *st = shd_get(fw);
    st->line = CORE_NIL;
    st->j = (int16_t)j;
    if (st->loops == CORE_NIL)
        return;
    core_ix sb = sec_line(fw, st->loops, j);
    st = shd_get(fw);
    st->line = sb;
}

static void shd_lamp(struct fw *fw, unsigned l, struct pen_lamp *pl)
{
    struct scn_lamp *la = scn_lamp(fw, l);
    pen_lamp_init(pl, &la->q1, &la->q2);
}

/* The exact 3D test against every object (penumbra.c). */
static enum shd_state shd_exact(struct fw *fw, unsigned l, unsigned skip, const struct fx_vec *p,
                                int32_t s0, int32_t s1, struct shd_part *parts, int *nparts)
{
    struct pen_lamp pl;
    shd_lamp(fw, l, &pl);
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
    enum cls_class c = cls_face(fw, l, f, &s0, &s1);
    if (c == CLS_C || s1 <= s0 || (fw->switches & HW_SW_NO_SHADOWS))
        return shd_whole(c, s0, s1, parts, nparts);
    unsigned own = scn_face(fw, f)->object;
    struct shd_ctl *st = fw->shadow ? shd_get(fw) : 0;
#ifdef SHD_BRUTE_FORCE /* diagnostic build: the exact test alone */
    if (st)
        return shd_exact(fw, l, own, p, s0, s1, parts, nparts);
#endif
    if (!st || st->loops == CORE_NIL || st->line == CORE_NIL)
        return shd_exact(fw, l, own, p, s0, s1, parts, nparts);
    unsigned n;
    const struct loop_entry *e = loop_list(fw, st->loops, l, f, &n);
    if (!e)
        return shd_exact(fw, l, own, p, s0, s1, parts, nparts);
    /* 3.5.2: the candidates at this pixel, umbra as soon as one says so */
    uint16_t *cand = sec_scratch(fw, st->line, st->loops);
    core_ix vb = shd_vol(fw)[l];
    unsigned nc = 0;
    for (unsigned k = 0; k < n; k++, e++) {
        int umbra = 0, pen;
        if (e->flags & LOOP_3D) {
            pen = vol_inside(fw, l, vb, e->obj, p, 0, 64);
            umbra = pen && vol_inside(fw, l, vb, e->obj, p, 1, -64);
        } else {
            pen = sec_pixel(fw, st->line, e->pair, i, &umbra);
            if (e->flags & LOOP_NO_UMBRA)
                umbra = 0;
        }
        if (umbra) {
            *nparts = 0;
            return SHD_UMBRA;
        }
        if (pen)
            cand[nc++] = e->obj;
    }
    if (nc == 0)
        return shd_whole(c, s0, s1, parts, nparts);
    struct pen_lamp pl;
    shd_lamp(fw, l, &pl);
    if (s1 > pl.len)
        s1 = pl.len;
    if (s0 < 0)
        s0 = 0;
    if (s1 <= s0) {
        *nparts = 0;
        return SHD_DARK;
    }
    return pen_visible(fw, &pl, p, s0, s1, cand, nc, own, parts, nparts);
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

core_ix shd_polyhedra(struct fw *fw, unsigned l)
{
    if (fw->shadow == CORE_NIL || l >= shd_get(fw)->nlamps)
        return CORE_NIL;
    return shd_vol(fw)[l];
}

core_ix shd_loops(struct fw *fw)
{
    return fw->shadow == CORE_NIL ? CORE_NIL : shd_get(fw)->loops;
}
