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
 *    part is visible; SHD_LIT iff the one part is the whole lit range;
 *  - shd_lit_until / shd_lit_sections claim a pixel only where shd_visible
 *    would take one of its SHD_LIT exits with the whole range: outside
 *    every active section of the face's band list on the line
 *    (tests/test_shadow.c checks every claimed pixel).
 *
 * Core: the state block and the polyhedra are CORE_LAMP, the lists (loops.h)
 * and penumbra.c's scene tables (shd_pen_tables) CORE_FRAME, the band of
 * loops the newest CORE_FRAME block (remade by shd_line when the line is
 * past it, with no CORE_LINE block held), the sections and run state
 * CORE_LINE (the caller releases CORE_LINE after the line).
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

/* The state block (fw->shadow), then nlamps polyhedra block indices, then
 * nlamps eq. 7 frames. */
struct shd_ctl {
    uint16_t nlamps;
    core_ix loops;     /* CORE_FRAME lists block (loops.h), or CORE_NIL */
    core_ix line;      /* this line's sections (CORE_LINE), or CORE_NIL */
    int16_t j;         /* the line they are for */
    uint32_t poly_words, loop_words;
    core_ix runs;      /* this line's run state (CORE_LINE), or CORE_NIL */
    uint16_t run_words; /* words a lamp in it */
    core_ix pen;       /* CORE_FRAME penumbra tables (penumbra.h), or CORE_NIL */
    int16_t rf, ri0, ri1; /* pass 2's run of face rf on this line: pixels ri0..ri1 */
    uint16_t pad[3];
};

/* Per lamp, in a CORE_LINE block after the sections (when core allows):
 * the face of the current run of pixels on this line and what holds for
 * every pixel of that face between columns w0 and w1 -- its lit range, and
 * which of its list's entries have a section there (the others can
 * neither put such a pixel in penumbra nor in umbra), with the union of
 * those sections.  A pixel outside the union is lit at the cost of a
 * comparison: the paper's point of per-line sections.  The columns are
 * pass 2's run of the face when it told them (shd_run_range), else the
 * whole line. */
struct shd_run {
    int16_t f;          /* the face, -1: none yet */
    uint16_t n;         /* active entries (idx[]) */
    int16_t w0;         /* the columns (1/8 px) it holds for */
    uint16_t nolist;    /* 1: the face has no list (the exact test) */
    int16_t x0, x1;     /* union of the active sections, 1/8 px (x0 > x1: none) */
    int16_t cls;        /* cls_face of (l, f) */
    int16_t w1;
    int32_t s0, s1;     /* its lit range */
    uint16_t idx[];     /* positions in the list, ascending (maxlist) */
};

static struct shd_ctl *shd_get(struct fw *fw)
{
    return (struct shd_ctl *)core_ptr(&fw->core, fw->shadow);
}

static core_ix *shd_vol(struct fw *fw)
{
    return (core_ix *)(shd_get(fw) + 1);
}

/* After the nlamps block indices: each lamp's eq. 7 frame (volume.h). */
static uint32_t shd_frames_at(unsigned nl)
{
    return ((uint32_t)(sizeof(struct shd_ctl) / 2) + nl + 1u) & ~1u;
}

