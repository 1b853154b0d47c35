/*
 * shd_scene.h -- for the shadow tests (test_penumbra, test_volume): small
 * scenes described in C (faces clockwise seen from outside, vertices in
 * whole millimetres) -- builders for boxes, tetrahedra, prisms and barrels,
 * lamps -- that the firmware sees through the real reader: t_fw() writes
 * the description as scene text and reads it (scn_read, firmware/scene.c,
 * the one set of scene accessors) whenever it changed, and then copies the
 * planes and lamps as the reader holds them back into T_plane and T_lamp;
 * and the exact double-precision hidden interval (triangle P-Q1-Q2 clipped
 * by the face planes, as senko-ref computes it).  Include once, after
 * cmocka.h; link fw/scene fw/lex and tests/hw_double.
 */
#ifndef SENKO_SHD_SCENE_H
#define SENKO_SHD_SCENE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "fw.h"
#include "hw.h"
#include "hw_double.h"
#include "penumbra.h"
#include "scene.h"

#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-variable"

/* --- a small scene on host arrays ----------------------------------------- */

#define T_MAXO 300
#define T_MAXV 320
#define T_MAXF 2400
static struct scn_scene T_sc;
static struct scn_object T_obj[T_MAXO];
static struct scn_vtx T_vtx[T_MAXO][T_MAXV];
static uint16_t T_facebuf[T_MAXF * 16];
static unsigned T_facetop;
static struct scn_face *T_face[T_MAXF];
static struct scn_plane T_plane[T_MAXF];
static struct fw T_fw;
static struct scn_lamp T_lamp[8];

static int T_dirty = 1;                 /* the description changed since t_fw() read it */
static unsigned T_loaded_nlamps;
static struct scn_lamp T_loaded_lamp[8]; /* the lamps as the reader holds them */

static void t_lamp(double ax, double ay, double az, double bx, double by, double bz)
{
    struct scn_lamp *la = &T_lamp[T_sc.nlamps++];
    memset(la, 0, sizeof *la);
    T_dirty = 1;
    la->q1.x = (int32_t)llround(ax * 65536);
    la->q1.y = (int32_t)llround(ay * 65536);
    la->q1.z = (int32_t)llround(az * 65536);
    la->q2.x = (int32_t)llround(bx * 65536);
    la->q2.y = (int32_t)llround(by * 65536);
    la->q2.z = (int32_t)llround(bz * 65536);
    /* the ends at 2^-16 mm, as the reader holds them (scene.h) */
    la->f1.x = (int32_t)llround(ax * 65536000);
    la->f1.y = (int32_t)llround(ay * 65536000);
    la->f1.z = (int32_t)llround(az * 65536000);
    la->f2.x = (int32_t)llround(bx * 65536000);
    la->f2.y = (int32_t)llround(by * 65536000);
    la->f2.z = (int32_t)llround(bz * 65536000);
    /* scene.h's len, lenr (the reader's rule) */
    long double dx = (long double)la->f2.x - la->f1.x, dy = (long double)la->f2.y - la->f1.y,
                dz = (long double)la->f2.z - la->f1.z;
    long double lu = floorl(sqrtl(dx * dx + dy * dy + dz * dz)) * 256; /* 2^-24 m / 1000 */
    la->len = (int32_t)llroundl(lu / 1000);
    la->lenr = (int32_t)llroundl((lu - 1000.0L * la->len) * 8388608.0L / 1e3L);
    la->intensity = 100 << 16;
    la->rgb[0] = la->rgb[1] = la->rgb[2] = SCN_RGB_ONE;
}

/* mm to Q16.16 m, rounded as the reader's scn_vertex_m */
static int32_t t_mm_to_q16(int v)
{
    int64_t n = (int64_t)v * 65536;
    return (int32_t)(n >= 0 ? (n + 500) / 1000 : -((-n + 500) / 1000));
}

static void t_reset(void)
{
    memset(&T_sc, 0, sizeof T_sc);
    T_facetop = 0;
    T_dirty = 1;
}

/* Add a convex polyhedron: nv vertices (mm), nf faces given as vertex
 * cycles in either orientation (fixed here to clockwise from outside). */
