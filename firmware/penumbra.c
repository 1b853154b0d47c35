/*
 * penumbra.c -- visible parts of the lamp seen from a point (PAPER.md 3.5.3,
 * appendix 2-4).  See penumbra.h for the method.
 *
 * Invariants and reasons:
 *  - The hidden part of the lamp by convex V seen from P is lamp ∩ SV, where
 *    SV = {X : segment PX meets V} is the shadow volume of V from P: the
 *    cone from P over V (bounded by the planes [P, P_i, P_i+1] of the
 *    silhouette edges seen from P) cut by the faces of V front to P.  Each
 *    bounding plane is one linear constraint along the lamp, so the hidden
 *    part is one interval and every end of it is an app. 4 crossing.
 *  - V is the intersection of its face planes, each through the centroid of
 *    its exact millimetre vertices (as senko-ref has it); a silhouette plane
 *    is the member of the pencil of its two faces that passes through P, so
 *    no vertex rounding and no orientation guess enters: the sign comes
 *    from the face classes themselves.
 *  - Plane values are int64 in a fine unit (Q28 normal times 2^-16 mm),
 *    below 2^62; products are taken after scaling both factors to 31 bits.
 *  - No core is taken here: everything is on the stack, bounded by
 *    PEN_MAX_CROSS and PEN_FCACHE.  The one core table read, the scene
 *    tables (lamp lengths, chunk boxes, polyhedron face planes and
 *    neighbours), is the
 *    caller's block, filled by pen_tables_fill and reached through
 *    pen_lamp_of; without it the answers are the same, only slower
 *    (pen_lamp_init's square root, the longer scan of pen_visible_some,
 *    the centroid sums of pen_face_plane and the edge search at every
 *    call).
 *  - Every shortcut here gives the answer of the plain computation bit for
 *    bit: the box face values in closed form, the order-free clipping, the
 *    millimetre thresholds of the box test, the chunk skips, the stored
 *    face planes (the same pen_face_plane, evaluated by the same code)
 *    (tests/test_penumbra.c compares with the previous implementation).
 */
#include "penumbra.h"
#include "fw.h"
#include "scene.h"

/* A lamp lying in a bounding plane of the shadow volume (within PEN_EPS_IN
 * plane units of it at both ends: a lamp in the plane of a face with P
 * in it too) only grazes V: not hidden, as in the exact computation with
 * open polyhedra.  0: exactly in the plane.  (A tolerance here would move
 * hard shadow edges, e.g. of edges parallel to the lamp, by the tolerance
 * times the lamp-to-receiver magnification.) */
#define PEN_EPS_IN 0

void pen_lamp_init(struct pen_lamp *pl, const struct fx_vec *q1, const struct fx_vec *q2)
{
    pl->q1 = *q1;
    pl->q2 = *q2;
    pl->f1.x = q1->x * 1000; /* Q16.16 m -> mm, exact within the scene's limits */
    pl->f1.y = q1->y * 1000;
    pl->f1.z = q1->z * 1000;
    pl->f2.x = q2->x * 1000;
    pl->f2.y = q2->y * 1000;
    pl->f2.z = q2->z * 1000;
    pl->chunks = 0;
    pl->tables = 0;
    pl->pofs = 0;
    int64_t dx = (int64_t)q2->x - q1->x, dy = (int64_t)q2->y - q1->y,
            dz = (int64_t)q2->z - q1->z;
    /* Q8.24: the Q32 square (< 3 2^44 within the scene's limits) times
     * 2^16, < 2^61.6 */
    pl->len = (int32_t)fx_isqrt64((uint64_t)(dx * dx + dy * dy + dz * dz) << 16);
}

void pen_lamp_scene(struct pen_lamp *pl, const struct scn_lamp *la)
{
    pen_lamp_init(pl, &la->q1, &la->q2);
    pl->f1 = la->f1;
    pl->f2 = la->f2;
    pl->len = la->len; /* the scene's, as the face classes and illum.h have it */
}

static int64_t pen_abs(int64_t v)
{
    return v < 0 ? -v : v;
}

/* Shift that brings |v| (v >= 0) below 2^bits. */
static int pen_fit(int64_t v, int bits)
{
    /* the least s >= 0 with v >> s < 2^bits: v's bit length less bits */
    int len = v > 0 ? 64 - __builtin_clzll((uint64_t)v) : 0;
    return len > bits ? len - bits : 0;
}

