/*
 * volume.c -- penumbra and umbra polyhedra per lamp and object (PAPER.md
 * 3.4.1, appendix 2) and the angle spans of eq. 7.  See volume.h.
 *
 * Invariants and reasons:
 *  - Only vertex numbers are stored; every plane is rebuilt from the lamp
 *    ends and two vertices when needed (one cross product), as appendix 2
 *    intends: the planes would cost 8 words each.
 *  - A bounding plane's inner side is the side of V's centroid (V lies in
 *    every polyhedron it bounds), never a sign convention that rounding
 *    could flip.
 *  - Whatever cannot be classified with certainty (a vertex on the lamp's
 *    line, a silhouette that does not close, the segment itself meeting V)
 *    becomes VOL_THROUGH: always a candidate, never umbra.  So the
 *    polyhedra can only make the renderer do more exact tests, never fewer.
 *  - Cross products are int64, shifted right by VOL_SHIFT (differences are
 *    below 2^22, so products below 2^45 and dot products below 2^61).
 */
#include "volume.h"
#include "classify.h"
#include "fw.h"
#include "scene.h"

#define VOL_SHIFT 8
#define VOL_NIL 0xFFFFu
/* words left free after the polyhedra for passes 1 and 2 (+3 a face);
 * objects past that get no record (VOL_THROUGH from ROM) */
#define VOL_RESERVE 4096

struct vol_v64 {
    int64_t x, y, z;
};

static void vol_cross(const struct fx_vec *a, const struct fx_vec *b, struct vol_v64 *m)
{
    m->x = fx_shr_round((int64_t)a->y * b->z - (int64_t)a->z * b->y, VOL_SHIFT);
    m->y = fx_shr_round((int64_t)a->z * b->x - (int64_t)a->x * b->z, VOL_SHIFT);
    m->z = fx_shr_round((int64_t)a->x * b->y - (int64_t)a->y * b->x, VOL_SHIFT);
}

static int64_t vol_dot(const struct vol_v64 *m, const struct fx_vec *d)
{
    return m->x * d->x + m->y * d->y + m->z * d->z;
}

static int64_t vol_absmax(const struct vol_v64 *m)
{
    int64_t a = m->x < 0 ? -m->x : m->x, b = m->y < 0 ? -m->y : m->y,
            c = m->z < 0 ? -m->z : m->z;
    return a > b ? (a > c ? a : c) : (b > c ? b : c);
}

/* F_S(X) of a face plane, Q16.16 (> 0: in front). */
static int64_t vol_fplane(const struct scn_plane *pl, const struct fx_vec *x)
{
    int64_t d = (int64_t)pl->n.x * x->x + (int64_t)pl->n.y * x->y + (int64_t)pl->n.z * x->z;
    return fx_shr_round(d, FX_UNIT_FRAC) - pl->d;
}

static int64_t vol_face_at(struct fw *fw, unsigned f, const struct fx_vec *x)
{
    struct scn_plane pl;
    scn_plane(fw, f, &pl);
    return vol_fplane(&pl, x);
}

/* mm to Q16.16 as scn_vertex_m rounds it */
static int32_t vol_mm_q16(int32_t mm)
{
    int64_t v = (int64_t)mm * 8192;
    return (int32_t)(v >= 0 ? (v + 62) / 125 : -((-v + 62) / 125));
}

static void vol_centroid(struct fw *fw, const struct scn_object *o, struct fx_vec *c)
{
    int64_t s[3] = {0, 0, 0};
    struct fx_vec a;
    if (o->flags & SCN_OBJ_BOX) {
        /* its 8 corners: each coordinate 4 times at either bound (the same
         * sum and quotient) */
        const int16_t *lo = &o->bmin.x, *hi = &o->bmax.x;
        int32_t *out = &c->x;
        for (int k = 0; k < 3; k++)
            out[k] = (int32_t)((4 * (int64_t)vol_mm_q16(lo[k]) + 4 * (int64_t)vol_mm_q16(hi[k])) / 8);
        return;
    }
    for (unsigned v = 0; v < o->nverts; v++) {
        scn_vertex_m(fw, o, v, &a);
        s[0] += a.x;
        s[1] += a.y;
        s[2] += a.z;
    }
    c->x = (int32_t)(s[0] / o->nverts);
    c->y = (int32_t)(s[1] / o->nverts);
    c->z = (int32_t)(s[2] / o->nverts);
}

/* The plane through apex q and points a, b, oriented so that the centroid c
 * is on its positive side: returns m.(x - q) for that orientation in *val,
 * and |m|_inf (0 for a degenerate plane). */
static int64_t vol_side(const struct fx_vec *q, const struct fx_vec *a, const struct fx_vec *b,
                        const struct fx_vec *c, const struct fx_vec *x, int64_t *val)
{
    struct fx_vec qa, qb, qc, qx;
    struct vol_v64 m;
    fx_sub(a, q, &qa);
    fx_sub(b, q, &qb);
    fx_sub(c, q, &qc);
    fx_sub(x, q, &qx);
    vol_cross(&qa, &qb, &m);
    int64_t v = vol_dot(&m, &qx);
    *val = vol_dot(&m, &qc) < 0 ? -v : v;
    return vol_absmax(&m);
}