static struct vol_frame *shd_frame(struct fw *fw, unsigned l)
{
    return (struct vol_frame *)(void *)((uint16_t *)shd_get(fw) +
                                        shd_frames_at(shd_get(fw)->nlamps)) + l;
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

/* Core the lists leave free: what pass 1 needs (its row list and lines),
 * or pass 2 (its lines, thresholds and the smallest band), whichever is
 * more. */
static uint32_t shd_keep_words(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    uint32_t pass1 = 3u * sc->nfaces + 3u * HW_DSP_WIDTH + 64u;
    uint32_t pass2 = LOOP_RESERVE + 2048u + 32u * sc->nlamps;
    return pass1 > pass2 ? pass1 : pass2;
}

/* What the band leaves free for the caller's line blocks and the run state
 * (loops.c adds the sections and the lists' share of the runs). */
static uint32_t shd_line_words(struct fw *fw)
{
    return 2u * HW_DSP_WIDTH + 64u +
           ((uint32_t)(sizeof(struct shd_run) / 2) + 16u) * scn_get(fw)->nlamps;
}

/* penumbra.c's scene tables (penumbra.h), when core allows (else
 * pen_lamp_init and the plain scan: same answers). */
static void shd_pen_tables(struct fw *fw)
{
    uint32_t fr = core_free_words(&fw->core), res = shd_keep_words(fw) + 64u;
    uint32_t w = fr > res ? pen_tables_words(fw, fr - res) : 0;
    if (w == 0)
        return;
    core_ix b = core_alloc(&fw->core, CORE_FRAME, w, "penumbra tables");
    pen_tables_fill(fw, core_ptr(&fw->core, b), w);
    shd_get(fw)->pen = b;
}

void shd_prepare(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps;
    uint32_t w = shd_frames_at(nl) + (uint32_t)(sizeof(struct vol_frame) / 2) * nl;
    fw->shadow = core_alloc(&fw->core, CORE_LAMP, (w + 1) & ~1u, "shadow state");
    struct shd_ctl *st = shd_get(fw);
    st->nlamps = (uint16_t)nl;
    st->loops = CORE_NIL;
    st->line = CORE_NIL;
    st->j = -1;
    st->runs = CORE_NIL;
    st->run_words = 0;
    st->pen = CORE_NIL;
    st->rf = -1;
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
        vol_frame_of_lamp(fw, l, shd_frame(fw, l));
        poly += vw;
    }
    st = shd_get(fw);
    st->poly_words = poly;
    uint32_t lw = 0;
    /* the penumbra tables before the loops, which take all the core the
     * reserve leaves when it is short (grid256): 2 words a lamp and 6 for
     * every PEN_CHUNK objects save more than the few list entries they
     * displace (the face planes only when core is ample) */
    shd_pen_tables(fw);
    st = shd_get(fw);
    if (!(fw->switches & HW_SW_PROBE) && fw->view != CORE_NIL) {
        core_ix lb = loop_build(fw, shd_vol(fw), shd_keep_words(fw), &lw);
        st = shd_get(fw);
        st->loops = lb;
    }
    st = shd_get(fw);
    st->loop_words = lw;
    io_measure(HW_MK_CORE_POLY, poly);
    io_measure(HW_MK_CORE_LOOPS, lw);
}

/* loop_band, in its own overlay: the band's loops are made once per band,
 * and their code need not share core with pass 2's.  Resident (tools/
 * fw_overlays.py keeps it so); its callers are pass 2 and lux-meter code,
 * so it brings their overlay back before it returns.  On the host both
 * hw_overlay calls do nothing. */
core_ix shd_band_load(struct fw *fw, core_ix lists, const core_ix *vol_blk, core_ix band, int j,
                      uint32_t keep);
core_ix shd_band_load(struct fw *fw, core_ix lists, const core_ix *vol_blk, core_ix band, int j,
                      uint32_t keep)
{
    hw_overlay(HW_OV_BAND);
    core_ix bb = loop_band(fw, lists, vol_blk, band, j, keep);
    hw_overlay(HW_OV_PASS2);
    return bb;
}