/* Keep the part of [*lo, *hi] where g(s) >= 0, g linear with g(0) = g1 and
 * g(len) = g2 (app. 4: the crossing is at len * g1 / (g1 - g2); which side
 * stays is the sign of the denominator).  s and len in Q8.24 metres (len <
 * 2^30.9, so len g1 < 2^62 with |g1| <= 2^31); the crossing is rounded to
 * the unit (60 nm), the ratio good to 2^-30 (len 2^-30: 1/64 unit a metre of
 * lamp). */
static void pen_clip(int64_t g1, int64_t g2, int32_t len, int32_t *lo, int32_t *hi)
{
    if (g1 >= 0 && g2 >= 0)
        return;
    if (g1 < 0 && g2 < 0) {
        *lo = len;
        *hi = 0;
        return;
    }
    /* scale both down to 31 bits (|g| <= INT32_MAX): the ratio keeps 30
     * bits of precision.  Halving k times with truncation toward zero is
     * |g| >> k with g's sign, so one shift by the least sufficient k does
     * it (|g| < 2^62: no INT64_MIN) */
    int k = pen_fit(pen_abs(g1) | pen_abs(g2), 31);
    if (k) {
        g1 = g1 >= 0 ? g1 >> k : -(-g1 >> k);
        g2 = g2 >= 0 ? g2 >> k : -(-g2 >> k);
    }
    int64_t den = g1 - g2; /* nonzero: the signs differ */
    int64_t num = (int64_t)len * g1;
    if (den < 0) {
        num = -num;
        den = -den;
    }
    int64_t s = num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
    if (s < 0)
        s = 0;
    if (s > len)
        s = len;
    if (g1 < 0) {
        if (s > *lo)
            *lo = (int32_t)s;
    } else {
        if (s < *hi)
            *hi = (int32_t)s;
    }
}

/* F_S of face f at P, Q1, Q2, in the fine unit: the outward normal (Q28)
 * times X - C, X in units of 2^-16 mm (P as given, the lamp's ends as read) and
 * C the face's centroid from its exact millimetre vertices -- the plane of
 * senko-ref (centroid, area normal), without the 7.6 um rounding of a
 * Q16.16 plane offset.  |X - C| < 2^32 units, so |F| < 2^61.6. */
struct pen_fval {
    int64_t p, q1, q2;
};

/* Face f's plane as pen_face_vals evaluates it: rec[0..2] the outward
 * normal in Q28 (Q2.30 >> 2, rounded), rec[3..5] the centroid in units of
 * 2^-16 mm (mm * 65536 / count, rounded; |.| < 2^31), 0 where the normal's
 * component is 0 (its term is 0 whatever the centroid: a box face, two of
 * three).  The scene tables keep it for polyhedron faces. */
static void pen_face_plane(struct fw *fw, const struct scn_object *o, unsigned f, int32_t *rec)
{
    struct scn_plane fp;
    scn_plane(fw, f, &fp);
    int64_t n[3] = {fx_shr_round(fp.n.x, 2), fx_shr_round(fp.n.y, 2), fx_shr_round(fp.n.z, 2)};
    struct scn_face *fc = scn_face(fw, f);
    const uint16_t *fv = scn_face_verts(fc);
    const struct scn_vtx *vt = scn_vertex(fw, o, 0);
    int64_t c[3] = {0, 0, 0};
    for (unsigned i = 0; i < fc->nverts; i++) {
        const struct scn_vtx *v = vt + fv[i];
        c[0] += v->x;
        c[1] += v->y;
        c[2] += v->z;
    }
    for (int k = 0; k < 3; k++) {
        rec[k] = (int32_t)n[k];
        if (n[k] == 0) {
            rec[3 + k] = 0;
            continue;
        }
        int64_t t = c[k] * 65536, m = fc->nverts;
        rec[3 + k] = (int32_t)(t >= 0 ? (t + m / 2) / m : -((-t + m / 2) / m));
    }
}

static void pen_plane_vals(const int32_t *rec, const struct fx_vec *p, const struct pen_lamp *pl,
                           struct pen_fval *out)
{
    const struct fx_vec *xs[3] = {p, &pl->f1, &pl->f2}; /* all in Q16.16 mm */
    int64_t r[3];
    for (int i = 0; i < 3; i++) {
        const int32_t *x = &xs[i]->x;
        r[i] = (int64_t)rec[0] * ((int64_t)x[0] - rec[3]) +
               (int64_t)rec[1] * ((int64_t)x[1] - rec[4]) +
               (int64_t)rec[2] * ((int64_t)x[2] - rec[5]);
    }
    out->p = r[0];
    out->q1 = r[1];
    out->q2 = r[2];
}

