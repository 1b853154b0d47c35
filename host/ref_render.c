/*
 * ref_render.c -- the reference picture: one ray per pixel centre (SPEC's
 * ray formula), the nearest entry wins, SPEC's colour formula on the
 * direct illuminance of every lamp at the hit point; the pixel statistics;
 * the edge mask.
 *
 * Edge mask (delta = edge_px, default REF_EDGE_PX = 0.02 px): pixel (i,j), centre c =
 * (i+0.5, j+0.5) in picture pixel units, is 255 iff
 *   (a) one of the four rays through c +- (delta,0), c +- (0,delta) sees a
 *       different face (or background) than the ray through c, or
 *   (b) the picture-plane projection of an edge of a face turned toward the
 *       eye passes within delta of c and, at its nearest point to c, that
 *       edge is not behind the plane of the face visible at c (over
 *       background, any such edge counts), or
 *   (c) the ray through c enters another object at the same distance
 *       (within 1e-9 relative): coplanar faces of two solids overlap there
 *       and which one is "nearest" is a tie, or
 *   (d) a shadow discontinuity passes within delta of c (with shadows
 *       on): the hidden part of a lamp moves continuously with the
 *       receiving point except across a "critical plane" -- the plane
 *       through the lamp's line and an edge of another object coplanar
 *       with that line (an edge parallel to the lamp, or pointing at its
 *       line), when the plane supports the object (the object on one side)
 *       and, for a point on the plane, the object touches a part of the
 *       lamp's lit range of positive length.  Crossing it, that part goes
 *       from visible to hidden at once (a zero-width penumbra).  Tested as:
 *       the signed distance to the plane changes sign between the points
 *       where the rays through c and c +- (delta,0), c +- (0,delta) meet
 *       the visible face's plane.
 *
 * Pixel states (as the firmware counts them): penumbra if some lamp is
 * partly hidden; umbra if every lamp that could light the point (lit range
 * not empty) is wholly hidden, and there is at least one; else lit
 * (including faces no lamp can light).  Background pixels are not counted.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ref.h"

void ref_camera_init(const struct ref_scene *s, struct ref_camera *c)
{
    c->eye = s->eye;
    c->f = ref_norm(ref_sub(s->look, s->eye));
    ref_vec side = ref_cross(c->f, ref_v(0, 0, 1));
    if (ref_len(side) < 1e-12)
        side = ref_cross(c->f, ref_v(0, 1, 0));
    c->r = ref_norm(side);
    c->u = ref_cross(c->r, c->f);
    c->s = tan(s->fov * M_PI / 360.0);
}

ref_vec ref_camera_dir(const struct ref_camera *c, double px, double py)
{
    double sx = px / (REF_W / 2.0) - 1, sy = 1 - py / (REF_H / 2.0);
    return ref_add(c->f, ref_scale(ref_add(ref_scale(c->r, sx), ref_scale(c->u, sy)), c->s));
}

static unsigned char level(double rho, double e, double exposure, double gamma)
{
    double v = rho * e / exposure;
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    if (gamma != 1)
        v = pow(v, 1.0 / gamma);
    return (unsigned char)floor(255 * v + 0.5);
}

void ref_shade_point(const struct ref_scene *s, int obj, int face, ref_vec p, int shadows, unsigned char out[3],
                     enum ref_state *pixstate)
{
    const struct ref_object *ob = &s->objects[obj];
    const struct ref_face *f = &ob->faces[face - ob->first_face];
    double e[3] = {s->ambient, s->ambient, s->ambient};
    int pen = 0, could = 0, umbra = 0;
    for (int l = 0; l < s->nlamps; l++) {
        enum ref_state st;
        double el = ref_lamp_lux(s, &s->lamps[l], p, f->n, obj, shadows, &st);
        for (int c = 0; c < 3; c++)
            e[c] += el * s->lamps[l].rgb[c];
        if (st != REF_DARK)
            could++;
        if (st == REF_PENUMBRA)
            pen = 1;
        if (st == REF_UMBRA)
            umbra++;
    }
    for (int c = 0; c < 3; c++)
        out[c] = level(ob->rgb[c], e[c], s->exposure, s->gamma);
    if (pixstate)
        *pixstate = pen ? REF_PENUMBRA : (could > 0 && umbra == could) ? REF_UMBRA : REF_LIT;
}

/* ---- edge mask, parts (b) and (c) ---------------------------------------- */

