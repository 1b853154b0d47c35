/*
 * view.h -- the camera of SPEC.md "Picture conventions", in fixed point.
 *
 *   f = normalize(look - eye), r = normalize(f x (0,0,1)) ((0,1,0) when f is
 *   vertical, i.e. look - eye has x = y = 0 exactly), u = r x f,
 *   s = tan(fov/2), sx = (2i+1)/512 - 1, sy = 1 - (2j+1)/512.
 *
 * Everything is scaled by c = cos(fov/2) so that no vector exceeds 1, even
 * for a wide view: the ray of pixel (i, j) is taken as
 *
 *   D(i, j) = 512 fc + k rs + m us,  k = 2i - 511, m = 511 - 2j
 *
 * with fc = f c, rs = r sin(fov/2), us = u sin(fov/2) in Q2.30: D is
 * 2^39 c (f + s (sx r + sy u)) exactly in integers given those three
 * vectors, i.e. the SPEC ray at every pixel centre with only the stored
 * vectors' rounding (<= 3 units of Q2.30 per component, so the ray's angle
 * is off by < 1e-8 rad, below 1e-5 pixel for any fov <= 170 degrees).
 *
 * Camera coordinates of a point V (eye-relative, Q8.24 metres):
 *   xr = V . (r c),  yu = V . (u c),  zf = V . (f sin(fov/2)),  Q26.38 each,
 * so that  k = 512 xr / zf  and  m = 512 yu / zf  (zf > 0 in front): the
 * point's picture column is X = (k + 512) / 2, row Y = (512 - m) / 2, in
 * pixel units with pixel (i, j)'s centre at (i + 0.5, j + 0.5).
 * The scan plane of row j is {V : 512 yu - m zf = 0} (positive above).
 *
 * Eye-relative coordinates (Q8.24, int32) are exact to 3e-8 m for object
 * vertices (whole millimetres) and exact for Q16.16 points.
 *
 * The view lives in core (fw->view, lifetime CORE_SCENE).
 */
#ifndef SENKO_VIEW_H
#define SENKO_VIEW_H

#include <stdint.h>
#include "core.h"
#include "fixed.h"
#include "scene.h"

struct fw;

#define VW_REL_FRAC 24          /* eye-relative coordinates: Q8.24 metres */
#define VW_CAM_FRAC 38          /* camera coordinates xr, yu, zf: Q26.38 */
#define VW_NEAR_LOG2 12         /* near distance along f: 2^-12 m = 0.24 mm */

struct vw_view {
    struct fx_vec eye;          /* metres Q16.16, as read */
    struct fx_vec f, r, u;      /* unit, Q2.30 */
    int32_t cs, sn;             /* cos, sin of fov/2, Q2.30 */
    struct fx_vec fc, rs, us;   /* ray basis f cs, r sn, u sn (Q2.30) */
    struct fx_vec fs, rc, uc;   /* camera basis f sn, r cs, u cs (Q2.30) */
    int32_t near_zf;            /* near limit as a zf value: 2^-12 m * sn, Q26.38 */
    core_ix cls;                /* classify.c's block (CORE_LAMP), found here
                                   because fw.h has no slot of its own */
    uint16_t pad[3];
};

/* Who: fw_main, once, right after scn_read (takes a CORE_SCENE block). */
void vw_setup(struct fw *fw);

static inline struct vw_view *vw_get(struct fw *fw);

/* Ray direction of pixel (i, j), 0 <= i, j < 512, as described above:
 * exact integers (|component| < 2^41). */
void vw_ray(const struct vw_view *v, int i, int j, int64_t d[3]);

/* Eye-relative coordinates, Q8.24 metres.  Points within the scene's
 * coordinate limits (|x| <= FX_COORD_MAX_M) always fit. */
void vw_rel_mm(const struct vw_view *v, const struct scn_vtx *p, struct fx_vec *out);
void vw_rel(const struct vw_view *v, const struct fx_vec *p, struct fx_vec *out);

/* Camera coordinates of an eye-relative point (Q26.38 each, |.| < 2^45).
 * Exact to 0.5 unit each. */
void vw_cam(const struct vw_view *v, const struct fx_vec *rel, int64_t *xr, int64_t *yu,
            int64_t *zf);

/* Picture coordinates of a point p (metres Q16.16): X column, Y row, Q16.16
 * pixel units, pixel (i, j)'s centre at (i + 0.5, j + 0.5).  Returns 0, or
 * -1 when p is not in front of the eye by the near distance (X, Y then
 * untouched).  Saturates far outside the picture.  Error: < 2^-15 pixel
 * from the rounding of the division, plus the basis error (< 1e-5 pixel). */
int vw_project(const struct vw_view *v, const struct fx_vec *p, int32_t *X, int32_t *Y);

/* Unit normal (Q2.30) of the plane through the eye and row j's pixel-centre
 * rays, oriented so that points above the row are on its positive side. */
void vw_scan_plane(const struct vw_view *v, int j, struct fx_vec *n);

/* (a * b) >> s rounded to nearest (ties away from zero), for any int64 a, b
 * whose exact product shifted fits int64 (0 <= s <= 126).  Exact to 0.5
 * unit.  A 64 x 64 -> 128-bit product (inline code, as fixed.h's fx_mulq;
 * no 128-bit division). */
static inline int64_t vw_mul_shr(int64_t a, int64_t b, int s)
{
    fx_i128 p = fx_smul128(a, b);
    if (s <= 0)
        return fx_i128_lo(p);
    fx_i128 half = fx_i128_pow2(s - 1);
    if (!fx_i128_neg_p(p))
        return fx_i128_sar64(fx_i128_add(p, half), s);
    return (int64_t)(0 - (uint64_t)fx_i128_sar64(fx_i128_add(fx_i128_neg(p), half), s));
}


/* The first 64-bit aligned word of a block taken with 2 spare words. */
static inline void *vw_align64(void *p)
{
    return ((uintptr_t)p & 7) ? (void *)((uint16_t *)p + 2) : p;
}

#include "fw.h"
static inline struct vw_view *vw_get(struct fw *fw)
{
    return (struct vw_view *)core_ptr(&fw->core, fw->view);
}

#endif
