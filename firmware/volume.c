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

static void vol_centroid(struct fw *fw, const struct scn_object *o, struct fx_vec *c)
{
    int64_t s[3] = {0, 0, 0};
    struct fx_vec a;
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

core_ix vol_build(struct fw *fw, unsigned l, uint32_t *words)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned no = sc->nobjects;
    struct scn_lamp *la = scn_lamp(fw, l);
    uint32_t top = (no + 1) & ~1u; /* the offset table, then the records */
    core_ix blk = core_alloc(&fw->core, CORE_LAMP, top, "shadow polyhedra");

    struct fx_vec u, ev, eh;
    struct vol_frame fr;
    fx_sub(&la->q2, &la->q1, &u);
    vol_frame_of_lamp(fw, l, &fr);
    ev = fr.ev;
    eh = fr.eh;
    for (unsigned o = 0; o < no; o++) {
        struct scn_object *ob = scn_object(fw, o);
        unsigned nv = ob->nverts;
        int wide = nv > 256;
        /* room: header, both silhouettes (<= nv each), scratch next[] */
        uint32_t need = (uint32_t)(sizeof(struct vol_rec) / 2) + 3 * nv + 2;
        /* short of core: a bare VOL_THROUGH record (always a candidate) */
        int room = core_free_words(&fw->core) >= need + VOL_RESERVE + 3u * sc->nfaces;
        if (!room) {
            /* no record at all: offset 0 reads as vol_through (ROM) */
            ((uint16_t *)core_ptr(&fw->core, blk))[o] = 0;
            continue;
        }
        core_grow(&fw->core, blk, need, "shadow polyhedra");
        uint16_t *base = (uint16_t *)core_ptr(&fw->core, blk);
        base[o] = (uint16_t)top;
        struct vol_rec *r = (struct vol_rec *)(base + top);
        uint16_t *scratch = base + top + need - nv;
        uint16_t *s1 = scratch - 2 * nv, *s2 = scratch - nv;
        r->vcase = VOL_THROUGH;
        r->swap = 0;
        r->wide = (uint8_t)wide;
        r->n1 = r->n2 = 0;
        r->gl = 0;
        r->gw = 0xFFFF;
        struct fx_vec q1 = la->q1, q2 = la->q2;
        int beyond2 = 0;
        int n1 = -1, n2 = -1;
        if (vol_line_meets(fw, ob, &q1, &q2, 0, 0)) {
            /* the segment meets V: VOL_THROUGH */
        } else if (vol_line_meets(fw, ob, &q1, &q2, 1, &beyond2)) {
            /* case B; eq. 6: Q2 inside the pyramid from Q1 over C1 exactly
             * when V lies beyond Q2 on the line -- then swap */
            if (beyond2) {
                r->swap = 1;
                q1 = la->q2;
                q2 = la->q1;
            }
            n1 = vol_silhouette(fw, ob, &q1, scratch, s1);
            n2 = n1 > 0 ? vol_silhouette(fw, ob, &q2, scratch, s2) : -1;
            if (n1 > 0 && n2 > 0)
                r->vcase = VOL_B;
        } else {
            /* case A: the critical vertices are the extreme vertices in
             * angle around the lamp axis (eqs. 4-5) */
            struct fx_vec a, vmin, vmax;
            unsigned imin = 0, imax = 0;
            int ok = 1;
            scn_vertex_m(fw, ob, 0, &vmin);
            vmax = vmin;
            for (unsigned v = 1; v < nv; v++) {
                scn_vertex_m(fw, ob, v, &a);
                if (vol_turn(&q1, &u, &a, &vmin) > 0) {
                    vmin = a;
                    imin = v;
                }
                if (vol_turn(&q1, &u, &vmax, &a) > 0) {
                    vmax = a;
                    imax = v;
                }
            }
            if (vol_turn(&q1, &u, &vmin, &vmax) <= 0)
                ok = 0;
            for (unsigned v = 0; v < nv && ok; v++) {
                scn_vertex_m(fw, ob, v, &a);
                if (vol_turn(&q1, &u, &vmin, &a) < 0 || vol_turn(&q1, &u, &a, &vmax) < 0)
                    ok = 0;
            }
            n1 = ok ? vol_silhouette(fw, ob, &q1, scratch, s1) : -1;
            n2 = n1 > 0 ? vol_silhouette(fw, ob, &q2, scratch, s2) : -1;
            if (n1 > 0 && n2 > 0) {
                /* P_L: V on the positive side of [Q1, Q2, P_L] (eq. 4),
                 * F_S = (X - Q1) . ((Q1 - Q2) x (P - Q2)) (app. 1) */
                struct fx_vec d12, dp, dx;
                struct vol_v64 m;
                fx_sub(&q1, &q2, &d12);
                fx_sub(&vmin, &q2, &dp);
                vol_cross(&d12, &dp, &m);
                fx_sub(&vmax, &q1, &dx);
                unsigned il = imin, ir = imax;
                if (vol_dot(&m, &dx) < 0) {
                    il = imax;
                    ir = imin;
                }
                int p1 = vol_find(s1, n1, il), p2 = vol_find(s1, n1, ir);
                int p3 = vol_find(s2, n2, il), p4 = vol_find(s2, n2, ir);
                /* ties (a face of V in a plane through the lamp: several
                 * vertices extreme in angle): the paper picks any; take one
                 * that lies on both silhouettes */
                if (p1 < 0 || p3 < 0) {
                    il = vol_tied(fw, ob, &q1, &q2, &u, il, s1, n1, s2, n2);
                    p1 = vol_find(s1, n1, il);
                    p3 = vol_find(s2, n2, il);
                }
                if (p2 < 0 || p4 < 0) {
                    ir = vol_tied(fw, ob, &q1, &q2, &u, ir, s1, n1, s2, n2);
                    p2 = vol_find(s1, n1, ir);
                    p4 = vol_find(s2, n2, ir);
                }
                if (p1 >= 0 && p2 >= 0 && p3 >= 0 && p4 >= 0) {
                    r->vcase = VOL_A;
                    r->il1 = (uint16_t)p1;
                    r->ir1 = (uint16_t)p2;
                    r->il2 = (uint16_t)p3;
                    r->ir2 = (uint16_t)p4;
                    uint16_t g0 = vol_gamma(&q1, &ev, &eh, &vmin);
                    uint16_t g1 = vol_gamma(&q1, &ev, &eh, &vmax);
                    /* vmax is counterclockwise of vmin: the span runs from
                     * the smaller binary angle in that sense; widened */
                    uint16_t s = (uint16_t)(g0 - 0), w = (uint16_t)(g1 - g0);
                    if (w > 0x8000) { /* rounding put them the other way */
                        s = g1;
                        w = (uint16_t)(g0 - g1);
                    }
                    r->gl = (uint16_t)(s - 4);
                    r->gw = (uint16_t)(w + 8);
                }
            }
        }
        if (r->vcase == VOL_THROUGH || n1 <= 0 || n2 <= 0) {
            r->vcase = VOL_THROUGH;
            r->n1 = r->n2 = 0;
            r->swap = 0;
            r->gl = 0;
            r->gw = 0xFFFF;
        } else {
            r->n1 = (uint16_t)n1;
            r->n2 = (uint16_t)n2;
            /* s1, s2 lie past where the lists go: copy forward in order */
            for (int k = 0; k < n1; k++)
                vol_put(r, (unsigned)k, s1[k]);
            for (int k = 0; k < n2; k++)
                vol_put(r, (unsigned)(n1 + k), s2[k]);
        }
        unsigned rw = vol_rec_words((unsigned)(r->n1 + r->n2), wide);
        top += rw;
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
 * (vol_inside_slow) and the per-frame plane cache (vol_cache_fill).  A side plane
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

/* --- the plane cache ----------------------------------------------------------
 *
 * A record (int64 slots): [0] counts (penumbra side planes, penumbra faces,
 * umbra side planes, umbra faces: 16 bits each), [1] flags, then the
 * penumbra's planes, then the umbra's.  A side plane is 4 slots: M (3) and C
 * with M = s m and C = s m.q (s the centroid's sign of vol_side), so that
 * M.x - C, taken modulo 2^64, is exactly vol_side's signed m.(x - q) (which
 * fits in int64); then its scale |m|_inf.  A face plane is 2 slots: n and d
 * of its scn_plane as int32. */
#define VOL_C_SIDE 5
#define VOL_C_FACE 2
#define VOL_C_DEGEN 1 /* the umbra has a degenerate plane: never inside */

struct vol_fill {
    struct vol_emit em; /* first */
    struct fw *fw;
    int64_t *out;       /* 0: count only */
    unsigned nside, nface, slots;
    int umbra, degen;
};

static int vol_fill_side(struct vol_emit *em, const struct fx_vec *q, const struct fx_vec *a,
                         const struct fx_vec *b, const struct fx_vec *c)
{
    struct vol_fill *t = (struct vol_fill *)em;
    struct fx_vec qa, qb, qc;
    struct vol_v64 m;
    fx_sub(a, q, &qa);
    fx_sub(b, q, &qb);
    fx_sub(c, q, &qc);
    vol_cross(&qa, &qb, &m);
    int64_t scale = vol_absmax(&m);
    if (scale == 0) {
        /* bounds nothing for the penumbra, everything for the umbra */
        if (t->umbra)
            t->degen = 1;
        return 0;
    }
    if (t->out) {
        int neg = vol_dot(&m, &qc) < 0;
        uint64_t mx = (uint64_t)m.x, my = (uint64_t)m.y, mz = (uint64_t)m.z;
        if (neg) {
            mx = 0 - mx;
            my = 0 - my;
            mz = 0 - mz;
        }
        uint64_t cq = mx * (uint64_t)(int64_t)q->x + my * (uint64_t)(int64_t)q->y +
                      mz * (uint64_t)(int64_t)q->z;
        int64_t *d = t->out + t->slots;
        d[0] = (int64_t)mx;
        d[1] = (int64_t)my;
        d[2] = (int64_t)mz;
        d[3] = (int64_t)cq;
        d[4] = scale;
    }
    t->slots += VOL_C_SIDE;
    t->nside++;
    return 0;
}

/* Side planes first, then faces: two passes of vol_enum per polyhedron. */
static int vol_fill_face(struct vol_emit *em, unsigned f)
{
    struct vol_fill *t = (struct vol_fill *)em;
    if (t->out) {
        struct scn_plane pl;
        scn_plane(t->fw, f, &pl);
        int32_t *d = (int32_t *)(t->out + t->slots);
        d[0] = pl.n.x;
        d[1] = pl.n.y;
        d[2] = pl.n.z;
        d[3] = pl.d;
    }
    t->slots += VOL_C_FACE;
    t->nface++;
    return 0;
}

static int vol_fill_none(struct vol_emit *em, const struct fx_vec *q, const struct fx_vec *a,
                         const struct fx_vec *b, const struct fx_vec *c)
{
    (void)em;
    (void)q;
    (void)a;
    (void)b;
    (void)c;
    return 0;
}

static int vol_fill_noface(struct vol_emit *em, unsigned f)
{
    (void)em;
    (void)f;
    return 0;
}

/* Fills (out != 0) or sizes the record; returns its size in int64 slots,
 * 0 when o needs none (VOL_NONE, VOL_THROUGH: vol_inside answers at once). */
static unsigned vol_cache_do(struct fw *fw, unsigned l, core_ix blk, unsigned o, int64_t *out)
{
    const struct vol_rec *r = vol_get(fw, blk, o);
    if (r->vcase != VOL_A && r->vcase != VOL_B)
        return 0;
    struct vol_fill t;
    unsigned cnt[4];
    int degen = 0;
    t.fw = fw;
    t.out = out;
    t.slots = 2;
    for (int umbra = 0; umbra < 2; umbra++) {
        t.umbra = umbra;
        t.degen = 0;
        t.nside = t.nface = 0;
        t.em.side = vol_fill_side;
        t.em.face = vol_fill_noface;
        vol_enum(fw, l, r, o, umbra, &t.em);
        t.em.side = vol_fill_none;
        t.em.face = vol_fill_face;
        vol_enum(fw, l, r, o, umbra, &t.em);
        cnt[2 * umbra] = t.nside;
        cnt[2 * umbra + 1] = t.nface;
        if (umbra && t.degen)
            degen = 1;
    }
    if (out) {
        out[0] = (int64_t)((uint64_t)cnt[0] | (uint64_t)cnt[1] << 16 | (uint64_t)cnt[2] << 32 |
                           (uint64_t)cnt[3] << 48);
        out[1] = degen ? VOL_C_DEGEN : 0;
    }
    return t.slots;
}

unsigned vol_cache_slots(struct fw *fw, unsigned l, core_ix blk, unsigned o)
{
    return vol_cache_do(fw, l, blk, o, 0);
}

void vol_cache_fill(struct fw *fw, unsigned l, core_ix blk, unsigned o, int64_t *rec)
{
    vol_cache_do(fw, l, blk, o, rec);
}

int vol_cache_inside(const int64_t *rec, const struct fx_vec *p, int umbra, int32_t tol)
{
    uint64_t cnt = (uint64_t)rec[0];
    unsigned ps = (unsigned)(cnt & 0xFFFF), pf = (unsigned)(cnt >> 16 & 0xFFFF);
    unsigned ns = ps, nf = pf;
    const int64_t *d = rec + 2;
    if (umbra) {
        if (rec[1] & VOL_C_DEGEN)
            return 0;
        d += VOL_C_SIDE * ps + VOL_C_FACE * pf;
        ns = (unsigned)(cnt >> 32 & 0xFFFF);
        nf = (unsigned)(cnt >> 48 & 0xFFFF);
    }
    uint64_t x = (uint64_t)(int64_t)p->x, y = (uint64_t)(int64_t)p->y,
             z = (uint64_t)(int64_t)p->z;
    int64_t t = tol;
    for (unsigned k = 0; k < ns; k++, d += VOL_C_SIDE) {
        int64_t g = (int64_t)((uint64_t)d[0] * x + (uint64_t)d[1] * y + (uint64_t)d[2] * z -
                              (uint64_t)d[3]);
        if (g < -t * d[4])
            return 0;
    }
    for (unsigned k = 0; k < nf; k++, d += VOL_C_FACE) {
        const int32_t *n = (const int32_t *)d;
        int64_t v = (int64_t)n[0] * p->x + (int64_t)n[1] * p->y + (int64_t)n[2] * p->z;
        int64_t fv = fx_shr_round(v, FX_UNIT_FRAC) - n[3];
        if (-fv < -t)
            return 0;
    }
    return 1;
}

/* Whether every point of the segment pa..pb is certainly outside (by tol,
 * as vol_cache_inside(rec, ., 0, tol) decides) one of the penumbra
 * polyhedron's planes, allowing each point 1 unit (2^-16 m) per coordinate
 * of rounding.  For shd_lit_segment (pass 2's per-span query). */
int vol_cache_segment_outside(const int64_t *rec, const struct fx_vec *pa, const struct fx_vec *pb,
                              int32_t tol)
{
    uint64_t cnt = (uint64_t)rec[0];
    unsigned ns = (unsigned)(cnt & 0xFFFF), nf = (unsigned)(cnt >> 16 & 0xFFFF);
    const int64_t *d = rec + 2;
    const struct fx_vec *pp[2] = {pa, pb};
    int64_t t = tol;
    for (unsigned k = 0; k < ns; k++, d += VOL_C_SIDE) {
        int64_t lim = -t * d[4], slack = 0;
        for (int c = 0; c < 3; c++)
            slack += 2 * (d[c] < 0 ? -d[c] : d[c]);
        int out = 1;
        for (int q = 0; q < 2 && out; q++) {
            uint64_t x = (uint64_t)(int64_t)pp[q]->x, y = (uint64_t)(int64_t)pp[q]->y,
                     z = (uint64_t)(int64_t)pp[q]->z;
            int64_t g = (int64_t)((uint64_t)d[0] * x + (uint64_t)d[1] * y +
                                  (uint64_t)d[2] * z - (uint64_t)d[3]);
            int64_t gs;
            if (__builtin_add_overflow(g, slack, &gs) || gs >= lim)
                out = 0;
        }
        if (out)
            return 1;
    }
    for (unsigned k = 0; k < nf; k++, d += VOL_C_FACE) {
        const int32_t *n = (const int32_t *)d;
        int out = 1;
        for (int q = 0; q < 2 && out; q++) {
            int64_t v = (int64_t)n[0] * pp[q]->x + (int64_t)n[1] * pp[q]->y +
                        (int64_t)n[2] * pp[q]->z;
            int64_t fv = fx_shr_round(v, FX_UNIT_FRAC) - n[3];
            if (fv <= t + 6)
                out = 0;
        }
        if (out)
            return 1;
    }
    return 0;
}

int vol_face_may_meet(struct fw *fw, unsigned l, core_ix blk, unsigned o, unsigned f)
{
    struct scn_face *fc = scn_face(fw, f);
    struct scn_object *ob = scn_object(fw, o), *fo = scn_object(fw, fc->object);
    const uint16_t *fv = scn_face_verts(fc);
    struct fx_vec a;
    /* V must reach in front of the face's plane */
    struct scn_plane pl;
    scn_plane(fw, f, &pl);
    int front = 0;
    for (unsigned v = 0; v < ob->nverts && !front; v++) {
        scn_vertex_m(fw, ob, v, &a);
        front = vol_fplane(&pl, &a) > 2;
    }
    if (!front)
        return 0;
    const struct vol_rec *r = vol_get(fw, blk, o);
    if (r->vcase == VOL_NONE)
        return 0;
    if (r->vcase == VOL_THROUGH)
        return 1;
    /* some plane of the penumbra polyhedron with every face vertex outside
     * it (by a millimetre) separates them */
    struct fx_vec q1, q2, c, pa, pb;
    vol_ends(fw, l, r, &q1, &q2);
    vol_centroid(fw, ob, &c);
    unsigned n1 = r->n1, n2 = r->n2;
    for (int part = 0; part < 2; part++) {
        unsigned n = part ? n2 : n1, off = part ? n1 : 0, from, cnt;
        const struct fx_vec *q = part ? &q2 : &q1;
        if (r->vcase == VOL_B) {
            if (part)
                continue;
            from = 0;
            cnt = n;
        } else {
            unsigned il = part ? r->il2 : r->il1, ir = part ? r->ir2 : r->ir1;
            from = part ? ir : il;
            cnt = ((part ? il : ir) + n - from) % n;
        }
        for (unsigned k = 0; k < cnt; k++) {
            scn_vertex_m(fw, ob, vol_vertex(r, off + (from + k) % n), &pa);
            scn_vertex_m(fw, ob, vol_vertex(r, off + (from + k + 1) % n), &pb);
            int all_out = 1;
            for (unsigned v = 0; v < fc->nverts && all_out; v++) {
                int64_t g;
                scn_vertex_m(fw, fo, fv[v], &a);
                int64_t sc = vol_side(q, &pa, &pb, &c, &a, &g);
                if (!sc || g >= -64 * sc)
                    all_out = 0;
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