static unsigned t_poly(int nv, const int (*v)[3], int nf, const int *fn, const int *fv)
{
    unsigned o = T_sc.nobjects++;
    struct scn_object *ob = &T_obj[o];
    T_dirty = 1;
    memset(ob, 0, sizeof *ob);
    ob->nverts = (uint16_t)nv;
    ob->first_face = T_sc.nfaces;
    ob->nfaces = (uint16_t)nf;
    double c[3] = {0, 0, 0};
    ob->bmin.x = ob->bmin.y = ob->bmin.z = INT16_MAX;
    ob->bmax.x = ob->bmax.y = ob->bmax.z = INT16_MIN;
    for (int i = 0; i < nv; i++) {
        T_vtx[o][i].x = (int16_t)v[i][0];
        T_vtx[o][i].y = (int16_t)v[i][1];
        T_vtx[o][i].z = (int16_t)v[i][2];
        int16_t *mn = &ob->bmin.x, *mx = &ob->bmax.x;
        for (int k = 0; k < 3; k++) {
            c[k] += v[i][k] / (double)nv;
            if (v[i][k] < mn[k]) mn[k] = (int16_t)v[i][k];
            if (v[i][k] > mx[k]) mx[k] = (int16_t)v[i][k];
        }
    }
    int at = 0;
    for (int f = 0; f < nf; f++) {
        /* vertex numbers first, the record after them (scene.h: vback) */
        unsigned vw = ((unsigned)fn[f] + 1) & ~1u;
        struct scn_face *fc = (struct scn_face *)&T_facebuf[T_facetop + vw];
        unsigned fnum = T_sc.nfaces;
        T_face[T_sc.nfaces++] = fc;
        fc->object = (uint16_t)o;
        fc->nverts = (uint16_t)fn[f];
        fc->vback = (uint16_t)vw;
        uint16_t *iv = scn_face_verts(fc);
        for (int k = 0; k < fn[f]; k++)
            iv[k] = (uint16_t)fv[at + k];
        at += fn[f];
        /* normal (P1 - P2) x (P3 - P2) (app. 1), exact in mm */
        const int *p1 = v[iv[0]], *p2 = v[iv[1]], *p3 = v[iv[2]];
        int64_t a[3] = {p1[0] - p2[0], p1[1] - p2[1], p1[2] - p2[2]};
        int64_t b[3] = {p3[0] - p2[0], p3[1] - p2[1], p3[2] - p2[2]};
        int64_t n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0]};
        double fcx[3] = {0, 0, 0};
        for (int k = 0; k < fn[f]; k++)
            for (int q = 0; q < 3; q++)
                fcx[q] += v[iv[k]][q] / (double)fn[f];
        if (n[0] * (fcx[0] - c[0]) + n[1] * (fcx[1] - c[1]) + n[2] * (fcx[2] - c[2]) < 0) {
            for (int k = 0; k < fn[f] / 2; k++) {
                uint16_t t = iv[k];
                iv[k] = iv[fn[f] - 1 - k];
                iv[fn[f] - 1 - k] = t;
            }
            for (int q = 0; q < 3; q++)
                n[q] = -n[q];
        }
        struct scn_plane *pl = &T_plane[fnum];
        fx_normalize64(n[0], n[1], n[2], &pl->n);
        double d = (pl->n.x * (double)v[iv[0]][0] + pl->n.y * (double)v[iv[0]][1] +
                    pl->n.z * (double)v[iv[0]][2]) /
                   (1 << 30) * 65536.0 / 1000.0;
        pl->d = (int32_t)llround(d);
        T_facetop += vw + 4;
    }
    return o;
}

static unsigned t_box(int x0, int y0, int z0, int x1, int y1, int z1)
{
    int v[8][3];
    for (int i = 0; i < 8; i++) {
        v[i][0] = i & 1 ? x1 : x0;
        v[i][1] = i & 2 ? y1 : y0;
        v[i][2] = i & 4 ? z1 : z0;
    }
    static const int fn[6] = {4, 4, 4, 4, 4, 4};
    static const int fv[24] = {0, 2, 6, 4, 1, 3, 7, 5, 0, 1, 5, 4,
                               2, 3, 7, 6, 0, 1, 3, 2, 4, 5, 7, 6};
    return t_poly(8, (const int(*)[3])v, 6, fn, fv);
}

static unsigned t_tet(const int v[4][3])
{
    static const int fn[4] = {3, 3, 3, 3};
    static const int fv[12] = {0, 1, 2, 0, 1, 3, 0, 2, 3, 1, 2, 3};
    return t_poly(4, v, 4, fn, fv);
}

