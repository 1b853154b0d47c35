/*
 * ref_geom.c -- the reference's visibility and illuminance, in double.
 *
 * Invariants:
 * - A convex object is the intersection of its faces' half-spaces
 *   n.X <= d; a ray enters it through the face that sets the largest lower
 *   bound of the ray parameter (slab clipping), and only when that bound is
 *   positive and below the smallest upper bound.
 * - The lamp points q(t) hidden from p by one convex object form one
 *   interval of t (the object's central projection from p onto the lamp line
 *   is convex); its ends are the extreme directions, seen from p, of the
 *   triangle (p, q(ta), q(tb)) clipped to the object.  Occluders are shrunk
 *   by eps, so mere contact never hides anything.
 * - Illuminance is the closed form of PAPER.md 3.5.1 rewritten without
 *   differences of large terms: the atan difference as one atan2, the
 *   rational terms over the common denominator r1^2 r2^2.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ref.h"

int ref_ray_object(const struct ref_object *ob, ref_vec o, ref_vec d, double *t, int *face)
{
    double tin = 0, tout = INFINITY;
    int fin = -1;
    for (int k = 0; k < ob->nfaces; k++) {
        const struct ref_face *f = &ob->faces[k];
        double den = ref_dot(f->n, d);
        double num = f->d - ref_dot(f->n, o);
        if (den < 0) {
            double tt = num / den;
            if (tt > tin) {
                tin = tt;
                fin = k;
            }
        } else if (den > 0) {
            double tt = num / den;
            if (tt < tout)
                tout = tt;
        } else if (num < 0) {
            return 0;
        }
        if (tin >= tout)
            return 0;
    }
    if (fin < 0 || !(tin < tout))
        return 0;
    *t = tin;
    *face = fin;
    return 1;
}

int ref_ray_tube(const struct ref_lamp *l, ref_vec o, ref_vec d, double *t)
{
    if (!(l->diameter > 0))
        return 0;
    double dl = ref_len(d), len = ref_len(ref_sub(l->q2, l->q1)), r = l->diameter / 2;
    ref_vec a = ref_scale(ref_sub(l->q2, l->q1), 1 / len), u = ref_scale(d, 1 / dl);
    ref_vec w = ref_sub(o, l->q1);
    double wa = ref_dot(w, a), da = ref_dot(u, a);
    ref_vec wp = ref_madd(w, -wa, a), dp = ref_madd(u, -da, a);
    double tin = -INFINITY, tout = INFINITY;
    double A = ref_dot(dp, dp), B = ref_dot(wp, dp), C = ref_dot(wp, wp) - r * r;
    if (A < 1e-24) {
        if (C > 0)
            return 0;
    } else {
        double disc = B * B - A * C;
        if (disc < 0)
            return 0;
        double sq = sqrt(disc);
        tin = (-B - sq) / A;
        tout = (-B + sq) / A;
    }
    if (fabs(da) < 1e-24) {
        if (wa < 0 || wa > len)
            return 0;
    } else {
        double ta = -wa / da, tb = (len - wa) / da;
        if (ta > tb) {
            double x = ta;
            ta = tb;
            tb = x;
        }
        tin = fmax(tin, ta);
        tout = fmin(tout, tb);
    }
    if (!(tin <= tout) || !(tin > 0))
        return 0;
    *t = tin / dl;
    return 1;
}

int ref_ray_view(const struct ref_scene *s, ref_vec o, ref_vec d, double *t, int *obj, int *face)
{
    double ts = INFINITY;
    int hit = ref_ray_scene(s, o, d, &ts, obj, face);
    for (int l = 0; l < s->nlamps; l++) {
        double tt;
        if (ref_ray_tube(&s->lamps[l], o, d, &tt) && tt < ts) {
            ts = tt;
            *obj = -1;
            *face = REF_FACE_LAMP - l;
            hit = 1;
        }
    }
    if (hit)
        *t = ts;
    return hit;
}

int ref_ray_scene(const struct ref_scene *s, ref_vec o, ref_vec d, double *t, int *obj, int *face)
{
    double best = INFINITY;
    int bo = -1, bf = -1;
    double dd = ref_dot(d, d);
    for (int i = 0; i < s->nobjects; i++) {
        const struct ref_object *ob = &s->objects[i];
        ref_vec w = ref_sub(ob->centre, o);
        double proj = ref_dot(w, d) / dd; /* ray parameter nearest the centre */
        ref_vec off = ref_madd(w, -proj, d);
        double r2 = ob->radius * ob->radius;
        if (ref_dot(off, off) > r2)
            continue;
        double tnear = proj - ob->radius / sqrt(dd);
        if (tnear > best)
            continue;
        double tt;
        int ff;
        if (ref_ray_object(ob, o, d, &tt, &ff) && tt < best) {
            best = tt;
            bo = i;
            bf = ff;
        }
    }
    if (bo < 0)
        return 0;
    *t = best;
    *obj = bo;
    *face = s->objects[bo].first_face + bf;
    return 1;
}