static void pen_face_vals(struct fw *fw, const struct scn_object *o, unsigned f,
                          const struct fx_vec *p, const struct pen_lamp *pl, struct pen_fval *out)
{
    int32_t rec[6];
    pen_face_plane(fw, o, f, rec);
    pen_plane_vals(rec, p, pl, out);
}

/* Box faces (scene.h, SCN_OBJ_BOX): z max, z min, x max, x min, y max, y min;
 * face k^1 is opposite face k, the other four are its neighbours. */
static const uint8_t pen_box_axis[6] = {2, 2, 0, 0, 1, 1};

/* pen_face_vals of face k of a box, in closed form (equal to it, bit for
 * bit): scn_plane gives n = +-axis exactly (Q2.30 one >> 2 = 2^28), and the
 * centroid of the face's four corners is its coordinate on that axis,
 * bmax (even k) or bmin (odd k), times 65536 with no rounding.  The box's
 * corners are its bounding box (scene.c). */
static void pen_box_vals(const struct scn_object *o, unsigned k, const struct fx_vec *p,
                         const struct pen_lamp *pl, struct pen_fval *out)
{
    unsigned ax = pen_box_axis[k];
    const int16_t *cb = (k & 1u) ? &o->bmin.x : &o->bmax.x;
    int64_t c = (int64_t)cb[ax] * 65536;
    int64_t n = (k & 1u) ? -((int64_t)1 << 28) : (int64_t)1 << 28;
    out->p = n * ((int64_t)(&p->x)[ax] - c);
    out->q1 = n * ((int64_t)(&pl->f1.x)[ax] - c);
    out->q2 = n * ((int64_t)(&pl->f2.x)[ax] - c);
}

/* One Q16.16 unit in the fine unit of pen_face_vals. */
#define PEN_FINE_Q16 ((int64_t)1000 << 28)
#define PEN_FCACHE 16 /* faces whose values pen_hidden keeps on the stack */

/* The values of face k of polyhedron o: from its plane record in the
 * scene tables (recs, 6 words a face) when there is one. */
static void pen_poly_vals(struct fw *fw, const struct scn_object *o, const int32_t *recs,
                          unsigned k, const struct fx_vec *p, const struct pen_lamp *pl,
                          struct pen_fval *out)
{
    if (recs)
        pen_plane_vals(recs + 6 * k, p, pl, out);
    else
        pen_face_vals(fw, o, o->first_face + k, p, pl, out);
}

static void pen_fget(struct fw *fw, const struct scn_object *o, const int32_t *recs, unsigned k,
                     const struct fx_vec *p, const struct pen_lamp *pl,
                     const struct pen_fval *cache, struct pen_fval *out)
{
    if (k < PEN_FCACHE)
        *out = cache[k];
    else
        pen_poly_vals(fw, o, recs, k, p, pl, out);
}

/* Clip [*lo, *hi] by the silhouette plane of front face k (values fk) and
 * back face j (fj) through P (see pen_hidden).  Returns 0 when nothing of
 * the lamp stays hidden (grazing, or the range emptied), else 1. */
static int pen_edge(const struct pen_fval *fk, const struct pen_fval *fj, int32_t len,
                    int32_t *lo, int32_t *hi)
{
    int sp = pen_fit(pen_abs(fk->p) | pen_abs(fj->p), 30);
    int sq = pen_fit(pen_abs(fk->q1) | pen_abs(fk->q2) | pen_abs(fj->q1) | pen_abs(fj->q2), 31);
    int64_t kp = fx_shr_round(fk->p, sp), jp = fx_shr_round(fj->p, sp);
    int64_t g1 = jp * fx_shr_round(fk->q1, sq) - kp * fx_shr_round(fj->q1, sq);
    int64_t g2 = jp * fx_shr_round(fk->q2, sq) - kp * fx_shr_round(fj->q2, sq);
    /* g = -G: >= 0 on V's side */
    if (g1 <= PEN_EPS_IN && g2 <= PEN_EPS_IN)
        return 0; /* the lamp lies in the plane: grazing */
    pen_clip(g1, g2, len, lo, hi);
    return *lo < *hi;
}

/* The cap, or a face of V's tangent cone at P: keep the part of the lamp
 * with F_S(Q) <= 0 for face values f.  Returns 0 when nothing of the lamp
 * stays hidden (grazing: the lamp runs along the face; or the range
 * emptied), else 1. */
