/*
 * obj.c -- Wavefront OBJ / MTL reader (see obj.h).
 *
 * Invariants: a model either parses whole or is left empty (obj_free is
 * safe on it either way); every face's vertex numbers are in [0, nv) when
 * obj_parse returns 0; every face's mtl is -1 or a valid index.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "obj.h"

static int obj_fail(char *err, size_t errsz, const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static int obj_fail(char *err, size_t errsz, const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    int n = line > 0 ? snprintf(err, errsz, "%s:%d: ", file, line) : snprintf(err, errsz, "%s: ", file);
    if (n < 0 || (size_t)n >= errsz)
        return -1;
    va_start(ap, fmt);
    vsnprintf(err + n, errsz - (size_t)n, fmt, ap);
    va_end(ap);
    return -1;
}

static int obj_grow(void **p, int *cap, int need, size_t elem)
{
    if (need <= *cap)
        return 0;
    int nc = *cap ? *cap : 16;
    while (nc < need) {
        if (nc > (1 << 28))
            return -1;
        nc *= 2;
    }
    void *q = realloc(*p, elem * (size_t)nc);
    if (!q)
        return -1;
    *p = q;
    *cap = nc;
    return 0;
}

void obj_free(struct obj_model *m)
{
    for (int i = 0; i < m->no; i++) {
        for (int k = 0; k < m->o[i].nf; k++)
            free(m->o[i].f[k].v);
        free(m->o[i].f);
    }
    free(m->o);
    free(m->v);
    free(m->vline);
    free(m->mtl);
    free(m->lib);
    memset(m, 0, sizeof *m);
}

int obj_read_file(const char *path, char **text, size_t *len, char *err, size_t errsz)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t n = 0, cap = 0;
    *text = NULL;
    *len = 0;
    if (!f)
        return obj_fail(err, errsz, path, 0, "%s", strerror(errno));
    for (;;) {
        if (n + 1 >= cap) {
            size_t nc = cap ? cap * 2 : 65536;
            char *q = nc > ((size_t)1 << 30) ? NULL : realloc(buf, nc);
            if (!q) {
                free(buf);
                fclose(f);
                return obj_fail(err, errsz, path, 0, "too large to read");
            }
            buf = q;
            cap = nc;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        int e = errno;
        free(buf);
        fclose(f);
        return obj_fail(err, errsz, path, 0, "%s", strerror(e));
    }
    fclose(f);
    buf[n] = 0;
    *text = buf;
    *len = n;
    return 0;
}

/* ---- lines and words ------------------------------------------------------ */

#define OBJ_WORDS 4096 /* words on one line (an f of up to ~4000 vertices) */

struct obj_line {
    int line;
    int n;
    const char *w[OBJ_WORDS];
    size_t len[OBJ_WORDS];
};

/* Split [s, e) into blank-separated words (a '#' ends the line).  -1 when
 * the line has more than OBJ_WORDS words. */
static int obj_split(const char *s, const char *e, struct obj_line *l)
{
    l->n = 0;
    while (s < e) {
        while (s < e && (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\f' || *s == '\v'))
            s++;
        if (s >= e || *s == '#')
            break;
        const char *b = s;
        while (s < e && *s != ' ' && *s != '\t' && *s != '\r' && *s != '\f' && *s != '\v' && *s != '#')
            s++;
        if (l->n == OBJ_WORDS)
            return -1;
        l->w[l->n] = b;
        l->len[l->n] = (size_t)(s - b);
        l->n++;
    }
    return 0;
}

static int obj_is(const struct obj_line *l, int k, const char *w)
{
    return k < l->n && strlen(w) == l->len[k] && memcmp(l->w[k], w, l->len[k]) == 0;
}

/* A finite number filling the whole word. */
static int obj_number(const char *w, size_t n, double *v)
{
    char buf[64], *end;
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, w, n);
    buf[n] = 0;
    errno = 0;
    *v = strtod(buf, &end);
    if (*end || errno == ERANGE || !(*v - *v == 0))
        return -1;
    return 0;
}

/* The rest of the line from word k, as one name (words joined by '_'). */
static void obj_rest(const struct obj_line *l, int k, char *out)
{
    size_t o = 0;
    for (int i = k; i < l->n; i++) {
        if (i > k && o < OBJ_NAME_MAX)
            out[o++] = '_';
        for (size_t c = 0; c < l->len[i] && o < OBJ_NAME_MAX; c++)
            out[o++] = l->w[i][c];
    }
    out[o] = 0;
}

/* ---- OBJ ---------------------------------------------------------------- */

static int obj_mtl_index(struct obj_model *m, const char *name)
{
    for (int i = 0; i < m->nmtl; i++)
        if (strcmp(m->mtl[i].name, name) == 0)
            return i;
    if (obj_grow((void **)&m->mtl, &m->mcap, m->nmtl + 1, sizeof *m->mtl))
        return -2;
    struct obj_mtl *t = &m->mtl[m->nmtl];
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "%s", name);
    return m->nmtl++;
}

