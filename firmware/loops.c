/*
 * loops.c -- shadows on faces (PAPER.md 3.4.2).  See loops.h.
 *
 * Invariants:
 *  - a face's list holds every object that can shadow any point of it from
 *    lamp l (the tests only ever drop objects that cannot); an entry is
 *    marked empty only when its penumbra loop is (vol_clip found no part of
 *    the face in the widened polyhedron), and a band list leaves out only
 *    entries whose loops miss the band's rows: the lists are conservative,
 *    the exact test in penumbra.c decides;
 *  - a penumbra loop holds every point of the face's plane, on the face and
 *    in view, that lies in the penumbra polyhedron widened by LOOP_TOL less
 *    the cuts' rounding (< 1 unit per coordinate per cut); an umbra loop
 *    holds only such points of the umbra polyhedron narrowed by LOOP_TOL
 *    (less the same): sections.c's margins then make pixels conservative;
 *  - the rows word of an entry, once known, bounds the rows its loops
 *    reach (they depend on the face, the object and the view only), so a
 *    later band may skip the entry without making its loops;
 *  - the lists block is built front to back with core_grow (the most
 *    recent block throughout) and its shape never changes afterwards (the
 *    entries' state and rows words and the faces' band offsets do); the
 *    band block is the newest block while it is made.
 *
 * Lists block (words): struct loop_lists, nfaces face record offsets (0:
 * none), then per face with a record: its rows word, its band record
 * offset (0: none in the current band), nlamps counts, then each lamp's
 * entries, two words each (object and state, rows).
 *
 * Band block: struct loop_band, then face records: face, record words,
 * per lamp (count, offset of its entries from the record), the entries
 * (struct loop_entry), then their loop data (struct loop_head and points).
 */
#include "loops.h"
#include "classify.h"
#include "fw.h"
#include "hsr.h"
#include "hw.h"
#include "scene.h"
#include "view.h"
#include "volume.h"

#define LOOP_MAXV 32       /* vertices of a face or a cut polygon */
#define LOOP_E_OBJ 0x3FFFu /* entry word 0: the object */
#define LOOP_E_KNOWN 0x4000u /* its rows word is set */
#define LOOP_E_EMPTY 0x8000u /* its penumbra loop is empty: never a candidate */

struct loop_lists {
    uint16_t nlamps, nfaces;
    core_ix band;       /* the current band block, or CORE_NIL */
    uint16_t maxlist;   /* longest list */
    uint16_t avg;       /* loop data words an entry, as seen so far (0: none yet) */
    uint16_t pad[3];
};

#define LOOP_LHDR ((uint32_t)(sizeof(struct loop_lists) / 2))
#define LOOP_BHDR ((uint32_t)(sizeof(struct loop_band) / 2))

/* rows r0..r1 (0..511) as one word: r0 / 2 and r1 / 2 in bytes (so the
 * word stands for rows 2 (r0 / 2) .. 2 (r1 / 2) + 1, a superset) */
static uint16_t loop_rows_pack(int r0, int r1)
{
    r0 = r0 < 0 ? 0 : r0 > 511 ? 511 : r0;
    r1 = r1 < 0 ? 0 : r1 > 511 ? 511 : r1;
    return (uint16_t)((unsigned)(r0 >> 1) | (unsigned)(r1 >> 1) << 8);
}

static int loop_rows_meet(uint16_t w, int j0, int j1)
{
    int r0 = 2 * (w & 0xFF), r1 = 2 * (w >> 8) + 1;
    return r1 >= j0 && r0 < j1;
}

/* z of (b - a) x (c - a) */
static int64_t loop_turn(const int16_t *a, const int16_t *b, const int16_t *c)
{
    return (int64_t)(b[0] - a[0]) * (c[1] - a[1]) - (int64_t)(b[1] - a[1]) * (c[0] - a[0]);
}

/* Convex hull of n points (gift wrapping, n small) into out; returns its
 * size (0 when degenerate). */