static int pen_cap(const struct pen_fval *f, int32_t len, int32_t *lo, int32_t *hi)
{
    if (-f->q1 <= PEN_EPS_IN && -f->q2 <= PEN_EPS_IN)
        return 0;
    pen_clip(-f->q1, -f->q2, len, lo, hi);
    return *lo < *hi;
}

/* pen_hidden for a box (SCN_OBJ_BOX), the same steps on the closed-form
 * face values, the silhouette pairs (k, j) straight from the face layout. */
static int pen_hidden_box(const struct scn_object *o, const struct pen_lamp *pl,
                          const struct fx_vec *p, int32_t lo, int32_t hi, int32_t *h0,
                          int32_t *h1)
{
    struct pen_fval fv[6];
    int64_t fmax = INT64_MIN;
    const int64_t eps = PEN_EPS * PEN_FINE_Q16;
    unsigned k;
    for (k = 0; k < 6; k++) {
        pen_box_vals(o, k, p, pl, &fv[k]);
        if (fv[k].p > fmax)
            fmax = fv[k].p;
        if (fv[k].p > 0 && !pen_cap(&fv[k], pl->len, &lo, &hi))
            return 0;
    }
    if (fmax <= eps) {
        for (k = 0; k < 6; k++)
            if (fv[k].p >= -eps && !pen_cap(&fv[k], pl->len, &lo, &hi))
                return 0;
    } else {
        for (k = 0; k < 6; k++) {
            if (fv[k].p <= 0)
                continue;
            for (unsigned j = 0; j < 6; j++) {
                if (j == k || j == (k ^ 1u) || fv[j].p > 0)
                    continue; /* not a neighbour, or both front */
                if (fv[k].p < eps && -fv[j].p < eps)
                    continue; /* P on the edge's line: seen end-on */
                if (!pen_edge(&fv[k], &fv[j], pl->len, &lo, &hi))
                    return 0;
            }
        }
    }
    *h0 = lo;
    *h1 = hi;
    return 1;
}

/* pen_hidden for a polyhedron.  Not inlined: its face cache stays off the
 * stack of the box path (pen_hidden_box). */
static __attribute__((noinline)) int pen_hidden_poly(struct fw *fw, unsigned obj,
                                                     const struct scn_object *o,
                                                     const struct pen_lamp *pl,
                                                     const struct fx_vec *p, int32_t lo,
                                                     int32_t hi, int32_t *h0, int32_t *h1)
{
    unsigned nf = o->nfaces, k;
    const int32_t *recs = pl->pofs && pl->pofs[obj]
                              ? (const int32_t *)(const void *)(pl->tables + pl->pofs[obj])
                              : 0;
    struct pen_fval cache[PEN_FCACHE], fk, fj;
    int64_t fmax = INT64_MIN;
    const int64_t eps = PEN_EPS * PEN_FINE_Q16;

    for (k = 0; k < nf; k++) {
        struct pen_fval *fv = k < PEN_FCACHE ? &cache[k] : &fk;
        pen_poly_vals(fw, o, recs, k, p, pl, fv);
        if (fv->p > fmax)
            fmax = fv->p;
        /* the cap: Q beyond the faces of V front to P (F_S(Q) <= 0) */
        if (fv->p > 0 && !pen_cap(fv, pl->len, &lo, &hi))
            return 0;
    }
    if (fmax <= eps) {
        /* P on V's surface (contact: a floor point at the foot of a box):
         * the cone from P over V is V's tangent cone at P, the half-spaces
         * of the faces whose planes pass through P */
        for (k = 0; k < nf; k++) {
            pen_fget(fw, o, recs, k, p, pl, cache, &fk);
            if (fk.p >= -eps && !pen_cap(&fk, pl->len, &lo, &hi))
                return 0;
        }
        *h0 = lo;
        *h1 = hi;
        return 1;
    }

    /* the silhouette seen from P: edges a -> b of front faces k whose other
     * face j is a back face.  S_t = [P, a, b] is the plane of the pencil of
     * k and j through P: G(X) = F_k(P) F_j(X) - F_j(P) F_k(X), which is <= 0
     * on V's side (F_k(P) > 0 >= F_j(P)); the lamp is clipped to G <= 0
     * (app. 3-4: the crossing is at G(Q1) / (G(Q1) - G(Q2))).  Every
     * clip only narrows [lo, hi] (and the grazing exits return 0 whatever
     * came before), so the answer does not depend on the order of the
     * planes: a box (pen_hidden_box) takes its pairs (k, j) straight from
     * the face layout. */
    struct scn_face *fp[PEN_FCACHE];
    for (k = 0; k < nf && k < PEN_FCACHE; k++)
        fp[k] = scn_face(fw, o->first_face + k);
    /* the faces across the edges, from the tables (pen_face_nbr) */
    const uint16_t *nbr = recs ? (const uint16_t *)(const void *)(recs + 6 * nf) : 0;
    for (k = 0; k < nf; k++) {
        struct scn_face *fc = k < PEN_FCACHE ? fp[k] : scn_face(fw, o->first_face + k);
        unsigned n = fc->nverts;
        const uint16_t *nk = nbr;
        if (nbr)
            nbr += n;
        pen_fget(fw, o, recs, k, p, pl, cache, &fk);
        if (fk.p <= 0)
            continue;
        const uint16_t *fv = scn_face_verts(fc);
        for (unsigned e = 0; e < n; e++) {
            uint16_t va = fv[e], vb = fv[e + 1 == n ? 0 : e + 1];
            unsigned j;
            if (nk) {
                j = nk[e];
            } else {
                /* the face along b -> a (every directed edge of a
                 * polyhedron is on exactly one face, scene.c): a cached
                 * front face cannot be it for the silhouette, so it is not
                 * searched */
                for (j = 0; j < nf; j++)
                    if (j < PEN_FCACHE
                            ? cache[j].p <= 0 && scn_face_has_edge(fp[j], vb, va)
                            : j != k && scn_face_has_edge(scn_face(fw, o->first_face + j), vb, va))
                        break;
            }
            if (j == nf)
                continue;
            pen_fget(fw, o, recs, j, p, pl, cache, &fj);
            if (fj.p > 0)
                continue; /* both front: not on the silhouette */
            if (fk.p < eps && -fj.p < eps)
                continue; /* P on the edge's line: seen end-on */
            if (!pen_edge(&fk, &fj, pl->len, &lo, &hi))
                return 0;
        }
    }
    *h0 = lo;
    *h1 = hi;
    return 1;
}

