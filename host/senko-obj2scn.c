/*
 * senko-obj2scn -- a Wavefront OBJ (as Blender exports it) to a senko scene.
 *
 *   senko-obj2scn IN.obj [-o OUT.scn] [--up y|z] [--hull]
 *
 * Every `o` or `g` object becomes a polyhedron (mesh.h: axes, winding,
 * closure, convexity, coplanar faces merged), its name made a valid senko
 * name (characters other than letters, digits, '_' and '-' become '_', a
 * name not starting with a letter gets "o_" in front, at most 31
 * characters; a repeated name gets "_2", "_3", ...).  Its colour is the Kd
 * of its first face's material from the OBJ's mtllib (or IN.mtl beside the
 * OBJ), else grey 0.7.  An object whose name begins with "lamp" (any case)
 * becomes a lamp instead: a tube along its longest side, through its
 * bounding box's centre, its diameter the mean of the two other sides,
 * 253 cd/m (a 40 W, 1.2 m tube's 3000 lm: pi^2 I L).  The scene also gets
 * a camera looking at the bounding box of everything from the front right,
 * above, and, when no object is a lamp, one 1.2 m tube over it; its
 * exposure shows that tube's illuminance on the top of the box below it as
 * full scale (with lamp objects: twice the first lamp's on the floor below
 * it).  So it renders as it is.
 *
 * Output goes to OUT (written whole, then renamed into place) or standard
 * output.  Warnings and errors go to standard error.  Exit codes: 0 done,
 * 1 usage or the output cannot be written, 2 bad input (an OBJ or MTL
 * error, an open or non-convex object: "FILE:LINE: object 'NAME': ...").
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "img.h"
#include "mesh.h"
#include "obj.h"

#define O2S_VERSION "senko-obj2scn 1.0 (senko 1)"
#define O2S_NAME_MAX 31
#define O2S_GREY 0.7
#define O2S_INTENSITY 253.0
#define O2S_TUBE 1.2        /* metres: the default lamp's length */

static void o2s_usage(FILE *f)
{
    fprintf(f,
"usage: senko-obj2scn IN.obj [-o OUT.scn] [--up y|z] [--hull]\n"
"Convert a Wavefront OBJ (Blender's export) to a senko scene.\n"
"\n"
"  -o OUT.scn   write the scene to OUT.scn (default: standard output)\n"
"  --up y|z     the OBJ's up axis: y (Blender's default export) or z\n"
"  --hull       take each object's convex hull (for non-convex or open meshes)\n"
"  --help, --version\n"
"\n"
"Each o/g object becomes a convex polyhedron; objects named lamp* become\n"
"lamps.  Colours come from the Kd of the .mtl materials.\n"
"Exit codes: 0 done, 1 usage, 2 bad input.\n");
}

static int o2s_bad(const char *msg, const char *arg)
{
    fprintf(stderr, "senko-obj2scn: %s%s\nTry 'senko-obj2scn --help'.\n", msg, arg ? arg : "");
    return 1;
}

/* ---- names ------------------------------------------------------------------ */

struct o2s_names {
    char (*n)[O2S_NAME_MAX + 1];
    int count, cap;
};

static int o2s_taken(const struct o2s_names *t, const char *s)
{
    for (int i = 0; i < t->count; i++)
        if (strcmp(t->n[i], s) == 0)
            return 1;
    return 0;
}

