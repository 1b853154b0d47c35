/*
 * ref_scene.c -- the reference renderer's own reader for SPEC.md's scene
 * grammar, in double precision.
 *
 * Contract: a scene either parses completely (every statement checked for
 * syntax, ranges and, for polyhedra, closure, orientation, planarity and
 * convexity) or the call fails with one "file:line:col: message" and
 * leaves nothing allocated.  Object vertex coordinates (box corners
 * included) are rounded to whole millimetres on their decimal digits, ties
 * away from zero, the firmware's rule (scene.h); lamp ends are held to
 * 2^-16 mm, the eye and look points to 2^-16 m, fov, exposure, gamma,
 * ambient and intensity to Q16.16 and colours to Q4.12, as the firmware
 * holds them (rd_grid, rd_q): the reference renders the scene the machine
 * has, so that what differs is the arithmetic.  A box becomes an 8-vertex, 6-face
 * polyhedron.  As in the firmware, the camera defaults to eye 0 -10 0,
 * look 0 0 0, fov 40; the scene's closing 'end' may be left out here.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ref.h"

#define REF_MAX_LAMPS 64
#define REF_MAX_FACES 65534
#define REF_MAX_FACE_VERTS 64
#define REF_MAX_OBJ_VERTS 1024
#define REF_COORD_MAX 32.767   /* metres: the int16-millimetre range */
#define REF_PLANE_TOL 1.5e-3   /* metres: millimetre rounding moves vertices <= 0.87 mm */

double ref_len(ref_vec a)
{
    return sqrt(ref_dot(a, a));
}

ref_vec ref_norm(ref_vec a)
{
    double l = ref_len(a);
    return l > 0 ? ref_scale(a, 1.0 / l) : a;
}

/* ---- numbers ------------------------------------------------------------ */

/* SPEC's decimal: [+-] (digits [. [digits]] | . digits) [(e|E) [+-] digits] */
static int num_syntax(const char *t, size_t n)
{
    size_t i = 0, dig = 0;
    if (i < n && (t[i] == '+' || t[i] == '-'))
        i++;
    while (i < n && isdigit((unsigned char)t[i]))
        i++, dig++;
    if (i < n && t[i] == '.') {
        i++;
        while (i < n && isdigit((unsigned char)t[i]))
            i++, dig++;
    }
    if (dig == 0)
        return 0;
    if (i < n && (t[i] == 'e' || t[i] == 'E')) {
        size_t ed = 0;
        i++;
        if (i < n && (t[i] == '+' || t[i] == '-'))
            i++;
        while (i < n && isdigit((unsigned char)t[i]))
            i++, ed++;
        if (ed == 0)
            return 0;
    }
    return i == n;
}

int ref_round_mm(const char *t, size_t n, long *mm)
{
    if (!num_syntax(t, n))
        return -1;
    size_t i = 0;
    int neg = 0;
    if (t[i] == '+' || t[i] == '-')
        neg = t[i++] == '-';
    /* significant digits (leading zeros dropped) and the decimal exponent of
     * the point: value = 0.D1D2D3... * 10^pos */
    char dig[64];
    size_t nd = 0, extra_nonzero = 0;
    long pos = 0;
    int seen_point = 0;
    for (; i < n && (isdigit((unsigned char)t[i]) || t[i] == '.'); i++) {
        if (t[i] == '.') {
            seen_point = 1;
            continue;
        }
        if (nd == 0 && t[i] == '0') {
            if (seen_point)
                pos--;
            continue;
        }
        if (nd < sizeof dig)
            dig[nd++] = t[i];
        else if (t[i] != '0')
            extra_nonzero = 1;
        if (!seen_point)
            pos++;
    }
    (void)extra_nonzero; /* digits past 64 cannot change a tie decision below 10^5 */
    long e = 0;
    if (i < n) { /* exponent */
        int eneg = 0;
        i++;
        if (t[i] == '+' || t[i] == '-')
            eneg = t[i++] == '-';
        for (; i < n; i++) {
            if (e < 100000)
                e = e * 10 + (t[i] - '0');
        }
        if (eneg)
            e = -e;
    }
    if (nd == 0) {
        *mm = 0;
        return 0;
    }
    long E = pos + e + 3; /* digits of the integer part of |x| * 1000 */
    if (E > 6)
        return -1;
    long v = 0;
    for (long k = 0; k < E; k++)
        v = v * 10 + (k < (long)nd ? dig[k] - '0' : 0);
    int rd = 0;
    if (E >= 0 && E < (long)nd)
        rd = dig[E] - '0';
    if (rd >= 5)
        v++;
    if (v > 32767)
        return -1;
    *mm = neg ? -v : v;
    return 0;
}

