/*
 * render_fix.c -- see render_fix.h.  Host code.
 */
#include "render_fix.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "hw.h"
#include "hw_double.h"
#include "scene.h"
#include "view.h"

double rf_q16(int32_t v) { return v / 65536.0; }
double rf_q30(int32_t v) { return v / 1073741824.0; }

static int32_t q16(double x) { return (int32_t)llround(x * 65536.0); }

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

/* outward normal by Newell's method on mm vertices; orientation fixed so
 * that the polygon order is clockwise seen from outside (paper's rule),
 * i.e. the normal is (P1-P2) x (P3-P2). */
static void rf_plane(const struct rf_obj *o, int f, struct scn_plane *pl)
{
    int n = o->fv[f][0];
    double nx = 0, ny = 0, nz = 0, cx = 0, cy = 0, cz = 0;
    for (int k = 0; k < n; k++) {
        const int16_t *a = o->v[o->fv[f][1 + k]], *b = o->v[o->fv[f][1 + (k + 1) % n]];
        nx += (double)(a[1] - b[1]) * (a[2] + b[2]);
        ny += (double)(a[2] - b[2]) * (a[0] + b[0]);
        nz += (double)(a[0] - b[0]) * (a[1] + b[1]);
        cx += a[0];
        cy += a[1];
        cz += a[2];
    }
    /* Newell gives the counter-clockwise normal; clockwise faces: negate */
    double len = sqrt(nx * nx + ny * ny + nz * nz);
    nx = -nx / len;
    ny = -ny / len;
    nz = -nz / len;
    pl->n.x = (int32_t)llround(nx * 1073741824.0);
    pl->n.y = (int32_t)llround(ny * 1073741824.0);
    pl->n.z = (int32_t)llround(nz * 1073741824.0);
    double d = (nx * cx + ny * cy + nz * cz) / n / 1000.0;
    pl->d = q16(d);
}

/* scene.h's len and lenr from the ends as held (the reader's rule, in
 * long double: the same values but at exact halves) */
static void rf_lamp_length(struct scn_lamp *la)
{
    long double dx = (long double)la->f2.x - la->f1.x, dy = (long double)la->f2.y - la->f1.y,
                dz = (long double)la->f2.z - la->f1.z;
    long double lu = floorl(sqrtl(dx * dx + dy * dy + dz * dz));
    la->len = (int32_t)llroundl(lu / 1000);
    la->lenr = (int32_t)llroundl((lu - 1000.0L * la->len) * 2147483648.0L / 1e3L);
}

static core_ix take(struct fw *fw, uint32_t words)
{
    return core_alloc(&fw->core, CORE_SCENE, words, "test scene");
}

/* the plane table, for stub_scene.c's scn_plane */
core_ix rf_plane_table;

