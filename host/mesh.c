/*
 * mesh.c -- an OBJ object made a senko polyhedron (see mesh.h).
 *
 * Working form: local vertices (double, senko axes) and faces as vertex
 * lists, counter-clockwise seen from outside (OBJ's order) until the very
 * end, where they are reversed.  Invariants after each step:
 *   closure   every undirected edge is used by exactly two faces;
 *   winding   every directed edge appears once, its reverse once;
 *   groups    g[f] names the merged face each face belongs to; each group is
 *             planar and its boundary one loop, traced along its faces'
 *             directed edges (so it keeps their orientation).
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "mesh.h"
#include "ref.h"

struct msh_work {
    int nv;
    double (*v)[3];
    int *vline;       /* OBJ line of each local vertex */
    int nf;
    int **f;
    int *fn;
    int *fline;       /* OBJ line of each face */
    const char *file, *name;
    char *err;
    size_t errsz;
    FILE *warn;
};

static int msh_fail(struct msh_work *w, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int msh_fail(struct msh_work *w, int line, const char *fmt, ...)
{
    va_list ap;
    int n = line > 0 ? snprintf(w->err, w->errsz, "%s:%d: object '%s': ", w->file, line, w->name)
                     : snprintf(w->err, w->errsz, "%s: object '%s': ", w->file, w->name);
    if (n < 0 || (size_t)n >= w->errsz)
        return -1;
    va_start(ap, fmt);
    vsnprintf(w->err + n, w->errsz - (size_t)n, fmt, ap);
    va_end(ap);
    return -1;
}

static void msh_work_free(struct msh_work *w)
{
    for (int k = 0; k < w->nf; k++)
        free(w->f[k]);
    free(w->f);
    free(w->fn);
    free(w->fline);
    free(w->v);
    free(w->vline);
    w->f = NULL;
    w->fn = w->fline = w->vline = NULL;
    w->v = NULL;
    w->nf = w->nv = 0;
}

void msh_free(struct msh_poly *p)
{
    for (int k = 0; k < p->nf; k++)
        free(p->f[k]);
    free(p->f);
    free(p->fn);
    free(p->v);
    memset(p, 0, sizeof *p);
}

/* ---- small vector helpers ------------------------------------------------ */

static void msh_sub(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}
static double msh_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static void msh_cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* Newell's area vector of a loop (counter-clockwise positive), its length
 * (twice the area) and the loop's centroid. */
static double msh_area(const struct msh_work *w, const int *f, int n, double *nrm, double *c)
{
    c[0] = c[1] = c[2] = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += w->v[f[i]][k] / n;
    nrm[0] = nrm[1] = nrm[2] = 0;
    for (int i = 0; i < n; i++) {
        double a[3], b[3], x[3];
        msh_sub(w->v[f[i]], c, a);
        msh_sub(w->v[f[(i + 1) % n]], c, b);
        msh_cross(a, b, x);
        for (int k = 0; k < 3; k++)
            nrm[k] += x[k];
    }
    return sqrt(msh_dot(nrm, nrm));
}

static int msh_add_face(struct msh_work *w, const int *v, int n, int line)
{
    int **nf = realloc(w->f, sizeof *w->f * (size_t)(w->nf + 1));
    if (!nf)
        return -1;
    w->f = nf;
    int *nn = realloc(w->fn, sizeof *w->fn * (size_t)(w->nf + 1));
    if (!nn)
        return -1;
    w->fn = nn;
    int *nl = realloc(w->fline, sizeof *w->fline * (size_t)(w->nf + 1));
    if (!nl)
        return -1;
    w->fline = nl;
    int *c = malloc(sizeof *c * (size_t)n);
    if (!c)
        return -1;
    memcpy(c, v, sizeof *c * (size_t)n);
    w->f[w->nf] = c;
    w->fn[w->nf] = n;
    w->fline[w->nf] = line;
    w->nf++;
    return 0;
}

/* ---- 1, 2: local vertices, clean faces ----------------------------------- */

struct msh_key {
    double p[3];
    int g;
};

static int msh_key_cmp(const void *x, const void *y)
{
    const struct msh_key *a = x, *b = y;
    for (int k = 0; k < 3; k++)
        if (a->p[k] != b->p[k])
            return a->p[k] < b->p[k] ? -1 : 1;
    return a->g < b->g ? -1 : a->g > b->g;
}

static int msh_local(struct msh_work *w, const struct obj_model *m, const struct obj_object *o, int zup)
{
    int *map = malloc(sizeof *map * (size_t)(m->nv ? m->nv : 1));
    struct msh_key *key = NULL;
    int nk = 0, rc = 0;
    if (!map)
        return msh_fail(w, 0, "out of memory");
    for (int i = 0; i < m->nv; i++)
        map[i] = -1;
    for (int k = 0; k < o->nf; k++)
        for (int i = 0; i < o->f[k].n; i++)
            if (map[o->f[k].v[i]] == -1) {
                map[o->f[k].v[i]] = -2;
                nk++;
            }
    key = malloc(sizeof *key * (size_t)(nk ? nk : 1));
    w->v = malloc(sizeof *w->v * (size_t)(nk ? nk : 1));
    w->vline = malloc(sizeof *w->vline * (size_t)(nk ? nk : 1));
    if (!key || !w->v || !w->vline) {
        free(map);
        free(key);
        return msh_fail(w, 0, "out of memory");
    }
    nk = 0;
    for (int i = 0; i < m->nv; i++)
        if (map[i] == -2) {
            const double *p = m->v[i];
            key[nk].p[0] = p[0];
            key[nk].p[1] = zup ? p[1] : -p[2];
            key[nk].p[2] = zup ? p[2] : p[1];
            if (key[nk].p[1] == 0)
                key[nk].p[1] = 0; /* no -0 */
            key[nk].g = i;
            nk++;
        }
    /* equal positions sort together (then by file order): each global
     * vertex maps first to the first of its equals, ... */
    qsort(key, (size_t)nk, sizeof *key, msh_key_cmp);
    for (int i = 0, rep = 0; i < nk; i++) {
        if (i == 0 || memcmp(key[i].p, key[i - 1].p, sizeof key[i].p) != 0)
            rep = i;
        map[key[i].g] = -3 - key[rep].g;
    }
    /* ... and those take local numbers in file order */
    for (int i = 0; i < m->nv; i++)
        if (map[i] <= -3 && map[i] == -3 - i) {
            const double *p = m->v[i];
            w->v[w->nv][0] = p[0];
            w->v[w->nv][1] = zup ? p[1] : -p[2];
            w->v[w->nv][2] = zup ? p[2] : p[1];
            if (w->v[w->nv][1] == 0)
                w->v[w->nv][1] = 0; /* no -0 */
            w->vline[w->nv] = m->vline[i];
            map[i] = w->nv++;
        }
    for (int i = 0; i < m->nv; i++)
        if (map[i] <= -3)
            map[i] = map[-3 - map[i]];
    free(key);
    int *buf = malloc(sizeof *buf * (size_t)(m->nv ? m->nv : 1));
    if (!buf) {
        free(map);
        return msh_fail(w, 0, "out of memory");
    }
    int dropped = 0, first_drop = 0;
    for (int k = 0; k < o->nf && rc == 0; k++) {
        const struct obj_face *f = &o->f[k];
        int n = 0;
        for (int i = 0; i < f->n; i++) {
            int v = map[f->v[i]];
            if (n == 0 || buf[n - 1] != v)
                buf[n++] = v;
        }
        while (n > 1 && buf[n - 1] == buf[0])
            n--;
        double nrm[3], c[3];
        int rep = 0;
        for (int i = 0; i < n && !rep; i++)
            for (int j = 0; j < i; j++)
                if (buf[i] == buf[j])
                    rep = 1;
        if (rep) {
            rc = msh_fail(w, f->line, "the face repeats a vertex (a face is a simple polygon)");
            break;
        }
        if (n < 3 || !(msh_area(w, buf, n, nrm, c) > 1e-12)) {
            if (!dropped++)
                first_drop = f->line;
            continue;
        }
        if (msh_add_face(w, buf, n, f->line) != 0)
            rc = msh_fail(w, 0, "out of memory");
    }
    if (dropped && w->warn)
        fprintf(w->warn, "%s:%d: warning: object '%s': %d face%s without area dropped\n", w->file,
                first_drop, w->name, dropped, dropped > 1 ? "s" : "");
    free(buf);
    free(map);
    return rc;
}

/* ---- 3, 4: closure and winding ------------------------------------------- */

struct msh_edge {
    int a, b;   /* a < b for undirected keys; as traversed for directed */
    int face, dir;
};

static int msh_edge_cmp(const void *x, const void *y)
{
    const struct msh_edge *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    if (p->b != q->b)
        return p->b < q->b ? -1 : 1;
    return p->face < q->face ? -1 : p->face > q->face;
}

static struct msh_edge *msh_edges(const struct msh_work *w, int directed, int *count)
{
    int n = 0;
    for (int k = 0; k < w->nf; k++)
        n += w->fn[k];
    struct msh_edge *e = malloc(sizeof *e * (size_t)(n ? n : 1));
    if (!e)
        return NULL;
    n = 0;
    for (int k = 0; k < w->nf; k++)
        for (int i = 0; i < w->fn[k]; i++) {
            int a = w->f[k][i], b = w->f[k][(i + 1) % w->fn[k]];
            e[n].dir = a < b;
            e[n].a = directed || a < b ? a : b;
            e[n].b = directed || a < b ? b : a;
            e[n].face = k;
            n++;
        }
    qsort(e, (size_t)n, sizeof *e, msh_edge_cmp);
    *count = n;
    return e;
}

static int msh_closed(struct msh_work *w)
{
    int n;
    struct msh_edge *e = msh_edges(w, 0, &n);
    if (!e)
        return msh_fail(w, 0, "out of memory");
    for (int i = 0; i < n;) {
        int j = i;
        while (j < n && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        if (j - i != 2) {
            int a = e[i].a, b = e[i].b, f = e[i].face, uses = j - i;
            free(e);
            if (uses == 1)
                return msh_fail(w, w->fline[f],
                                "not closed: the edge between the vertices of lines %d and %d belongs to "
                                "this face only (an open mesh; --hull closes it)",
                                w->vline[a], w->vline[b]);
            return msh_fail(w, w->fline[f],
                            "the edge between the vertices of lines %d and %d joins %d faces (an edge "
                            "joins exactly two)",
                            w->vline[a], w->vline[b], uses);
        }
        i = j;
    }
    free(e);
    return 0;
}

static void msh_centroid(const struct msh_work *w, double *c)
{
    c[0] = c[1] = c[2] = 0;
    for (int i = 0; i < w->nv; i++)
        for (int k = 0; k < 3; k++)
            c[k] += w->v[i][k] / w->nv;
}

static int msh_wind(struct msh_work *w)
{
    double c[3];
    int turned = 0, first = 0;
    msh_centroid(w, c);
    for (int k = 0; k < w->nf; k++) {
        double nrm[3], fc[3], d[3];
        msh_area(w, w->f[k], w->fn[k], nrm, fc);
        msh_sub(fc, c, d);
        if (msh_dot(nrm, d) < 0) {
            for (int i = 0, j = w->fn[k] - 1; i < j; i++, j--) {
                int t = w->f[k][i];
                w->f[k][i] = w->f[k][j];
                w->f[k][j] = t;
            }
            if (!turned++)
                first = w->fline[k];
        }
    }
    if (turned && w->warn)
        fprintf(w->warn,
                "%s:%d: warning: object '%s': %d face%s listed clockwise seen from outside "
                "(OBJ goes counter-clockwise); turned round\n",
                w->file, first, w->name, turned, turned > 1 ? "s" : "");
    int n;
    struct msh_edge *e = msh_edges(w, 1, &n);
    if (!e)
        return msh_fail(w, 0, "out of memory");
    for (int i = 0; i + 1 < n; i++)
        if (e[i].a == e[i + 1].a && e[i].b == e[i + 1].b) {
            int f1 = e[i].face, f2 = e[i + 1].face;
            free(e);
            return msh_fail(w, w->fline[f2],
                            "this face and the one at line %d run along an edge in the same direction "
                            "(not a convex solid)",
                            w->fline[f1]);
        }
    free(e);
    return 0;
}

/* ---- 5: convexity --------------------------------------------------------- */

static int msh_convex(struct msh_work *w)
{
    for (int k = 0; k < w->nf; k++) {
        double nrm[3], c[3];
        double len = msh_area(w, w->f[k], w->fn[k], nrm, c);
        for (int q = 0; q < 3; q++)
            nrm[q] /= len;
        double d = msh_dot(nrm, c);
        for (int i = 0; i < w->nv; i++) {
            double off = msh_dot(nrm, w->v[i]) - d;
            if (off > MSH_TOL_CONVEX)
                return msh_fail(w, w->fline[k],
                                "not convex: the vertex of line %d is %.1f mm in front of this face "
                                "(senko's solids are convex; --hull takes the convex hull)",
                                w->vline[i], off * 1000);
        }
    }
    return 0;
}

/* ---- the convex hull (--hull) -------------------------------------------- */

struct msh_tri {
    int v[3];
    double n[3], d;
    int dead;
};

static int msh_tri_make(const struct msh_work *w, struct msh_tri *t, int a, int b, int c)
{
    double e1[3], e2[3];
    t->v[0] = a;
    t->v[1] = b;
    t->v[2] = c;
    t->dead = 0;
    msh_sub(w->v[b], w->v[a], e1);
    msh_sub(w->v[c], w->v[a], e2);
    msh_cross(e1, e2, t->n);
    double l = sqrt(msh_dot(t->n, t->n));
    if (!(l > 0))
        return -1;
    for (int k = 0; k < 3; k++)
        t->n[k] /= l;
    t->d = msh_dot(t->n, w->v[a]);
    return 0;
}

/* Incremental hull: triangles counter-clockwise seen from outside; the
 * faces of w are replaced by them.  Points within eps of the hull are left
 * out. */
static int msh_hull(struct msh_work *w, int line)
{
    int n = w->nv;
    double lo[3], hi[3];
    if (n < 4)
        return msh_fail(w, line, "%d vertices: a solid needs at least 4", n);
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = w->v[0][k];
    for (int i = 1; i < n; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], w->v[i][k]);
            hi[k] = fmax(hi[k], w->v[i][k]);
        }
    double size = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
    double eps = 1e-7 * (size + 1);
    /* a first tetrahedron: extreme x, farthest from it, from their line,
     * from their plane */
    int i0 = 0, i1 = -1, i2 = -1, i3 = -1;
    for (int i = 1; i < n; i++)
        if (w->v[i][0] < w->v[i0][0])
            i0 = i;
    double best = 0;
    for (int i = 0; i < n; i++) {
        double d[3];
        msh_sub(w->v[i], w->v[i0], d);
        if (msh_dot(d, d) > best) {
            best = msh_dot(d, d);
            i1 = i;
        }
    }
    best = 0;
    for (int i = 0; i < n && i1 >= 0; i++) {
        double a[3], b[3], x[3];
        msh_sub(w->v[i1], w->v[i0], a);
        msh_sub(w->v[i], w->v[i0], b);
        msh_cross(a, b, x);
        if (msh_dot(x, x) > best) {
            best = msh_dot(x, x);
            i2 = i;
        }
    }
    best = 0;
    double pn[3] = {0, 0, 0};
    if (i2 >= 0) {
        double a[3], b[3];
        msh_sub(w->v[i1], w->v[i0], a);
        msh_sub(w->v[i2], w->v[i0], b);
        msh_cross(a, b, pn);
        double l = sqrt(msh_dot(pn, pn));
        for (int k = 0; k < 3; k++)
            pn[k] /= l;
        for (int i = 0; i < n; i++) {
            double d[3];
            msh_sub(w->v[i], w->v[i0], d);
            if (fabs(msh_dot(d, pn)) > best) {
                best = fabs(msh_dot(d, pn));
                i3 = i;
            }
        }
    }
    if (i3 < 0 || best <= 1e3 * eps)
        return msh_fail(w, line, "flat: its vertices lie in one plane or on one line (a solid needs volume)");
    int cap = 64, nt = 0;
    struct msh_tri *t = malloc(sizeof *t * (size_t)cap);
    int *hor = NULL, nh = 0, hcap = 0;
    if (!t)
        return msh_fail(w, 0, "out of memory");
    double d3[3];
    msh_sub(w->v[i3], w->v[i0], d3);
    int a = i0, b = i1, c = i2;
    if (msh_dot(d3, pn) > 0) { /* i3 above (i0, i1, i2): that face looks away from it */
        b = i2;
        c = i1;
    }
    msh_tri_make(w, &t[nt++], a, b, c);
    msh_tri_make(w, &t[nt++], a, i3, b);
    msh_tri_make(w, &t[nt++], b, i3, c);
    msh_tri_make(w, &t[nt++], c, i3, a);
    int rc = 0;
    for (int p = 0; p < n && rc == 0; p++) {
        if (p == i0 || p == i1 || p == i2 || p == i3)
            continue;
        int vis = 0;
        for (int k = 0; k < nt; k++)
            if (!t[k].dead && msh_dot(t[k].n, w->v[p]) - t[k].d > eps)
                vis = 1;
        if (!vis)
            continue;
        /* the horizon: directed edges of visible triangles whose reverse
         * is not an edge of a visible triangle */
        nh = 0;
        for (int k = 0; k < nt; k++) {
            if (t[k].dead || !(msh_dot(t[k].n, w->v[p]) - t[k].d > eps))
                continue;
            for (int e = 0; e < 3; e++) {
                int ea = t[k].v[e], eb = t[k].v[(e + 1) % 3], shared = 0;
                for (int q = 0; q < nt && !shared; q++) {
                    if (q == k || t[q].dead || !(msh_dot(t[q].n, w->v[p]) - t[q].d > eps))
                        continue;
                    for (int r = 0; r < 3; r++)
                        if (t[q].v[r] == eb && t[q].v[(r + 1) % 3] == ea)
                            shared = 1;
                }
                if (!shared) {
                    if (nh + 2 > hcap) {
                        hcap = hcap ? 2 * hcap : 64;
                        int *nhv = realloc(hor, sizeof *hor * (size_t)hcap);
                        if (!nhv) {
                            rc = msh_fail(w, 0, "out of memory");
                            break;
                        }
                        hor = nhv;
                    }
                    hor[nh++] = ea;
                    hor[nh++] = eb;
                }
            }
        }
        for (int k = 0; k < nt; k++)
            if (!t[k].dead && msh_dot(t[k].n, w->v[p]) - t[k].d > eps)
                t[k].dead = 1;
        for (int h = 0; h + 1 < nh && rc == 0; h += 2) {
            if (nt == cap) {
                cap *= 2;
                struct msh_tri *nt2 = realloc(t, sizeof *t * (size_t)cap);
                if (!nt2) {
                    rc = msh_fail(w, 0, "out of memory");
                    break;
                }
                t = nt2;
            }
            if (msh_tri_make(w, &t[nt], hor[h], hor[h + 1], p) == 0)
                nt++;
        }
    }
    free(hor);
    if (rc == 0) {
        for (int k = 0; k < w->nf; k++)
            free(w->f[k]);
        w->nf = 0;
        for (int k = 0; k < nt && rc == 0; k++)
            if (!t[k].dead && msh_add_face(w, t[k].v, 3, line) != 0)
                rc = msh_fail(w, 0, "out of memory");
    }
    free(t);
    return rc;
}