/* (c): does another object than obj start at distance t along the ray? */
static int depth_tie(const struct ref_scene *s, ref_vec o, ref_vec d, double t, int obj)
{
    for (int i = 0; i < s->nobjects; i++) {
        double tt;
        int ff;
        if (i != obj && ref_ray_object(&s->objects[i], o, d, &tt, &ff) && fabs(tt - t) <= 1e-9 * t)
            return 1;
    }
    return 0;
}

struct hitmap {
    int *face;   /* global face number or -1 */
};

static void mark_edge(const struct ref_scene *s, const struct ref_camera *cam, const struct hitmap *hm, ref_vec X0,
                      ref_vec X1, double dl, unsigned char *edge)
{
    const double near = 1e-9;
    double z0 = ref_dot(ref_sub(X0, cam->eye), cam->f), z1 = ref_dot(ref_sub(X1, cam->eye), cam->f);
    if (z0 < near && z1 < near)
        return;
    if (z0 < near)
        X0 = ref_madd(X0, (near - z0) / (z1 - z0), ref_sub(X1, X0)), z0 = near;
    if (z1 < near)
        X1 = ref_madd(X1, (near - z1) / (z0 - z1), ref_sub(X0, X1)), z1 = near;
    double P[2][2];
    const ref_vec X[2] = {X0, X1};
    const double Z[2] = {z0, z1};
    for (int k = 0; k < 2; k++) {
        ref_vec w = ref_sub(X[k], cam->eye);
        P[k][0] = (ref_dot(w, cam->r) / (Z[k] * cam->s) + 1) * (REF_W / 2.0);
        P[k][1] = (1 - ref_dot(w, cam->u) / (Z[k] * cam->s)) * (REF_H / 2.0);
    }
    double ymin = fmin(P[0][1], P[1][1]) - dl, ymax = fmax(P[0][1], P[1][1]) + dl;
    double jlo = ceil(ymin - 0.5), jhi = floor(ymax - 0.5);
    if (jlo < 0)
        jlo = 0;
    if (jhi > REF_H - 1)
        jhi = REF_H - 1;
    double dx = P[1][0] - P[0][0], dy = P[1][1] - P[0][1];
    double len2 = dx * dx + dy * dy;
    for (int j = (int)jlo; j <= (int)jhi; j++) {
        double cy = j + 0.5;
        /* the segment's parameters within the band |y - cy| <= dl */
        double l0 = 0, l1 = 1;
        if (dy != 0) {
            double a = (cy - dl - P[0][1]) / dy, b = (cy + dl - P[0][1]) / dy;
            l0 = fmax(0, fmin(a, b));
            l1 = fmin(1, fmax(a, b));
            if (l0 > l1)
                continue;
        } else if (fabs(P[0][1] - cy) > dl) {
            continue;
        }
        double xa = P[0][0] + l0 * dx, xb = P[0][0] + l1 * dx;
        double xmin = fmin(xa, xb) - dl, xmax = fmax(xa, xb) + dl;
        double ilo = ceil(xmin - 0.5), ihi = floor(xmax - 0.5);
        if (ilo < 0)
            ilo = 0;
        if (ihi > REF_W - 1)
            ihi = REF_W - 1;
        for (int i = (int)ilo; i <= (int)ihi; i++) {
            size_t ix = (size_t)j * REF_W + (size_t)i;
            if (edge[ix])
                continue;
            double cx = i + 0.5;
            double mu = len2 > 0 ? ((cx - P[0][0]) * dx + (cy - P[0][1]) * dy) / len2 : 0;
            mu = mu < 0 ? 0 : mu > 1 ? 1 : mu;
            double qx = P[0][0] + mu * dx - cx, qy = P[0][1] + mu * dy - cy;
            if (qx * qx + qy * qy > dl * dl)
                continue;
            int fc = hm->face[ix];
            if (fc >= 0) {
                /* depth of the edge at its nearest point (1/z is linear on the picture) */
                double ez = 1.0 / ((1 - mu) / z0 + mu / z1);
                /* depth of the visible face's plane along the ray through that point */
                int o = 0;
                while (o + 1 < s->nobjects && s->objects[o + 1].first_face <= fc)
                    o++;
                const struct ref_face *f = &s->objects[o].faces[fc - s->objects[o].first_face];
                ref_vec d = ref_camera_dir(cam, P[0][0] + mu * dx, P[0][1] + mu * dy);
                double den = ref_dot(f->n, d);
                if (den < 0) {
                    double tp = (f->d - ref_dot(f->n, cam->eye)) / den;
                    if (ez > tp * (1 + 1e-9) + 1e-9)
                        continue; /* behind the visible surface */
                }
            }
            edge[ix] = 255;
        }
    }
}