static struct obj_object *obj_new_object(struct obj_model *m, const char *name, int line)
{
    if (obj_grow((void **)&m->o, &m->ocap, m->no + 1, sizeof *m->o))
        return NULL;
    struct obj_object *o = &m->o[m->no++];
    memset(o, 0, sizeof *o);
    snprintf(o->name, sizeof o->name, "%s", name);
    o->line = line;
    return o;
}

/* One vertex reference of an f line: "a", "a/b", "a//c", "a/b/c". */
static int obj_vref(const char *w, size_t n, int nv, int *out)
{
    char buf[32], *end;
    size_t k = 0;
    while (k < n && w[k] != '/')
        k++;
    if (k == 0 || k >= sizeof buf)
        return -1;
    memcpy(buf, w, k);
    buf[k] = 0;
    errno = 0;
    long v = strtol(buf, &end, 10);
    if (*end || errno)
        return -1;
    /* the other parts must be numbers or empty: "1/2/3", "1//3" */
    int slashes = 0;
    for (size_t i = k; i < n; i++) {
        if (w[i] == '/') {
            if (++slashes > 2)
                return -1;
        } else if (!((w[i] >= '0' && w[i] <= '9') || w[i] == '-')) {
            return -1;
        }
    }
    if (v > 0 && v <= nv)
        *out = (int)(v - 1);
    else if (v < 0 && -v <= nv)
        *out = (int)(nv + v);
    else
        return -2;
    return 0;
}

int obj_parse(const char *file, const char *text, size_t len, struct obj_model *m, char *err,
              size_t errsz, FILE *warn)
{
    struct obj_line *l = malloc(sizeof *l);
    const char *p = text, *end = text + len;
    int line = 0, cur_mtl = -1, rc = 0;
    struct obj_object *cur = NULL;
    memset(m, 0, sizeof *m);
    if (!l)
        return obj_fail(err, errsz, file, 0, "out of memory");
    while (p < end && rc == 0) {
        const char *e = memchr(p, '\n', (size_t)(end - p));
        if (!e)
            e = end;
        line++;
        if (memchr(p, 0, (size_t)(e - p))) {
            rc = obj_fail(err, errsz, file, line, "a NUL byte: not an OBJ text file");
            break;
        }
        if (obj_split(p, e, l) != 0) {
            rc = obj_fail(err, errsz, file, line, "more than %d words on a line", OBJ_WORDS);
            break;
        }
        p = e < end ? e + 1 : end;
        l->line = line;
        if (l->n == 0)
            continue;
        if (obj_is(l, 0, "v")) {
            double c[3];
            if (l->n < 4 || l->n > 5 || obj_number(l->w[1], l->len[1], &c[0]) ||
                obj_number(l->w[2], l->len[2], &c[1]) || obj_number(l->w[3], l->len[3], &c[2])) {
                rc = obj_fail(err, errsz, file, line, "expected \"v X Y Z\" with 3 finite numbers");
                break;
            }
            int oldcap = m->vcap;
            if (obj_grow((void **)&m->v, &m->vcap, m->nv + 1, sizeof *m->v)) {
                rc = obj_fail(err, errsz, file, line, "out of memory");
                break;
            }
            if (m->vcap != oldcap) {
                int *nl = realloc(m->vline, sizeof *m->vline * (size_t)m->vcap);
                if (!nl) {
                    rc = obj_fail(err, errsz, file, line, "out of memory");
                    break;
                }
                m->vline = nl;
            }
            memcpy(m->v[m->nv], c, sizeof c);
            m->vline[m->nv] = line;
            m->nv++;
        } else if (obj_is(l, 0, "f")) {
            if (l->n < 4) {
                rc = obj_fail(err, errsz, file, line, "a face needs at least 3 vertices");
                break;
            }
            if (!cur && !(cur = obj_new_object(m, "", 0))) {
                rc = obj_fail(err, errsz, file, line, "out of memory");
                break;
            }
            if (obj_grow((void **)&cur->f, &cur->fcap, cur->nf + 1, sizeof *cur->f)) {
                rc = obj_fail(err, errsz, file, line, "out of memory");
                break;
            }
            struct obj_face *f = &cur->f[cur->nf];
            f->n = l->n - 1;
            f->line = line;
            f->mtl = cur_mtl;
            f->v = malloc(sizeof *f->v * (size_t)f->n);
            if (!f->v) {
                rc = obj_fail(err, errsz, file, line, "out of memory");
                break;
            }
            cur->nf++;
            for (int k = 1; k < l->n && rc == 0; k++) {
                int r = obj_vref(l->w[k], l->len[k], m->nv, &f->v[k - 1]);
                if (r == -1)
                    rc = obj_fail(err, errsz, file, line, "vertex reference %d (\"%.*s\"): expected V, V/T, V//N or V/T/N",
                                  k, (int)l->len[k], l->w[k]);
                else if (r == -2)
                    rc = obj_fail(err, errsz, file, line,
                                  "vertex reference %d (\"%.*s\"): no such vertex (%d so far)", k,
                                  (int)l->len[k], l->w[k], m->nv);
            }
        } else if (obj_is(l, 0, "o") || obj_is(l, 0, "g")) {
            char name[OBJ_NAME_MAX + 1];
            obj_rest(l, 1, name);
            if (!name[0])
                continue; /* "g" alone: the default group, nothing new */
            if (cur && cur->nf == 0) {
                snprintf(cur->name, sizeof cur->name, "%s", name);
                cur->line = line;
            } else if (!(cur = obj_new_object(m, name, line))) {
                rc = obj_fail(err, errsz, file, line, "out of memory");
            }
        } else if (obj_is(l, 0, "usemtl")) {
            char name[OBJ_NAME_MAX + 1];
            obj_rest(l, 1, name);
            cur_mtl = name[0] ? obj_mtl_index(m, name) : -1;
            if (cur_mtl == -2)
                rc = obj_fail(err, errsz, file, line, "out of memory");
        } else if (obj_is(l, 0, "mtllib")) {
            for (int k = 1; k < l->n && rc == 0; k++) {
                if (obj_grow((void **)&m->lib, &m->libcap, m->nlib + 1, sizeof *m->lib)) {
                    rc = obj_fail(err, errsz, file, line, "out of memory");
                    break;
                }
                snprintf(m->lib[m->nlib++], sizeof *m->lib, "%.*s", (int)l->len[k], l->w[k]);
            }
        } else if (obj_is(l, 0, "vt") || obj_is(l, 0, "vn") || obj_is(l, 0, "vp") ||
                   obj_is(l, 0, "s") || obj_is(l, 0, "l") || obj_is(l, 0, "p") ||
                   obj_is(l, 0, "cstype") || obj_is(l, 0, "deg") || obj_is(l, 0, "curv") ||
                   obj_is(l, 0, "curv2") || obj_is(l, 0, "surf") || obj_is(l, 0, "parm") ||
                   obj_is(l, 0, "end") || obj_is(l, 0, "mg") || obj_is(l, 0, "lod") ||
                   obj_is(l, 0, "usemap") || obj_is(l, 0, "shadow_obj") ||
                   obj_is(l, 0, "trace_obj")) {
            continue;
        } else if (!m->warned_unknown) {
            m->warned_unknown = 1;
            if (warn)
                fprintf(warn, "%s:%d: warning: ignoring the unknown statement '%.*s' (and any others)\n",
                        file, line, (int)l->len[0], l->w[0]);
        }
    }
    free(l);
    if (rc == 0 && m->no == 0)
        rc = obj_fail(err, errsz, file, 0, "no faces: nothing to convert");
    if (rc != 0)
        obj_free(m);
    return rc;
}