int pen_hidden(struct fw *fw, unsigned obj, const struct pen_lamp *pl, const struct fx_vec *p,
               int32_t lo, int32_t hi, int32_t *h0, int32_t *h1)
{
    const struct scn_object *o = scn_object(fw, obj);
    if (lo >= hi)
        return 0;
    if (o->flags & SCN_OBJ_BOX)
        return pen_hidden_box(o, pl, p, lo, hi, h0, h1);
    return pen_hidden_poly(fw, obj, o, pl, p, lo, hi, h0, h1);
}

/* Q16.16 value of a bounding box coordinate, widened by a millimetre for
 * rounding, as pen_box_may_hide compares it: trunc(mm * 65536 / 1000). */
static int64_t pen_mm_q16(int32_t mm)
{
    return (int64_t)mm * FX_LEN_ONE / 1000;
}

/* The bounding box of the triangle p-q1-q2 as millimetre bounds on an
 * object's box: it may meet box [bmin, bmax] on axis k iff bmax[k] >=
 * amin[k] and bmin[k] <= amax[k].  Exactly the test of the Q16.16 form
 * (pen_mm_q16(bmax + 1) >= lo and pen_mm_q16(bmin - 1) <= hi, lo and hi
 * the triangle's extent): pen_mm_q16 is nondecreasing, so each is a
 * threshold on the millimetre value, found here once per point. */
struct pen_tbox {
    int32_t amin[3], amax[3];
};