/* --- building ------------------------------------------------------------ */

/* Silhouette of object o seen from q: the cycle of edges between faces
 * front to q (F > 0) and the others, clockwise seen from q, into out[].
 * next[] is scratch of o->nverts words.  Returns its length, or -1 when it
 * is not one simple cycle (then the caller falls back to VOL_THROUGH). */
static int vol_silhouette(struct fw *fw, const struct scn_object *o, const struct fx_vec *q,
                          uint16_t *next, uint16_t *out)
{
    unsigned nf = o->nfaces, nv = o->nverts, set = 0;
    for (unsigned v = 0; v < nv; v++)
        next[v] = VOL_NIL;
    for (unsigned k = 0; k < nf; k++) {
        unsigned fk = o->first_face + k;
        if (vol_face_at(fw, fk, q) <= 0)
            continue;
        struct scn_face *fc = scn_face(fw, fk);
        const uint16_t *fv = scn_face_verts(fc);
        unsigned n = fc->nverts;
        for (unsigned e = 0; e < n; e++) {
            uint16_t a = fv[e], b = fv[e + 1 == n ? 0 : e + 1];
            for (unsigned j = 0; j < nf; j++) {
                unsigned fj = o->first_face + j;
                if (j == k || !scn_face_has_edge(scn_face(fw, fj), b, a))
                    continue;
                if (vol_face_at(fw, fj, q) <= 0) {
                    if (next[a] != VOL_NIL)
                        return -1;
                    next[a] = b;
                    set++;
                }
                break;
            }
        }
    }
    if (set < 3)
        return -1;
    unsigned start = 0;
    while (next[start] == VOL_NIL)
        start++;
    unsigned len = 0, v = start;
    do {
        if (len >= set || next[v] == VOL_NIL)
            return -1;
        out[len++] = (uint16_t)v;
        v = next[v];
    } while (v != start);
    return len == set ? (int)len : -1;
}

static int vol_find(const uint16_t *list, int n, unsigned v)
{
    for (int i = 0; i < n; i++)
        if (list[i] == v)
            return i;
    return -1;
}

/* Whether the lamp segment (whole = 0) or its whole line (whole = 1) meets
 * the interior of V; for the line, *beyond2 = 1 when V lies beyond q2. */
static int vol_line_meets(struct fw *fw, const struct scn_object *o, const struct fx_vec *q1,
                          const struct fx_vec *q2, int line, int *beyond2)
{
    /* t in Q30; the segment is t in [0, 2^30] */
    const int64_t one = (int64_t)1 << 30, big = (int64_t)1 << 40;
    int64_t lo = line ? -big : 0, hi = line ? big : one;
    for (unsigned k = 0; k < o->nfaces; k++) {
        int64_t f1 = vol_face_at(fw, o->first_face + k, q1);
        int64_t f2 = vol_face_at(fw, o->first_face + k, q2);
        /* keep f1 + t (f2 - f1) < 0 */
        if (f1 == f2) {
            if (f1 >= 0)
                return 0;
            continue;
        }
        int64_t t = ((f1 * one) / (f1 - f2)); /* where it crosses the plane */
        if (f2 > f1) {
            if (t < hi)
                hi = t;
        } else {
            if (t > lo)
                lo = t;
        }
        if (hi - lo <= 16)
            return 0;
    }
    if (beyond2)
        *beyond2 = lo >= one;
    return 1;
}

/* det(u, a - q1, b - q1) > 0: b is counterclockwise of a around u. */
static int64_t vol_turn(const struct fx_vec *q1, const struct fx_vec *u, const struct fx_vec *a,
                        const struct fx_vec *b)
{
    struct fx_vec qa, qb;
    struct vol_v64 m;
    fx_sub(a, q1, &qa);
    fx_sub(b, q1, &qb);
    vol_cross(&qa, &qb, &m);
    return vol_dot(&m, u);
}

/* A vertex of V tied in angle around the lamp axis with vertex t (so with
 * the same plane [Q1, Q2, .] and V on the same side of it), on both
 * silhouettes and not on the lamp's line; t itself when there is none. */
static unsigned vol_tied(struct fw *fw, const struct scn_object *o, const struct fx_vec *q1,
                         const struct fx_vec *q2, const struct fx_vec *u, unsigned t,
                         const uint16_t *s1, int n1, const uint16_t *s2, int n2)
{
    struct fx_vec a, b, d12, dp;
    struct vol_v64 m;
    scn_vertex_m(fw, o, t, &a);
    fx_sub(q1, q2, &d12);
    for (unsigned v = 0; v < o->nverts; v++) {
        if (vol_find(s1, n1, v) < 0 || vol_find(s2, n2, v) < 0)
            continue;
        scn_vertex_m(fw, o, v, &b);
        if (vol_turn(q1, u, &a, &b) != 0)
            continue;
        fx_sub(&b, q2, &dp);
        vol_cross(&d12, &dp, &m);
        if (vol_absmax(&m) == 0)
            continue;
        return v;
    }
    return t;
}