/* A valid, unique senko name for `raw` (fallback when raw is empty). */
static int o2s_name(struct o2s_names *t, const char *raw, const char *fallback, char *out)
{
    char base[O2S_NAME_MAX + 1];
    const char *s = raw[0] ? raw : fallback;
    size_t o = 0;
    if (!isalpha((unsigned char)s[0])) {
        base[o++] = 'o';
        base[o++] = '_';
    }
    for (size_t i = 0; s[i] && o < O2S_NAME_MAX; i++) {
        unsigned char c = (unsigned char)s[i];
        base[o++] = (char)(isalnum(c) || c == '_' || c == '-' ? c : '_');
    }
    base[o] = 0;
    snprintf(out, O2S_NAME_MAX + 1, "%s", base);
    for (int k = 2; o2s_taken(t, out); k++) {
        char suf[16];
        int sl = snprintf(suf, sizeof suf, "_%d", k);
        size_t keep = strlen(base);
        if (keep + (size_t)sl > O2S_NAME_MAX)
            keep = O2S_NAME_MAX - (size_t)sl;
        snprintf(out, O2S_NAME_MAX + 1, "%.*s%s", (int)keep, base, suf);
    }
    if (t->count == t->cap) {
        int nc = t->cap ? 2 * t->cap : 16;
        void *q = realloc(t->n, sizeof *t->n * (size_t)nc);
        if (!q)
            return -1;
        t->n = q;
        t->cap = nc;
    }
    snprintf(t->n[t->count++], O2S_NAME_MAX + 1, "%s", out);
    return 0;
}

/* ---- numbers ------------------------------------------------------------------- */

/* v with at most `dec` decimals, trailing zeros dropped ("1.25", "3", "0"). */
static const char *o2s_num(char *buf, double v, int dec)
{
    snprintf(buf, 32, "%.*f", dec, v);
    if (strchr(buf, '.')) {
        size_t n = strlen(buf);
        while (buf[n - 1] == '0')
            buf[--n] = 0;
        if (buf[n - 1] == '.')
            buf[--n] = 0;
    }
    if (strcmp(buf, "-0") == 0)
        strcpy(buf, "0");
    return buf;
}

/* The illuminance straight below the middle of a horizontal diffuse line
 * source (I sin(theta) per unit length) of length L at height h, on a
 * horizontal plane: I / h (a / (1 + a^2) + atan a), a = L / 2h. */
static double o2s_lux_below(double intensity, double len, double h)
{
    double a = len / (2 * h);
    return intensity / h * (a / (1 + a * a) + atan(a));
}

/* x rounded to two significant digits */
static double o2s_round2(double x)
{
    if (!(x > 0))
        return 1;
    double p = pow(10, floor(log10(x)) - 1);
    return floor(x / p + 0.5) * p;
}

/* ---- the scene --------------------------------------------------------------- */

struct o2s_lamp {
    char name[O2S_NAME_MAX + 1];
    double a[3], b[3], diam;
};

struct o2s_opts {
    const char *in, *out;
    int zup, hull;
};

static int o2s_parse(int argc, char **argv, struct o2s_opts *o)
{
    memset(o, 0, sizeof *o);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            o2s_usage(stdout);
            exit(0);
        } else if (!strcmp(a, "--version")) {
            printf("%s\n", O2S_VERSION);
            exit(0);
        } else if (!strcmp(a, "-o")) {
            if (i + 1 >= argc || !argv[i + 1][0])
                return o2s_bad("-o needs a file name", NULL);
            o->out = argv[++i];
        } else if (!strcmp(a, "--up")) {
            if (i + 1 >= argc)
                return o2s_bad("--up needs y or z", NULL);
            const char *v = argv[++i];
            if (!strcmp(v, "y"))
                o->zup = 0;
            else if (!strcmp(v, "z"))
                o->zup = 1;
            else
                return o2s_bad("--up must be y or z, not ", v);
        } else if (!strcmp(a, "--hull")) {
            o->hull = 1;
        } else if (a[0] == '-' && a[1]) {
            return o2s_bad("unknown option ", a);
        } else if (o->in) {
            return o2s_bad("one OBJ file at a time; also given: ", a);
        } else {
            o->in = a;
        }
    }
    if (!o->in)
        return o2s_bad("no OBJ file given", NULL);
    return 0;
}

/* The directory part of path, with its slash ("" for none). */
static void o2s_dir(const char *path, char *out, size_t n)
{
    const char *s = strrchr(path, '/');
    size_t len = s ? (size_t)(s - path) + 1 : 0;
    if (len >= n)
        len = n - 1;
    memcpy(out, path, len);
    out[len] = 0;
}