static void pen_tbox_init(struct pen_tbox *tb, const struct pen_lamp *pl, const struct fx_vec *p)
{
    const int32_t *pp = &p->x, *q1 = &pl->q1.x, *q2 = &pl->q2.x;
    for (int k = 0; k < 3; k++) {
        /* P (Q16.16 mm) in Q16.16 m, rounded down and up: both the point
         * itself when it is a Q16.16-metre point (x 1000) */
        int32_t lo = pp[k] / 1000, hi = lo;
        if (lo * 1000 > pp[k])
            lo--;
        if (hi * 1000 < pp[k])
            hi++;
        /* the ends' planes are taken at 2^-16 mm (pen_lamp.f1, f2), within
         * half a unit of their Q16.16 here: one unit wider */
        if (q1[k] - 1 < lo) lo = q1[k] - 1;
        if (q2[k] - 1 < lo) lo = q2[k] - 1;
        if (q1[k] + 1 > hi) hi = q1[k] + 1;
        if (q2[k] + 1 > hi) hi = q2[k] + 1;
        /* |lo|, |hi| < 2^31: the millimetre estimates are within 2 of the
         * thresholds (65.536 units a millimetre) */
        int32_t a = (int32_t)((int64_t)lo * 1000 / FX_LEN_ONE);
        while (pen_mm_q16(a + 1) >= lo)
            a--;
        while (pen_mm_q16(a + 1) < lo)
            a++; /* the least a with pen_mm_q16(a + 1) >= lo */
        int32_t b = (int32_t)((int64_t)hi * 1000 / FX_LEN_ONE);
        while (pen_mm_q16(b - 1) > hi)
            b--;
        while (pen_mm_q16(b) <= hi)
            b++; /* the greatest b with pen_mm_q16(b - 1) <= hi */
        tb->amin[k] = a;
        tb->amax[k] = b;
    }
}

static int pen_tbox_meets(const struct pen_tbox *tb, const struct scn_object *o)
{
    return o->bmax.x >= tb->amin[0] && o->bmin.x <= tb->amax[0] && o->bmax.y >= tb->amin[1] &&
           o->bmin.y <= tb->amax[1] && o->bmax.z >= tb->amin[2] && o->bmin.z <= tb->amax[2];
}

/* The same test on a chunk's box (pen_tables_fill). */
static int pen_tbox_meets_chunk(const struct pen_tbox *tb, const int16_t *b)
{
    return b[3] >= tb->amin[0] && b[0] <= tb->amax[0] && b[4] >= tb->amin[1] &&
           b[1] <= tb->amax[1] && b[5] >= tb->amin[2] && b[2] <= tb->amax[2];
}

/* The tables' layout (words): the lamp lengths (2 a lamp); the chunk
 * boxes (6 a chunk); when the block is longer than that, the plane
 * records: an offset a object (words from the block's start to its first
 * face record, 0 for a box), padded to even, then per polyhedron 12 words
 * (6 int32) a face (pen_face_plane) and a word a face edge (pen_face_nbr),
 * padded to even. */
static uint32_t pen_poly_words(struct fw *fw, const struct scn_object *o)
{
    uint32_t w = 12u * o->nfaces;
    for (unsigned f = 0; f < o->nfaces; f++)
        w += scn_face(fw, o->first_face + f)->nverts;
    return (w + 1u) & ~1u;
}

/* For each edge a -> b of face k of polyhedron o, the face j != k that
 * runs along b -> a, the first in order (nf: none), as pen_hidden_poly
 * would search it; returns the face's vertex count. */
static unsigned pen_face_nbr(struct fw *fw, const struct scn_object *o, unsigned k, uint16_t *out)
{
    unsigned nf = o->nfaces;
    struct scn_face *fc = scn_face(fw, o->first_face + k);
    const uint16_t *fv = scn_face_verts(fc);
    unsigned n = fc->nverts;
    for (unsigned e = 0; e < n; e++) {
        uint16_t va = fv[e], vb = fv[e + 1 == n ? 0 : e + 1];
        unsigned j;
        for (j = 0; j < nf; j++)
            if (j != k && scn_face_has_edge(scn_face(fw, o->first_face + j), vb, va))
                break;
        out[e] = (uint16_t)j;
    }
    return n;
}
static uint32_t pen_tables_base(const struct scn_scene *sc)
{
    return 2u * sc->nlamps + (sc->nobjects + PEN_CHUNK - 1u) / PEN_CHUNK * 6u;
}

uint32_t pen_tables_words(struct fw *fw, uint32_t avail)
{
    const struct scn_scene *sc = scn_get(fw);
    uint32_t base = pen_tables_base(sc), faces = 0;
    for (unsigned k = 0; k < sc->nobjects; k++) {
        const struct scn_object *o = scn_object(fw, k);
        if (!(o->flags & SCN_OBJ_BOX))
            faces += pen_poly_words(fw, o);
    }
    uint32_t full = base + ((sc->nobjects + 1u) & ~1u) + faces;
    if (faces && full <= avail / 4 && full <= 0xFFFFu)
        return full; /* the records only where they leave the loops most of the room */
    return base <= avail ? base : 0;
}