/* ---- objects ------------------------------------------------------------- */

void ref_object_free(struct ref_object *o)
{
    if (o->faces) {
        for (int k = 0; k < o->nfaces; k++)
            free(o->faces[k].v);
    }
    free(o->faces);
    free(o->verts);
    o->faces = NULL;
    o->verts = NULL;
    o->nfaces = o->nverts = 0;
}

struct edge {
    int a, b, face;
};

static int edge_cmp(const void *x, const void *y)
{
    const struct edge *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    if (p->b != q->b)
        return p->b < q->b ? -1 : 1;
    return 0;
}

static int build_fail(char *err, size_t errsz, int *bad_face, int face, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errsz, fmt, ap);
    va_end(ap);
    if (bad_face)
        *bad_face = face;
    return -1;
}

int ref_object_build(struct ref_object *o, const ref_vec *verts, int nverts, const int *const *faces,
                     const int *face_nverts, int nfaces, int *bad_face, char *err, size_t errsz)
{
    o->verts = NULL;
    o->faces = NULL;
    o->nverts = o->nfaces = 0;
    if (bad_face)
        *bad_face = -1;
    if (nverts < 4)
        return build_fail(err, errsz, bad_face, -1, "a polyhedron needs at least 4 vertices (has %d)",
                          nverts);
    if (nfaces < 4)
        return build_fail(err, errsz, bad_face, -1, "a polyhedron needs at least 4 faces (has %d)",
                          nfaces);
    o->verts = malloc(sizeof *o->verts * (size_t)nverts);
    o->faces = calloc((size_t)nfaces, sizeof *o->faces);
    if (!o->verts || !o->faces) {
        ref_object_free(o);
        return build_fail(err, errsz, bad_face, -1, "out of memory");
    }
    memcpy(o->verts, verts, sizeof *verts * (size_t)nverts);
    o->nverts = nverts;
    o->nfaces = nfaces;
    long nedges = 0;
    for (int k = 0; k < nfaces; k++) {
        struct ref_face *f = &o->faces[k];
        int m = face_nverts[k];
        if (m < 3) {
            ref_object_free(o);
            return build_fail(err, errsz, bad_face, k, "face %d has %d vertices; a face needs 3 or more",
                              k + 1, m);
        }
        f->v = malloc(sizeof *f->v * (size_t)m);
        if (!f->v) {
            ref_object_free(o);
            return build_fail(err, errsz, bad_face, k, "out of memory");
        }
        f->nverts = m;
        for (int a = 0; a < m; a++) {
            int vi = faces[k][a];
            if (vi < 0 || vi >= nverts) {
                ref_object_free(o);
                return build_fail(err, errsz, bad_face, k, "face %d: vertex number %d out of range 1..%d",
                                  k + 1, vi + 1, nverts);
            }
            for (int b = 0; b < a; b++)
                if (faces[k][b] == vi) {
                    ref_object_free(o);
                    return build_fail(err, errsz, bad_face, k, "face %d repeats vertex %d", k + 1,
                                      vi + 1);
                }
            f->v[a] = vi;
        }
        nedges += m;
        /* area vector of the loop (counter-clockwise positive); the loop is
         * clockwise from outside, so the outward normal is its opposite */
        ref_vec c = ref_v(0, 0, 0);
        for (int a = 0; a < m; a++)
            c = ref_add(c, verts[f->v[a]]);
        c = ref_scale(c, 1.0 / m);
        ref_vec area = ref_v(0, 0, 0);
        for (int a = 0; a < m; a++)
            area = ref_add(area, ref_cross(ref_sub(verts[f->v[a]], c), ref_sub(verts[f->v[(a + 1) % m]], c)));
        double al = ref_len(area);
        if (!(al > 1e-12)) {
            ref_object_free(o);
            return build_fail(err, errsz, bad_face, k, "face %d is degenerate (no area)", k + 1);
        }
        f->n = ref_scale(area, -1.0 / al);
        f->d = ref_dot(f->n, c);
        for (int a = 0; a < m; a++) {
            double off = ref_dot(f->n, verts[f->v[a]]) - f->d;
            if (fabs(off) > REF_PLANE_TOL) {
                int vn = f->v[a] + 1;
                ref_object_free(o);
                return build_fail(err, errsz, bad_face, k,
                                  "face %d is not planar (vertex %d is %.1f mm off its plane)", k + 1, vn,
                                  fabs(off) * 1000);
            }
        }
    }
    /* closure: every directed edge once, and its reverse once */
    struct edge *e = malloc(sizeof *e * (size_t)nedges);
    if (!e) {
        ref_object_free(o);
        return build_fail(err, errsz, bad_face, -1, "out of memory");
    }
    long ne = 0;
    for (int k = 0; k < nfaces; k++)
        for (int a = 0; a < o->faces[k].nverts; a++) {
            e[ne].a = o->faces[k].v[a];
            e[ne].b = o->faces[k].v[(a + 1) % o->faces[k].nverts];
            e[ne].face = k;
            ne++;
        }
    qsort(e, (size_t)ne, sizeof *e, edge_cmp);
    for (long i = 0; i < ne; i++) {
        if (i + 1 < ne && edge_cmp(&e[i], &e[i + 1]) == 0) {
            int f1 = e[i].face, f2 = e[i + 1].face, a = e[i].a, b = e[i].b;
            free(e);
            ref_object_free(o);
            return build_fail(err, errsz, bad_face, f2,
                              "faces %d and %d both run along edge %d-%d in the same direction: "
                              "one of them is listed counter-clockwise (faces go clockwise seen from outside)",
                              f1 + 1, f2 + 1, a + 1, b + 1);
        }
        struct edge rev = {e[i].b, e[i].a, 0};
        if (!bsearch(&rev, e, (size_t)ne, sizeof *e, edge_cmp)) {
            int f1 = e[i].face, a = e[i].a, b = e[i].b;
            free(e);
            ref_object_free(o);
            return build_fail(err, errsz, bad_face, f1,
                              "polyhedron is not closed: edge %d-%d of face %d belongs to no other face",
                              a + 1, b + 1, f1 + 1);
        }
    }
    free(e);
    /* orientation, then convexity */
    ref_vec c = ref_v(0, 0, 0);
    for (int i = 0; i < nverts; i++)
        c = ref_add(c, verts[i]);
    c = ref_scale(c, 1.0 / nverts);
    int front = 0;
    for (int k = 0; k < nfaces; k++)
        if (ref_dot(o->faces[k].n, c) - o->faces[k].d > 0)
            front++;
    if (2 * front > nfaces) {
        ref_object_free(o);
        return build_fail(err, errsz, bad_face, -1,
                          "the faces are listed counter-clockwise seen from outside; list them clockwise "
                          "(reverse each face's vertex order)");
    }
    for (int k = 0; k < nfaces; k++)
        for (int i = 0; i < nverts; i++) {
            double off = ref_dot(o->faces[k].n, verts[i]) - o->faces[k].d;
            if (off > REF_PLANE_TOL) {
                ref_object_free(o);
                return build_fail(err, errsz, bad_face, k,
                                  "polyhedron is not convex: vertex %d is %.1f mm in front of face %d", i + 1,
                                  off * 1000, k + 1);
            }
        }
    o->bmin = o->bmax = verts[0];
    for (int i = 1; i < nverts; i++) {
        o->bmin = ref_v(fmin(o->bmin.x, verts[i].x), fmin(o->bmin.y, verts[i].y), fmin(o->bmin.z, verts[i].z));
        o->bmax = ref_v(fmax(o->bmax.x, verts[i].x), fmax(o->bmax.y, verts[i].y), fmax(o->bmax.z, verts[i].z));
    }
    o->centre = ref_scale(ref_add(o->bmin, o->bmax), 0.5);
    o->radius = 0;
    for (int i = 0; i < nverts; i++)
        o->radius = fmax(o->radius, ref_len(ref_sub(verts[i], o->centre)));
    o->radius = o->radius * (1 + 1e-12) + 1e-12;
    return 0;
}