void shd_line(struct fw *fw, int j)
{
    if (fw->shadow == CORE_NIL)
        return;
    struct shd_ctl *st = shd_get(fw);
    st->line = CORE_NIL;
    st->j = (int16_t)j;
    st->rf = -1;
    if (st->loops == CORE_NIL)
        return;
    /* the band of loops holding row j: remade when j is past it and it can
     * be (no CORE_LINE block held, the band the newest block); else no
     * sections on this line (the exact test at every pixel) */
    core_ix bb = loop_band_of(fw, st->loops);
    const struct loop_band *bh = bb ? (const struct loop_band *)core_ptr(&fw->core, bb) : 0;
    if (!bh || j < bh->j0 || j >= bh->j1) {
        const struct core *c = &fw->core;
        if (c->life_last[CORE_LINE] != 0 ||
            (bb != CORE_NIL && c->last + CORE_HDR_WORDS != bb))
            return;
        bb = shd_band_load(fw, st->loops, shd_vol(fw), bb, j, shd_line_words(fw));
        st = shd_get(fw);
        if (bb == CORE_NIL)
            return;
        bh = (const struct loop_band *)core_ptr(&fw->core, bb);
        if (j < bh->j0 || j >= bh->j1)
            return;
    }
    core_ix sb = sec_line(fw, st->loops, j);
    st = shd_get(fw);
    st->line = sb;
    st->runs = CORE_NIL;
    /* the run state, if core allows (else every pixel walks its list) */
    uint32_t rw = ((uint32_t)(sizeof(struct shd_run) / 2) + bh->maxlist + 1u) & ~1u;
    uint32_t w = rw * st->nlamps;
    if (w == 0 || rw > 0xFFFFu || core_free_words(&fw->core) < w + 64u)
        return;
    core_ix rb = core_alloc(&fw->core, CORE_LINE, w, "shadow runs");
    st = shd_get(fw);
    st->runs = rb;
    st->run_words = (uint16_t)rw;
    uint16_t *r = (uint16_t *)core_ptr(&fw->core, rb);
    for (unsigned l = 0; l < st->nlamps; l++)
        ((struct shd_run *)(void *)(r + l * rw))->f = -1;
}

void shd_run_range(struct fw *fw, unsigned f, int i0, int i1)
{
    if (fw->shadow == CORE_NIL)
        return;
    struct shd_ctl *st = shd_get(fw);
    st->rf = (int16_t)f;
    st->ri0 = (int16_t)i0;
    st->ri1 = (int16_t)i1;
}

/* Lamp l's run state, or 0. */
static struct shd_run *shd_run_of(struct fw *fw, const struct shd_ctl *st, unsigned l)
{
    if (!st || st->runs == CORE_NIL)
        return 0;
    return (struct shd_run *)(void *)((uint16_t *)core_ptr(&fw->core, st->runs) +
                                      l * st->run_words);
}

/* Whether the run state holds for face f at column x (1/8 px). */
static int shd_run_holds(const struct shd_run *run, unsigned f, int x)
{
    return run->f == (int)f && run->w0 <= x && x <= run->w1;
}

/* Start a run of face f (class c, lit range s0..s1, not empty) at pixel i:
 * for pass 2's run of f when it holds i, else for the whole line. */
static void shd_run_fill(struct fw *fw, const struct shd_ctl *st, struct shd_run *run,
                         unsigned l, unsigned f, int i, enum cls_class c, int32_t s0,
                         int32_t s1)
{
    unsigned n;
    const struct loop_entry *e = loop_list(fw, st->loops, l, f, &n);
    const int16_t *sd = (const int16_t *)core_ptr(&fw->core, st->line);
    int x0 = INT16_MAX, x1 = INT16_MIN, w0 = INT16_MIN, w1 = INT16_MAX;
    if (st->rf == (int)f && st->ri0 <= i && i <= st->ri1) {
        w0 = LOOP_SUB * st->ri0 + LOOP_SUB / 2;
        w1 = LOOP_SUB * st->ri1 + LOOP_SUB / 2;
    }
    run->f = (int16_t)f;
    run->w0 = (int16_t)w0;
    run->w1 = (int16_t)w1;
    run->cls = (int16_t)c;
    run->s0 = s0;
    run->s1 = s1;
    run->nolist = e == 0;
    run->n = 0;
    for (unsigned k = 0; e && k < n; k++) {
        /* sections.h: p0, p1, u0, u1; the umbra one is set only with the
         * penumbra one, and within it (so the penumbra one decides) */
        const int16_t *d = sd + 4 * e[k].pair;
        if (d[0] > d[1] || d[1] < w0 || d[0] > w1)
            continue;
        run->idx[run->n++] = (uint16_t)k;
        if (d[0] < x0)
            x0 = d[0];
        if (d[1] > x1)
            x1 = d[1];
        if (d[2] <= d[3]) {
            if (d[2] < x0)
                x0 = d[2];
            if (d[3] > x1)
                x1 = d[3];
        }
    }
    run->x0 = (int16_t)x0;
    run->x1 = (int16_t)x1;
}