static unsigned loop_hull(const int16_t *p, unsigned n, int16_t *out)
{
    unsigned start = 0, m = 0;
    if (n < 3)
        return 0;
    for (unsigned k = 1; k < n; k++)
        if (p[2 * k] < p[2 * start] || (p[2 * k] == p[2 * start] && p[2 * k + 1] < p[2 * start + 1]))
            start = k;
    unsigned cur = start;
    do {
        if (m >= n)
            return 0;
        out[2 * m] = p[2 * cur];
        out[2 * m + 1] = p[2 * cur + 1];
        m++;
        unsigned nxt = cur == 0 ? 1 : 0;
        for (unsigned k = 0; k < n; k++) {
            if (k == cur)
                continue;
            int64_t t = loop_turn(p + 2 * cur, p + 2 * nxt, p + 2 * k);
            int64_t dk = (int64_t)(p[2 * k] - p[2 * cur]) * (p[2 * k] - p[2 * cur]) +
                         (int64_t)(p[2 * k + 1] - p[2 * cur + 1]) * (p[2 * k + 1] - p[2 * cur + 1]);
            int64_t dn = (int64_t)(p[2 * nxt] - p[2 * cur]) * (p[2 * nxt] - p[2 * cur]) +
                         (int64_t)(p[2 * nxt + 1] - p[2 * cur + 1]) * (p[2 * nxt + 1] - p[2 * cur + 1]);
            if (t < 0 || (t == 0 && dk > dn))
                nxt = k;
        }
        cur = nxt;
    } while (cur != start);
    return m >= 3 ? m : 0;
}

static int64_t loop_area2(const int16_t *p, unsigned n)
{
    int64_t a = 0;
    for (unsigned i = 0; i < n; i++) {
        unsigned j = i + 1 == n ? 0 : i + 1;
        a += (int64_t)p[2 * i] * p[2 * j + 1] - (int64_t)p[2 * j] * p[2 * i + 1];
    }
    return a;
}

int loop_section(const int16_t *pts, unsigned n, int ccw, int y0, int y1, int outer, int32_t *x0,
                 int32_t *x1)
{
    int32_t lo = INT32_MIN, hi = INT32_MAX;
    int32_t olo = INT32_MAX, ohi = INT32_MIN;
    int hit = 0;
    for (int pass = 0; pass < 2; pass++) {
        int y = pass ? y1 : y0;
        int32_t plo = INT32_MIN, phi = INT32_MAX;
        int crossed = 0;
        for (unsigned i = 0; i < n; i++) {
            unsigned j = i + 1 == n ? 0 : i + 1;
            int ay = pts[2 * i + 1], by = pts[2 * j + 1];
            int ax = pts[2 * i], bx = pts[2 * j];
            if (!((ay <= y && y < by) || (by <= y && y < ay)))
                continue;
            crossed = 1;
            int64_t xc = ax + ((int64_t)(y - ay) * (bx - ax)) / (by - ay);
            /* clockwise on screen (y down): a downward segment has the
             * inside at smaller x, an upward one at larger x; cut away the
             * other side (its left) */
            int down = by > ay;
            if (ccw)
                down = !down;
            if (down) {
                if (xc < phi)
                    phi = (int32_t)xc;
            } else {
                if (xc > plo)
                    plo = (int32_t)xc;
            }
        }
        if (!crossed || plo > phi) {
            if (!outer)
                return -1;
            continue;
        }
        hit = 1;
        if (plo > lo)
            lo = plo;
        if (phi < hi)
            hi = phi;
        if (plo < olo)
            olo = plo;
        if (phi > ohi)
            ohi = phi;
    }
    if (outer) {
        /* vertices inside the band widen the union */
        for (unsigned i = 0; i < n; i++) {
            int vy = pts[2 * i + 1];
            if (vy >= y0 && vy <= y1) {
                hit = 1;
                if (pts[2 * i] < olo)
                    olo = pts[2 * i];
                if (pts[2 * i] > ohi)
                    ohi = pts[2 * i];
            }
        }
        if (!hit)
            return -1;
        *x0 = olo;
        *x1 = ohi;
        return 0;
    }
    if (lo > hi)
        return -1;
    *x0 = lo;
    *x1 = hi;
    return 0;
}

/* Whether object o may shadow face f from lamp l (cheap tests first). */
static int loop_candidate(struct fw *fw, unsigned l, core_ix vblk, unsigned f, unsigned o)
{
    struct scn_face *fc = scn_face(fw, f);
    if (o == fc->object)
        return 0;
    const struct vol_rec *ro = vol_get(fw, vblk, o), *rf = vol_get(fw, vblk, fc->object);
    if (ro->vcase == VOL_NONE)
        return 0;
    if (ro->vcase == VOL_A && rf->vcase == VOL_A && !vol_spans_overlap(ro, rf))
        return 0; /* eq. 7 */
    return vol_face_may_meet(fw, l, vblk, o, f);
}