int ref_object_box(struct ref_object *o, ref_vec lo, ref_vec hi, char *err, size_t errsz)
{
    /* vertex b: x from bit 0, y bit 1, z bit 2; faces clockwise from outside */
    static const int fv[6][4] = {
        {6, 7, 5, 4}, /* z max */
        {0, 1, 3, 2}, /* z min */
        {5, 7, 3, 1}, /* x max */
        {0, 2, 6, 4}, /* x min */
        {7, 6, 2, 3}, /* y max */
        {1, 0, 4, 5}, /* y min */
    };
    ref_vec v[8];
    for (int b = 0; b < 8; b++)
        v[b] = ref_v(b & 1 ? hi.x : lo.x, b & 2 ? hi.y : lo.y, b & 4 ? hi.z : lo.z);
    const int *f[6];
    int nv[6];
    for (int k = 0; k < 6; k++) {
        f[k] = fv[k];
        nv[k] = 4;
    }
    return ref_object_build(o, v, 8, f, nv, 6, NULL, err, errsz);
}

void ref_scene_free(struct ref_scene *s)
{
    for (int i = 0; i < s->nobjects; i++)
        ref_object_free(&s->objects[i]);
    free(s->objects);
    free(s->lamps);
    memset(s, 0, sizeof *s);
}