void pen_tables_fill(struct fw *fw, void *blk, uint32_t words)
{
    const struct scn_scene *sc = scn_get(fw);
    unsigned no = sc->nobjects, nl = sc->nlamps;
    uint16_t *w = (uint16_t *)blk;
    uint32_t base = pen_tables_base(sc);
    int32_t *len = (int32_t *)blk;
    for (unsigned l = 0; l < nl; l++) {
        struct pen_lamp pl;
        const struct scn_lamp *la = scn_lamp(fw, l);
        pen_lamp_scene(&pl, la);
        len[l] = pl.len;
    }
    int16_t *box = (int16_t *)(len + nl);
    for (unsigned k = 0; k < no; k++) {
        const struct scn_object *o = scn_object(fw, k);
        const int16_t *bmin = &o->bmin.x, *bmax = &o->bmax.x;
        int16_t *b = box + 6 * (k / PEN_CHUNK);
        for (int a = 0; a < 3; a++) {
            if (k % PEN_CHUNK == 0 || bmin[a] < b[a])
                b[a] = bmin[a];
            if (k % PEN_CHUNK == 0 || bmax[a] > b[3 + a])
                b[3 + a] = bmax[a];
        }
    }
    if (words <= base)
        return;
    uint16_t *ofs = w + base;
    uint32_t at = base + ((no + 1u) & ~1u);
    for (unsigned k = 0; k < no; k++) {
        const struct scn_object *o = scn_object(fw, k);
        ofs[k] = 0;
        if (o->flags & SCN_OBJ_BOX)
            continue;
        ofs[k] = (uint16_t)at;
        uint16_t *nbr = w + at + 12u * o->nfaces;
        for (unsigned f = 0; f < o->nfaces; f++) {
            pen_face_plane(fw, o, o->first_face + f, (int32_t *)(void *)(w + at + 12u * f));
            nbr += pen_face_nbr(fw, o, f, nbr);
        }
        at += pen_poly_words(fw, o);
    }
}

void pen_lamp_of(struct fw *fw, const void *blk, uint32_t words, unsigned l, struct pen_lamp *pl)
{
    const struct scn_scene *sc = scn_get(fw);
    const uint16_t *w = (const uint16_t *)blk;
    const struct scn_lamp *la = scn_lamp(fw, l);
    const int32_t *len = (const int32_t *)blk;
    uint32_t base = pen_tables_base(sc);
    pl->q1 = la->q1;
    pl->q2 = la->q2;
    pl->f1 = la->f1;
    pl->f2 = la->f2;
    pl->len = len[l];
    pl->chunks = (const int16_t *)(len + sc->nlamps);
    pl->tables = w;
    pl->pofs = words > base ? w + base : 0;
}

int pen_box_may_hide(struct fw *fw, unsigned obj, const struct pen_lamp *pl,
                     const struct fx_vec *p)
{
    struct pen_tbox tb;
    pen_tbox_init(&tb, pl, p);
    return pen_tbox_meets(&tb, scn_object(fw, obj));
}

/* --- quantitative invisibility (Fig. 6) --------------------------------- */

struct pen_cross {
    int32_t s;
    int32_t d; /* +1: entering a hidden part, -1: leaving it */
};

static void pen_sort(struct pen_cross *c, int n)
{
    for (int i = 1; i < n; i++) {
        struct pen_cross t = c[i];
        int j = i - 1;
        while (j >= 0 && (c[j].s > t.s || (c[j].s == t.s && c[j].d < t.d))) {
            c[j + 1] = c[j];
            j--;
        }
        c[j + 1] = t;
    }
}

/* Rewrite the crossings as their union (disjoint hidden intervals, as
 * +1/-1 pairs), filling the smallest visible gaps until at most `keep`
 * intervals remain.  Returns the new count of crossings. */
static int pen_fold(struct pen_cross *c, int n, int keep)
{
    int m = 0, cnt = 0;
    pen_sort(c, n);
    for (int i = 0; i < n; i++) {
        if (c[i].d > 0) {
            if (cnt++ == 0) {
                if (m > 0 && c[m - 1].s >= c[i].s) {
                    m--; /* touching: the previous interval goes on */
                } else {
                    c[m].s = c[i].s;
                    c[m].d = 1;
                    m++;
                }
            }
        } else if (--cnt == 0) {
            c[m].s = c[i].s;
            c[m].d = -1;
            m++;
        }
    }
    while (m / 2 > keep) {
        int best = 1;
        for (int i = 3; i + 1 < m; i += 2)
            if (c[i + 1].s - c[i].s < c[best + 1].s - c[best].s)
                best = i;
        for (int i = best; i + 2 < m; i++)
            c[i] = c[i + 2];
        m -= 2;
    }
    return m;
}