/* --- the lists -------------------------------------------------------------- */

static struct loop_lists *loop_hdr(struct fw *fw, core_ix lists)
{
    return (struct loop_lists *)core_ptr(&fw->core, lists);
}

/* Face f's record in the lists, or 0. */
static uint16_t *loop_frec(struct fw *fw, core_ix lists, unsigned f)
{
    uint16_t *base = (uint16_t *)core_ptr(&fw->core, lists);
    uint16_t off = base[LOOP_LHDR + f];
    return off ? base + off : 0;
}

core_ix loop_build(struct fw *fw, const core_ix *vol_blk, uint32_t keep, uint32_t *words)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps, nf = sc->nfaces, no = sc->nobjects;
    uint32_t top = (LOOP_LHDR + nf + 1u) & ~1u;
    *words = 0;
    if (core_free_words(&fw->core) < keep + top + 2 || no > LOOP_E_OBJ + 1u)
        return CORE_NIL; /* no room: the exact test at every pixel */
    core_ix blk = core_alloc(&fw->core, CORE_FRAME, top, "shadow lists");
    struct loop_lists *h = loop_hdr(fw, blk);
    h->nlamps = (uint16_t)nl;
    h->nfaces = (uint16_t)nf;
    h->band = CORE_NIL;
    uint16_t maxlist = 0;
    for (unsigned f = 0; f < nf; f++) {
        int y0, y1;
        if (hsr_face_rows(fw, f, &y0, &y1) != 0)
            continue; /* pass 1 draws none of it */
        uint32_t rw = 2u + nl, start = top;
        if (core_free_words(&fw->core) < keep + rw + 2u)
            break; /* the faces from here on get no list */
        core_grow(&fw->core, blk, rw, "shadow lists");
        top += rw;
        int full = 0;
        for (unsigned l = 0; l < nl && !full; l++) {
            int32_t s0, s1;
            if (cls_face(fw, l, f, &s0, &s1) == CLS_C || s1 <= s0)
                continue;
            unsigned cnt = 0;
            for (unsigned o = 0; o < no; o++) {
                if (!loop_candidate(fw, l, vol_blk[l], f, o))
                    continue;
                if (core_free_words(&fw->core) < keep + 4u) {
                    full = 1;
                    break;
                }
                core_grow(&fw->core, blk, 2, "shadow lists");
                uint16_t *e = (uint16_t *)core_ptr(&fw->core, blk) + top;
                e[0] = (uint16_t)o;
                e[1] = 0;
                top += 2;
                cnt++;
            }
            ((uint16_t *)core_ptr(&fw->core, blk))[start + 2 + l] = (uint16_t)cnt;
            if (cnt > maxlist)
                maxlist = (uint16_t)cnt;
        }
        if (full) {
            core_shrink(&fw->core, blk, start); /* this face gets none */
            top = start;
            break;
        }
        uint16_t *base = (uint16_t *)core_ptr(&fw->core, blk);
        base[start] = loop_rows_pack(y0, y1);
        base[start + 1] = 0;
        base[LOOP_LHDR + f] = (uint16_t)start;
    }
    if (top & 1u) {
        core_grow(&fw->core, blk, 1, "shadow lists");
        top++;
    }
    h = loop_hdr(fw, blk);
    h->maxlist = maxlist;
    *words = top;
    return blk;
}

/* --- the loops of one entry ------------------------------------------------- */

/* Cut pts[0..n) to the view: in front of the eye by 4 times pass 1's near
 * distance, and within two picture half-widths of the axis (|xr|, |yu| <=
 * 2 zf): every point pass 2 can ask about is kept, and every kept point
 * projects within the int16 range of 1/8 px.  Returns the count or -1. */