/* ---- the reader ---------------------------------------------------------- */

#define MAXTOK 80

struct tok {
    const char *s;
    size_t n;
    int col;
};

struct rd {
    const char *file;
    char *err;
    size_t errsz;
    jmp_buf fail;
    int line;
    int eol_col;            /* column just past the last character of the line */
    struct tok t[MAXTOK];
    int nt, i;
    struct ref_scene *s;
    int cap_obj, cap_lamp;
    /* the polyhedron being read */
    ref_vec *pv;
    int npv, cap_pv;
    int **pf;
    int *pfn, *pfline;
    int npf, cap_pf;
};

static void rd_fail(struct rd *r, int col, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(r->err, r->errsz, "%s:%d:%d: %s", r->file, r->line, col, msg);
    longjmp(r->fail, 1);
}

static int tok_is(const struct tok *t, const char *w)
{
    return t->n == strlen(w) && memcmp(t->s, w, t->n) == 0;
}

static const struct tok *rd_next(struct rd *r, const char *what)
{
    if (r->i >= r->nt)
        rd_fail(r, r->eol_col, "expected %s before the end of the line", what);
    return &r->t[r->i++];
}

static void rd_kw(struct rd *r, const char *kw)
{
    char what[48];
    snprintf(what, sizeof what, "'%s'", kw);
    const struct tok *t = rd_next(r, what);
    if (!tok_is(t, kw))
        rd_fail(r, t->col, "expected '%s', found '%.*s'", kw, (int)t->n, t->s);
}

static void rd_end(struct rd *r)
{
    if (r->i < r->nt) {
        const struct tok *t = &r->t[r->i];
        rd_fail(r, t->col, "unexpected '%.*s' after the end of the statement", (int)t->n, t->s);
    }
}

static double rd_num(struct rd *r, const char *what, const struct tok **where)
{
    const struct tok *t = rd_next(r, what);
    if (where)
        *where = t;
    if (!num_syntax(t->s, t->n))
        rd_fail(r, t->col, "expected %s (a decimal number), found '%.*s'", what, (int)t->n, t->s);
    char buf[128];
    if (t->n >= sizeof buf)
        rd_fail(r, t->col, "number too long");
    memcpy(buf, t->s, t->n);
    buf[t->n] = 0;
    errno = 0;
    double v = strtod(buf, NULL);
    if (!isfinite(v))
        rd_fail(r, t->col, "number out of range: %s", buf);
    return v;
}

static double rd_range(struct rd *r, const char *what, double lo, double hi, int lo_open, int hi_open)
{
    const struct tok *t;
    double v = rd_num(r, what, &t);
    if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi))
        rd_fail(r, t->col, "%s %.*s out of range (%s%g .. %g%s)", what, (int)t->n, t->s, lo_open ? "(" : "[",
                lo, hi, hi_open ? ")" : "]");
    return v;
}

static ref_vec rd_point(struct rd *r, const char *what)
{
    ref_vec p;
    p.x = rd_range(r, what, -REF_COORD_MAX, REF_COORD_MAX, 0, 0);
    p.y = rd_range(r, what, -REF_COORD_MAX, REF_COORD_MAX, 0, 0);
    p.z = rd_range(r, what, -REF_COORD_MAX, REF_COORD_MAX, 0, 0);
    return p;
}

/* p on the grid of 1/scale metres, nearest, ties away from zero: the
 * firmware holds lamp ends to 2^-16 mm (scale 65536000) and the camera to
 * 2^-16 m (65536), so the reference sees the same lamp and camera, as it
 * sees the same millimetre solids.  (x scale is exact for these powers of
 * two times 1000 up to rounding of 2^-53 relative, below the grid's half
 * unit except for decimals within 1e-16 of a tie.) */
static ref_vec rd_grid(ref_vec p, double scale)
{
    p.x = round(p.x * scale) / scale;
    p.y = round(p.y * scale) / scale;
    p.z = round(p.z * scale) / scale;
    return p;
}

/* An object vertex coordinate: rounded to the millimetre on its digits. */
static double rd_mm(struct rd *r, const char *what)
{
    const struct tok *t = rd_next(r, what);
    if (!num_syntax(t->s, t->n))
        rd_fail(r, t->col, "expected %s (a decimal number), found '%.*s'", what, (int)t->n, t->s);
    long mm;
    if (ref_round_mm(t->s, t->n, &mm) != 0)
        rd_fail(r, t->col, "%s %.*s out of range (object vertices within +-32.767 m)", what, (int)t->n, t->s);
    return (double)mm / 1000.0;
}