static void o2s_materials(const char *in, struct obj_model *m)
{
    char dir[4096], path[8192], err[512];
    o2s_dir(in, dir, sizeof dir);
    int nlib = m->nlib;
    char guess[4096];
    if (nlib == 0) {
        /* no mtllib: IN.mtl beside it, when there is one */
        const char *base = strrchr(in, '/') ? strrchr(in, '/') + 1 : in;
        size_t bl = strlen(base);
        if (bl > 4 && strcmp(base + bl - 4, ".obj") == 0)
            bl -= 4;
        snprintf(guess, sizeof guess, "%.*s.mtl", (int)bl, base);
        snprintf(path, sizeof path, "%s%s", dir, guess);
        if (access(path, R_OK) != 0)
            return;
    }
    for (int k = 0; k < (nlib ? nlib : 1); k++) {
        const char *name = nlib ? m->lib[k] : guess;
        char *text;
        size_t len;
        snprintf(path, sizeof path, "%s%s", name[0] == '/' ? "" : dir, name);
        if (obj_read_file(path, &text, &len, err, sizeof err) != 0) {
            fprintf(stderr, "senko-obj2scn: warning: cannot read the material library %s (grey)\n", err);
            continue;
        }
        if (obj_parse_mtl(path, text, len, m, err, sizeof err) != 0)
            fprintf(stderr, "senko-obj2scn: warning: %s (materials from it ignored)\n", err);
        free(text);
    }
}

static int o2s_is_lamp(const char *name)
{
    return strncasecmp(name, "lamp", 4) == 0;
}

