/*
 * loops.c -- shadows on faces (PAPER.md 3.4.2).  See loops.h.
 *
 * Invariants:
 *  - a face's list holds every object that can shadow any point of it from
 *    lamp l (the tests only ever drop objects that cannot): the lists are
 *    conservative, the exact test in penumbra.c decides;
 *  - a penumbra loop contains the face's true penumbra and umbra on its
 *    plane (it is the hull of C1' and C2'); an umbra loop is used only
 *    where it is exact (all of V between the face's plane and both lamp
 *    ends);
 *  - the block is built front to back with core_grow (it is the most recent
 *    block throughout) and never changed afterwards.
 */
#include "loops.h"
#include "classify.h"
#include "fw.h"
#include "scene.h"
#include "view.h"
#include "volume.h"

#define LOOP_MAXPTS 256 /* coordinates of one entry's loops on the stack (int16) */

static int64_t loop_fplane(const struct scn_plane *pl, const struct fx_vec *x)
{
    int64_t d = (int64_t)pl->n.x * x->x + (int64_t)pl->n.y * x->y + (int64_t)pl->n.z * x->z;
    return fx_shr_round(d, FX_UNIT_FRAC) - pl->d;
}

/* Project vertex x from lamp end q onto the plane (app. 3-4):
 * x' = q + (x - q) F(q) / (F(q) - F(x)); then onto the picture, 1/8 px.
 * Returns -1 when it cannot (q not farther from the plane than x, behind
 * the eye, off the int16 range). */
static int loop_project(struct fw *fw, const struct vw_view *v, const struct scn_plane *pl,
                        const struct fx_vec *q, const struct fx_vec *x, int16_t *out)
{
    int64_t fq = loop_fplane(pl, q), fx = loop_fplane(pl, x);
    (void)fw;
    if (fq - fx <= 16 || fq <= 0)
        return -1;
    int64_t t = (fq << 30) / (fq - fx); /* Q30, in (0, 1] for fx >= 0 */
    struct fx_vec d, y;
    fx_sub(x, q, &d);
    y.x = q->x + (int32_t)fx_shr_round((int64_t)d.x * t, 30);
    y.y = q->y + (int32_t)fx_shr_round((int64_t)d.y * t, 30);
    y.z = q->z + (int32_t)fx_shr_round((int64_t)d.z * t, 30);
    int32_t X, Y;
    if (vw_project(v, &y, &X, &Y) != 0)
        return -1;
    int32_t xs = (int32_t)fx_shr_round(X, 16 - 3), ys = (int32_t)fx_shr_round(Y, 16 - 3);
    if (xs < -32000 || xs > 32000 || ys < -32000 || ys > 32000)
        return -1;
    out[0] = (int16_t)xs;
    out[1] = (int16_t)ys;
    return 0;
}

/* Project all n vertices of the silhouette at offset off in the record from
 * q, into pts (x, y pairs). */