static ref_vec rd_mm_point(struct rd *r, const char *what)
{
    ref_vec p;
    p.x = rd_mm(r, what);
    p.y = rd_mm(r, what);
    p.z = rd_mm(r, what);
    return p;
}

static void rd_name(struct rd *r, char *out, const char *what)
{
    const struct tok *t = rd_next(r, what);
    if (t->n < 1 || t->n > REF_NAME_MAX)
        rd_fail(r, t->col, "a name has 1 to %d characters ('%.*s' has %zu)", REF_NAME_MAX, (int)t->n, t->s, t->n);
    if (!isalpha((unsigned char)t->s[0]))
        rd_fail(r, t->col, "a name starts with a letter: '%.*s'", (int)t->n, t->s);
    for (size_t k = 0; k < t->n; k++) {
        unsigned char ch = (unsigned char)t->s[k];
        if (!isalnum(ch) && ch != '_' && ch != '-')
            rd_fail(r, t->col + (int)k, "a name holds letters, digits, '_' or '-': '%.*s'", (int)t->n, t->s);
    }
    memcpy(out, t->s, t->n);
    out[t->n] = 0;
}

static void *rd_grow(struct rd *r, void *p, int *cap, int need, size_t elem)
{
    if (need <= *cap)
        return p;
    int nc = *cap ? *cap * 2 : 16;
    while (nc < need)
        nc *= 2;
    void *q = realloc(p, (size_t)nc * elem);
    if (!q)
        rd_fail(r, 1, "out of memory");
    *cap = nc;
    return q;
}

static struct ref_object *rd_new_object(struct rd *r)
{
    struct ref_scene *s = r->s;
    s->objects = rd_grow(r, s->objects, &r->cap_obj, s->nobjects + 1, sizeof *s->objects);
    struct ref_object *o = &s->objects[s->nobjects];
    memset(o, 0, sizeof *o);
    return o;
}

static void rd_poly_reset(struct rd *r)
{
    for (int k = 0; k < r->npf; k++)
        free(r->pf[k]);
    r->npf = 0;
    r->npv = 0;
}

static void rd_tokenise(struct rd *r, const char *l, size_t n)
{
    r->nt = r->i = 0;
    r->eol_col = 1;
    size_t k = 0;
    while (k < n) {
        unsigned char ch = (unsigned char)l[k];
        if (ch == '#')
            break;
        if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') {
            k++;
            continue;
        }
        if (ch < 0x21 || ch > 0x7e)
            rd_fail(r, (int)k + 1, "unexpected character (byte 0x%02x)", ch);
        size_t b = k;
        while (k < n) {
            unsigned char c2 = (unsigned char)l[k];
            if (c2 == ' ' || c2 == '\t' || c2 == '\r' || c2 == '\f' || c2 == '\v' || c2 == '#')
                break;
            if (c2 < 0x21 || c2 > 0x7e)
                rd_fail(r, (int)k + 1, "unexpected character (byte 0x%02x)", c2);
            k++;
        }
        if (r->nt == MAXTOK)
            rd_fail(r, (int)b + 1, "line too long (more than %d words)", MAXTOK);
        r->t[r->nt].s = l + b;
        r->t[r->nt].n = k - b;
        r->t[r->nt].col = (int)b + 1;
        r->nt++;
        r->eol_col = (int)k + 1;
    }
}

/* v on the grid of 1/scale, nearest, ties away from zero (rd_grid) */
static double rd_q(double v, double scale)
{
    return round(v * scale) / scale;
}

/* colours are held in Q4.12, as the firmware holds them (scene.h) */
static void rd_rgb01(struct rd *r, double rgb[3], double hi, const char *what)
{
    for (int c = 0; c < 3; c++)
        rgb[c] = rd_q(rd_range(r, what, 0, hi, 0, 0), 4096.0);
}

static void rd_finish_poly(struct rd *r, int poly_line)
{
    struct ref_object *o = &r->s->objects[r->s->nobjects];
    char name[REF_NAME_MAX + 1];
    double rgb[3];
    memcpy(name, o->name, sizeof name);
    memcpy(rgb, o->rgb, sizeof rgb);
    char msg[200];
    int bad = -1;
    if (r->s->nfaces + r->npf > REF_MAX_FACES)
        rd_fail(r, 1, "too many faces in the scene (more than %d)", REF_MAX_FACES);
    if (ref_object_build(o, r->pv, r->npv, (const int *const *)r->pf, r->pfn, r->npf, &bad, msg, sizeof msg) != 0) {
        if (bad >= 0)
            r->line = r->pfline[bad];
        else
            r->line = poly_line;
        rd_fail(r, 1, "polyhedron %s: %s", name, msg);
    }
    memcpy(o->name, name, sizeof name);
    memcpy(o->rgb, rgb, sizeof rgb);
    o->first_face = r->s->nfaces;
    r->s->nfaces += o->nfaces;
    r->s->nobjects++;
    rd_poly_reset(r);
}