static int loop_view_cut(const struct vw_view *v, struct fx_vec *pts, int n, struct fx_vec *tmp)
{
    int64_t g[LOOP_MAXV];
    for (int c = 0; c < 5 && n > 0; c++) {
        int64_t h = 0;
        for (int k = 0; k < n; k++) {
            struct fx_vec d;
            fx_sub(&pts[k], &v->eye, &d);
            int64_t zf = fx_dot(&d, &v->fs); /* Q18.46 */
            int64_t s = c == 0 ? 0 : fx_dot(&d, c < 3 ? &v->rc : &v->uc);
            g[k] = c == 0 ? zf : 2 * zf + ((c & 1) ? s : -s);
        }
        if (c == 0)
            h = (int64_t)v->near_zf << 10; /* Q26.38 -> Q18.46, times 4 */
        n = vol_clip_plane(pts, n, g, h, tmp, LOOP_MAXV);
    }
    return n;
}

/* pts[0..n) projected (1/8 px) into out and their hull into hull: returns
 * the hull's size, 0 when degenerate, -1 when a point does not project. */
static int loop_project(const struct vw_view *v, const struct fx_vec *pts, int n, int16_t *out,
                        int16_t *hull)
{
    for (int k = 0; k < n; k++) {
        int32_t X, Y;
        if (vw_project(v, &pts[k], &X, &Y) != 0)
            return -1;
        int32_t xs = (int32_t)fx_shr_round(X, 16 - 3), ys = (int32_t)fx_shr_round(Y, 16 - 3);
        if (xs < -32000 || xs > 32000 || ys < -32000 || ys > 32000)
            return -1;
        out[2 * k] = (int16_t)xs;
        out[2 * k + 1] = (int16_t)ys;
    }
    return (int)loop_hull(out, (unsigned)n, hull);
}

/* The loops of entry (l, f, o) into pts (penumbra hull, then umbra hull;
 * the penumbra's alone when !both): returns 1 (*np, *nu, *flags set), 0
 * when the penumbra loop is empty, -1 when the loops cannot be made (then
 * the face gets no list). */
static int loop_make(struct fw *fw, const struct vw_view *v, unsigned l, core_ix vblk,
                     unsigned f, unsigned o, int both, int16_t *pts, unsigned *np, unsigned *nu,
                     uint16_t *flags)
{
    struct scn_face *fc = scn_face(fw, f);
    struct scn_object *fo = scn_object(fw, fc->object);
    const uint16_t *fv = scn_face_verts(fc);
    int nv = fc->nverts;
    struct fx_vec a[LOOP_MAXV], t[LOOP_MAXV];
    int16_t proj[2 * LOOP_MAXV];
    if (nv > LOOP_MAXV)
        return -1;
    *flags = 0;
    *nu = 0;
    for (int umbra = 0; umbra < 1 + both; umbra++) {
        for (int k = 0; k < nv; k++)
            scn_vertex_m(fw, fo, fv[k], &a[k]);
        int n = vol_clip(fw, l, vblk, o, umbra, umbra ? -LOOP_TOL : LOOP_TOL, a, nv, t,
                         LOOP_MAXV);
        if (n > 0)
            n = loop_view_cut(v, a, n, t);
        if (n < 0)
            return -1;
        int16_t *dst = umbra ? pts + 2 * *np : pts;
        int m = 0;
        if (n > 0) {
            m = loop_project(v, a, n, proj, dst);
            if (m < 0)
                return -1;
        }
        if (!umbra) {
            if (n == 0)
                return 0;
            if (m == 0) {
                /* a sliver seen edge-on: its box */
                int16_t x0 = INT16_MAX, x1 = INT16_MIN, y0 = INT16_MAX, y1 = INT16_MIN;
                for (int k = 0; k < n; k++) {
                    int16_t x = proj[2 * k], y = proj[2 * k + 1];
                    x0 = x < x0 ? x : x0;
                    x1 = x > x1 ? x : x1;
                    y0 = y < y0 ? y : y0;
                    y1 = y > y1 ? y : y1;
                }
                const int16_t box[8] = {x0, y0, x1, y0, x1, y1, x0, y1};
                for (int k = 0; k < 8; k++)
                    dst[k] = box[k];
                m = 4;
            }
            *np = (unsigned)m;
            if (loop_area2(dst, (unsigned)m) < 0)
                *flags |= LOOP_CCW; /* y down: a clockwise loop has positive area */
        } else {
            *nu = (unsigned)m;
            if (m == 0)
                *flags |= LOOP_NO_UMBRA;
            else if (loop_area2(dst, (unsigned)m) < 0)
                *flags |= LOOP_UCCW;
        }
    }
    return 1;
}

/* --- bands ------------------------------------------------------------------- */