/* Lamp l for penumbra.c, and the range [s0, s1] clamped to the lamp:
 * returns 0 when nothing of it is left. */
static int shd_lamp(struct fw *fw, unsigned l, struct pen_lamp *pl, int32_t *s0, int32_t *s1)
{
    core_ix pt = fw->shadow != CORE_NIL ? shd_get(fw)->pen : CORE_NIL;
    if (pt != CORE_NIL) {
        pen_lamp_of(fw, core_ptr(&fw->core, pt), core_size(&fw->core, pt), l, pl);
    } else {
        pen_lamp_scene(pl, scn_lamp(fw, l));
    }
    if (*s1 > pl->len)
        *s1 = pl->len;
    if (*s0 < 0)
        *s0 = 0;
    return *s1 > *s0;
}

/* The exact 3D test against every object (penumbra.c), at pf (Q16.16 mm). */
static enum shd_state shd_exact(struct fw *fw, unsigned l, unsigned skip, const struct fx_vec *pf,
                                int32_t s0, int32_t s1, struct shd_part *parts, int *nparts)
{
    struct pen_lamp pl;
    if (!shd_lamp(fw, l, &pl, &s0, &s1)) {
        *nparts = 0;
        return SHD_DARK;
    }
    return pen_visible_all(fw, &pl, pf, s0, s1, skip, parts, nparts);
}

/* p's angle around lamp l's axis (eq. 7), found when first needed. */
struct shd_gam {
    struct fw *fw;
    core_ix vb;
    const uint16_t *vbase; /* shd_exact_spans: vb's words */
    int state;  /* 0 not yet, 1 g valid, -1 p too near the axis */
    uint16_t g;
};

static int shd_gam_get(struct shd_gam *ga, unsigned l, const struct fx_vec *p)
{
    if (ga->state == 0)
        ga->state = vol_point_gamma(ga->fw, l, shd_frame(ga->fw, l), p, &ga->g) ? 1 : -1;
    return ga->state > 0;
}

static int shd_keep(void *ctx, unsigned obj)
{
    struct shd_gam *ga = (struct shd_gam *)ctx;
    /* vol_get on the block's offset table (0: no record, VOL_THROUGH) */
    uint16_t off = ga->vbase[obj];
    return !off || vol_rec_span_holds((const struct vol_rec *)(const void *)(ga->vbase + off),
                                      ga->g);
}

/* A face without a list: the exact test against every object, less those
 * whose eq. 7 span does not hold p's angle (they hide nothing from p). */
static enum shd_state shd_exact_spans(struct fw *fw, unsigned l, unsigned skip,
                                      const struct fx_vec *p, const struct fx_vec *pf,
                                      int32_t s0, int32_t s1, struct shd_part *parts,
                                      int *nparts)
{
    struct shd_gam ga;
    ga.fw = fw;
    ga.vb = shd_vol(fw)[l];
    ga.state = 0;
    if (ga.vb == CORE_NIL || !shd_gam_get(&ga, l, p))
        return shd_exact(fw, l, skip, pf, s0, s1, parts, nparts);
    ga.vbase = (const uint16_t *)core_ptr(&fw->core, ga.vb);
    struct pen_lamp pl;
    if (!shd_lamp(fw, l, &pl, &s0, &s1)) {
        *nparts = 0;
        return SHD_DARK;
    }
    return pen_visible_some(fw, &pl, pf, s0, s1, skip, shd_keep, &ga, parts, nparts);
}