int main(int argc, char **argv)
{
    struct o2s_opts o;
    struct obj_model m;
    char err[1024], *text;
    size_t len;
    if (o2s_parse(argc, argv, &o) != 0)
        return 1;
    if (obj_read_file(o.in, &text, &len, err, sizeof err) != 0) {
        fprintf(stderr, "senko-obj2scn: cannot read %s\n", err);
        return 2;
    }
    int rc = obj_parse(o.in, text, len, &m, err, sizeof err, stderr);
    free(text);
    if (rc != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    o2s_materials(o.in, &m);

    /* the file's base name, for faces before any o/g */
    char fallback[O2S_NAME_MAX + 1];
    {
        const char *b = strrchr(o.in, '/') ? strrchr(o.in, '/') + 1 : o.in;
        size_t bl = strlen(b);
        if (bl > 4 && strcmp(b + bl - 4, ".obj") == 0)
            bl -= 4;
        snprintf(fallback, sizeof fallback, "%.*s", (int)(bl < O2S_NAME_MAX ? bl : O2S_NAME_MAX), b);
        if (!fallback[0])
            strcpy(fallback, "object");
    }
    struct o2s_names names = {NULL, 0, 0};
    struct msh_poly *poly = calloc((size_t)m.no, sizeof *poly);
    char (*pname)[O2S_NAME_MAX + 1] = calloc((size_t)m.no, sizeof *pname);
    int *pobj = calloc((size_t)m.no, sizeof *pobj);
    struct o2s_lamp *lamps = calloc((size_t)m.no, sizeof *lamps);
    int np = 0, nl = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    if (!poly || !pname || !pobj || !lamps) {
        fprintf(stderr, "senko-obj2scn: out of memory\n");
        return 2;
    }
    rc = 0;
    for (int i = 0; i < m.no && rc == 0; i++) {
        char name[O2S_NAME_MAX + 1];
        if (m.o[i].nf == 0)
            continue;
        if (o2s_name(&names, m.o[i].name, fallback, name) != 0) {
            fprintf(stderr, "senko-obj2scn: out of memory\n");
            rc = 2;
            break;
        }
        struct msh_poly p;
        /* lamps take the hull too: a tube modelled as a cylinder is convex,
         * but only its extent matters */
        int is_lamp = o2s_is_lamp(name);
        if (msh_build(&m, &m.o[i], o.zup, o.hull || is_lamp, o.in, name, &p, err, sizeof err, stderr) != 0) {
            fprintf(stderr, "%s\n", err);
            rc = 2;
            break;
        }
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], p.lo[k]);
            hi[k] = fmax(hi[k], p.hi[k]);
        }
        if (is_lamp) {
            struct o2s_lamp *l = &lamps[nl++];
            double ext[3], c[3];
            int ax = 0;
            for (int k = 0; k < 3; k++) {
                ext[k] = p.hi[k] - p.lo[k];
                c[k] = (p.hi[k] + p.lo[k]) / 2;
                if (ext[k] > ext[ax])
                    ax = k;
            }
            snprintf(l->name, sizeof l->name, "%s", name);
            for (int k = 0; k < 3; k++)
                l->a[k] = l->b[k] = c[k];
            l->a[ax] = p.lo[ax];
            l->b[ax] = p.hi[ax];
            l->diam = (ext[0] + ext[1] + ext[2] - ext[ax]) / 2;
            if (l->diam < 0.001)
                l->diam = 0.001;
            msh_free(&p);
            continue;
        }
        poly[np] = p;
        memcpy(pname[np], name, sizeof name);
        pobj[np] = i;
        np++;
    }
    if (rc == 0 && np == 0) {
        fprintf(stderr, "%s: no objects but lamps: nothing to light\n", o.in);
        rc = 2;
    }

    char *buf = NULL;
    size_t blen = 0;
    FILE *f = NULL;
    if (rc == 0 && !(f = open_memstream(&buf, &blen))) {
        fprintf(stderr, "senko-obj2scn: out of memory\n");
        rc = 2;
    }
    if (rc == 0) {
        char n1[32], n2[32], n3[32], n4[32], n5[32], n6[32];
        double c[3], ext[3], diag = 0;
        for (int k = 0; k < 3; k++) {
            c[k] = (lo[k] + hi[k]) / 2;
            ext[k] = hi[k] - lo[k];
            diag += ext[k] * ext[k];
        }
        diag = sqrt(diag);
        if (!(diag > 0.01))
            diag = 0.01;
        /* the camera: from the front right, above, the bounding
         * box within a 50 degree view */
        double eye[3] = {c[0] + 0.5 * diag, c[1] - 0.9 * diag, c[2] + 0.5 * diag};
        double exposure, lamp_h = 0;
        if (nl == 0) {
            lamp_h = fmin(2.0, fmax(0.3, 0.25 * diag));
            double tube = fmin(O2S_TUBE, fmax(0.1, ext[0]));
            struct o2s_lamp *l = &lamps[nl++];
            snprintf(l->name, sizeof l->name, "tube");
            while (o2s_taken(&names, l->name))
                snprintf(l->name, sizeof l->name, "tube_%d", nl + names.count);
            l->a[0] = c[0] - tube / 2;
            l->b[0] = c[0] + tube / 2;
            l->a[1] = l->b[1] = c[1];
            l->a[2] = l->b[2] = hi[2] + lamp_h;
            l->diam = 0.026;
            exposure = o2s_lux_below(O2S_INTENSITY, tube, lamp_h);
        } else {
            struct o2s_lamp *l = &lamps[0];
            double d[3], ll = 0;
            for (int k = 0; k < 3; k++) {
                d[k] = l->b[k] - l->a[k];
                ll += d[k] * d[k];
            }
            /* twice the first lamp's lux on the floor below it: the
             * walls and desks near the lamps get more */
            double h = (l->a[2] + l->b[2]) / 2 - lo[2];
            exposure = 2 * o2s_lux_below(O2S_INTENSITY, sqrt(ll), h > 0.1 ? h : 0.1);
        }
        exposure = o2s_round2(exposure);
        if (exposure > 30000)
            exposure = 30000;
        fprintf(f, "# senko-obj2scn: %s (%s up), %d object%s, %d lamp%s\n", o.in, o.zup ? "z" : "y", np,
                np == 1 ? "" : "s", nl, nl == 1 ? "" : "s");
        fprintf(f, "senko 1\n");
        fprintf(f, "camera eye %s %s %s look %s %s %s fov 50\n", o2s_num(n1, eye[0], 3),
                o2s_num(n2, eye[1], 3), o2s_num(n3, eye[2], 3), o2s_num(n4, c[0], 3), o2s_num(n5, c[1], 3),
                o2s_num(n6, c[2], 3));
        fprintf(f, "exposure %s\n", o2s_num(n1, exposure, 3));
        fprintf(f, "gamma 2.2\n");
        for (int i = 0; i < nl; i++) {
            struct o2s_lamp *l = &lamps[i];
            fprintf(f, "lamp %s from %s %s %s", l->name, o2s_num(n1, l->a[0], 3), o2s_num(n2, l->a[1], 3),
                    o2s_num(n3, l->a[2], 3));
            fprintf(f, " to %s %s %s intensity %s", o2s_num(n1, l->b[0], 3), o2s_num(n2, l->b[1], 3),
                    o2s_num(n3, l->b[2], 3), o2s_num(n4, O2S_INTENSITY, 3));
            if (strcmp(o2s_num(n5, l->diam, 3), "0.026") != 0)
                fprintf(f, " diameter %s", n5); /* 26 mm is the default */
            fprintf(f, "\n");
        }
        for (int i = 0; i < np; i++) {
            const struct obj_object *ob = &m.o[pobj[i]];
            double kd[3] = {O2S_GREY, O2S_GREY, O2S_GREY};
            int mi = ob->f[0].mtl;
            if (mi >= 0 && m.mtl[mi].has_kd)
                for (int k = 0; k < 3; k++)
                    kd[k] = fmin(1, fmax(0, m.mtl[mi].kd[k]));
            fprintf(f, "polyhedron %s color %s %s %s\n", pname[i], o2s_num(n1, kd[0], 3),
                    o2s_num(n2, kd[1], 3), o2s_num(n3, kd[2], 3));
            for (int v = 0; v < poly[i].nv; v++)
                fprintf(f, "  v %s %s %s\n", o2s_num(n1, poly[i].v[v][0], 3), o2s_num(n2, poly[i].v[v][1], 3),
                        o2s_num(n3, poly[i].v[v][2], 3));
            for (int k = 0; k < poly[i].nf; k++) {
                fprintf(f, "  f");
                for (int v = 0; v < poly[i].fn[k]; v++)
                    fprintf(f, " %d", poly[i].f[k][v] + 1);
                fprintf(f, "\n");
            }
            fprintf(f, "end\n");
        }
        if (fclose(f) != 0) {
            fprintf(stderr, "senko-obj2scn: out of memory\n");
            rc = 2;
        }
    }
    if (rc == 0) {
        if (!o.out) {
            if (fwrite(buf, 1, blen, stdout) != blen || fflush(stdout) != 0) {
                fprintf(stderr, "senko-obj2scn: cannot write to standard output: %s\n", strerror(errno));
                rc = 1;
            }
        } else {
            char tmp[4096];
            FILE *of = NULL;
            if (img_temp_name(o.out, tmp, sizeof tmp) != 0 || !(of = fopen(tmp, "w"))) {
                fprintf(stderr, "senko-obj2scn: cannot write %s: %s\n", o.out, strerror(errno));
                rc = 1;
            } else if ((fwrite(buf, 1, blen, of) != blen) | (fclose(of) != 0) ||
                       img_commit(tmp, o.out) != 0) {
                fprintf(stderr, "senko-obj2scn: cannot write %s: %s\n", o.out, strerror(errno));
                img_discard(tmp, o.out);
                rc = 1;
            }
        }
    }
    free(buf);
    for (int i = 0; i < np; i++)
        msh_free(&poly[i]);
    free(poly);
    free(pname);
    free(pobj);
    free(lamps);
    free(names.n);
    obj_free(&m);
    return rc;
}