/* The rows whose band (centre +- 2/8 px) meets the loops' points pts[0..n):
 * their rows word, or 0xFFFF when there is none (a loop between two rows'
 * bands); *ymin, *ymax their extent. */
static uint16_t loop_rows_of(const int16_t *pts, unsigned n, int *ymin, int *ymax)
{
    int y0 = INT16_MAX, y1 = INT16_MIN;
    for (unsigned q = 0; q < n; q++) {
        int y = pts[2 * q + 1];
        y0 = y < y0 ? y : y0;
        y1 = y > y1 ? y : y1;
    }
    *ymin = y0;
    *ymax = y1;
    int r0 = -((-(y0 - 6)) >> 3), r1 = (y1 - 2) >> 3;
    return r1 < r0 ? 0xFFFFu : loop_rows_pack(r0, r1);
}

/* Learn the rows (or emptiness) of every entry not yet known of the faces
 * on rows [j0, j1): the penumbra loop alone, not kept. */
static void loop_band_learn(struct fw *fw, core_ix lists, const core_ix *vol_blk, int j0, int j1)
{
    const struct vw_view *v = vw_get(fw);
    const struct loop_lists *lh = loop_hdr(fw, lists);
    unsigned nl = lh->nlamps, nf = lh->nfaces;
    int16_t pts[4 * LOOP_MAXV];
    for (unsigned f = 0; f < nf; f++) {
        uint16_t *fr = loop_frec(fw, lists, f);
        if (!fr || !loop_rows_meet(fr[0], j0, j1))
            continue;
        uint16_t *e = fr + 2 + nl;
        for (unsigned l = 0; l < nl; l++)
            for (unsigned k = 0; k < fr[2 + l]; k++, e += 2) {
                if (e[0] & LOOP_E_KNOWN)
                    continue;
                unsigned np, nu;
                uint16_t flags;
                int r = loop_make(fw, v, l, vol_blk[l], f, e[0] & LOOP_E_OBJ, 0, pts, &np, &nu,
                                  &flags);
                if (r < 0)
                    continue; /* the fill finds it so too */
                int ymin, ymax;
                uint16_t rows = r ? loop_rows_of(pts, np, &ymin, &ymax) : 0xFFFFu;
                if (rows == 0xFFFFu) {
                    e[0] |= LOOP_E_KNOWN | LOOP_E_EMPTY;
                    continue;
                }
                e[1] = rows;
                e[0] |= LOOP_E_KNOWN;
            }
    }
}

/* Words the band's lines need beyond the caller's reserve. */
static uint32_t loop_line_need(unsigned nl, uint32_t npairs, uint32_t maxlist)
{
    return LOOP_LINE_WORDS_PAIR * npairs + (nl + 1u) * maxlist + 8u;
}

/* A band being filled (loop_band_fill): where, the rows, the running
 * totals its lines will need. */
struct loop_fill {
    struct fw *fw;
    const struct vw_view *v;
    core_ix lists, bb;
    const core_ix *vol_blk;
    int j0, j1;
    unsigned nl;
    uint32_t reserve;
    uint32_t top, npairs, maxlist; /* the band's size, pairs, longest list */
    int16_t pts[4 * LOOP_MAXV];
};

/* Whether list entry e (its two words) may have loops on the band's rows. */
static int loop_fill_wants(const struct loop_fill *bf, const uint16_t *e)
{
    return !(e[0] & LOOP_E_EMPTY) &&
           (!(e[0] & LOOP_E_KNOWN) || loop_rows_meet(e[1], bf->j0, bf->j1));
}

/* Entry k of face f's lists (from lamp l's, ent before it) into the band
 * at slot of the face's record at start: its loop made, the entry marked
 * with its rows, the loop's data stored.  Returns 1 stored, 0 none on the
 * rows, -1 the loop cannot be made, -2 core ran short. */