enum shd_state shd_visible(struct fw *fw, unsigned l, unsigned f, int i, const struct fx_vec *p,
                           const struct fx_vec *pf, struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    struct shd_ctl *st = fw->shadow ? shd_get(fw) : 0;
    struct shd_run *run = shd_run_of(fw, st, l);
    enum cls_class c;
    int x = LOOP_SUB * i + LOOP_SUB / 2;
    if (run && run->f == (int)f) {
        c = (enum cls_class)run->cls;
        s0 = run->s0;
        s1 = run->s1;
    } else {
        c = cls_face(fw, l, f, &s0, &s1);
    }
    if (c == CLS_C || s1 <= s0 || (fw->switches & HW_SW_NO_SHADOWS))
        return shd_whole(c, s0, s1, parts, nparts);
    unsigned own = scn_face(fw, f)->object;
#ifdef SHD_BRUTE_FORCE /* diagnostic build: the exact test alone */
    if (st)
        return shd_exact(fw, l, own, pf, s0, s1, parts, nparts);
#endif
    if (!st || st->loops == CORE_NIL || st->line == CORE_NIL)
        return shd_exact(fw, l, own, pf, s0, s1, parts, nparts);
    unsigned n;
    const struct loop_entry *e;
    if (run) {
        if (!shd_run_holds(run, f, x))
            shd_run_fill(fw, st, run, l, f, i, c, s0, s1);
        if (run->nolist)
            return shd_exact_spans(fw, l, own, p, pf, s0, s1, parts, nparts);
        if (x < run->x0 || x > run->x1)
            return shd_whole(c, s0, s1, parts, nparts); /* no section here */
        e = loop_list(fw, st->loops, l, f, &n);
        n = run->n;
    } else {
        e = loop_list(fw, st->loops, l, f, &n);
        if (!e)
            return shd_exact_spans(fw, l, own, p, pf, s0, s1, parts, nparts);
    }
    /* 3.5.2: the candidates at this pixel, umbra as soon as one says so
     * (in list order: the run's idx[] is ascending) */
    uint16_t *cand = sec_scratch(fw, st->line, st->loops);
    const int16_t *sd = (const int16_t *)core_ptr(&fw->core, st->line);
    unsigned nc = 0;
    for (unsigned k = 0; k < n; k++) {
        const struct loop_entry *ek = run ? e + run->idx[k] : e + k;
        /* sections.h: p0, p1, u0, u1 (no umbra section for LOOP_NO_UMBRA) */
        const int16_t *d = sd + 4 * ek->pair;
        if (x < d[0] || x > d[1])
            continue;
        if (d[2] <= x && x <= d[3]) {
            *nparts = 0;
            return SHD_UMBRA;
        }
        cand[nc++] = ek->obj;
    }
    if (nc == 0)
        return shd_whole(c, s0, s1, parts, nparts);
    struct pen_lamp pl;
    if (!shd_lamp(fw, l, &pl, &s0, &s1)) {
        *nparts = 0;
        return SHD_DARK;
    }
    return pen_visible(fw, &pl, pf, s0, s1, cand, nc, own, parts, nparts);
}

/* The run state of face f on this line for lamp l, filled as shd_visible
 * would fill it; 0 when shd_visible would not use sections for f (no loop
 * block, no line, no run state, no lit range, no list). */
static struct shd_run *shd_lit_run(struct fw *fw, unsigned l, unsigned f, int i)
{
    struct shd_ctl *st = shd_get(fw);
    if (l >= st->nlamps || st->loops == CORE_NIL || st->line == CORE_NIL)
        return 0;
    struct shd_run *run = shd_run_of(fw, st, l);
    if (!run)
        return 0;
    if (!shd_run_holds(run, f, LOOP_SUB * i + LOOP_SUB / 2)) {
        int32_t s0, s1;
        enum cls_class c = cls_face(fw, l, f, &s0, &s1);
        if (c == CLS_C || s1 <= s0)
            return 0;
        shd_run_fill(fw, st, run, l, f, i, c, s0, s1);
    } else if (run->cls == CLS_C || run->s1 <= run->s0) {
        return 0;
    }
    return run->nolist ? 0 : run;
}