/* Binary angle (65536 = 2 pi) of vertex x around the lamp axis, from the
 * vertical (eq. 7, Fig. 3). */
static uint16_t vol_gamma(const struct fx_vec *q1, const struct fx_vec *ev, const struct fx_vec *eh,
                          const struct fx_vec *x)
{
    struct fx_vec d;
    fx_sub(x, q1, &d);
    int64_t cv = fx_dot(&d, ev), ch = fx_dot(&d, eh);
    fx_ang g = fx_atan2(ch, cv); /* Q2.30 radians, [-pi, pi] */
    int64_t b = g * 32768 / (int64_t)FX_PI_Q30;
    return (uint16_t)(int16_t)b;
}

static unsigned vol_rec_words(unsigned n, int wide)
{
    unsigned w = (unsigned)(sizeof(struct vol_rec) / 2) + (wide ? n : (n + 1) / 2);
    return (w + 1) & ~1u;
}

static void vol_put(struct vol_rec *r, unsigned k, unsigned v)
{
    if (r->wide)
        ((uint16_t *)(r + 1))[k] = (uint16_t)v;
    else
        ((uint8_t *)(r + 1))[k] = (uint8_t)v;
}

unsigned vol_vertex(const struct vol_rec *r, unsigned k)
{
    return r->wide ? ((const uint16_t *)(r + 1))[k] : ((const uint8_t *)(r + 1))[k];
}

/* The lamp ends in the record's order (after the swap of eq. 6). */
static void vol_ends(struct fw *fw, unsigned l, const struct vol_rec *r, struct fx_vec *q1,
                     struct fx_vec *q2)
{
    struct scn_lamp *la = scn_lamp(fw, l);
    *q1 = r->swap ? la->q2 : la->q1;
    *q2 = r->swap ? la->q1 : la->q2;
}

void vol_frame_of_lamp(struct fw *fw, unsigned l, struct vol_frame *fr)
{
    /* the lamp axis and the reference directions of eq. 7 */
    struct scn_lamp *la = scn_lamp(fw, l);
    struct fx_vec u, ev, z = {0, 0, FX_UNIT_ONE};
    fx_sub(&la->q2, &la->q1, &u);
    struct fx_vec un;
    fx_normalize64(u.x, u.y, u.z, &un);
    int64_t uz = un.z;
    if (uz > (FX_UNIT_ONE / 8) * 7 || uz < -(FX_UNIT_ONE / 8) * 7)
        z.x = FX_UNIT_ONE, z.z = 0; /* a vertical lamp: angles from x */
    int64_t zu = fx_shr_round(fx_dot(&z, &un), FX_UNIT_FRAC);
    fx_normalize64((int64_t)z.x * FX_UNIT_ONE - zu * un.x, (int64_t)z.y * FX_UNIT_ONE - zu * un.y,
                   (int64_t)z.z * FX_UNIT_ONE - zu * un.z, &ev);
    struct fx_vec t;
    fx_cross_shr(&un, &ev, 30, &t);
    fr->ev = ev;
    fr->eh = t;

}

/* One object's record under construction (vol_build): the lamp ends in
 * the record's order, the lamp axis u = Q2 - Q1 as the scene has it, the
 * frame of eq. 7, and the silhouettes C1 (from q1) and C2 (from q2) in
 * scratch past the record (n1, n2: their lengths, <= 0 when none). */
struct vol_obj {
    struct fw *fw;
    const struct scn_object *ob;
    struct vol_rec *r;
    struct fx_vec q1, q2, u;
    const struct vol_frame *fr;
    uint16_t *scratch, *s1, *s2;
    int n1, n2;
};

/* Both silhouettes, C2 only when C1 closes. */
static void vol_silhouettes(struct vol_obj *c)
{
    c->n1 = vol_silhouette(c->fw, c->ob, &c->q1, c->scratch, c->s1);
    c->n2 = c->n1 > 0 ? vol_silhouette(c->fw, c->ob, &c->q2, c->scratch, c->s2) : -1;
}

/* Case B (the lamp's line meets V, its segment does not); eq. 6: Q2 inside
 * the pyramid from Q1 over C1 exactly when V lies beyond Q2 on the line --
 * then swap. */
static void vol_case_b(struct vol_obj *c, int beyond2)
{
    if (beyond2) {
        struct fx_vec t = c->q1;
        c->r->swap = 1;
        c->q1 = c->q2;
        c->q2 = t;
    }
    vol_silhouettes(c);
    if (c->n1 > 0 && c->n2 > 0)
        c->r->vcase = VOL_B;
}

/* Case A's extreme vertices in angle around the lamp axis (eqs. 4-5):
 * vmin (number *imin) and vmax, every vertex of V turning from vmin
 * towards vmax by less than half a turn; 0 when V does not lie in such a
 * wedge. */