static enum shd_state pen_finish(struct pen_cross *c, int n, int32_t lo, int32_t hi,
                                 struct shd_part *parts, int *nparts)
{
    int np = 0, cnt = 0;
    int32_t cur = lo;
    n = pen_fold(c, n, PEN_MAX_CROSS / 2);
    for (int i = 0; i < n; i++) {
        if (c[i].d > 0) {
            if (cnt == 0 && c[i].s > cur) {
                if (np == SHD_MAX_PARTS) {
                    /* fill the smallest hidden gap between visible parts */
                    int best = 0;
                    for (int k = 1; k + 1 < np; k++)
                        if (parts[k + 1].s0 - parts[k].s1 < parts[best + 1].s0 - parts[best].s1)
                            best = k;
                    parts[best].s1 = parts[best + 1].s1;
                    for (int k = best + 1; k + 1 < np; k++)
                        parts[k] = parts[k + 1];
                    np--;
                }
                parts[np].s0 = cur;
                parts[np].s1 = c[i].s;
                np++;
            }
            cnt++;
        } else if (--cnt == 0) {
            cur = c[i].s;
        }
    }
    if (cnt == 0 && cur < hi) {
        if (np == SHD_MAX_PARTS) {
            parts[np - 1].s1 = hi;
        } else {
            parts[np].s0 = cur;
            parts[np].s1 = hi;
            np++;
        }
    }
    *nparts = np;
    if (np == 0)
        return SHD_UMBRA;
    if (np == 1 && parts[0].s0 == lo && parts[0].s1 == hi)
        return SHD_LIT;
    return SHD_PENUMBRA;
}

/* Add object obj's hidden interval to the crossings. */
static int pen_add(struct fw *fw, unsigned obj, const struct pen_lamp *pl, const struct fx_vec *p,
                   int32_t lo, int32_t hi, struct pen_cross *c, int n)
{
    int32_t h0, h1;
    if (!pen_hidden(fw, obj, pl, p, lo, hi, &h0, &h1))
        return n;
    if (n + 2 > PEN_MAX_CROSS)
        n = pen_fold(c, n, PEN_MAX_CROSS / 2 - 1);
    c[n].s = h0;
    c[n].d = 1;
    c[n + 1].s = h1;
    c[n + 1].d = -1;
    return n + 2;
}

enum shd_state pen_visible(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                           int32_t lo, int32_t hi, const uint16_t *objs, unsigned n,
                           unsigned skip, struct shd_part *parts, int *nparts)
{
    struct pen_cross c[PEN_MAX_CROSS];
    int nc = 0;
    for (unsigned k = 0; k < n; k++)
        if (objs[k] != skip)
            nc = pen_add(fw, objs[k], pl, p, lo, hi, c, nc);
    return pen_finish(c, nc, lo, hi, parts, nparts);
}

enum shd_state pen_visible_some(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                                int32_t lo, int32_t hi, unsigned skip, pen_keep_fn keep,
                                void *ctx, struct shd_part *parts, int *nparts)
{
    struct pen_cross c[PEN_MAX_CROSS];
    int nc = 0;
    unsigned no = scn_get(fw)->nobjects;
    struct pen_tbox tb;
    pen_tbox_init(&tb, pl, p);
    /* the box test (pen_box_may_hide) first: it is the cheaper, and keep
     * is a pure predicate, so the objects kept are the same; a chunk whose
     * box misses the triangle's holds none of them */
    for (unsigned k0 = 0; k0 < no; k0 += PEN_CHUNK) {
        if (pl->chunks && !pen_tbox_meets_chunk(&tb, pl->chunks + 6 * (k0 / PEN_CHUNK)))
            continue;
        unsigned k1 = no - k0 > PEN_CHUNK ? k0 + PEN_CHUNK : no;
        for (unsigned k = k0; k < k1; k++)
            if (k != skip && pen_tbox_meets(&tb, scn_object(fw, k)) && (!keep || keep(ctx, k)))
                nc = pen_add(fw, k, pl, p, lo, hi, c, nc);
    }
    return pen_finish(c, nc, lo, hi, parts, nparts);
}

enum shd_state pen_visible_all(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                               int32_t lo, int32_t hi, unsigned skip, struct shd_part *parts,
                               int *nparts)
{
    return pen_visible_some(fw, pl, p, lo, hi, skip, 0, 0, parts, nparts);
}