double ref_lum_segment(ref_vec p, ref_vec n, ref_vec a, ref_vec b, double intensity)
{
    ref_vec ab = ref_sub(b, a);
    double len = ref_len(ab);
    if (!(len > 0))
        return 0;
    ref_vec L = ref_scale(ab, 1.0 / len);
    ref_vec pa = ref_sub(p, a);
    double along = ref_dot(pa, L);     /* position of the foot F from a */
    ref_vec fp = ref_madd(ref_scale(pa, -1), along, L); /* F - p */
    double rho = ref_len(ref_cross(L, pa));
    if (!(rho > 1e-300))
        return 0; /* p on the lamp line: sin(theta) = 0 along the lamp */
    double x1 = -along, x2 = len - along;
    double h = ref_dot(n, fp), g = ref_dot(n, L);
    double r1 = x1 * x1 + rho * rho, r2 = x2 * x2 + rho * rho;
    double D = r1 * r2;
    double dx = x2 - x1; /* = len, exactly the segment */
    double atan_diff = atan2(dx * rho, rho * rho + x1 * x2);
    double rat = rho * dx * (rho * rho - x1 * x2) / D;
    double e = h / (2 * rho * rho) * (rat + atan_diff) + g * rho * dx * (x1 + x2) / (2 * D);
    e *= intensity;
    return e > 0 ? e : 0;
}

int ref_lit_range(ref_vec p, ref_vec n, ref_vec q1, ref_vec q2, double *t0, double *t1)
{
    double f1 = ref_dot(n, ref_sub(q1, p)), f2 = ref_dot(n, ref_sub(q2, p));
    if (f1 <= 0 && f2 <= 0)
        return 0;
    if (f1 >= 0 && f2 >= 0) {
        *t0 = 0;
        *t1 = 1;
        return 1;
    }
    double tc = f1 / (f1 - f2);
    if (f1 > 0) {
        *t0 = 0;
        *t1 = tc;
    } else {
        *t0 = tc;
        *t1 = 1;
    }
    return *t1 > *t0;
}

/* A vertex of the clipped triangle: x = p + a (A - p) + b (B - p). */
struct cvtx {
    ref_vec x;
    double a, b;
};

#define REF_MAX_CLIP 4200 /* 3 + faces of the largest polyhedron (2V - 4 for V = 1024) */