static int loop_fill_entry(struct loop_fill *bf, unsigned f, unsigned l, uint32_t ent, uint32_t start,
                           uint32_t slot, unsigned n)
{
    struct fw *fw = bf->fw;
    unsigned nl = bf->nl;
    uint16_t *e = loop_frec(fw, bf->lists, f) + 2 + nl + 2 * ent;
    if (!loop_fill_wants(bf, e))
        return 0;
    unsigned o = e[0] & LOOP_E_OBJ, np = 0, nu = 0;
    uint16_t flags;
    int r = loop_make(fw, bf->v, l, bf->vol_blk[l], f, o, 1, bf->pts, &np, &nu, &flags);
    if (r < 0)
        return -1;
    e = loop_frec(fw, bf->lists, f) + 2 + nl + 2 * ent;
    if (r == 0) {
        e[0] |= LOOP_E_KNOWN | LOOP_E_EMPTY;
        return 0;
    }
    int ymin, ymax;
    uint16_t rows = loop_rows_of(bf->pts, np + nu, &ymin, &ymax);
    if (rows == 0xFFFFu) {
        e[0] |= LOOP_E_KNOWN | LOOP_E_EMPTY; /* between two rows' bands */
        return 0;
    }
    e[1] = rows;
    e[0] |= LOOP_E_KNOWN;
    if (!loop_rows_meet(e[1], bf->j0, bf->j1))
        return 0;
    uint32_t dw = ((uint32_t)(sizeof(struct loop_head) / 2) + 2u * (np + nu) + 1u) & ~1u;
    uint32_t mx = n + 1 > bf->maxlist ? n + 1 : bf->maxlist;
    if (core_free_words(&fw->core) < bf->reserve + dw + loop_line_need(nl, bf->npairs + 1, mx))
        return -2;
    core_grow(&fw->core, bf->bb, dw, "shadow band");
    uint16_t *bp = (uint16_t *)core_ptr(&fw->core, bf->bb);
    struct loop_head *hd = (struct loop_head *)(bp + bf->top);
    hd->np = (uint16_t)np;
    hd->nu = (uint16_t)nu;
    hd->ymin = (int16_t)ymin;
    hd->ymax = (int16_t)ymax;
    int16_t *dst = (int16_t *)(hd + 1);
    for (unsigned q = 0; q < 2 * (np + nu); q++)
        dst[q] = bf->pts[q];
    struct loop_entry *le = (struct loop_entry *)(bp + start + slot);
    le->obj = (uint16_t)o;
    le->flags = flags;
    le->pair = (uint16_t)bf->npairs++;
    le->data = (uint16_t)bf->top;
    bf->top += dw;
    return 1;
}

/* Face f's record in the band: per lamp its list of the loops on the
 * rows.  Returns 1 made, 0 none (its loops cannot be made: the exact
 * test), -1 core ran short; without a record the band is as before. */
static int loop_fill_face(struct loop_fill *bf, unsigned f)
{
    struct fw *fw = bf->fw;
    unsigned nl = bf->nl;
    uint16_t *fr = loop_frec(fw, bf->lists, f);
    /* slots: the entries whose loops may reach the rows */
    uint32_t slots = 0, ent = 0;
    for (unsigned l = 0; l < nl; l++) {
        const uint16_t *e = fr + 2 + nl + 2 * ent;
        for (unsigned k = 0; k < fr[2 + l]; k++, e += 2)
            slots += (uint32_t)loop_fill_wants(bf, e);
        ent += fr[2 + l];
    }
    uint32_t start = bf->top, hw = (2u + 2u * nl + 1u) & ~1u;
    uint32_t rw = hw + 4u * slots;
    uint32_t save_pairs = bf->npairs, save_max = bf->maxlist;
    if (core_free_words(&fw->core) <
        bf->reserve + rw +
            loop_line_need(nl, bf->npairs + slots, bf->maxlist > slots ? bf->maxlist : slots))
        return -1;
    core_grow(&fw->core, bf->bb, rw, "shadow band");
    bf->top += rw;
    uint16_t *rec = (uint16_t *)core_ptr(&fw->core, bf->bb) + start;
    rec[0] = (uint16_t)f;
    uint32_t slot = hw;
    int ok = 1;
    ent = 0;
    for (unsigned l = 0; l < nl && ok > 0; l++) {
        unsigned cnt = loop_frec(fw, bf->lists, f)[2 + l], n = 0;
        rec = (uint16_t *)core_ptr(&fw->core, bf->bb) + start;
        rec[2 + 2 * l + 1] = (uint16_t)slot;
        for (unsigned k = 0; k < cnt && ok > 0; k++) {
            ok = loop_fill_entry(bf, f, l, ent + k, start, slot, n);
            if (ok == 1) {
                slot += 4;
                n++;
            }
            ok = ok >= 0 ? 1 : ok;
        }
        rec = (uint16_t *)core_ptr(&fw->core, bf->bb) + start;
        rec[2 + 2 * l] = (uint16_t)n;
        if (n > bf->maxlist)
            bf->maxlist = n;
        ent += cnt;
    }
    if (ok < 0) {
        /* this face gets no record in the band */
        core_shrink(&fw->core, bf->bb, start);
        bf->top = start;
        bf->npairs = save_pairs;
        bf->maxlist = save_max;
        return ok == -2 ? -1 : 0;
    }
    rec = (uint16_t *)core_ptr(&fw->core, bf->bb) + start;
    rec[1] = (uint16_t)(bf->top - start);
    loop_frec(fw, bf->lists, f)[1] = (uint16_t)start;
    return 1;
}