/* ---- MTL ---------------------------------------------------------------- */

int obj_parse_mtl(const char *file, const char *text, size_t len, struct obj_model *m, char *err,
                  size_t errsz)
{
    struct obj_line *l = malloc(sizeof *l);
    const char *p = text, *end = text + len;
    int line = 0, cur = -1, rc = 0;
    if (!l)
        return obj_fail(err, errsz, file, 0, "out of memory");
    while (p < end && rc == 0) {
        const char *e = memchr(p, '\n', (size_t)(end - p));
        if (!e)
            e = end;
        line++;
        if (obj_split(p, e, l) != 0) {
            rc = obj_fail(err, errsz, file, line, "more than %d words on a line", OBJ_WORDS);
            break;
        }
        p = e < end ? e + 1 : end;
        if (obj_is(l, 0, "newmtl")) {
            char name[OBJ_NAME_MAX + 1];
            obj_rest(l, 1, name);
            cur = -1;
            for (int i = 0; i < m->nmtl; i++)
                if (strcmp(m->mtl[i].name, name) == 0)
                    cur = i;
        } else if (obj_is(l, 0, "Kd") && cur >= 0) {
            double c[3];
            if (l->n != 4 || obj_number(l->w[1], l->len[1], &c[0]) ||
                obj_number(l->w[2], l->len[2], &c[1]) || obj_number(l->w[3], l->len[3], &c[2])) {
                rc = obj_fail(err, errsz, file, line, "expected \"Kd R G B\" with 3 numbers");
                break;
            }
            memcpy(m->mtl[cur].kd, c, sizeof c);
            m->mtl[cur].has_kd = 1;
        }
    }
    free(l);
    return rc;
}