int ref_occlusion(const struct ref_object *ob, ref_vec p, ref_vec q1, ref_vec q2, double ta, double tb,
                  double eps, double *lo, double *hi)
{
    ref_vec dq = ref_sub(q2, q1);
    ref_vec A = ref_madd(q1, ta, dq), B = ref_madd(q1, tb, dq);
    ref_vec u = ref_sub(A, p), v = ref_sub(B, p);
    ref_vec m = ref_cross(u, v);
    double ml = ref_len(m);
    if (!(ml > 0))
        return 0;
    /* cull with the bounding sphere: the triangle's plane, then its edges */
    ref_vec mh = ref_scale(m, 1.0 / ml);
    double r = ob->radius;
    if (fabs(ref_dot(mh, ref_sub(ob->centre, p))) > r)
        return 0;
    const ref_vec tri[3] = {p, A, B};
    for (int k = 0; k < 3; k++) {
        ref_vec e = ref_sub(tri[(k + 1) % 3], tri[k]);
        ref_vec w = ref_norm(ref_cross(mh, e)); /* inward in the plane */
        if (ref_dot(w, ref_sub(ob->centre, tri[k])) < -r)
            return 0;
    }
    if (ob->nfaces + 3 > REF_MAX_CLIP)
        return 0; /* cannot happen for scenes the reader accepts */
    static _Thread_local struct cvtx buf[2][REF_MAX_CLIP];
    struct cvtx *cur = buf[0], *nxt = buf[1];
    int n = 3;
    cur[0] = (struct cvtx){p, 0, 0};
    cur[1] = (struct cvtx){A, 1, 0};
    cur[2] = (struct cvtx){B, 0, 1};
    for (int k = 0; k < ob->nfaces && n > 0; k++) {
        const struct ref_face *f = &ob->faces[k];
        double lim = f->d - eps;
        int nn = 0;
        for (int i = 0; i < n; i++) {
            const struct cvtx *c0 = &cur[i], *c1 = &cur[(i + 1) % n];
            double s0 = ref_dot(f->n, c0->x) - lim, s1 = ref_dot(f->n, c1->x) - lim;
            if (s0 <= 0)
                nxt[nn++] = *c0;
            if ((s0 < 0 && s1 > 0) || (s0 > 0 && s1 < 0)) {
                double w = s0 / (s0 - s1);
                nxt[nn].x = ref_add(c0->x, ref_scale(ref_sub(c1->x, c0->x), w));
                nxt[nn].a = c0->a + w * (c1->a - c0->a);
                nxt[nn].b = c0->b + w * (c1->b - c0->b);
                nn++;
            }
        }
        struct cvtx *tmp = cur;
        cur = nxt;
        nxt = tmp;
        n = nn;
    }
    if (n < 3)
        return 0;
    double smin = INFINITY, smax = -INFINITY;
    for (int i = 0; i < n; i++) {
        double w = cur[i].a + cur[i].b;
        if (!(w > 1e-12))
            continue; /* p itself: its direction is undefined, its neighbours bound the cone */
        double sv = cur[i].b / w;
        smin = fmin(smin, sv);
        smax = fmax(smax, sv);
    }
    if (!(smin <= smax))
        return 0;
    smin = fmax(0, fmin(1, smin));
    smax = fmax(0, fmin(1, smax));
    *lo = ta + smin * (tb - ta);
    *hi = ta + smax * (tb - ta);
    if (smin == 0)
        *lo = ta;
    if (smax == 1)
        *hi = tb;
    return 1;
}

struct ivl {
    double lo, hi;
};

static int ivl_cmp(const void *x, const void *y)
{
    const struct ivl *a = x, *b = y;
    return a->lo < b->lo ? -1 : a->lo > b->lo ? 1 : 0;
}

#define REF_PART_MIN 1e-12 /* parts of the lamp shorter than this (in t) count as nothing */

double ref_lamp_lux(const struct ref_scene *s, const struct ref_lamp *l, ref_vec p, ref_vec n, int skip_obj,
                    int shadows, enum ref_state *state)
{
    double ta, tb;
    if (!ref_lit_range(p, n, l->q1, l->q2, &ta, &tb)) {
        if (state)
            *state = REF_DARK;
        return 0;
    }
    ref_vec dq = ref_sub(l->q2, l->q1);
    struct ivl stackbuf[64];
    struct ivl *iv = stackbuf;
    int niv = 0;
    if (shadows && s->nobjects > 64) {
        iv = malloc(sizeof *iv * (size_t)s->nobjects);
        if (!iv)
            abort();
    }
    if (shadows) {
        for (int i = 0; i < s->nobjects; i++) {
            if (i == skip_obj)
                continue;
            double lo, hi;
            if (ref_occlusion(&s->objects[i], p, l->q1, l->q2, ta, tb, REF_EPS_CONTACT, &lo, &hi) &&
                hi - lo > REF_PART_MIN) {
                iv[niv].lo = lo;
                iv[niv].hi = hi;
                niv++;
            }
        }
    }
    qsort(iv, (size_t)niv, sizeof *iv, ivl_cmp);
    double e = 0, cur = ta, visible = 0;
    int hidden_any = 0;
    for (int k = 0; k <= niv; k++) {
        double end = k < niv ? iv[k].lo : tb;
        if (end - cur > REF_PART_MIN) {
            e += ref_lum_segment(p, n, ref_madd(l->q1, cur, dq), ref_madd(l->q1, end, dq), l->intensity);
            visible += end - cur;
        }
        if (k < niv) {
            hidden_any = 1;
            if (iv[k].hi > cur)
                cur = iv[k].hi;
        }
    }
    if (iv != stackbuf)
        free(iv);
    if (state)
        *state = !hidden_any ? REF_LIT : visible > 0 ? REF_PENUMBRA : REF_UMBRA;
    return e;
}