static int vol_extremes(const struct vol_obj *c, unsigned *imin, struct fx_vec *vmin,
                        unsigned *imax, struct fx_vec *vmax)
{
    struct fx_vec a;
    const struct fx_vec *q1 = &c->q1, *u = &c->u;
    *imin = *imax = 0;
    scn_vertex_m(c->fw, c->ob, 0, vmin);
    *vmax = *vmin;
    for (unsigned v = 1; v < c->ob->nverts; v++) {
        scn_vertex_m(c->fw, c->ob, v, &a);
        if (vol_turn(q1, u, &a, vmin) > 0) {
            *vmin = a;
            *imin = v;
        }
        if (vol_turn(q1, u, vmax, &a) > 0) {
            *vmax = a;
            *imax = v;
        }
    }
    if (vol_turn(q1, u, vmin, vmax) <= 0)
        return 0;
    for (unsigned v = 0; v < c->ob->nverts; v++) {
        scn_vertex_m(c->fw, c->ob, v, &a);
        if (vol_turn(q1, u, vmin, &a) < 0 || vol_turn(q1, u, &a, vmax) < 0)
            return 0;
    }
    return 1;
}

/* Case A with both silhouettes: the critical vertices P_L, P_R on both
 * (their positions in C1, C2) and the span of eq. 7; the record stays
 * VOL_THROUGH when they are not on both. */
static void vol_critical(struct vol_obj *c, unsigned imin, const struct fx_vec *vmin,
                         unsigned imax, const struct fx_vec *vmax)
{
    const uint16_t *s1 = c->s1, *s2 = c->s2;
    int n1 = c->n1, n2 = c->n2;
    /* P_L: V on the positive side of [Q1, Q2, P_L] (eq. 4),
     * F_S = (X - Q1) . ((Q1 - Q2) x (P - Q2)) (app. 1) */
    struct fx_vec d12, dp, dx;
    struct vol_v64 m;
    fx_sub(&c->q1, &c->q2, &d12);
    fx_sub(vmin, &c->q2, &dp);
    vol_cross(&d12, &dp, &m);
    fx_sub(vmax, &c->q1, &dx);
    unsigned il = imin, ir = imax;
    if (vol_dot(&m, &dx) < 0) {
        il = imax;
        ir = imin;
    }
    int p1 = vol_find(s1, n1, il), p2 = vol_find(s1, n1, ir);
    int p3 = vol_find(s2, n2, il), p4 = vol_find(s2, n2, ir);
    /* ties (a face of V in a plane through the lamp: several vertices
     * extreme in angle): the paper picks any; take one that lies on both
     * silhouettes */
    if (p1 < 0 || p3 < 0) {
        il = vol_tied(c->fw, c->ob, &c->q1, &c->q2, &c->u, il, s1, n1, s2, n2);
        p1 = vol_find(s1, n1, il);
        p3 = vol_find(s2, n2, il);
    }
    if (p2 < 0 || p4 < 0) {
        ir = vol_tied(c->fw, c->ob, &c->q1, &c->q2, &c->u, ir, s1, n1, s2, n2);
        p2 = vol_find(s1, n1, ir);
        p4 = vol_find(s2, n2, ir);
    }
    if (p1 < 0 || p2 < 0 || p3 < 0 || p4 < 0)
        return;
    struct vol_rec *r = c->r;
    r->vcase = VOL_A;
    r->il1 = (uint16_t)p1;
    r->ir1 = (uint16_t)p2;
    r->il2 = (uint16_t)p3;
    r->ir2 = (uint16_t)p4;
    uint16_t g0 = vol_gamma(&c->q1, &c->fr->ev, &c->fr->eh, vmin);
    uint16_t g1 = vol_gamma(&c->q1, &c->fr->ev, &c->fr->eh, vmax);
    /* vmax is counterclockwise of vmin: the span runs from the smaller
     * binary angle in that sense; widened */
    uint16_t s = g0, w = (uint16_t)(g1 - g0);
    if (w > 0x8000) { /* rounding put them the other way */
        s = g1;
        w = (uint16_t)(g0 - g1);
    }
    r->gl = (uint16_t)(s - 4);
    r->gw = (uint16_t)(w + 8);
}

/* Case A (the lamp's line misses V): the extremes, both silhouettes, the
 * critical vertices. */
static void vol_case_a(struct vol_obj *c)
{
    struct fx_vec vmin, vmax;
    unsigned imin, imax;
    if (!vol_extremes(c, &imin, &vmin, &imax, &vmax)) {
        c->n1 = c->n2 = -1;
        return;
    }
    vol_silhouettes(c);
    if (c->n1 > 0 && c->n2 > 0)
        vol_critical(c, imin, &vmin, imax, &vmax);
}

/* The record's header for its case, and C1, C2 copied forward into it
 * (s1, s2 lie past where the lists go); returns its size in words. */
static unsigned vol_close(const struct vol_obj *c, int wide)
{
    struct vol_rec *r = c->r;
    int n1 = c->n1, n2 = c->n2;
    if (r->vcase == VOL_THROUGH || n1 <= 0 || n2 <= 0) {
        r->vcase = VOL_THROUGH;
        r->n1 = r->n2 = 0;
        r->swap = 0;
        r->gl = 0;
        r->gw = 0xFFFF;
    } else {
        r->n1 = (uint16_t)n1;
        r->n2 = (uint16_t)n2;
        for (int k = 0; k < n1; k++)
            vol_put(r, (unsigned)k, c->s1[k]);
        for (int k = 0; k < n2; k++)
            vol_put(r, (unsigned)(n1 + k), c->s2[k]);
    }
    return vol_rec_words((unsigned)(r->n1 + r->n2), wide);
}