/* hexagonal prism, vertical, centre (cx, cy), radius r, z0..z1 (mm) */
static unsigned t_prism(int cx, int cy, int r, int z0, int z1)
{
    int v[12][3];
    static const double cs[6][2] = {{1, 0}, {0.5, 0.8660254}, {-0.5, 0.8660254},
                                    {-1, 0}, {-0.5, -0.8660254}, {0.5, -0.8660254}};
    for (int i = 0; i < 6; i++) {
        v[i][0] = v[i + 6][0] = cx + (int)lround(r * cs[i][0]);
        v[i][1] = v[i + 6][1] = cy + (int)lround(r * cs[i][1]);
        v[i][2] = z0;
        v[i + 6][2] = z1;
    }
    int fn[8] = {6, 6, 4, 4, 4, 4, 4, 4};
    int fv[36] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    for (int i = 0; i < 6; i++) {
        int j = (i + 1) % 6;
        fv[12 + 4 * i] = i;
        fv[13 + 4 * i] = j;
        fv[14 + 4 * i] = j + 6;
        fv[15 + 4 * i] = i + 6;
    }
    return t_poly(12, (const int(*)[3])v, 8, fn, fv);
}

/* A convex "barrel": nr (3..5) rings of n vertices around a vertical axis
 * at (cx, cy), heights z0 + k dz, each ring the base n-gon (radius r, its
 * coordinates multiples of 8 mm) scaled by a k/8 from a concave profile:
 * every ring pair is a frustum of one pyramid, so the side faces are
 * exactly planar in whole millimetres. */
static unsigned t_barrel(int cx, int cy, int r, int z0, int dz, int nr, int n)
{
    static int v[T_MAXV][3];
    static int fn[2 + T_MAXV], fv[8 * T_MAXV];
    static const int prof[6][5] = {{0}, {0}, {0}, {4, 8, 4}, {4, 7, 7, 4}, {4, 7, 8, 7, 4}};
    int nv = 0, nf = 0, at = 0;
    for (int k = 0; k < nr; k++) {
        for (int i = 0; i < n; i++) {
            double a = 2 * 3.14159265358979 * i / n;
            int bx = 8 * (int)lround(r * cos(a) / 8), by = 8 * (int)lround(r * sin(a) / 8);
            v[nv][0] = cx + bx * prof[nr][k] / 8;
            v[nv][1] = cy + by * prof[nr][k] / 8;
            v[nv][2] = z0 + k * dz;
            nv++;
        }
    }
    fn[nf++] = n;
    for (int i = 0; i < n; i++)
        fv[at++] = i;
    fn[nf++] = n;
    for (int i = 0; i < n; i++)
        fv[at++] = (nr - 1) * n + i;
    for (int k = 0; k + 1 < nr; k++)
        for (int i = 0; i < n; i++) {
            int j = (i + 1) % n;
            fn[nf++] = 4;
            fv[at++] = k * n + i;
            fv[at++] = k * n + j;
            fv[at++] = (k + 1) * n + j;
            fv[at++] = (k + 1) * n + i;
        }
    return t_poly(nv, (const int(*)[3])v, nf, fn, fv);
}

/* --- the description as the firmware sees it -------------------------------- */

static void t_put_mm(char **at, int mm)
{
    *at += sprintf(*at, " %s%d.%03d", mm < 0 ? "-" : "", abs(mm) / 1000, abs(mm) % 1000);
}

/* A lamp end at 2^-16 mm, in metres (exact to far below the unit). */
static void t_put_fine(char **at, int32_t f)
{
    *at += sprintf(*at, " %.12f", f / 65536000.0);
}