/* Fill band block bb (its header only) for rows [j0, j1).  Returns 1 when
 * every face on those rows got its record, 0 when core ran short (the
 * records made so far stay). */
static int loop_band_fill(struct fw *fw, core_ix lists, const core_ix *vol_blk, core_ix bb,
                          int j0, int j1, uint32_t reserve)
{
    struct loop_fill bf;
    bf.fw = fw;
    bf.v = vw_get(fw);
    bf.lists = lists;
    bf.bb = bb;
    bf.vol_blk = vol_blk;
    bf.j0 = j0;
    bf.j1 = j1;
    bf.reserve = reserve;
    bf.top = LOOP_BHDR;
    bf.npairs = bf.maxlist = 0;
    struct loop_lists *lh = loop_hdr(fw, lists);
    unsigned nf = lh->nfaces;
    bf.nl = lh->nlamps;
    uint32_t nrec = 0;
    for (unsigned f = 0; f < nf; f++) {
        uint16_t *fr = loop_frec(fw, lists, f);
        if (!fr || !loop_rows_meet(fr[0], j0, j1))
            continue;
        int r = loop_fill_face(&bf, f);
        if (r < 0)
            return 0; /* core ran short */
        if (r == 0)
            continue;
        nrec++;
        struct loop_band *bh = (struct loop_band *)core_ptr(&fw->core, bb);
        bh->npairs = (uint16_t)bf.npairs;
        bh->maxlist = (uint16_t)bf.maxlist;
        bh->nrec = (uint16_t)nrec;
    }
    return 1;
}

/* The words a band of rows [j, j + 2^k) would take, for k = 0..9 at once
 * (est[k]), from what the lists know: an entry whose rows are known counts
 * where they meet the band, one not yet made wherever its face does; each
 * with its slot, the average loop seen so far and its sections, and the
 * longest list its share of the run state. */
#define LOOP_NK 10
#define LOOP_LEARN 32 /* rows ahead whose entries' rows are learnt first */
static int loop_bucket(int d)
{
    int k = 0;
    while (k < LOOP_NK - 1 && (1 << k) <= d)
        k++;
    return k;
}

static void loop_band_estimate(struct fw *fw, core_ix lists, int j, uint32_t *est)
{
    const struct loop_lists *lh = loop_hdr(fw, lists);
    unsigned nl = lh->nlamps, nf = lh->nfaces;
    uint32_t avg = lh->avg ? lh->avg : 24u, per = 4u + avg + LOOP_LINE_WORDS_PAIR;
    uint32_t mx[LOOP_NK];
    for (int k = 0; k < LOOP_NK; k++)
        est[k] = mx[k] = 0;
    for (unsigned f = 0; f < nf; f++) {
        const uint16_t *fr = loop_frec(fw, lists, f);
        if (!fr || 2 * (fr[0] >> 8) + 1 < j)
            continue;
        int df = 2 * (fr[0] & 0xFF) - j;
        est[loop_bucket(df)] += 2u + 2u * nl + 1u;
        const uint16_t *e = fr + 2 + nl;
        for (unsigned l = 0; l < nl; l++) {
            uint32_t c[LOOP_NK];
            for (int k = 0; k < LOOP_NK; k++)
                c[k] = 0;
            for (unsigned q = 0; q < fr[2 + l]; q++, e += 2) {
                int d = df;
                if (e[0] & LOOP_E_EMPTY)
                    continue;
                if (e[0] & LOOP_E_KNOWN) {
                    if (2 * (e[1] >> 8) + 1 < j)
                        continue;
                    d = 2 * (e[1] & 0xFF) - j;
                }
                c[loop_bucket(d)]++;
            }
            for (int k = 0; k < LOOP_NK; k++) {
                if (k)
                    c[k] += c[k - 1];
                est[k] += c[k] * per - (k ? c[k - 1] * per : 0);
                if (c[k] > mx[k])
                    mx[k] = c[k];
            }
        }
    }
    for (int k = 1; k < LOOP_NK; k++)
        est[k] += est[k - 1];
    for (int k = 0; k < LOOP_NK; k++)
        est[k] += (nl + 1u) * mx[k] + 8u;
}

