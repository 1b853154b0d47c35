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
 *  - A silhouette plane's inner side is decided by the centroid of V (inside
 *    V, so strictly inside the cone), never by the face classes: a face whose
 *    plane nearly holds P (contact with a floor, a lamp in a face's plane)
 *    then yields the same plane whichever class rounding gives it.
 *  - Lengths are Q16.16 (coordinate differences < 2^22); silhouette-plane
 *    normals are cross products shifted right by PEN_CROSS_SHIFT, so their
 *    dot products with differences stay below 2^61.
 *  - No core is used: everything is on the stack, bounded by PEN_MAX_CROSS.
 */
#include "penumbra.h"
#include "fw.h"
#include "scene.h"

#define PEN_CROSS_SHIFT 8
/* A lamp lying in a bounding plane of the shadow volume (within PEN_EPS_IN
 * units of Q16.16 of it at both ends: a lamp in the plane of a face with P
 * in it too) only grazes V: not hidden, as in the exact computation with
 * open polyhedra.  0: exactly in the plane.  (A tolerance here would move
 * hard shadow edges, e.g. of edges parallel to the lamp, by the tolerance
 * times the lamp-to-receiver magnification.) */
#define PEN_EPS_IN 0

void pen_lamp_init(struct pen_lamp *pl, const struct fx_vec *q1, const struct fx_vec *q2)
{
    pl->q1 = *q1;
    pl->q2 = *q2;
    int64_t dx = (int64_t)q2->x - q1->x, dy = (int64_t)q2->y - q1->y,
            dz = (int64_t)q2->z - q1->z;
    pl->len = (int32_t)fx_isqrt64((uint64_t)(dx * dx + dy * dy + dz * dz));
}

/* Keep the part of [*lo, *hi] where g(s) >= 0, g linear with g(0) = g1 and
 * g(len) = g2 (app. 4: the crossing is at len * g1 / (g1 - g2); which side
 * stays is the sign of the denominator). */
static void pen_clip(int64_t g1, int64_t g2, int32_t len, int32_t *lo, int32_t *hi)
{
    if (g1 >= 0 && g2 >= 0)
        return;
    if (g1 < 0 && g2 < 0) {
        *lo = len;
        *hi = 0;
        return;
    }
    /* scale both down to 31 bits: the ratio keeps 30 bits of precision */
    while (g1 > INT32_MAX || g1 < -INT32_MAX || g2 > INT32_MAX || g2 < -INT32_MAX) {
        g1 /= 2;
        g2 /= 2;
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

/* F_S(X) of a face plane, Q16.16 in int64 (> 0: X in front). */
static int64_t pen_fplane(const struct scn_plane *pl, const struct fx_vec *x)
{
    int64_t d = (int64_t)pl->n.x * x->x + (int64_t)pl->n.y * x->y + (int64_t)pl->n.z * x->z;
    return fx_shr_round(d, FX_UNIT_FRAC) - pl->d;
}

struct pen_v64 {
    int64_t x, y, z;
};

/* m . d, m below 2^40, d below 2^23: below 2^64.6 in the worst corner, but
 * m = (a-P) x (b-P) >> 8 with all differences below 2^22 is below 2^37, so
 * the sum stays below 2^61. */
static int64_t pen_dot(const struct pen_v64 *m, const struct fx_vec *d)
{
    return m->x * d->x + m->y * d->y + m->z * d->z;
}

/* Vertex v of object o minus p, in Q22 metres from the exact millimetres
 * (scn_vertex_m rounds to Q16, 7.7 um, which the lamp/occluder distance
 * ratio magnifies along the lamp; here the rounding is 0.12 um). */
static void pen_rel_fine(struct fw *fw, const struct scn_object *o, unsigned v,
                         const struct fx_vec *p, int64_t d[3])
{
    const struct scn_vtx *x = scn_vertex(fw, o, v);
    const int16_t *mm = &x->x;
    const int32_t *pp = &p->x;
    for (int k = 0; k < 3; k++) {
        int64_t n = (int64_t)mm[k] * ((int64_t)1 << 22); /* mm 2^22 / 1000, rounded */
        int64_t q = n >= 0 ? (n + 500) / 1000 : -((-n + 500) / 1000);
        d[k] = q - (int64_t)pp[k] * 64;
    }
}

/* ((a - p) x (b - p)) >> (PEN_CROSS_SHIFT + 12) from the Q22 differences
 * (below 2^28: the products stay below 2^57): the same units as pen_cross
 * on Q16 differences, with the vertices exact. */
static void pen_cross_fine(struct fw *fw, const struct scn_object *o, unsigned va, unsigned vb,
                           const struct fx_vec *p, struct pen_v64 *m)
{
    int64_t a[3], b[3];
    pen_rel_fine(fw, o, va, p, a);
    pen_rel_fine(fw, o, vb, p, b);
    m->x = fx_shr_round(a[1] * b[2] - a[2] * b[1], PEN_CROSS_SHIFT + 12);
    m->y = fx_shr_round(a[2] * b[0] - a[0] * b[2], PEN_CROSS_SHIFT + 12);
    m->z = fx_shr_round(a[0] * b[1] - a[1] * b[0], PEN_CROSS_SHIFT + 12);
}

static int64_t pen_absmax3(int64_t a, int64_t b, int64_t c)
{
    a = a < 0 ? -a : a;
    b = b < 0 ? -b : b;
    c = c < 0 ? -c : c;
    return a > b ? (a > c ? a : c) : (b > c ? b : c);
}

/* Whether face `face` (global) holds the directed edge a -> b. */
static int pen_face_has_edge(struct fw *fw, unsigned face, uint16_t a, uint16_t b)
{
    struct scn_face *fc = scn_face(fw, face);
    const uint16_t *v = scn_face_verts(fc);
    unsigned n = fc->nverts;
    for (unsigned i = 0; i < n; i++)
        if (v[i] == a && v[i + 1 == n ? 0 : i + 1] == b)
            return 1;
    return 0;
}

int pen_hidden(struct fw *fw, unsigned obj, const struct pen_lamp *pl, const struct fx_vec *p,
               int32_t lo, int32_t hi, int32_t *h0, int32_t *h1)
{
    struct scn_object *o = scn_object(fw, obj);
    unsigned nf = o->nfaces, k;
    uint64_t front = 0; /* face classes seen from P, for objects of <= 64 faces */
    int64_t fmax = INT64_MIN;
    struct scn_plane fp;

    if (lo >= hi)
        return 0;
    for (k = 0; k < nf; k++) {
        scn_plane(fw, o->first_face + k, &fp);
        int64_t f = pen_fplane(&fp, p);
        if (f > fmax)
            fmax = f;
        if (f > 0) {
            if (k < 64)
                front |= (uint64_t)1 << k;
            /* the cap: Q beyond the faces of V front to P (F_S(Q) <= 0) */
            int64_t g1 = -pen_fplane(&fp, &pl->q1), g2 = -pen_fplane(&fp, &pl->q2);
            if (g1 <= PEN_EPS_IN && g2 <= PEN_EPS_IN)
                return 0; /* the lamp runs along the face: grazing */
            pen_clip(g1, g2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
    }
    if (fmax <= PEN_EPS) {
        /* P on V's surface (contact: a floor point at the foot of a box):
         * the cone from P over V is V's tangent cone at P, the half-spaces
         * of the faces whose planes pass through P */
        for (k = 0; k < nf; k++) {
            scn_plane(fw, o->first_face + k, &fp);
            if (pen_fplane(&fp, p) < -PEN_EPS)
                continue;
            int64_t g1 = -pen_fplane(&fp, &pl->q1), g2 = -pen_fplane(&fp, &pl->q2);
            if (g1 <= PEN_EPS_IN && g2 <= PEN_EPS_IN)
                return 0;
            pen_clip(g1, g2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
        *h0 = lo;
        *h1 = hi;
        return 1;
    }

    /* centroid of V: strictly inside, it orients the silhouette planes */
    int64_t cx = 0, cy = 0, cz = 0;
    struct fx_vec c, a, b;
    for (unsigned v = 0; v < o->nverts; v++) {
        scn_vertex_m(fw, o, v, &a);
        cx += a.x;
        cy += a.y;
        cz += a.z;
    }
    c.x = (int32_t)(cx / o->nverts);
    c.y = (int32_t)(cy / o->nverts);
    c.z = (int32_t)(cz / o->nverts);
    struct fx_vec pc, pq1, pq2;
    fx_sub(&c, p, &pc);
    fx_sub(&pl->q1, p, &pq1);
    fx_sub(&pl->q2, p, &pq2);

    /* the silhouette seen from P: edges a -> b of front faces whose other
     * face is a back face; each gives the plane S_t = [P, a, b] */
    for (k = 0; k < nf; k++) {
        unsigned fk = o->first_face + k;
        int isfront;
        if (k < 64) {
            isfront = (int)((front >> k) & 1);
        } else {
            scn_plane(fw, fk, &fp);
            isfront = pen_fplane(&fp, p) > 0;
        }
        if (!isfront)
            continue;
        struct scn_face *fc = scn_face(fw, fk);
        const uint16_t *fv = scn_face_verts(fc);
        unsigned n = fc->nverts;
        for (unsigned e = 0; e < n; e++) {
            uint16_t va = fv[e], vb = fv[e + 1 == n ? 0 : e + 1];
            int sil = 0;
            for (unsigned j = 0; j < nf && !sil; j++) {
                if (j == k)
                    continue;
                int jfront;
                if (j < 64) {
                    jfront = (int)((front >> j) & 1);
                } else {
                    scn_plane(fw, o->first_face + j, &fp);
                    jfront = pen_fplane(&fp, p) > 0;
                }
                if (!jfront && pen_face_has_edge(fw, o->first_face + j, vb, va))
                    sil = 1;
            }
            if (!sil)
                continue;
            struct fx_vec ab;
            struct pen_v64 m;
            scn_vertex_m(fw, o, va, &a);
            scn_vertex_m(fw, o, vb, &b);
            fx_sub(&b, &a, &ab);
            pen_cross_fine(fw, o, va, vb, p, &m);
            /* |m| = |ab| * dist(P, line ab): skip edges seen end-on */
            if (pen_absmax3(m.x, m.y, m.z) * ((int64_t)1 << PEN_CROSS_SHIFT) <
                pen_absmax3(ab.x, ab.y, ab.z) * PEN_EPS)
                continue;
            int64_t side = pen_dot(&m, &pc);
            int64_t g1 = pen_dot(&m, &pq1), g2 = pen_dot(&m, &pq2);
            if (side < 0) {
                g1 = -g1;
                g2 = -g2;
            }
            /* interior only: a lamp lying in the plane (both ends within
             * PEN_EPS_IN of it) grazes V and is not hidden */
            int64_t graze = pen_absmax3(m.x, m.y, m.z) * PEN_EPS_IN;
            if (g1 <= graze && g2 <= graze)
                return 0;
            pen_clip(g1, g2, pl->len, &lo, &hi);
            if (lo >= hi)
                return 0;
        }
    }
    *h0 = lo;
    *h1 = hi;
    return 1;
}

int pen_box_may_hide(struct fw *fw, unsigned obj, const struct pen_lamp *pl,
                     const struct fx_vec *p)
{
    struct scn_object *o = scn_object(fw, obj);
    const int32_t *pp = &p->x, *q1 = &pl->q1.x, *q2 = &pl->q2.x;
    const int16_t *bmin = &o->bmin.x, *bmax = &o->bmax.x;
    for (int k = 0; k < 3; k++) {
        int32_t lo = pp[k], hi = pp[k];
        if (q1[k] < lo) lo = q1[k];
        if (q2[k] < lo) lo = q2[k];
        if (q1[k] > hi) hi = q1[k];
        if (q2[k] > hi) hi = q2[k];
        /* box in mm -> Q16.16, widened by a millimetre for rounding */
        int64_t bl = ((int64_t)bmin[k] - 1) * FX_LEN_ONE / 1000;
        int64_t bh = ((int64_t)bmax[k] + 1) * FX_LEN_ONE / 1000;
        if (bh < lo || bl > hi)
            return 0;
    }
    return 1;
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

enum shd_state pen_visible_all(struct fw *fw, const struct pen_lamp *pl, const struct fx_vec *p,
                               int32_t lo, int32_t hi, unsigned skip, struct shd_part *parts,
                               int *nparts)
{
    struct pen_cross c[PEN_MAX_CROSS];
    int nc = 0;
    unsigned no = scn_get(fw)->nobjects;
    for (unsigned k = 0; k < no; k++)
        if (k != skip && pen_box_may_hide(fw, k, pl, p))
            nc = pen_add(fw, k, pl, p, lo, hi, c, nc);
    return pen_finish(c, nc, lo, hi, parts, nparts);
}