static char *t_text(void)
{
    size_t cap = 4096 + (size_t)T_sc.nlamps * 256 + (size_t)T_sc.nobjects * 128 +
                 (size_t)T_facetop * 8;
    for (unsigned o = 0; o < T_sc.nobjects; o++)
        cap += (size_t)T_obj[o].nverts * 40;
    char *t = malloc(cap), *at = t;
    if (!t)
        abort();
    at += sprintf(at, "senko 1\n");
    for (unsigned l = 0; l < T_sc.nlamps; l++) {
        const struct scn_lamp *la = &T_lamp[l];
        at += sprintf(at, "lamp l%u from", l);
        t_put_fine(&at, la->f1.x), t_put_fine(&at, la->f1.y), t_put_fine(&at, la->f1.z);
        at += sprintf(at, " to");
        t_put_fine(&at, la->f2.x), t_put_fine(&at, la->f2.y), t_put_fine(&at, la->f2.z);
        at += sprintf(at, " intensity 100\n");
    }
    for (unsigned o = 0; o < T_sc.nobjects; o++) {
        const struct scn_object *ob = &T_obj[o];
        if (ob->flags & SCN_OBJ_BOX) {
            /* the reader's box: the same vertices and faces as t_sbox's */
            at += sprintf(at, "box o%u min", o);
            t_put_mm(&at, ob->bmin.x), t_put_mm(&at, ob->bmin.y), t_put_mm(&at, ob->bmin.z);
            at += sprintf(at, " max");
            t_put_mm(&at, ob->bmax.x), t_put_mm(&at, ob->bmax.y), t_put_mm(&at, ob->bmax.z);
            at += sprintf(at, " color 1 1 1\n");
            continue;
        }
        at += sprintf(at, "polyhedron o%u color 1 1 1\n", o);
        for (unsigned k = 0; k < ob->nverts; k++) {
            at += sprintf(at, "  v");
            t_put_mm(&at, T_vtx[o][k].x), t_put_mm(&at, T_vtx[o][k].y), t_put_mm(&at, T_vtx[o][k].z);
            at += sprintf(at, "\n");
        }
        for (unsigned f = 0; f < ob->nfaces; f++) {
            const struct scn_face *fc = T_face[ob->first_face + f];
            const uint16_t *iv = scn_face_verts((struct scn_face *)fc);
            at += sprintf(at, "  f");
            for (unsigned k = 0; k < fc->nverts; k++)
                at += sprintf(at, " %u", iv[k] + 1u);
            at += sprintf(at, "\n");
        }
    }
    at += sprintf(at, "end\n");
    return t;
}

static void t_read(void *arg)
{
    (void)arg;
    memset(&T_fw, 0, sizeof T_fw);
    core_init(&T_fw.core, hw_core(), hw_core_words(), hw_data_base());
    T_fw.scene = scn_read(&T_fw);
}

/* Read the description into a fresh machine (core reset) now. */
static struct fw *t_load(void)
{
    char *text = t_text();
    hwd_reset(49152, 2048);
    hwd_set_tape_text(0, "shd_scene.scn", text);
    free(text);
    int rc = hwd_run(t_read, NULL);
    if (rc != -1)
        fail_msg("the reader refused the test scene (halt %d): %s", rc, hwd_console());
    for (unsigned f = 0; f < T_sc.nfaces; f++)
        scn_plane(&T_fw, f, &T_plane[f]);
    for (unsigned l = 0; l < T_sc.nlamps; l++)
        T_lamp[l] = *scn_lamp(&T_fw, l);
    memcpy(T_loaded_lamp, T_lamp, sizeof T_lamp);
    T_loaded_nlamps = T_sc.nlamps;
    T_dirty = 0;
    return &T_fw;
}

/* The firmware's view of the description: read again when it changed (a
 * builder ran, or a test wrote T_lamp / T_sc.nlamps). */
static struct fw *t_fw(void)
{
    if (T_dirty || T_sc.nlamps != T_loaded_nlamps ||
        memcmp(T_lamp, T_loaded_lamp, T_sc.nlamps * sizeof T_lamp[0]) != 0)
        return t_load();
    return &T_fw;
}

/* --- the exact computation, in double --------------------------------------- */

struct d_iv {
    double a, b;
};

/* Hidden interval of the lamp [0, L] by object o seen from p: clip the
 * triangle P, Q1, Q2 (coordinates (a, b): X = P + a (Q1 - P) + b (Q2 - P))
 * by the face half-spaces F <= -eps. */