core_ix vol_build(struct fw *fw, unsigned l, uint32_t *words)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned no = sc->nobjects;
    struct scn_lamp *la = scn_lamp(fw, l);
    uint32_t top = (no + 1) & ~1u; /* the offset table, then the records */
    core_ix blk = core_alloc(&fw->core, CORE_LAMP, top, "shadow polyhedra");

    struct vol_frame fr;
    struct vol_obj c;
    c.fw = fw;
    c.fr = &fr;
    fx_sub(&la->q2, &la->q1, &c.u);
    vol_frame_of_lamp(fw, l, &fr);
    for (unsigned o = 0; o < no; o++) {
        const struct scn_object *ob = scn_object(fw, o);
        unsigned nv = ob->nverts;
        int wide = nv > 256;
        /* room: header, both silhouettes (<= nv each), scratch next[] */
        uint32_t need = (uint32_t)(sizeof(struct vol_rec) / 2) + 3 * nv + 2;
        /* short of core: no record at all; offset 0 reads as vol_through
         * (ROM), always a candidate */
        if (core_free_words(&fw->core) < need + VOL_RESERVE + 3u * sc->nfaces) {
            ((uint16_t *)core_ptr(&fw->core, blk))[o] = 0;
            continue;
        }
        core_grow(&fw->core, blk, need, "shadow polyhedra");
        uint16_t *base = (uint16_t *)core_ptr(&fw->core, blk);
        base[o] = (uint16_t)top;
        struct vol_rec *r = (struct vol_rec *)(base + top);
        c.ob = ob;
        c.r = r;
        c.scratch = base + top + need - nv;
        c.s1 = c.scratch - 2 * nv;
        c.s2 = c.scratch - nv;
        c.n1 = c.n2 = -1;
        c.q1 = la->q1;
        c.q2 = la->q2;
        r->vcase = VOL_THROUGH;
        r->swap = 0;
        r->wide = (uint8_t)wide;
        r->n1 = r->n2 = 0;
        r->gl = 0;
        r->gw = 0xFFFF;
        int beyond2 = 0;
        if (vol_line_meets(fw, ob, &c.q1, &c.q2, 0, 0))
            ; /* the segment meets V: VOL_THROUGH */
        else if (vol_line_meets(fw, ob, &c.q1, &c.q2, 1, &beyond2))
            vol_case_b(&c, beyond2);
        else
            vol_case_a(&c);
        top += vol_close(&c, wide);
        core_shrink(&fw->core, blk, top);
    }
    *words = top;
    return blk;
}

/* The record of an object that got none (core was short): always a
 * candidate, never umbra. */
static const struct vol_rec vol_through = {VOL_THROUGH, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFFFF};

const struct vol_rec *vol_get(struct fw *fw, core_ix blk, unsigned o)
{
    const uint16_t *base = (const uint16_t *)core_ptr(&fw->core, blk);
    if (base[o] == 0)
        return &vol_through;
    return (const struct vol_rec *)(base + base[o]);
}

/* --- tests on the polyhedra -------------------------------------------------- */

/* The bounding planes of the penumbra (umbra = 0) or umbra polyhedron are
 * enumerated once, by vol_enum, for both users: the direct test at a point
 * (vol_inside_slow) and the cut of a polygon (vol_clip).  A side plane
 * is given as apex q, points a, b and the centroid c (vol_side); a face of V
 * by its number.  Each emitter returns nonzero to stop. */
struct vol_emit {
    int (*side)(struct vol_emit *em, const struct fx_vec *q, const struct fx_vec *a,
                const struct fx_vec *b, const struct fx_vec *c);
    int (*face)(struct vol_emit *em, unsigned f);
};

