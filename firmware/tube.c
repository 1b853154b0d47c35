/*
 * tube.c -- the lamps' tubes in pass 1 (tube.h).
 *
 * Owns: the ray-tube test (tube_hit: the cylinder about the axis cut by
 * the end slab) and the choice of a row's pixels to test (tube_row).
 * Invariants: every pixel whose ray meets a tube in front of the near
 * plane is among those tested (the end columns are widened by a bound,
 * or the whole row is tested); a hit is the later entry, positive and
 * before the earlier exit.
 * Error: h to ~1e-7 m: a silhouette moves by < 1e-4 pixel.
 * Derivation: docs/algorithm.md, "tube.c: the tube test and its columns".
 */
#include "tube.h"
#include "core.h"
#include "fixed.h"
#include "fw.h"
#include "depthkey.h"
#include "hw.h"
#include "scene.h"
#include "view.h"

struct tube_lamp {
    struct fx_vec a;     /* unit axis, Q2.30 */
    struct fx_vec A, B;  /* the ends, eye-relative Q8.24 */
    struct fx_vec wp;    /* w', Q8.24 */
    int32_t wa;          /* w.a: the eye's axial coordinate, Q8.24 */
    int32_t len;         /* L, Q8.24 */
    int32_t rho;         /* the radius, Q8.24; 0: not drawn */
    int32_t zfa, zfb;    /* the ends' zf, Q26.38 >> 16 (Q22, so they fit) */
};

#define TUBE_W (sizeof(struct tube_lamp) / 2)
#define TUBE_FAR ((int64_t)1 << 31) /* 128 m, Q8.24: beyond any scene */

core_ix tube_setup(struct fw *fw, const struct vw_view *v)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps, on = 0;
    for (unsigned l = 0; l < nl; l++)
        on += scn_lamp(fw, l)->diam_mm != 0;
    if (!on)
        return CORE_NIL;
    core_ix ix = core_alloc(&fw->core, CORE_FRAME, (uint32_t)(TUBE_W * nl), "pass 1 tubes");
    struct tube_lamp *t = (struct tube_lamp *)core_ptr(&fw->core, ix);
    for (unsigned l = 0; l < nl; l++, t++) {
        const struct scn_lamp *la = scn_lamp(fw, l);
        int64_t xr, yu, zf;
        vw_rel(v, &la->q1, &t->A);
        vw_rel(v, &la->q2, &t->B);
        int64_t dx = (int64_t)t->B.x - t->A.x, dy = (int64_t)t->B.y - t->A.y,
                dz = (int64_t)t->B.z - t->A.z;
        if (la->diam_mm == 0 || fx_normalize64(dx, dy, dz, &t->a) != 0)
            continue; /* rho stays 0 (the block is zeroed) */
        t->len = (int32_t)fx_isqrt64((uint64_t)(dx * dx + dy * dy + dz * dz));
        t->rho = (int32_t)(((int64_t)la->diam_mm * (1 << 23) + 500) / 1000);
        struct fx_vec w = {-t->A.x, -t->A.y, -t->A.z};
        t->wa = (int32_t)fx_shr_round(fx_dot(&w, &t->a), 30);
        t->wp.x = w.x - (int32_t)fx_shr_round((int64_t)t->wa * t->a.x, 30);
        t->wp.y = w.y - (int32_t)fx_shr_round((int64_t)t->wa * t->a.y, 30);
        t->wp.z = w.z - (int32_t)fx_shr_round((int64_t)t->wa * t->a.z, 30);
        vw_cam(v, &t->A, &xr, &yu, &zf);
        t->zfa = (int32_t)fx_shr_round(zf, 16);
        vw_cam(v, &t->B, &xr, &yu, &zf);
        t->zfb = (int32_t)fx_shr_round(zf, 16);
    }
    return ix;
}

/* Whether the ray D (vw_ray) enters tube t; then *key is its depth key. */
static int tube_hit(const struct vw_view *v, const struct tube_lamp *t, const int64_t *D,
                    uint32_t *key)
{
    struct fx_vec d, dp, e, c;
    if (fx_normalize64(D[0], D[1], D[2], &d) != 0)
        return 0;
    int64_t da = fx_shr_round(fx_dot(&d, &t->a), 30);
    dp.x = d.x - (int32_t)fx_shr_round(da * t->a.x, 30);
    dp.y = d.y - (int32_t)fx_shr_round(da * t->a.y, 30);
    dp.z = d.z - (int32_t)fx_shr_round(da * t->a.z, 30);
    int64_t lam2 = fx_dot(&dp, &dp), rho2 = (int64_t)t->rho * t->rho;
    int64_t tin = -TUBE_FAR, tout = TUBE_FAR;
    if (lam2 < ((int64_t)1 << 20)) {
        if (fx_dot(&t->wp, &t->wp) > rho2)
            return 0; /* along the axis, outside the cylinder */
    } else {
        fx_normalize64(dp.x, dp.y, dp.z, &e);
        fx_cross_shr(&t->wp, &e, 30, &c);
        int64_t h2 = fx_dot(&c, &c);
        if (h2 > rho2)
            return 0;
        int64_t b = fx_shr_round(fx_dot(&t->wp, &e), 30);
        int64_t q = fx_isqrt64((uint64_t)(rho2 - h2));
        int64_t lam = fx_isqrt64((uint64_t)lam2);
        tin = fx_div_shl(-b - q, lam, 30);
        tout = fx_div_shl(-b + q, lam, 30);
    }
    int64_t s0 = -(int64_t)t->wa, s1 = (int64_t)t->len - t->wa;
    if (da > -((int64_t)1 << 10) && da < ((int64_t)1 << 10)) {
        if (s0 > 0 || s1 < 0)
            return 0; /* across the axis, beyond an end */
    } else {
        int64_t ta = fx_div_shl(s0, da, 30), tb = fx_div_shl(s1, da, 30);
        if (ta > tb) {
            int64_t x = ta;
            ta = tb;
            tb = x;
        }
        tin = ta > tin ? ta : tin;
        tout = tb < tout ? tb : tout;
    }
    if (tin > tout || tin <= 0 || tin >= TUBE_FAR)
        return 0;
    /* the entry's zf = t (d . fs), Q26.38 */
    int64_t zf = fx_shr_round(tin * fx_shr_round(fx_dot(&d, &v->fs), 30), 16);
    if (zf < v->near_zf)
        return 0;
    *key = hsr_key(fx_div_shl(v->sn, zf, 58));
    return 1;
}