/* (d): critical planes n.X = d through a lamp's line and a coplanar edge
 * of object obj that support obj. */
struct crit {
    ref_vec n;
    double d;
    int obj, lamp;
};

static struct crit *critical_planes(const struct ref_scene *s, int *count)
{
    int n = 0, cap = 0;
    struct crit *c = NULL;
    for (int l = 0; l < s->nlamps; l++) {
        const struct ref_lamp *lp = &s->lamps[l];
        ref_vec L = ref_norm(ref_sub(lp->q2, lp->q1));
        for (int o = 0; o < s->nobjects; o++) {
            const struct ref_object *ob = &s->objects[o];
            for (int k = 0; k < ob->nfaces; k++) {
                const struct ref_face *f = &ob->faces[k];
                for (int a = 0; a < f->nverts; a++) {
                    int ia = f->v[a], ib = f->v[(a + 1) % f->nverts];
                    if (ia > ib)
                        continue; /* each edge once */
                    ref_vec va = ob->verts[ia], vb = ob->verts[ib];
                    ref_vec m = ref_cross(L, ref_sub(va, lp->q1));
                    ref_vec mb = ref_cross(L, ref_sub(vb, lp->q1));
                    if (ref_len(mb) > ref_len(m))
                        m = mb;
                    if (!(ref_len(m) > 1e-9))
                        continue; /* the edge lies on the lamp's line */
                    m = ref_norm(m);
                    double d = ref_dot(m, lp->q1);
                    double elen = ref_len(ref_sub(vb, va));
                    if (fabs(ref_dot(m, va) - d) > 1e-7 * elen + 1e-12 || fabs(ref_dot(m, vb) - d) > 1e-7 * elen + 1e-12)
                        continue; /* skew to the lamp: its shadow edge is a penumbra */
                    int pos = 0, neg = 0;
                    for (int v = 0; v < ob->nverts; v++) {
                        double sd = ref_dot(m, ob->verts[v]) - d;
                        pos |= sd > 1e-9;
                        neg |= sd < -1e-9;
                    }
                    if (pos && neg)
                        continue; /* the plane cuts the object: nothing jumps */
                    if (n == cap) {
                        cap = cap ? 2 * cap : 64;
                        c = realloc(c, sizeof *c * (size_t)cap);
                        if (!c)
                            abort();
                    }
                    c[n].n = m;
                    c[n].d = d;
                    c[n].obj = o;
                    c[n].lamp = l;
                    n++;
                }
            }
        }
    }
    *count = n;
    return c;
}

