/*
 * render_fix.c -- see render_fix.h.  Host code.
 */
#include "render_fix.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "hw.h"
#include "hw_double.h"
#include "scene.h"
#include "view.h"

double rf_q16(int32_t v) { return v / 65536.0; }
double rf_lamp_m(int32_t v) { return v / (double)(1 << FX_LAMP_FRAC); }
double rf_q30(int32_t v) { return v / 1073741824.0; }

void rf_defaults(struct rf_scene *s)
{
    memset(s, 0, sizeof *s);
    s->fov = 40;
    s->exposure = 1000;
    s->gamma = 1;
}

void rf_box(struct rf_obj *o, double x0, double y0, double z0, double x1, double y1, double z1)
{
    memset(o, 0, sizeof *o);
    o->nv = 8;
    for (int k = 0; k < 8; k++) {
        o->v[k][0] = (int16_t)lround((k & 1 ? x1 : x0) * 1000);
        o->v[k][1] = (int16_t)lround((k & 2 ? y1 : y0) * 1000);
        o->v[k][2] = (int16_t)lround((k & 4 ? z1 : z0) * 1000);
    }
    /* clockwise seen from outside (normal (P1-P2) x (P3-P2) outward) */
    static const int f[6][4] = {
        {4, 6, 7, 5}, /* top z1 */
        {0, 1, 3, 2}, /* bottom */
        {0, 4, 5, 1}, /* y0 */
        {2, 3, 7, 6}, /* y1 */
        {0, 2, 6, 4}, /* x0 */
        {1, 5, 7, 3}, /* x1 */
    };
    o->nf = 6;
    for (int i = 0; i < 6; i++) {
        o->fv[i][0] = 4;
        for (int k = 0; k < 4; k++)
            o->fv[i][1 + k] = f[i][k];
    }
    o->rgb[0] = o->rgb[1] = o->rgb[2] = 1;
}

/* A metre value of a millimetre count, as the scene text writes it. */
static void rf_put_mm(char **at, int mm)
{
    *at += sprintf(*at, " %s%d.%03d", mm < 0 ? "-" : "", abs(mm) / 1000, abs(mm) % 1000);
}

/* The scene as text (the format of docs/scene.md), for the real reader. */
static char *rf_text(const struct rf_scene *s)
{
    size_t cap = 4096 + (size_t)s->nobj * (128 + RF_MAX_V * 40 + RF_MAX_F * (8 + RF_MAX_V * 4));
    char *t = malloc(cap), *at = t;
    if (!t)
        abort();
    at += sprintf(at, "senko 1\ncamera eye %.9f %.9f %.9f look %.9f %.9f %.9f fov %.9f\n",
                  s->eye[0], s->eye[1], s->eye[2], s->look[0], s->look[1], s->look[2], s->fov);
    at += sprintf(at, "exposure %.9f\ngamma %.9f\nambient %.9f\nbackground %d %d %d\n",
                  s->exposure, s->gamma, s->ambient, s->bg[0], s->bg[1], s->bg[2]);
    for (int l = 0; l < s->nlamps; l++) {
        const struct rf_lamp *r = &s->lamp[l];
        /* coordinates to 2^-16 mm: 12 decimals of a metre are more than enough */
        at += sprintf(at, "lamp l%d from %.12f %.12f %.12f to %.12f %.12f %.12f intensity %.9f", l,
                      r->q1[0], r->q1[1], r->q1[2], r->q2[0], r->q2[1], r->q2[2], r->intensity);
        if (r->rgb[0] + r->rgb[1] + r->rgb[2] != 0)
            at += sprintf(at, " color %.9f %.9f %.9f", r->rgb[0], r->rgb[1], r->rgb[2]);
        at += sprintf(at, " diameter 0\n"); /* the tube not drawn: the tests look at faces */
    }
    for (int o = 0; o < s->nobj; o++) {
        const struct rf_obj *ob = &s->obj[o];
        at += sprintf(at, "polyhedron o%d color %.9f %.9f %.9f\n", o, ob->rgb[0], ob->rgb[1],
                      ob->rgb[2]);
        for (int k = 0; k < ob->nv; k++) {
            at += sprintf(at, "  v");
            for (int c = 0; c < 3; c++)
                rf_put_mm(&at, ob->v[k][c]);
            at += sprintf(at, "\n");
        }
        for (int f = 0; f < ob->nf; f++) {
            at += sprintf(at, "  f");
            for (int k = 0; k < ob->fv[f][0]; k++)
                at += sprintf(at, " %d", ob->fv[f][1 + k] + 1);
            at += sprintf(at, "\n");
        }
    }
    at += sprintf(at, "end\n");
    return t;
}

void rf_build(struct fw *fw, const struct rf_scene *s)
{
    char *text = rf_text(s);
    hwd_set_tape_text(0, "render_fix.scn", text);
    free(text);
    memset(fw, 0, sizeof *fw);
    core_init(&fw->core, hw_core(), hw_core_words(), hw_data_base());
    fw->scene = scn_read(fw);
    vw_setup(fw);
}

static void norm(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

void rf_camera(struct fw *fw, struct rf_cam *c)
{
    struct scn_scene *sc = scn_get(fw);
    double look[3] = {rf_q16(sc->look.x), rf_q16(sc->look.y), rf_q16(sc->look.z)};
    c->eye[0] = rf_q16(sc->eye.x);
    c->eye[1] = rf_q16(sc->eye.y);
    c->eye[2] = rf_q16(sc->eye.z);
    for (int k = 0; k < 3; k++)
        c->f[k] = look[k] - c->eye[k];
    norm(c->f);
    int vertical = sc->look.x == sc->eye.x && sc->look.y == sc->eye.y;
    double up[3] = {0, vertical ? 1 : 0, vertical ? 0 : 1};
    cross(c->f, up, c->r);
    norm(c->r);
    cross(c->r, c->f, c->u);
    c->s = tan(rf_q16(sc->fov) / 2 * M_PI / 180);
}

void rf_ray(const struct rf_cam *c, double i, double j, double d[3])
{
    double sx = (2 * i + 1) / 512 - 1, sy = 1 - (2 * j + 1) / 512;
    for (int k = 0; k < 3; k++)
        d[k] = c->f[k] + c->s * (sx * c->r[k] + sy * c->u[k]);
}