static int loop_sil(struct fw *fw, const struct vw_view *v, const struct scn_plane *pl,
                    const struct vol_rec *r, const struct scn_object *ob, const struct fx_vec *q,
                    unsigned off, unsigned n, int16_t *pts, int *behind)
{
    for (unsigned k = 0; k < n; k++) {
        struct fx_vec x;
        scn_vertex_m(fw, ob, vol_vertex(r, off + k), &x);
        if (loop_fplane(pl, &x) < -16)
            *behind = 1;
        if (loop_project(fw, v, pl, q, &x, pts + 2 * k) != 0)
            return -1;
    }
    return 0;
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

/* Whether face f needs shadows from lamp l: front to the eye, class a/b. */
static int loop_face_needed(struct fw *fw, const struct vw_view *v, unsigned l, unsigned f)
{
    struct scn_plane pl;
    int32_t s0, s1;
    scn_plane(fw, f, &pl);
    if (loop_fplane(&pl, &v->eye) <= 0)
        return 0;
    return cls_face(fw, l, f, &s0, &s1) != CLS_C && s1 > s0;
}

/* Loops of entry (l, f, o) appended at the block's end; returns the flags.
 * The penumbra loop is stored as the convex hull of C1' and C2' (for a face
 * beyond V it is the paper's loop C1'[P_L..P_R] + C2'[P_R..P_L]; the hull
 * stays a superset of the face's shadow also when V reaches behind the
 * face's plane, where the paper's loop does not).  The umbra loop is the
 * paper's virtual umbra loop. */
static uint16_t loop_make(struct fw *fw, const struct vw_view *v, unsigned l, core_ix vblk,
                          unsigned f, unsigned o, core_ix blk, uint32_t *top)
{
    const struct vol_rec *r = vol_get(fw, vblk, o);
    if (r->vcase != VOL_A && r->vcase != VOL_B)
        return LOOP_3D;
    unsigned n1 = r->n1, n2 = r->n2;
    if (4 * (n1 + n2) + 8 > LOOP_MAXPTS)
        return LOOP_3D;
    struct scn_plane pl;
    scn_plane(fw, f, &pl);
    struct scn_object *ob = scn_object(fw, o);
    struct scn_lamp *la = scn_lamp(fw, l);
    const struct fx_vec *q1 = r->swap ? &la->q2 : &la->q1, *q2 = r->swap ? &la->q1 : &la->q2;
    int16_t all[LOOP_MAXPTS / 2], pts[LOOP_MAXPTS / 2];
    int behind = 0;
    if (loop_sil(fw, v, &pl, r, ob, q1, 0, n1, all, &behind) != 0 ||
        loop_sil(fw, v, &pl, r, ob, q2, n1, n2, all + 2 * n1, &behind) != 0)
        return LOOP_3D;
    unsigned np = loop_hull(all, n1 + n2, pts), nu = 0;
    if (np == 0)
        return LOOP_3D;
    uint16_t flags = 0;
    if (loop_area2(pts, np) < 0)
        flags |= LOOP_CCW; /* y down: a clockwise loop has positive area */
    if (loop_area2(all, n1) < 0)
        flags |= LOOP_UCCW;
    if (behind) {
        flags |= LOOP_NO_UMBRA;
    } else if (r->vcase == VOL_A) {
        /* C1'[P_R..P_L] + C2'[P_L..P_R] */
        unsigned il1 = r->il1, ir1 = r->ir1, il2 = r->il2, ir2 = r->ir2;
        int16_t *u = pts + 2 * np;
        for (unsigned k = 0; k <= (il1 + n1 - ir1) % n1; k++, nu++) {
            u[2 * nu] = all[2 * ((ir1 + k) % n1)];
            u[2 * nu + 1] = all[2 * ((ir1 + k) % n1) + 1];
        }
        for (unsigned k = 0; k <= (ir2 + n2 - il2) % n2; k++, nu++) {
            u[2 * nu] = all[2 * (n1 + (il2 + k) % n2)];
            u[2 * nu + 1] = all[2 * (n1 + (il2 + k) % n2) + 1];
        }
    } else {
        int16_t *u = pts + 2 * np;
        for (unsigned k = 0; k < 2 * n2; k++)
            u[k] = all[2 * n1 + k];
        nu = n2;
        flags &= (uint16_t)~LOOP_UCCW;
        if (loop_area2(u, nu) < 0)
            flags |= LOOP_UCCW;
    }
    uint32_t w = (uint32_t)(sizeof(struct loop_head) / 2) + 2 * (np + nu);
    w = (w + 1) & ~1u;
    core_grow(&fw->core, blk, w, "shadow loops");
    uint16_t *base = (uint16_t *)core_ptr(&fw->core, blk);
    struct loop_head *h = (struct loop_head *)(base + *top);
    int16_t *dst = (int16_t *)(h + 1);
    int ymin = INT16_MAX, ymax = INT16_MIN;
    for (unsigned k = 0; k < 2 * (np + nu); k++) {
        dst[k] = pts[k];
        if (k & 1) {
            if (pts[k] < ymin)
                ymin = pts[k];
            if (pts[k] > ymax)
                ymax = pts[k];
        }
    }
    h->np = (uint16_t)np;
    h->nu = (uint16_t)nu;
    h->ymin = (int16_t)ymin;
    h->ymax = (int16_t)ymax;
    *top += w;
    return flags;
}

core_ix loop_build(struct fw *fw, const core_ix *vol_blk, uint32_t *words)
{
    struct scn_scene *sc = scn_get(fw);
    const struct vw_view *v = vw_get(fw);
    unsigned nl = sc->nlamps, nf = sc->nfaces, no = sc->nobjects;
    uint32_t top = (uint32_t)(sizeof(struct loop_block) / 2) + nl * nf;
    top = (top + 1) & ~1u;
    /* what passes 1 and 2 will still need: their lines and row list */
    uint32_t reserve = LOOP_RESERVE + 3 * (uint32_t)nf;
    if (core_free_words(&fw->core) < reserve + top + 2) {
        *words = 0;
        return CORE_NIL; /* no room: the exact test at every pixel */
    }
    core_ix blk = core_alloc(&fw->core, CORE_FRAME, top, "shadow loops");
    struct loop_block *b = (struct loop_block *)core_ptr(&fw->core, blk);
    b->nlamps = (uint16_t)nl;
    b->nfaces = (uint16_t)nf;
    uint16_t npairs = 0, maxlist = 0;
    for (unsigned l = 0; l < nl; l++) {
        for (unsigned f = 0; f < nf; f++) {
            if (!loop_face_needed(fw, v, l, f))
                continue;
            /* count, then the list, then each entry's loops */
            unsigned cnt = 0;
            for (unsigned o = 0; o < no; o++)
                cnt += (unsigned)loop_candidate(fw, l, vol_blk[l], f, o);
            uint32_t lw = (2 + 4 * cnt + 1) & ~1u;
            /* room for the list and, per line, its sections (4 words an
             * entry); else no list: the exact test for this face */
            if (core_free_words(&fw->core) < reserve + lw + 4 * ((uint32_t)npairs + cnt) +
                                                 maxlist + cnt)
                continue;
            core_grow(&fw->core, blk, lw, "shadow loops");
            uint16_t *base = (uint16_t *)core_ptr(&fw->core, blk);
            uint32_t lst = top;
            base[(sizeof(struct loop_block) / 2) + l * nf + f] = (uint16_t)lst;
            base[lst] = (uint16_t)cnt;
            top += lw;
            if (cnt > maxlist)
                maxlist = (uint16_t)cnt;
            unsigned k = 0;
            for (unsigned o = 0; o < no && k < cnt; o++) {
                if (!loop_candidate(fw, l, vol_blk[l], f, o))
                    continue;
                uint32_t data = top;
                uint16_t flags = LOOP_3D;
                if (core_free_words(&fw->core) >= reserve + 4 * ((uint32_t)npairs + 1 + cnt) +
                                                      maxlist + cnt + 4 * LOOP_MAXPTS)
                    flags = loop_make(fw, v, l, vol_blk[l], f, o, blk, &top);
                base = (uint16_t *)core_ptr(&fw->core, blk);
                struct loop_entry *e = (struct loop_entry *)(base + lst + 2) + k;
                e->obj = (uint16_t)o;
                e->flags = flags;
                e->data = (uint16_t)data;
                e->pair = 0xFFFF;
                if (!(flags & LOOP_3D))
                    e->pair = npairs++;
                k++;
            }
        }
    }
    b = (struct loop_block *)core_ptr(&fw->core, blk);
    b->npairs = npairs;
    b->maxlist = maxlist;
    *words = top;
    return blk;
}

const struct loop_entry *loop_list(struct fw *fw, core_ix blk, unsigned l, unsigned f,
                                   unsigned *n)
{
    const uint16_t *base = (const uint16_t *)core_ptr(&fw->core, blk);
    const struct loop_block *b = (const struct loop_block *)base;
    uint16_t off = base[(sizeof(struct loop_block) / 2) + l * b->nfaces + f];
    if (off == 0) {
        *n = 0;
        return 0;
    }
    *n = base[off];
    return (const struct loop_entry *)(base + off + 2);
}