static int vol_enum(struct fw *fw, unsigned l, const struct vol_rec *r, unsigned o, int umbra,
                    struct vol_emit *em)
{
    struct scn_object *ob = scn_object(fw, o);
    struct fx_vec q1, q2, c, a, b;
    int rv;
    vol_ends(fw, l, r, &q1, &q2);
    vol_centroid(fw, ob, &c);
    unsigned n1 = r->n1, n2 = r->n2;
    /* side planes: from C1 with apex Q1, from C2 with apex Q2, over the
     * ranges of 3.4.1 */
    for (int part = 0; part < 2; part++) {
        unsigned n = part ? n2 : n1, off = part ? n1 : 0, from, to;
        const struct fx_vec *q = part ? &q2 : &q1;
        if (r->vcase == VOL_B) {
            if (part != umbra)
                continue; /* case B: penumbra from Q1's C1, umbra from Q2's C2 */
            from = 0;
            to = n;
        } else {
            /* case A: penumbra C1 P_L -> P_R, C2 P_R -> P_L; umbra the rest */
            unsigned il = part ? r->il2 : r->il1, ir = part ? r->ir2 : r->ir1;
            int fwd = (part == 0) != (umbra != 0); /* C1 pen, C2 umb: L -> R */
            from = fwd ? il : ir;
            to = fwd ? ir : il;
            to = (to + n - from) % n;
            if (to == 0)
                continue;
        }
        for (unsigned k = 0; k < to; k++) {
            unsigned i0 = (from + k) % n, i1 = (from + k + 1) % n;
            scn_vertex_m(fw, ob, vol_vertex(r, off + i0), &a);
            scn_vertex_m(fw, ob, vol_vertex(r, off + i1), &b);
            if ((rv = em->side(em, q, &a, &b, &c)) != 0)
                return rv;
        }
    }
    if (r->vcase == VOL_A && !umbra) {
        /* [Q2, Q1, P_L] and [Q1, Q2, P_R] */
        for (int k = 0; k < 2; k++) {
            scn_vertex_m(fw, ob, vol_vertex(r, k ? r->ir1 : r->il1), &a);
            if ((rv = em->side(em, &q1, &q2, &a, &c)) != 0)
                return rv;
        }
    }
    /* faces of V: case A penumbra class a, umbra class a or b; case B the
     * faces front to Q1 (penumbra) or Q2 (umbra) */
    for (unsigned k = 0; k < ob->nfaces; k++) {
        unsigned f = ob->first_face + k;
        int64_t f1 = vol_face_at(fw, f, &q1), f2 = vol_face_at(fw, f, &q2);
        int use;
        if (r->vcase == VOL_B)
            use = umbra ? f2 > 0 : f1 > 0;
        else if (umbra)
            use = f1 > 0 || f2 > 0;
        else
            use = f1 >= 0 && f2 >= 0 && (f1 > 0 || f2 > 0);
        if (!use)
            continue;
        if ((rv = em->face(em, f)) != 0)
            return rv;
    }
    return 0;
}

/* The direct test at x: every bounding plane as value g at x (>= 0 inside)
 * and scale |m|_inf (g / scale ~ distance in Q16.16, up to sqrt 3; 0 for a
 * degenerate plane, -1 for a face of V, whose g is the distance itself). */
struct vol_at {
    struct vol_emit em; /* first */
    struct fw *fw;
    const struct fx_vec *x;
    int64_t tol; /* Q16.16 */
    int umbra;
};

/* outside by more than tol: stop.  A degenerate plane (scale 0) bounds
 * nothing for the penumbra test (bigger is safe) and everything for the
 * umbra test (smaller is safe). */
static int vol_at_side(struct vol_emit *em, const struct fx_vec *q, const struct fx_vec *a,
                       const struct fx_vec *b, const struct fx_vec *c)
{
    struct vol_at *t = (struct vol_at *)em;
    int64_t g, scale = vol_side(q, a, b, c, t->x, &g);
    if (scale == 0)
        return t->umbra;
    return g < -t->tol * scale;
}

static int vol_at_face(struct vol_emit *em, unsigned f)
{
    struct vol_at *t = (struct vol_at *)em;
    /* a face plane: -F is the distance already */
    return -vol_face_at(t->fw, f, t->x) < -t->tol;
}

static int vol_inside_slow(struct fw *fw, unsigned l, const struct vol_rec *r, unsigned o,
                           const struct fx_vec *p, int umbra, int32_t tol)
{
    struct vol_at t;
    t.em.side = vol_at_side;
    t.em.face = vol_at_face;
    t.fw = fw;
    t.x = p;
    t.tol = tol;
    t.umbra = umbra;
    return vol_enum(fw, l, r, o, umbra, &t.em) == 0;
}

int vol_inside(struct fw *fw, unsigned l, core_ix blk, unsigned o, const struct fx_vec *p,
               int umbra, int32_t tol)
{
    const struct vol_rec *r = vol_get(fw, blk, o);
    if (r->vcase == VOL_NONE)
        return 0;
    if (r->vcase == VOL_THROUGH)
        return !umbra;
    return vol_inside_slow(fw, l, r, o, p, umbra, tol);
}

/* --- clipping a polygon by a polyhedron (the loops of loops.c) ---------------- */

struct vol_clipper {
    struct vol_emit em; /* first */
    struct fw *fw;
    struct fx_vec *pts, *tmp; /* the polygon, scratch (max each) */
    int n, max;
    int64_t tol;
    int umbra, over;
};