void rf_build(struct fw *fw, const struct rf_scene *s)
{
    memset(fw, 0, sizeof *fw);
    core_init(&fw->core, hw_core(), hw_core_words(), hw_data_base());
    core_ix hix = take(fw, sizeof(struct scn_scene) / 2);
    fw->scene = hix;
    unsigned nfaces = 0;
    for (int o = 0; o < s->nobj; o++)
        nfaces += (unsigned)s->obj[o].nf;
    core_ix lt = take(fw, (uint32_t)(sizeof(struct scn_lamp) / 2 * (s->nlamps ? s->nlamps : 1)));
    struct scn_scene *sc = core_ptr(&fw->core, hix);
    sc->eye.x = q16(s->eye[0]);
    sc->eye.y = q16(s->eye[1]);
    sc->eye.z = q16(s->eye[2]);
    sc->look.x = q16(s->look[0]);
    sc->look.y = q16(s->look[1]);
    sc->look.z = q16(s->look[2]);
    sc->fov = q16(s->fov);
    sc->exposure = q16(s->exposure);
    sc->gamma = q16(s->gamma);
    sc->ambient = q16(s->ambient);
    sc->flags = 1;
    for (int c = 0; c < 3; c++)
        sc->background[c] = (uint16_t)s->bg[c];
    sc->nlamps = (uint16_t)s->nlamps;
    sc->nobjects = (uint16_t)s->nobj;
    sc->nfaces = (uint16_t)nfaces;
    sc->lamps = s->nlamps ? lt : CORE_NIL;
    for (int l = 0; l < s->nlamps; l++) {
        struct scn_lamp *la = (struct scn_lamp *)core_ptr(&fw->core, lt) + l;
        const struct rf_lamp *r = &s->lamp[l];
        la->q1.x = q16(r->q1[0]);
        la->q1.y = q16(r->q1[1]);
        la->q1.z = q16(r->q1[2]);
        la->q2.x = q16(r->q2[0]);
        la->q2.y = q16(r->q2[1]);
        la->q2.z = q16(r->q2[2]);
        /* the ends at 2^-16 mm, as the reader holds them (scene.h) */
        la->f1.x = (int32_t)llround(r->q1[0] * 65536000.0);
        la->f1.y = (int32_t)llround(r->q1[1] * 65536000.0);
        la->f1.z = (int32_t)llround(r->q1[2] * 65536000.0);
        la->f2.x = (int32_t)llround(r->q2[0] * 65536000.0);
        la->f2.y = (int32_t)llround(r->q2[1] * 65536000.0);
        la->f2.z = (int32_t)llround(r->q2[2] * 65536000.0);
        rf_lamp_length(la);
        la->intensity = q16(r->intensity);
        int white = r->rgb[0] + r->rgb[1] + r->rgb[2] == 0;
        for (int c = 0; c < 3; c++)
            la->rgb[c] = (uint16_t)lround((white ? 1 : r->rgb[c]) * 4096);
    }
    core_ix *vnum = calloc(nfaces + 1, sizeof *vnum);
    core_ix *objix = calloc((size_t)s->nobj + 1, sizeof *objix);
    unsigned fnum = 0;
    for (int o = 0; o < s->nobj; o++) {
        const struct rf_obj *ob = &s->obj[o];
        core_ix oix = take(fw, sizeof(struct scn_object) / 2);
        objix[o] = oix;
        core_ix vix = take(fw, (uint32_t)(3 * ob->nv));
        struct scn_object *so = core_ptr(&fw->core, oix);
        so->verts = vix;
        so->nverts = (uint16_t)ob->nv;
        so->first_face = (uint16_t)fnum;
        so->nfaces = (uint16_t)ob->nf;
        for (int c = 0; c < 3; c++)
            so->rgb[c] = (uint16_t)lround(ob->rgb[c] * 4096);
        struct scn_vtx *vt = core_ptr(&fw->core, vix);
        so->bmin.x = so->bmin.y = so->bmin.z = INT16_MAX;
        so->bmax.x = so->bmax.y = so->bmax.z = INT16_MIN;
        for (int k = 0; k < ob->nv; k++) {
            vt[k].x = ob->v[k][0];
            vt[k].y = ob->v[k][1];
            vt[k].z = ob->v[k][2];
            if (vt[k].x < so->bmin.x) so->bmin.x = vt[k].x;
            if (vt[k].y < so->bmin.y) so->bmin.y = vt[k].y;
            if (vt[k].z < so->bmin.z) so->bmin.z = vt[k].z;
            if (vt[k].x > so->bmax.x) so->bmax.x = vt[k].x;
            if (vt[k].y > so->bmax.y) so->bmax.y = vt[k].y;
            if (vt[k].z > so->bmax.z) so->bmax.z = vt[k].z;
        }
        for (int f = 0; f < ob->nf; f++) {
            int n = ob->fv[f][0];
            core_ix ix = take(fw, (uint32_t)n);
            for (int k = 0; k < n; k++)
                ((uint16_t *)core_ptr(&fw->core, ix))[k] = (uint16_t)ob->fv[f][1 + k];
            vnum[fnum++] = ix;
        }
    }
    core_ix ot = take(fw, (uint32_t)(s->nobj ? s->nobj : 1));
    for (int o = 0; o < s->nobj; o++)
        ((core_ix *)core_ptr(&fw->core, ot))[o] = objix[o];
    core_ix ft = take(fw, 3 * (nfaces ? nfaces : 1));
    core_ix pt = take(fw, (uint32_t)(sizeof(struct scn_plane) / 2 * (nfaces ? nfaces : 1)));
    rf_plane_table = pt;
    sc = core_ptr(&fw->core, hix);
    sc->objects = s->nobj ? ot : CORE_NIL;
    sc->faces = nfaces ? ft : CORE_NIL;
    fnum = 0;
    for (int o = 0; o < s->nobj; o++) {
        const struct rf_obj *ob = &s->obj[o];
        for (int f = 0; f < ob->nf; f++) {
            struct scn_face *sf = (struct scn_face *)core_ptr(&fw->core, ft) + fnum;
            sf->object = (uint16_t)o;
            sf->nverts = (uint16_t)ob->fv[f][0];
            sf->vback = (uint16_t)(ft + 3 * fnum - vnum[fnum]);
            rf_plane(ob, f, (struct scn_plane *)core_ptr(&fw->core, pt) + fnum);
            fnum++;
        }
    }
    free(vnum);
    free(objix);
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