core_ix loop_band(struct fw *fw, core_ix lists, const core_ix *vol_blk, core_ix band, int j,
                  uint32_t reserve)
{
    struct loop_lists *lh = loop_hdr(fw, lists);
    unsigned nf = lh->nfaces;
    if (band == CORE_NIL) {
        if (core_free_words(&fw->core) < reserve + LOOP_BHDR + 2u)
            return CORE_NIL;
        band = core_alloc(&fw->core, CORE_FRAME, LOOP_BHDR, "shadow band");
    }
    lh = loop_hdr(fw, lists);
    lh->band = band;
    /* the tallest band the estimate lets fit (then halved until it does),
     * the rows of the entries met first learnt */
    core_shrink(&fw->core, band, LOOP_BHDR);
    uint32_t est[LOOP_NK], fr0 = core_free_words(&fw->core);
    uint32_t avail = fr0 > reserve ? fr0 - reserve : 0;
    loop_band_learn(fw, lists, vol_blk, j, j + LOOP_LEARN);
    loop_band_estimate(fw, lists, j, est);
    int k = 0;
    while (k + 1 < LOOP_NK && est[k + 1] <= avail && (1 << k) < HW_DSP_HEIGHT - j)
        k++;
    int h = 1 << k;
    if (h > HW_DSP_HEIGHT - j || est[LOOP_NK - 1] <= avail)
        h = HW_DSP_HEIGHT - j;
    for (;;) {
        int j1 = j + h > HW_DSP_HEIGHT ? HW_DSP_HEIGHT : j + h;
        for (unsigned f = 0; f < nf; f++) {
            uint16_t *fr = loop_frec(fw, lists, f);
            if (fr)
                fr[1] = 0;
        }
        core_shrink(&fw->core, band, LOOP_BHDR);
        struct loop_band *bh = (struct loop_band *)core_ptr(&fw->core, band);
        bh->j0 = (int16_t)j;
        bh->j1 = (int16_t)j1;
        bh->npairs = 0;
        bh->maxlist = 0;
        bh->nrec = 0;
        int done = loop_band_fill(fw, lists, vol_blk, band, j, j1, reserve);
        if (done || h == 1) {
            lh = loop_hdr(fw, lists);
            bh = (struct loop_band *)core_ptr(&fw->core, band);
            /* the loops' average size, for the next estimate */
            uint32_t words = core_size(&fw->core, band), npairs = bh->npairs;
            if (npairs) {
                uint32_t fixed = LOOP_BHDR + (2u + 2u * lh->nlamps + 1u) * bh->nrec + 4u * npairs;
                uint32_t a = words > fixed ? (words - fixed + npairs - 1) / npairs : 4u;
                lh->avg = (uint16_t)(lh->avg ? (3u * lh->avg + a + 3u) / 4u : a);
            }
            if (!done)
                bh->j1 = (int16_t)(j + 1);
            return band;
        }
        h = (h + 1) / 2;
    }
}

core_ix loop_band_of(struct fw *fw, core_ix lists)
{
    return loop_hdr(fw, lists)->band;
}

const struct loop_entry *loop_list(struct fw *fw, core_ix lists, unsigned l, unsigned f,
                                   unsigned *n)
{
    const struct loop_lists *lh = loop_hdr(fw, lists);
    const uint16_t *fr = loop_frec(fw, lists, f);
    *n = 0;
    if (!fr || !fr[1] || lh->band == CORE_NIL)
        return 0;
    const uint16_t *rec = (const uint16_t *)core_ptr(&fw->core, lh->band) + fr[1];
    *n = rec[2 + 2 * l];
    return (const struct loop_entry *)(rec + rec[2 + 2 * l + 1]);
}