/* ---- 6: coplanar faces merged ------------------------------------------- */

static int msh_find(int *g, int x)
{
    while (g[x] != x)
        x = g[x] = g[g[x]];
    return x;
}

/* Whether faces a and b lie in one plane (within MSH_TOL_PLANE), facing
 * the same way. */
static int msh_coplanar(const struct msh_work *w, int a, int b)
{
    double na[3], ca[3], nb[3], cb[3];
    double la = msh_area(w, w->f[a], w->fn[a], na, ca), lb = msh_area(w, w->f[b], w->fn[b], nb, cb);
    for (int k = 0; k < 3; k++) {
        na[k] /= la;
        nb[k] /= lb;
    }
    if (msh_dot(na, nb) < 0.999999)
        return 0;
    for (int i = 0; i < w->fn[b]; i++) {
        double d[3];
        msh_sub(w->v[w->f[b][i]], ca, d);
        if (fabs(msh_dot(d, na)) > MSH_TOL_PLANE)
            return 0;
    }
    for (int i = 0; i < w->fn[a]; i++) {
        double d[3];
        msh_sub(w->v[w->f[a][i]], cb, d);
        if (fabs(msh_dot(d, nb)) > MSH_TOL_PLANE)
            return 0;
    }
    return 1;
}

/* The merged faces, counter-clockwise seen from outside, replace w's. */
static int msh_merge(struct msh_work *w)
{
    int n, rc = 0;
    struct msh_edge *e = msh_edges(w, 1, &n); /* directed, sorted by (a, b) */
    int *g = malloc(sizeof *g * (size_t)(w->nf ? w->nf : 1));
    if (!e || !g) {
        free(e);
        free(g);
        return msh_fail(w, 0, "out of memory");
    }
    for (int k = 0; k < w->nf; k++)
        g[k] = k;
    /* the face across each directed edge */
    int *twin = malloc(sizeof *twin * (size_t)(n ? n : 1));
    if (!twin) {
        free(e);
        free(g);
        return msh_fail(w, 0, "out of memory");
    }
    for (int i = 0; i < n; i++) {
        struct msh_edge key = {e[i].b, e[i].a, -1, 0};
        int lo = 0, hi = n;
        while (lo < hi) { /* first entry >= (b, a, -1) */
            int mid = (lo + hi) / 2;
            if (msh_edge_cmp(&e[mid], &key) < 0)
                lo = mid + 1;
            else
                hi = mid;
        }
        twin[i] = lo < n && e[lo].a == key.a && e[lo].b == key.b ? e[lo].face : -1;
        if (twin[i] >= 0 && e[i].face < twin[i] && msh_find(g, e[i].face) != msh_find(g, twin[i]) &&
            msh_coplanar(w, e[i].face, twin[i]))
            g[msh_find(g, e[i].face)] = msh_find(g, twin[i]);
    }
    for (int k = 0; k < w->nf; k++)
        g[k] = msh_find(g, k);
    /* per group, its boundary: edges whose twin is in another group,
     * traced from vertex to vertex */
    struct msh_work out = *w;
    out.nf = 0;
    out.f = NULL;
    out.fn = out.fline = NULL;
    int *loop = malloc(sizeof *loop * (size_t)(n + 1));
    int *used = calloc((size_t)(n ? n : 1), sizeof *used);
    if (!loop || !used)
        rc = msh_fail(w, 0, "out of memory");
    int *done = calloc((size_t)(w->nf ? w->nf : 1), sizeof *done);
    if (!done)
        rc = msh_fail(w, 0, "out of memory");
    for (int f0 = 0; f0 < w->nf && rc == 0; f0++) {
        /* the merged faces in the order of their first face */
        int k = g[f0];
        if (done[k]++)
            continue;
        int nb = 0, start = -1, firstline = w->fline[f0];
        for (int i = 0; i < n; i++)
            if (g[e[i].face] == k && (twin[i] < 0 || g[twin[i]] != k)) {
                nb++;
                if (start < 0)
                    start = i;
            }
        int len = 0, cur = start;
        while (cur >= 0 && !used[cur] && len <= nb) {
            used[cur] = 1;
            loop[len++] = e[cur].a;
            int nxt = -1, b = e[cur].b;
            /* the boundary edge of this group leaving b */
            int lo = 0, hi = n;
            while (lo < hi) {
                int mid = (lo + hi) / 2;
                if (e[mid].a < b)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            for (int i = lo; i < n && e[i].a == b; i++)
                if (g[e[i].face] == k && (twin[i] < 0 || g[twin[i]] != k)) {
                    if (nxt >= 0) {
                        nxt = -2;
                        break;
                    }
                    nxt = i;
                }
            if (nxt == -2) {
                rc = msh_fail(w, firstline, "coplanar faces that touch at a single vertex (not a convex solid)");
                break;
            }
            cur = nxt;
        }
        if (rc)
            break;
        if (len != nb || cur != start) {
            rc = msh_fail(w, firstline,
                          "the coplanar faces here do not form one polygon (a hole or a gap)");
            break;
        }
        if (msh_add_face(&out, loop, len, firstline) != 0)
            rc = msh_fail(w, 0, "out of memory");
    }
    free(done);
    free(loop);
    free(used);
    free(twin);
    free(e);
    free(g);
    if (rc != 0) {
        for (int k = 0; k < out.nf; k++)
            free(out.f[k]);
        free(out.f);
        free(out.fn);
        free(out.fline);
        return rc;
    }
    for (int k = 0; k < w->nf; k++)
        free(w->f[k]);
    free(w->f);
    free(w->fn);
    free(w->fline);
    w->f = out.f;
    w->fn = out.fn;
    w->fline = out.fline;
    w->nf = out.nf;
    /* vertices on the boundary of at most two faces lie in the middle of
     * the edge between them: they go */
    int *deg = calloc((size_t)(w->nv ? w->nv : 1), sizeof *deg);
    if (!deg)
        return msh_fail(w, 0, "out of memory");
    for (int k = 0; k < w->nf; k++)
        for (int i = 0; i < w->fn[k]; i++)
            deg[w->f[k][i]]++;
    for (int k = 0; k < w->nf; k++) {
        int m = 0;
        for (int i = 0; i < w->fn[k]; i++)
            if (deg[w->f[k][i]] >= 3)
                w->f[k][m++] = w->f[k][i];
        if (m < 3) {
            free(deg);
            return msh_fail(w, w->fline[k], "a face with fewer than 3 corners (not a solid)");
        }
        w->fn[k] = m;
    }
    free(deg);
    return 0;
}

/* Faces with more vertices than the machine holds, cut into fans of at
 * most MSH_FACE_VERTS (each piece convex, the cuts shared by two pieces in
 * opposite directions). */
static int msh_split(struct msh_work *w)
{
    int nf = w->nf;
    for (int k = 0; k < nf; k++) {
        int m = w->fn[k];
        if (m <= MSH_FACE_VERTS)
            continue;
        int *f = w->f[k], piece[MSH_FACE_VERTS];
        int at = MSH_FACE_VERTS - 1; /* the first piece keeps f[0 .. at] */
        while (at < m - 1) {
            int end = at + MSH_FACE_VERTS - 2 < m - 1 ? at + MSH_FACE_VERTS - 2 : m - 1;
            int q = 0;
            piece[q++] = f[0];
            for (int i = at; i <= end; i++)
                piece[q++] = f[i];
            if (msh_add_face(w, piece, q, w->fline[k]) != 0)
                return msh_fail(w, 0, "out of memory");
            at = end;
        }
        w->fn[k] = MSH_FACE_VERTS; /* f (its own block) did not move */
    }
    return 0;
}

/* ---- 7: output ------------------------------------------------------------ */

int msh_build(const struct obj_model *m, const struct obj_object *o, int zup, int hull,
              const char *file, const char *name, struct msh_poly *out, char *err, size_t errsz,
              FILE *warn)
{
    struct msh_work w;
    memset(&w, 0, sizeof w);
    memset(out, 0, sizeof *out);
    w.file = file;
    w.name = name;
    w.err = err;
    w.errsz = errsz;
    w.warn = warn;
    int rc = msh_local(&w, m, o, zup);
    if (rc == 0 && hull)
        rc = msh_hull(&w, o->line > 0 ? o->line : (o->nf ? o->f[0].line : 0));
    if (rc == 0 && !hull && w.nf < 4)
        rc = msh_fail(&w, o->line, "%d faces: a closed solid needs at least 4", w.nf);
    if (rc == 0 && !hull)
        rc = msh_closed(&w);
    if (rc == 0 && !hull)
        rc = msh_wind(&w);
    if (rc == 0 && !hull)
        rc = msh_convex(&w);
    if (rc == 0)
        rc = msh_merge(&w);
    if (rc == 0)
        rc = msh_split(&w);
    /* the vertices still used, renumbered, in whole millimetres */
    int *ren = NULL;
    if (rc == 0) {
        ren = malloc(sizeof *ren * (size_t)(w.nv ? w.nv : 1));
        if (!ren)
            rc = msh_fail(&w, 0, "out of memory");
    }
    if (rc == 0) {
        for (int i = 0; i < w.nv; i++)
            ren[i] = -1;
        for (int k = 0; k < w.nf; k++)
            for (int i = 0; i < w.fn[k]; i++)
                ren[w.f[k][i]] = 0;
        int nv = 0;
        for (int i = 0; i < w.nv; i++)
            if (ren[i] == 0)
                ren[i] = nv++;
        if (nv > MSH_MAX_VERTS)
            rc = msh_fail(&w, o->line, "%d vertices (the machine holds at most %d a polyhedron)", nv,
                          MSH_MAX_VERTS);
        else if (w.nf > MSH_MAX_FACES)
            rc = msh_fail(&w, o->line, "%d faces (the machine holds at most %d a polyhedron)", w.nf,
                          MSH_MAX_FACES);
        if (rc == 0) {
            out->v = malloc(sizeof *out->v * (size_t)(nv ? nv : 1));
            out->f = calloc((size_t)(w.nf ? w.nf : 1), sizeof *out->f);
            out->fn = malloc(sizeof *out->fn * (size_t)(w.nf ? w.nf : 1));
            if (!out->v || !out->f || !out->fn)
                rc = msh_fail(&w, 0, "out of memory");
        }
        if (rc == 0) {
            out->nv = nv;
            for (int i = 0; i < w.nv; i++) {
                if (ren[i] < 0)
                    continue;
                for (int k = 0; k < 3; k++) {
                    double mm = floor(fabs(w.v[i][k]) * 1000 + 0.5);
                    if (mm > 32767)
                        rc = msh_fail(&w, w.vline[i], "a coordinate beyond +-32.767 m");
                    double v = (w.v[i][k] < 0 ? -mm : mm) / 1000;
                    out->v[ren[i]][k] = v == 0 ? 0 : v;
                }
            }
            for (int k = 0; k < w.nf && rc == 0; k++) {
                out->f[k] = malloc(sizeof *out->f[k] * (size_t)w.fn[k]);
                if (!out->f[k]) {
                    rc = msh_fail(&w, 0, "out of memory");
                    break;
                }
                out->nf = k + 1;
                out->fn[k] = w.fn[k];
                for (int i = 0; i < w.fn[k]; i++) /* reversed: clockwise seen from outside */
                    out->f[k][i] = ren[w.f[k][w.fn[k] - 1 - i]];
            }
        }
    }
    free(ren);
    if (rc == 0) {
        /* what the scene reader will check, on what it will read */
        struct ref_object ro;
        ref_vec *rv = malloc(sizeof *rv * (size_t)(out->nv ? out->nv : 1));
        char msg[256];
        int bad = -1;
        if (!rv) {
            rc = msh_fail(&w, 0, "out of memory");
        } else {
            for (int i = 0; i < out->nv; i++)
                rv[i] = ref_v(out->v[i][0], out->v[i][1], out->v[i][2]);
            if (ref_object_build(&ro, rv, out->nv, (const int *const *)out->f, out->fn, out->nf, &bad, msg,
                                 sizeof msg) != 0)
                rc = msh_fail(&w, bad >= 0 && bad < w.nf ? w.fline[bad] : o->line,
                              "after rounding to whole millimetres: %s", msg);
            else
                ref_object_free(&ro);
            free(rv);
        }
    }
    if (rc == 0) {
        for (int k = 0; k < 3; k++) {
            out->lo[k] = out->hi[k] = out->v[0][k];
            for (int i = 1; i < out->nv; i++) {
                out->lo[k] = fmin(out->lo[k], out->v[i][k]);
                out->hi[k] = fmax(out->hi[k], out->v[i][k]);
            }
        }
    } else {
        msh_free(out);
    }
    msh_work_free(&w);
    return rc;
}