int shd_lit_sections(struct fw *fw, unsigned l, unsigned f, int i, int *nosec, int *resume)
{
    *nosec = 0;
    *resume = i + 1;
    if (fw->shadow == CORE_NIL)
        return i - 1;
    if (fw->switches & HW_SW_NO_SHADOWS) {
        int32_t s0, s1;
        enum cls_class c = cls_face(fw, l, f, &s0, &s1);
        return c == CLS_C || s1 <= s0 ? i - 1 : INT16_MAX;
    }
#ifdef SHD_BRUTE_FORCE
    return i - 1;
#endif
    struct shd_run *run = shd_lit_run(fw, l, f, i);
    if (!run) {
        *nosec = 1; /* not on this line: every pixel of f needs shd_visible */
        return i - 1;
    }
    /* shd_visible gives the whole range at column x iff no active entry's
     * penumbra or umbra section holds x (outside the union, or no
     * candidate and no umbra): clear of the sections up to the next
     * section start */
    int x = LOOP_SUB * i + LOOP_SUB / 2;
    if (x > run->x1)
        return run->w1 == INT16_MAX ? INT16_MAX : (run->w1 - LOOP_SUB / 2) / LOOP_SUB;
    int next = run->x0;
    if (x >= run->x0) {
        struct shd_ctl *st = shd_get(fw);
        unsigned n;
        const struct loop_entry *e = loop_list(fw, st->loops, l, f, &n);
        const int16_t *sd = (const int16_t *)core_ptr(&fw->core, st->line);
        next = INT16_MAX;
        for (unsigned k = 0; k < run->n; k++) {
            const int16_t *d = sd + 4 * e[run->idx[k]].pair;
            if (d[0] <= x && x <= d[1]) {
                *resume = (d[1] - LOOP_SUB / 2) / LOOP_SUB + 1; /* past this section */
                return i - 1;
            }
            if (d[0] > x && d[0] < next)
                next = d[0];
            if (d[2] <= d[3]) {
                if (d[2] <= x && x <= d[3]) {
                    *resume = (d[3] - LOOP_SUB / 2) / LOOP_SUB + 1;
                    return i - 1;
                }
                if (d[2] > x && d[2] < next)
                    next = d[2];
            }
        }
    }
    /* the last column whose centre is below next (next > x >= 4), and not
     * past the columns the run state holds for */
    int last = (next - LOOP_SUB / 2 - 1) / LOOP_SUB;
    if (run->w1 != INT16_MAX && last > (run->w1 - LOOP_SUB / 2) / LOOP_SUB)
        last = (run->w1 - LOOP_SUB / 2) / LOOP_SUB;
    return last;
}

int shd_lit_until(struct fw *fw, unsigned l, unsigned f, int i)
{
    int nosec, resume;
    return shd_lit_sections(fw, l, f, i, &nosec, &resume);
}

enum shd_state shd_visible_point(struct fw *fw, unsigned l, const struct fx_vec *p,
                                 const struct fx_vec *n, struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    enum cls_class c = cls_clip(fw, l, p, n, &s0, &s1);
    if (c == CLS_C || s1 <= s0 || (fw->switches & HW_SW_NO_SHADOWS))
        return shd_whole(c, s0, s1, parts, nparts);
    struct fx_vec pf = {p->x * 1000, p->y * 1000, p->z * 1000}; /* Q16.16 mm, exact */
    return shd_exact(fw, l, 0xFFFFu, &pf, s0, s1, parts, nparts);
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