int vol_clip_plane(struct fx_vec *pts, int n, const int64_t *g, int64_t h, struct fx_vec *tmp,
                   int max)
{
    int m = 0, in = 0;
    for (int k = 0; k < n; k++)
        in += g[k] >= h;
    if (in == n)
        return n;
    if (in == 0)
        return 0;
    for (int k = 0; k < n; k++) {
        int k1 = k + 1 == n ? 0 : k + 1;
        int ik = g[k] >= h, ik1 = g[k1] >= h;
        if (ik) {
            if (m == max)
                return -1;
            tmp[m++] = pts[k];
        }
        if (ik == ik1)
            continue;
        /* the crossing: t = a / (a - b), a and b the end values less h
         * (their signs differ), scaled to 31 bits, t in Q30 */
        int64_t a = g[k] - h, b = g[k1] - h;
        int64_t ma = a < 0 ? -a : a, mb = b < 0 ? -b : b;
        int64_t big = ma > mb ? ma : mb;
        int s = 0;
        while ((big >> s) >= ((int64_t)1 << 31))
            s++;
        if (s) {
            a = a >= 0 ? a >> s : -(-a >> s);
            b = b >= 0 ? b >> s : -(-b >> s);
        }
        int64_t den = a - b; /* nonzero: |a| or |b| is >= 2^30 after a shift */
        if (den == 0)
            den = a >= 0 ? 1 : -1;
        int64_t tq = (a * ((int64_t)1 << 30)) / den; /* in [0, 2^30] */
        const int32_t *pa = &pts[k].x, *pb = &pts[k1].x;
        if (m == max)
            return -1;
        int32_t *o = &tmp[m++].x;
        for (int c = 0; c < 3; c++)
            o[c] = pa[c] + (int32_t)fx_shr_round(((int64_t)pb[c] - pa[c]) * tq, 30);
    }
    for (int k = 0; k < m; k++)
        pts[k] = tmp[k];
    return m < 3 ? 0 : m;
}

/* vol_clip_plane on the clipper's polygon; nonzero to stop (nothing left,
 * or too many vertices). */
static int vol_clip_by(struct vol_clipper *t, const int64_t *g, int64_t h)
{
    int m = vol_clip_plane(t->pts, t->n, g, h, t->tmp, t->max);
    if (m < 0) {
        t->over = 1;
        return 1;
    }
    t->n = m;
    return m == 0;
}

#define VOL_CLIP_MAXV 32 /* vertex values on the stack */

static int vol_clip_side(struct vol_emit *em, const struct fx_vec *q, const struct fx_vec *a,
                         const struct fx_vec *b, const struct fx_vec *c)
{
    struct vol_clipper *t = (struct vol_clipper *)em;
    struct fx_vec qa, qb, qc;
    struct vol_v64 m;
    int64_t g[VOL_CLIP_MAXV];
    fx_sub(a, q, &qa);
    fx_sub(b, q, &qb);
    fx_sub(c, q, &qc);
    vol_cross(&qa, &qb, &m);
    int64_t scale = vol_absmax(&m);
    if (scale == 0) {
        /* as vol_at_side: bounds nothing for the penumbra, all for the umbra */
        if (t->umbra)
            t->n = 0;
        return t->umbra;
    }
    /* vol_side's oriented m . (x - q) as m . x - m . q: the same integers
     * (|m| < 2^37, coordinates and differences < 2^22: no overflow) */
    if (vol_dot(&m, &qc) < 0) {
        m.x = -m.x;
        m.y = -m.y;
        m.z = -m.z;
    }
    int64_t mq = vol_dot(&m, q);
    for (int k = 0; k < t->n; k++)
        g[k] = vol_dot(&m, &t->pts[k]) - mq;
    return vol_clip_by(t, g, -t->tol * scale);
}

static int vol_clip_face(struct vol_emit *em, unsigned f)
{
    struct vol_clipper *t = (struct vol_clipper *)em;
    struct scn_plane pl;
    int64_t g[VOL_CLIP_MAXV];
    scn_plane(t->fw, f, &pl);
    for (int k = 0; k < t->n; k++)
        g[k] = -vol_fplane(&pl, &t->pts[k]);
    return vol_clip_by(t, g, -t->tol);
}

int vol_clip(struct fw *fw, unsigned l, core_ix blk, unsigned o, int umbra, int32_t tol,
             struct fx_vec *pts, int n, struct fx_vec *tmp, int max)
{
    const struct vol_rec *r = vol_get(fw, blk, o);
    if (max > VOL_CLIP_MAXV)
        max = VOL_CLIP_MAXV;
    if (r->vcase == VOL_NONE || (r->vcase == VOL_THROUGH && umbra) || n < 3)
        return 0;
    if (n > max)
        return -1;
    if (r->vcase == VOL_THROUGH)
        return n;
    struct vol_clipper t;
    t.em.side = vol_clip_side;
    t.em.face = vol_clip_face;
    t.fw = fw;
    t.pts = pts;
    t.tmp = tmp;
    t.n = n;
    t.max = max;
    t.tol = tol;
    t.umbra = umbra;
    t.over = 0;
    vol_enum(fw, l, r, o, umbra, &t.em);
    return t.over ? -1 : t.n;
}

#define VOL_MEET_V 16 /* face vertices kept on the stack */

