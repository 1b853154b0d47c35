/*
 * view.c -- the camera (see view.h for the conventions and error bounds).
 *
 * Invariants of a set-up view:
 *  - f, r, u are unit to 4e-9 and orthogonal to 1e-8 (fx_normalize64 on
 *    exact integer inputs; u is renormalised from r x f);
 *  - cs^2 + sn^2 = 1 to 2 units of Q2.30 (both from one Q0.60 Taylor sum);
 *  - fc, rs, us, fs, rc, uc are the products rounded to 0.5 unit.
 * No 64-bit field is kept in core: blocks are only 32-bit aligned.
 */
#include "view.h"
#include "core.h"
#include "fw.h"
#include "scene.h"

/* sin and cos of theta (radians, Q0.60, 0 <= theta <= pi/2) by their Taylor
 * series to the 25th power (truncation < 1e-20), Horner in Q0.60; each
 * result rounded to Q2.30: error <= 1 unit. */
static void vw_sincos(int64_t theta, int32_t *sn, int32_t *cs)
{
    const int64_t one = (int64_t)1 << 60;
    int64_t t2 = vw_mul_shr(theta, theta, 60);
    int64_t as = one, ac = one;
    for (int n = 12; n >= 1; n--) {
        as = one - vw_mul_shr(t2, as, 60) / ((2 * n) * (2 * n + 1));
        ac = one - vw_mul_shr(t2, ac, 60) / ((2 * n - 1) * (2 * n));
    }
    *sn = (int32_t)fx_shr_round(vw_mul_shr(theta, as, 60), 30);
    *cs = (int32_t)fx_shr_round(ac, 30);
}

static void vw_scale(const struct fx_vec *a, int32_t k, struct fx_vec *out)
{
    out->x = (int32_t)fx_mul_shr(a->x, k, 30);
    out->y = (int32_t)fx_mul_shr(a->y, k, 30);
    out->z = (int32_t)fx_mul_shr(a->z, k, 30);
}

void vw_setup(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    core_ix ix = core_alloc(&fw->core, CORE_SCENE, (uint32_t)(sizeof(struct vw_view) / 2), "view");
    fw->view = ix;
    struct vw_view *v = vw_get(fw);
    v->eye = sc->eye;
    int64_t dx = (int64_t)sc->look.x - sc->eye.x;
    int64_t dy = (int64_t)sc->look.y - sc->eye.y;
    int64_t dz = (int64_t)sc->look.z - sc->eye.z;
    if (fx_normalize64(dx, dy, dz, &v->f) != 0) {
        /* the reader rejects look == eye; keep a defined camera anyway */
        v->f.x = 0;
        v->f.y = FX_UNIT_ONE;
        v->f.z = 0;
        dx = 0;
        dy = 1;
    }
    if (dx != 0 || dy != 0) {
        /* f x (0,0,1) = (fy, -fx, 0), from the exact differences */
        fx_normalize64(dy, -dx, 0, &v->r);
    } else {
        /* vertical: f x (0,1,0) = (-fz, 0, fx) */
        fx_normalize64(-(int64_t)v->f.z, 0, v->f.x, &v->r);
    }
    /* u = r x f, full precision, renormalised */
    {
        const struct fx_vec *r = &v->r, *f = &v->f;
        int64_t ux = (int64_t)r->y * f->z - (int64_t)r->z * f->y;
        int64_t uy = (int64_t)r->z * f->x - (int64_t)r->x * f->z;
        int64_t uz = (int64_t)r->x * f->y - (int64_t)r->y * f->x;
        fx_normalize64(ux, uy, uz, &v->u);
    }
    /* theta = fov/2 in radians, Q0.60: fov (deg Q16.16) * pi/360 * 2^44 */
    int64_t theta = (int64_t)sc->fov * 153520784549LL;
    vw_sincos(theta, &v->sn, &v->cs);
    vw_scale(&v->f, v->cs, &v->fc);
    vw_scale(&v->r, v->sn, &v->rs);
    vw_scale(&v->u, v->sn, &v->us);
    vw_scale(&v->f, v->sn, &v->fs);
    vw_scale(&v->r, v->cs, &v->rc);
    vw_scale(&v->u, v->cs, &v->uc);
    /* 2^-12 m in Q26.38 is 2^(38-12); times sn (Q2.30) */
    v->near_zf = (int32_t)fx_shr_round((int64_t)v->sn << (VW_CAM_FRAC - VW_NEAR_LOG2), 30);
    v->cls = CORE_NIL;
}

void vw_ray(const struct vw_view *v, int i, int j, int64_t d[3])
{
    int64_t k = 2 * i - 511, m = 511 - 2 * j;
    d[0] = 512 * (int64_t)v->fc.x + k * v->rs.x + m * v->us.x;
    d[1] = 512 * (int64_t)v->fc.y + k * v->rs.y + m * v->us.y;
    d[2] = 512 * (int64_t)v->fc.z + k * v->rs.z + m * v->us.z;
}

/* round(mm * 2^24 / 1000), ties away from zero */
static int32_t vw_mm24(int16_t mm)
{
    int64_t x = (int64_t)mm * ((int64_t)1 << 24);
    return (int32_t)(x >= 0 ? (x + 500) / 1000 : -((-x + 500) / 1000));
}

void vw_rel_mm(const struct vw_view *v, const struct scn_vtx *p, struct fx_vec *out)
{
    out->x = vw_mm24(p->x) - v->eye.x * 256;
    out->y = vw_mm24(p->y) - v->eye.y * 256;
    out->z = vw_mm24(p->z) - v->eye.z * 256;
}

void vw_rel(const struct vw_view *v, const struct fx_vec *p, struct fx_vec *out)
{
    out->x = (int32_t)(((int64_t)p->x - v->eye.x) * 256);
    out->y = (int32_t)(((int64_t)p->y - v->eye.y) * 256);
    out->z = (int32_t)(((int64_t)p->z - v->eye.z) * 256);
}

void vw_cam(const struct vw_view *v, const struct fx_vec *rel, int64_t *xr, int64_t *yu,
            int64_t *zf)
{
    *xr = fx_shr_round(fx_dot(rel, &v->rc), 16);
    *yu = fx_shr_round(fx_dot(rel, &v->uc), 16);
    *zf = fx_shr_round(fx_dot(rel, &v->fs), 16);
}

int vw_project(const struct vw_view *v, const struct fx_vec *p, int32_t *X, int32_t *Y)
{
    struct fx_vec rel;
    int64_t xr, yu, zf;
    vw_rel(v, p, &rel);
    vw_cam(v, &rel, &xr, &yu, &zf);
    if (zf < v->near_zf)
        return -1;
    /* X = 256 + 256 xr/zf pixels, in Q16.16: xr/zf * 2^24 */
    *X = fx_sat32(((int64_t)256 << 16) + fx_sat32(fx_div_shl(xr, zf, 24)));
    *Y = fx_sat32(((int64_t)256 << 16) - fx_sat32(fx_div_shl(yu, zf, 24)));
    return 0;
}

void vw_scan_plane(const struct vw_view *v, int j, struct fx_vec *n)
{
    int64_t m = 511 - 2 * j;
    fx_normalize64(512 * (int64_t)v->uc.x - m * v->fs.x, 512 * (int64_t)v->uc.y - m * v->fs.y,
                   512 * (int64_t)v->uc.z - m * v->fs.z, n);
}