static int near_critical(const struct ref_scene *s, const struct ref_camera *cam, const struct crit *c, int nc,
                         int obj, const struct ref_face *f, ref_vec p, double i, double j, double dl)
{
    static const double off[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    ref_vec x[4];
    for (int k = 0; k < 4; k++) {
        ref_vec d = ref_camera_dir(cam, i + 0.5 + off[k][0] * dl, j + 0.5 + off[k][1] * dl);
        double den = ref_dot(f->n, d);
        if (!(den < 0))
            return 1; /* grazing: the face is edge-on, (a) has it anyway */
        x[k] = ref_madd(cam->eye, (f->d - ref_dot(f->n, cam->eye)) / den, d);
    }
    for (int q = 0; q < nc; q++) {
        if (c[q].obj == obj)
            continue; /* a convex object does not shadow its own front faces */
        double s0 = ref_dot(c[q].n, p) - c[q].d;
        int cross = s0 == 0;
        for (int k = 0; k < 4 && !cross; k++) {
            double sk = ref_dot(c[q].n, x[k]) - c[q].d;
            cross = (sk <= 0 && s0 >= 0) || (sk >= 0 && s0 <= 0);
        }
        if (!cross)
            continue;
        /* on the plane, does the object touch a part of the lit range? */
        const struct ref_lamp *lp = &s->lamps[c[q].lamp];
        ref_vec pp = ref_madd(p, -s0, c[q].n);
        double ta, tb, lo, hi;
        if (ref_lit_range(pp, f->n, lp->q1, lp->q2, &ta, &tb) &&
            ref_occlusion(&s->objects[c[q].obj], pp, lp->q1, lp->q2, ta, tb, -1e-9, &lo, &hi) && hi - lo > 1e-9)
            return 1;
    }
    return 0;
}

void ref_render(const struct ref_scene *s, int shadows, unsigned char *rgb, unsigned char *edge, double edge_px,
                struct ref_stats *st)
{
    struct crit *crit = NULL;
    int ncrit = 0;
    if (edge && shadows)
        crit = critical_planes(s, &ncrit);
    struct ref_camera cam;
    ref_camera_init(s, &cam);
    memset(st, 0, sizeof *st);
    struct hitmap hm = {NULL};
    if (edge) {
        hm.face = malloc(sizeof *hm.face * REF_W * REF_H);
        if (!hm.face)
            abort();
        memset(edge, 0, REF_W * REF_H);
    }
    for (int j = 0; j < REF_H; j++) {
        for (int i = 0; i < REF_W; i++) {
            size_t ix = (size_t)j * REF_W + (size_t)i;
            ref_vec d = ref_camera_dir(&cam, i + 0.5, j + 0.5);
            double t;
            int obj = -1, face;
            unsigned char *px = rgb + 3 * ix;
            int hit = ref_ray_view(s, cam.eye, d, &t, &obj, &face);
            if (hit && face <= REF_FACE_LAMP) {
                px[0] = px[1] = px[2] = 255; /* a lamp's tube: full white */
                st->pixels_lamp++;
            } else if (hit) {
                enum ref_state ps;
                ref_shade_point(s, obj, face, ref_madd(cam.eye, t, d), shadows, px, &ps);
                if (ps == REF_PENUMBRA)
                    st->pixels_penumbra++;
                else if (ps == REF_UMBRA)
                    st->pixels_umbra++;
                else
                    st->pixels_lit++;
            } else {
                face = -1;
                t = INFINITY;
                for (int c = 0; c < 3; c++)
                    px[c] = (unsigned char)s->background[c];
                st->pixels_background++;
            }
            if (edge) {
                hm.face[ix] = face;
                if (face >= 0 && depth_tie(s, cam.eye, d, t, obj))
                    edge[ix] = 255;
                if (face >= 0 && !edge[ix] && ncrit > 0 &&
                    near_critical(s, &cam, crit, ncrit, obj, &s->objects[obj].faces[face - s->objects[obj].first_face],
                                  ref_madd(cam.eye, t, d), i, j, edge_px))
                    edge[ix] = 255;
                static const double off[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
                for (int k = 0; k < 4; k++) {
                    ref_vec d2 = ref_camera_dir(&cam, i + 0.5 + off[k][0] * edge_px, j + 0.5 + off[k][1] * edge_px);
                    double t2;
                    int o2, f2;
                    if (!ref_ray_view(s, cam.eye, d2, &t2, &o2, &f2))
                        f2 = -1;
                    if (f2 != face) {
                        edge[ix] = 255;
                        break;
                    }
                }
            }
        }
    }
    if (edge) {
        for (int o = 0; o < s->nobjects; o++) {
            const struct ref_object *ob = &s->objects[o];
            for (int k = 0; k < ob->nfaces; k++) {
                const struct ref_face *f = &ob->faces[k];
                if (!(ref_dot(f->n, cam.eye) - f->d > 0))
                    continue;
                for (int a = 0; a < f->nverts; a++)
                    mark_edge(s, &cam, &hm, ob->verts[f->v[a]], ob->verts[f->v[(a + 1) % f->nverts]], edge_px, edge);
            }
        }
        free(hm.face);
        free(crit);
    }
}