static void rd_scene(struct rd *r, const char *text, size_t len)
{
    struct ref_scene *s = r->s;
    int seen_header = 0, in_poly = 0, poly_line = 0;
    int seen_cam = 0, seen_exp = 0, seen_gam = 0, seen_amb = 0, seen_bg = 0, seen_end = 0;
    size_t pos = 0;
    r->line = 0;
    while (pos < len) {
        const char *lp = text + pos;
        const char *nl = memchr(lp, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - lp) : len - pos;
        pos += n + (nl ? 1 : 0);
        r->line++;
        if (memchr(lp, 0, n))
            rd_fail(r, (int)((const char *)memchr(lp, 0, n) - lp) + 1, "unexpected NUL byte");
        rd_tokenise(r, lp, n);
        if (r->nt == 0)
            continue;
        const struct tok *kw = &r->t[r->i++];
        if (!seen_header) {
            if (!tok_is(kw, "senko"))
                rd_fail(r, kw->col, "the first statement must be 'senko 1', found '%.*s'", (int)kw->n, kw->s);
            const struct tok *v = rd_next(r, "the format version 1");
            if (!tok_is(v, "1"))
                rd_fail(r, v->col, "unsupported format version '%.*s' (this reader knows 1)", (int)v->n, v->s);
            rd_end(r);
            seen_header = 1;
            continue;
        }
        if (in_poly) {
            if (tok_is(kw, "v")) {
                if (r->npv == REF_MAX_OBJ_VERTS)
                    rd_fail(r, kw->col, "too many vertices in one polyhedron (more than %d)", REF_MAX_OBJ_VERTS);
                ref_vec p = rd_mm_point(r, "a vertex coordinate");
                rd_end(r);
                r->pv = rd_grow(r, r->pv, &r->cap_pv, r->npv + 1, sizeof *r->pv);
                r->pv[r->npv++] = p;
            } else if (tok_is(kw, "f")) {
                int m = r->nt - 1;
                if (m < 3)
                    rd_fail(r, m ? r->eol_col : kw->col, "a face needs at least 3 vertex numbers (has %d)", m);
                if (m > REF_MAX_FACE_VERTS)
                    rd_fail(r, r->t[1 + REF_MAX_FACE_VERTS].col, "too many vertices on one face (more than %d)",
                            REF_MAX_FACE_VERTS);
                if (r->npf == r->cap_pf) {
                    int cap = r->cap_pf;
                    r->pf = rd_grow(r, r->pf, &cap, r->npf + 1, sizeof *r->pf);
                    cap = r->cap_pf;
                    r->pfn = rd_grow(r, r->pfn, &cap, r->npf + 1, sizeof *r->pfn);
                    cap = r->cap_pf;
                    r->pfline = rd_grow(r, r->pfline, &cap, r->npf + 1, sizeof *r->pfline);
                    r->cap_pf = cap;
                }
                int *fv = malloc(sizeof *fv * (size_t)m);
                if (!fv)
                    rd_fail(r, 1, "out of memory");
                r->pf[r->npf] = fv;
                r->pfn[r->npf] = m;
                r->pfline[r->npf] = r->line;
                r->npf++;
                for (int a = 0; a < m; a++) {
                    const struct tok *t = &r->t[1 + a];
                    long vn = 0;
                    for (size_t k = 0; k < t->n; k++) {
                        if (!isdigit((unsigned char)t->s[k]))
                            rd_fail(r, t->col, "expected a vertex number, found '%.*s'", (int)t->n, t->s);
                        if (vn < 100000)
                            vn = vn * 10 + (t->s[k] - '0');
                    }
                    if (vn < 1 || vn > r->npv)
                        rd_fail(r, t->col, "vertex number %.*s out of range (vertices so far: 1..%d)", (int)t->n, t->s,
                                r->npv);
                    fv[a] = (int)vn - 1;
                }
                r->i = r->nt;
            } else if (tok_is(kw, "end")) {
                rd_end(r);
                in_poly = 0;
                rd_finish_poly(r, poly_line);
            } else {
                /* SPEC's 'end' is read both ways: as closing the polyhedron
                 * and (tools/mkscenes.py) as closing the scene, so any other
                 * statement also closes the polyhedron being read. */
                in_poly = 0;
                rd_finish_poly(r, poly_line);
                goto statement;
            }
            continue;
        }
    statement:
        if (seen_end)
            rd_fail(r, kw->col, "'%.*s' after the scene's 'end'", (int)kw->n, kw->s);
        if (tok_is(kw, "camera")) {
            if (seen_cam++)
                rd_fail(r, kw->col, "second camera statement");
            s->fov = 40;
            rd_kw(r, "eye");
            s->eye = rd_grid(rd_point(r, "an eye coordinate"), 65536.0);
            rd_kw(r, "look");
            s->look = rd_grid(rd_point(r, "a look coordinate"), 65536.0);
            if (r->i < r->nt) {
                rd_kw(r, "fov");
                s->fov = rd_q(rd_range(r, "fov", 0, 180, 1, 1), 65536.0);
            }
            rd_end(r);
            if (ref_len(ref_sub(s->look, s->eye)) == 0)
                rd_fail(r, kw->col, "camera: eye and look are the same point");
            s->have_camera = 1;
        } else if (tok_is(kw, "exposure")) {
            if (seen_exp++)
                rd_fail(r, kw->col, "second exposure statement");
            s->exposure = rd_q(rd_range(r, "exposure", 0, 1e9, 1, 0), 65536.0);
            rd_end(r);
        } else if (tok_is(kw, "gamma")) {
            if (seen_gam++)
                rd_fail(r, kw->col, "second gamma statement");
            s->gamma = rd_q(rd_range(r, "gamma", 0.1, 10, 0, 0), 65536.0);
            rd_end(r);
        } else if (tok_is(kw, "ambient")) {
            if (seen_amb++)
                rd_fail(r, kw->col, "second ambient statement");
            s->ambient = rd_q(rd_range(r, "ambient", 0, 1e9, 0, 0), 65536.0);
            rd_end(r);
        } else if (tok_is(kw, "background")) {
            if (seen_bg++)
                rd_fail(r, kw->col, "second background statement");
            for (int c = 0; c < 3; c++) {
                const struct tok *t;
                double v = rd_num(r, "a background level", &t);
                if (v != floor(v) || v < 0 || v > 255)
                    rd_fail(r, t->col, "background level %.*s must be a whole number 0..255", (int)t->n, t->s);
                s->background[c] = (int)v;
            }
            rd_end(r);
        } else if (tok_is(kw, "lamp")) {
            if (s->nlamps == REF_MAX_LAMPS)
                rd_fail(r, kw->col, "too many lamps (more than %d)", REF_MAX_LAMPS);
            s->lamps = rd_grow(r, s->lamps, &r->cap_lamp, s->nlamps + 1, sizeof *s->lamps);
            struct ref_lamp *l = &s->lamps[s->nlamps];
            memset(l, 0, sizeof *l);
            rd_name(r, l->name, "a lamp name");
            rd_kw(r, "from");
            l->q1 = rd_grid(rd_point(r, "a lamp coordinate"), 65536000.0);
            rd_kw(r, "to");
            l->q2 = rd_grid(rd_point(r, "a lamp coordinate"), 65536000.0);
            rd_kw(r, "intensity");
            l->intensity = rd_q(rd_range(r, "intensity", 0, 30000, 1, 0), 65536.0);
            l->rgb[0] = l->rgb[1] = l->rgb[2] = 1;
            l->diameter = REF_LAMP_DIAMETER;
            /* [color R G B] and [diameter D], each at most once, either order */
            int had_color = 0, had_diam = 0;
            while (r->i < r->nt) {
                const struct tok *t = &r->t[r->i];
                if (tok_is(t, "color") && !had_color) {
                    r->i++;
                    rd_rgb01(r, l->rgb, 15.99, "a lamp colour");
                    had_color = 1;
                } else if (tok_is(t, "diameter") && !had_diam) {
                    r->i++;
                    const struct tok *dt;
                    rd_num(r, "a diameter", &dt);
                    long mm;
                    if (ref_round_mm(dt->s, dt->n, &mm) != 0 || mm < 0 || mm > 1000)
                        rd_fail(r, dt->col, "diameter %.*s out of range (0 .. 1 m; 0: the tube is not drawn)",
                                (int)dt->n, dt->s);
                    l->diameter = (double)mm / 1000.0;
                    had_diam = 1;
                } else {
                    rd_fail(r, t->col, "expected 'color', 'diameter' or the end of the line, found '%.*s'",
                            (int)t->n, t->s);
                }
            }
            /* the firmware's test: the ends' Q16.16-metre roundings (its
             * shadows' lamp) are the same point */
            ref_vec g1 = rd_grid(l->q1, 65536.0), g2 = rd_grid(l->q2, 65536.0);
            if (g1.x == g2.x && g1.y == g2.y && g1.z == g2.z)
                rd_fail(r, kw->col, "lamp %s has zero length ('from' and 'to' are the same point)", l->name);
            s->nlamps++;
        } else if (tok_is(kw, "box")) {
            struct ref_object *o = rd_new_object(r);
            char name[REF_NAME_MAX + 1];
            rd_name(r, name, "a box name");
            rd_kw(r, "min");
            int mincol = r->i < r->nt ? r->t[r->i].col : r->eol_col;
            ref_vec lo = rd_mm_point(r, "a box coordinate");
            rd_kw(r, "max");
            ref_vec hi = rd_mm_point(r, "a box coordinate");
            rd_kw(r, "color");
            double rgb[3];
            rd_rgb01(r, rgb, 1, "an object colour");
            rd_end(r);
            if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
                rd_fail(r, mincol, "box %s: min must be below max on every axis (after rounding to mm)", name);
            if (s->nfaces + 6 > REF_MAX_FACES)
                rd_fail(r, kw->col, "too many faces in the scene (more than %d)", REF_MAX_FACES);
            char msg[200];
            if (ref_object_box(o, lo, hi, msg, sizeof msg) != 0)
                rd_fail(r, kw->col, "box %s: %s", name, msg);
            memcpy(o->name, name, sizeof name);
            memcpy(o->rgb, rgb, sizeof rgb);
            o->first_face = s->nfaces;
            s->nfaces += 6;
            s->nobjects++;
        } else if (tok_is(kw, "polyhedron")) {
            struct ref_object *o = rd_new_object(r);
            rd_name(r, o->name, "a polyhedron name");
            rd_kw(r, "color");
            rd_rgb01(r, o->rgb, 1, "an object colour");
            rd_end(r);
            in_poly = 1;
            poly_line = r->line;
            rd_poly_reset(r);
        } else if (tok_is(kw, "senko")) {
            rd_fail(r, kw->col, "second 'senko' header");
        } else if (tok_is(kw, "end")) {
            rd_end(r);
            seen_end = 1;
        } else if (tok_is(kw, "v") || tok_is(kw, "f")) {
            rd_fail(r, kw->col, "'%.*s' outside a polyhedron", (int)kw->n, kw->s);
        } else {
            rd_fail(r, kw->col, "unknown statement '%.*s'", (int)kw->n, kw->s);
        }
    }
    r->line++;
    if (!seen_header) {
        r->line = 1;
        rd_fail(r, 1, "empty scene: the first statement must be 'senko 1'");
    }
    if (in_poly)
        rd_finish_poly(r, poly_line);
}