/* Column k (units of half a pixel, k = 2i - 511) of the axis point s (Q30
 * of the way from A to B), and its zf (Q26.38). */
static int64_t tube_k(const struct vw_view *v, const struct tube_lamp *t, int64_t s, int64_t *zf)
{
    struct fx_vec p;
    int64_t xr, yu;
    p.x = t->A.x + (int32_t)fx_shr_round(((int64_t)t->B.x - t->A.x) * s, 30);
    p.y = t->A.y + (int32_t)fx_shr_round(((int64_t)t->B.y - t->A.y) * s, 30);
    p.z = t->A.z + (int32_t)fx_shr_round(((int64_t)t->B.z - t->A.z) * s, 30);
    vw_cam(v, &p, &xr, &yu, zf);
    return fx_div_shl(512 * xr, *zf, 0);
}

void tube_row(struct fw *fw, const struct vw_view *v, core_ix tubes, int j, uint16_t *fline,
              uint32_t *depth)
{
    unsigned nl = scn_get(fw)->nlamps;
    const struct tube_lamp *t = (const struct tube_lamp *)core_ptr(&fw->core, tubes);
    struct fx_vec n;
    vw_scan_plane(v, j, &n);
    const int64_t one = (int64_t)1 << 30;
    for (unsigned l = 0; l < nl; l++, t++) {
        if (t->rho == 0)
            continue;
        /* [s0, s1]: the axis within r' of the scan plane */
        int64_t ga = fx_shr_round(fx_dot(&n, &t->A), 30), gb = fx_shr_round(fx_dot(&n, &t->B), 30);
        int64_t rr = t->rho + (t->rho >> 10) + 4;
        if ((ga > rr && gb > rr) || (ga < -rr && gb < -rr))
            continue;
        int64_t s0 = 0, s1 = one;
        if (ga != gb) {
            int64_t u0 = fx_div_shl(rr - ga, gb - ga, 30), u1 = fx_div_shl(-rr - ga, gb - ga, 30);
            s0 = u0 < u1 ? u0 : u1;
            s1 = u0 < u1 ? u1 : u0;
            s0 = s0 < 0 ? 0 : s0;
            s1 = s1 > one ? one : s1;
        }
        /* zf along it (Q22 here), against the depth 4 r in front and r
         * behind the near distance */
        int64_t rsn = fx_shr_round((int64_t)t->rho * v->sn, 32); /* r sn, Q22 */
        int64_t zt = 4 * rsn + (v->near_zf >> 16) + 1, zlo = (v->near_zf >> 16) - rsn - 1;
        int64_t z0 = t->zfa + fx_shr_round(((int64_t)t->zfb - t->zfa) * (s0 >> 8), 22);
        int64_t z1 = t->zfa + fx_shr_round(((int64_t)t->zfb - t->zfa) * (s1 >> 8), 22);
        int64_t zmn = z0 < z1 ? z0 : z1, zmx = z0 < z1 ? z1 : z0;
        int i0 = 0, i1 = HW_DSP_WIDTH - 1;
        if (zmx < zlo) {
            continue; /* all of it behind the eye */
        } else if (zmn < zt) {
            /* axis points near the eye: the whole row */
        } else {
            int64_t zm0, zm1;
            int64_t k0 = tube_k(v, t, s0, &zm0), k1 = tube_k(v, t, s1, &zm1);
            int64_t kmin = k0 < k1 ? k0 : k1, kmax = k0 < k1 ? k1 : k0;
            int64_t kabs = kmax > -kmin ? kmax : -kmin, zmin = zm0 < zm1 ? zm0 : zm1;
            if (kabs > ((int64_t)1 << 20))
                kabs = (int64_t)1 << 20;
            /* (4/3) r (512 cs + |k| sn) / zf, rounded up: r Q24 x a whole
             * number, / zf Q38 -> Q16 */
            int64_t num = (int64_t)t->rho * (((512 * (int64_t)v->cs + kabs * v->sn) >> 30) + 1);
            int64_t del = (fx_div_shl(num * 4 / 3 + 1, zmin, 30) >> 16) + 5;
            kmin -= del;
            kmax += del;
            if (kmax < -511 || kmin > 511)
                continue;
            if (kmin > -511)
                i0 = (int)((kmin + 511) >> 1);
            if (kmax < 511)
                i1 = (int)((kmax + 512) >> 1);
        }
        for (int i = i0; i <= i1; i++) {
            int64_t D[3];
            uint32_t key;
            vw_ray(v, i, j, D);
            if (tube_hit(v, t, D, &key) && key > depth[i]) {
                depth[i] = key;
                fline[i] = TUBE_PIXEL;
            }
        }
    }
}