static int d_hidden(unsigned o, const double p[3], const double q1[3], const double q2[3],
                    double L, struct d_iv *out)
{
    struct scn_object *ob = &T_obj[o];
    double poly[64][2], tmp[64][2];
    int n = 3;
    poly[0][0] = 0; poly[0][1] = 0;
    poly[1][0] = 1; poly[1][1] = 0;
    poly[2][0] = 0; poly[2][1] = 1;
    for (unsigned f = 0; f < ob->nfaces; f++) {
        struct scn_face *fc = T_face[ob->first_face + f];
        uint16_t *iv = scn_face_verts(fc);
        struct scn_vtx *P1 = &T_vtx[o][iv[0]], *P2 = &T_vtx[o][iv[1]], *P3 = &T_vtx[o][iv[2]];
        double a[3] = {(P1->x - P2->x) / 1e3, (P1->y - P2->y) / 1e3, (P1->z - P2->z) / 1e3};
        double b[3] = {(P3->x - P2->x) / 1e3, (P3->y - P2->y) / 1e3, (P3->z - P2->z) / 1e3};
        double nn[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0]};
        double ln = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        for (int k = 0; k < 3; k++)
            nn[k] /= ln;
        /* the plane through the face's centroid (as senko-ref and the
         * firmware have it: rounding to mm leaves faces a little off plane) */
        double p1[3] = {0, 0, 0};
        for (unsigned q = 0; q < fc->nverts; q++) {
            p1[0] += T_vtx[o][iv[q]].x / 1e3 / fc->nverts;
            p1[1] += T_vtx[o][iv[q]].y / 1e3 / fc->nverts;
            p1[2] += T_vtx[o][iv[q]].z / 1e3 / fc->nverts;
        }
#define DF(X) (nn[0] * ((X)[0] - p1[0]) + nn[1] * ((X)[1] - p1[1]) + nn[2] * ((X)[2] - p1[2]) + 1e-9)
        double fp = DF(p), f1 = DF(q1) - fp, f2 = DF(q2) - fp;
        int m = 0;
        for (int i = 0; i < n; i++) {
            double *u = poly[i], *w = poly[(i + 1) % n];
            double gu = fp + u[0] * f1 + u[1] * f2, gw = fp + w[0] * f1 + w[1] * f2;
            if (gu <= 0) {
                tmp[m][0] = u[0];
                tmp[m][1] = u[1];
                m++;
            }
            if ((gu <= 0) != (gw <= 0)) {
                double t = gu / (gu - gw);
                tmp[m][0] = u[0] + t * (w[0] - u[0]);
                tmp[m][1] = u[1] + t * (w[1] - u[1]);
                m++;
            }
        }
        n = m;
        if (n == 0)
            return 0;
        memcpy(poly, tmp, sizeof(double) * 2 * (size_t)n);
    }
    double smin = 2, smax = -1;
    for (int i = 0; i < n; i++) {
        double w = poly[i][0] + poly[i][1];
        if (w < 1e-12)
            continue;
        double s = poly[i][1] / w;
        if (s < smin) smin = s;
        if (s > smax) smax = s;
    }
    if (smax <= smin)
        return 0;
    out->a = smin * L;
    out->b = smax * L;
    return 1;
}

static double t_q(int32_t v)
{
    return v / 65536.0;
}

/* a Q16.16-metre point as penumbra.h takes P: Q16.16 mm (exact) */
#define T_FINE(p) (&(const struct fx_vec){(p).x * 1000, (p).y * 1000, (p).z * 1000})

/* a lamp parameter (fixed.h: metres Q8.24) in metres */
static double t_s(int32_t v)
{
    return v / (double)(1 << FX_LAMP_FRAC);
}

/* Length of the lamp range [lo, hi] (metres) that is visible in exactly one
 * of: the firmware's parts, the exact computation. */
static double t_disagreement(const struct pen_lamp *pl, const struct fx_vec *p, int32_t lo,
                             int32_t hi, const struct shd_part *parts, int np, unsigned skip)
{
    double P[3] = {t_q(p->x), t_q(p->y), t_q(p->z)};
    double Q1[3] = {t_q(pl->q1.x), t_q(pl->q1.y), t_q(pl->q1.z)};
    double Q2[3] = {t_q(pl->q2.x), t_q(pl->q2.y), t_q(pl->q2.z)};
    double L = sqrt((Q2[0] - Q1[0]) * (Q2[0] - Q1[0]) + (Q2[1] - Q1[1]) * (Q2[1] - Q1[1]) +
                    (Q2[2] - Q1[2]) * (Q2[2] - Q1[2]));
    struct d_iv hid[T_MAXO];
    int nh = 0;
    for (unsigned o = 0; o < T_sc.nobjects; o++)
        if (o != skip && d_hidden(o, P, Q1, Q2, L, &hid[nh]))
            nh++;
    /* sample the range finely: exact enough for a measure (step 10 um) */
    double a = t_s(lo), b = t_s(hi), bad = 0, step = 1e-5;
    for (double s = a + step / 2; s < b; s += step) {
        int vis_exact = 1, vis_fw = 0;
        for (int k = 0; k < nh; k++)
            if (s > hid[k].a && s < hid[k].b)
                vis_exact = 0;
        for (int k = 0; k < np; k++)
            if (s > t_s(parts[k].s0) && s < t_s(parts[k].s1))
                vis_fw = 1;
        if (vis_exact != vis_fw)
            bad += step;
    }
    return bad;
}

void t_debug_case(double px, double py, double pz, double ax, double ay, double az, double bx, double by, double bz);

#endif