int ref_scene_parse(const char *file, const char *text, size_t len, struct ref_scene *s, char *err, size_t errsz)
{
    struct rd *r = calloc(1, sizeof *r);
    if (!r) {
        snprintf(err, errsz, "%s: out of memory", file);
        return -1;
    }
    memset(s, 0, sizeof *s);
    /* no camera statement: the firmware's default view (scene.c) */
    s->eye = ref_v(0, -10, 0);
    s->look = ref_v(0, 0, 0);
    s->fov = 40;
    s->exposure = 1000;
    s->gamma = 1;
    s->ambient = 0;
    r->file = file;
    r->err = err;
    r->errsz = errsz;
    r->s = s;
    int rc = 0;
    if (setjmp(r->fail) == 0) {
        rd_scene(r, text, len);
    } else {
        /* the slot of an object being read holds nothing allocated: a
         * failed build frees itself, a good one is counted at once */
        ref_scene_free(s);
        rc = -1;
    }
    rd_poly_reset(r);
    free(r->pv);
    free(r->pf);
    free(r->pfn);
    free(r->pfline);
    free(r);
    return rc;
}

int ref_scene_load(const char *path, struct ref_scene *s, char *err, size_t errsz)
{
    FILE *fp = fopen(path, "rb");
    memset(s, 0, sizeof *s);
    if (!fp) {
        snprintf(err, errsz, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    for (;;) {
        if (!buf) {
            fclose(fp);
            snprintf(err, errsz, "%s: out of memory", path);
            return -1;
        }
        size_t got = fread(buf + n, 1, cap - n, fp);
        n += got;
        if (n < cap)
            break;
        if (cap >= (size_t)1 << 30) {
            free(buf);
            fclose(fp);
            snprintf(err, errsz, "%s: file too large", path);
            return -1;
        }
        char *nb = realloc(buf, cap * 2);
        if (!nb)
            free(buf);
        buf = nb;
        cap *= 2;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        free(buf);
        snprintf(err, errsz, "%s: read error", path);
        return -1;
    }
    int rc = ref_scene_parse(path, buf, n, s, err, errsz);
    free(buf);
    return rc;
}