int vol_face_may_meet(struct fw *fw, unsigned l, core_ix blk, unsigned o, unsigned f)
{
    struct scn_face *fc = scn_face(fw, f);
    struct scn_object *ob = scn_object(fw, o), *fo = scn_object(fw, fc->object);
    const uint16_t *fv = scn_face_verts(fc);
    struct fx_vec a;
    /* V must reach in front of the face's plane: for a plane normal to an
     * axis, V's extreme vertex on it is its bounding box's bound there */
    struct scn_plane pl;
    scn_plane(fw, f, &pl);
    int front = 0;
    const int32_t *n = &pl.n.x;
    int ax = -1;
    for (int k = 0; k < 3; k++)
        if (n[k] == FX_UNIT_ONE || n[k] == -FX_UNIT_ONE)
            ax = k;
    if (ax >= 0 && n[(ax + 1) % 3] == 0 && n[(ax + 2) % 3] == 0) {
        int64_t x = n[ax] > 0 ? vol_mm_q16((&ob->bmax.x)[ax]) : -(int64_t)vol_mm_q16((&ob->bmin.x)[ax]);
        front = x - pl.d > 2;
    } else {
        for (unsigned v = 0; v < ob->nverts && !front; v++) {
            scn_vertex_m(fw, ob, v, &a);
            front = vol_fplane(&pl, &a) > 2;
        }
    }
    if (!front)
        return 0;
    const struct vol_rec *r = vol_get(fw, blk, o);
    if (r->vcase == VOL_NONE)
        return 0;
    if (r->vcase == VOL_THROUGH)
        return 1;
    /* some plane of the penumbra polyhedron with every face vertex outside
     * it (by a millimetre) separates them; vol_side's value m . (x - q),
     * oriented, as m . x - m . q (the same integers) */
    struct fx_vec q1, q2, c, pa, pb, fx[VOL_MEET_V];
    unsigned nfv = fc->nverts;
    int fast = nfv <= VOL_MEET_V;
    for (unsigned v = 0; fast && v < nfv; v++)
        scn_vertex_m(fw, fo, fv[v], &fx[v]);
    vol_ends(fw, l, r, &q1, &q2);
    vol_centroid(fw, ob, &c);
    unsigned n1 = r->n1, n2 = r->n2;
    for (int part = 0; part < 2; part++) {
        unsigned nn = part ? n2 : n1, off = part ? n1 : 0, from, cnt;
        const struct fx_vec *q = part ? &q2 : &q1;
        if (r->vcase == VOL_B) {
            if (part)
                continue;
            from = 0;
            cnt = nn;
        } else {
            unsigned il = part ? r->il2 : r->il1, ir = part ? r->ir2 : r->ir1;
            from = part ? ir : il;
            cnt = ((part ? il : ir) + nn - from) % nn;
        }
        for (unsigned k = 0; k < cnt; k++) {
            scn_vertex_m(fw, ob, vol_vertex(r, off + (from + k) % nn), &pa);
            scn_vertex_m(fw, ob, vol_vertex(r, off + (from + k + 1) % nn), &pb);
            int all_out = 1;
            if (fast) {
                struct fx_vec qa, qb, qc;
                struct vol_v64 m;
                fx_sub(&pa, q, &qa);
                fx_sub(&pb, q, &qb);
                fx_sub(&c, q, &qc);
                vol_cross(&qa, &qb, &m);
                int64_t sc = vol_absmax(&m);
                if (!sc)
                    continue; /* degenerate: separates nothing */
                if (vol_dot(&m, &qc) < 0) {
                    m.x = -m.x;
                    m.y = -m.y;
                    m.z = -m.z;
                }
                int64_t lim = vol_dot(&m, q) - 64 * sc;
                for (unsigned v = 0; v < nfv && all_out; v++)
                    if (vol_dot(&m, &fx[v]) >= lim)
                        all_out = 0;
            } else {
                for (unsigned v = 0; v < nfv && all_out; v++) {
                    int64_t g;
                    scn_vertex_m(fw, fo, fv[v], &a);
                    int64_t sc = vol_side(q, &pa, &pb, &c, &a, &g);
                    if (!sc || g >= -64 * sc)
                        all_out = 0;
                }
            }
            if (all_out)
                return 0;
        }
    }
    return 1;
}

int vol_point_gamma(struct fw *fw, unsigned l, const struct vol_frame *fr, const struct fx_vec *p,
                    uint16_t *g)
{
    struct fx_vec d;
    fx_sub(p, &scn_lamp(fw, l)->q1, &d);
    int64_t cv = fx_dot(&d, &fr->ev), ch = fx_dot(&d, &fr->eh); /* Q46 */
    const int64_t near = (int64_t)VOL_PT_NEAR << 30;
    if ((cv < 0 ? -cv : cv) < near && (ch < 0 ? -ch : ch) < near)
        return 0;
    *g = vol_gamma(&scn_lamp(fw, l)->q1, &fr->ev, &fr->eh, p);
    return 1;
}

int vol_span_holds(struct fw *fw, core_ix blk, unsigned o, uint16_t g)
{
    return vol_rec_span_holds(vol_get(fw, blk, o), g);
}

int vol_spans_overlap(const struct vol_rec *a, const struct vol_rec *b)
{
    if (a->gw == 0xFFFF || b->gw == 0xFFFF)
        return 1;
    uint16_t d1 = (uint16_t)(b->gl - a->gl), d2 = (uint16_t)(a->gl - b->gl);
    return d1 <= a->gw || d2 <= b->gw;
}
