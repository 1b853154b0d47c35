/*
 * hsr.c -- pass 1, scan-line hidden-surface removal (hsr.h).
 *
 * Owns: the frame's row list of front faces (hsr_rows), each face's span
 * on a row (hsr_span: cuts with the scan plane, the clip to the view, the
 * ends decided, the depths) and the depth key of 1/z (hsr_key).
 * Invariants:
 *  - a face is listed only if the eye is strictly in front of its plane
 *    and part of it lies in front of the near plane within the view; its
 *    rows [y0, y1] hold every row whose scan plane meets it there;
 *  - depth[i] is the largest key over the faces drawn at pixel i (0 for
 *    none), face[i] that face's number + 1, the lower number on a tie;
 *  - a span's ends that face edges give are decided by the edge's exact
 *    integer edge function at the pixel's ray (top-left: of two faces
 *    sharing an edge exactly one takes the pixel); ends a clip made keep
 *    the estimate.
 * Error: cut points within 2^-40 of the edge plus 1 unit of Q26.38.
 * Derivation: docs/algorithm.md, "hsr.c: ownership at a span's ends".
 */
#include "hsr.h"
#include "core.h"
#include "display.h"
#include "fw.h"
#include "hw.h"
#include "scene.h"
#include "tube.h"
#include "view.h"

#define HSR_SIDE 520 /* sides of the view, in units of k (pixel = 2) */

/* a 32-bit store that may alias the 16-bit face line */
typedef uint32_t __attribute__((may_alias)) hsr_u32a;

struct hsr_row {
    uint16_t face, y0, y1;
};

struct hsr_pt {
    int64_t x, z; /* xr, zf of a point in the scan plane, Q26.38 */
};

/* The edge function's normal A x (B - A) of the edge from vertex a to
 * vertex b (mm): A = a - eye in 2^-16 mm (|.| < 2^33), B - A in mm (< 2^17),
 * each component < 2^51. */
static void hsr_edge_n(const struct vw_view *v, const struct scn_vtx *a, const struct scn_vtx *b,
                       int64_t n[3])
{
    int64_t A[3] = {(int64_t)a->x * 65536 - (int64_t)v->eye.x * 1000,
                    (int64_t)a->y * 65536 - (int64_t)v->eye.y * 1000,
                    (int64_t)a->z * 65536 - (int64_t)v->eye.z * 1000};
    int64_t e[3] = {(int64_t)b->x - a->x, (int64_t)b->y - a->y, (int64_t)b->z - a->z};
    n[0] = A[1] * e[2] - A[2] * e[1];
    n[1] = A[2] * e[0] - A[0] * e[2];
    n[2] = A[0] * e[1] - A[1] * e[0];
}

/* Whether pixel (i, j)'s sample ray is on the inner side of the edge with
 * normal n (docs/algorithm.md, "hsr.c"): exact, D . n < 2^41 2^51 3 in 128 bits. */
static int hsr_inside(const struct vw_view *v, int i, int j, const int64_t n[3])
{
    int64_t d[3];
    vw_ray(v, i, j, d);
    fx_i128 e = fx_i128_add(fx_i128_add(fx_smul128(d[0], n[0]), fx_smul128(d[1], n[1])),
                            fx_smul128(d[2], n[2]));
    if (fx_i128_neg_p(e))
        return 0;
    if (fx_i128_lt(fx_i128_of(0), e))
        return 1;
    /* on the edge's plane: the tie rule, top-left: the face takes the
     * pixel when its inside lies to the right of the edge (E grows along
     * the row, with rs) or, for an edge along the row, below it (E grows
     * down the column, against us) */
    const struct fx_vec *g[2] = {&v->rs, &v->us};
    for (int k = 0; k < 2; k++) {
        fx_i128 r = fx_i128_add(fx_i128_add(fx_smul128(g[k]->x, n[0]), fx_smul128(g[k]->y, n[1])),
                                fx_smul128(g[k]->z, n[2]));
        if (fx_i128_neg_p(r))
            return k;
        if (fx_i128_lt(fx_i128_of(0), r))
            return !k;
    }
    return 0;
}

/* Cut the segment a-b to where g = ga + (gb - ga) t >= 0.  Returns 0 when
 * nothing is left. */
static int hsr_clip(struct hsr_pt *a, struct hsr_pt *b, int64_t ga, int64_t gb)
{
    if (ga < 0 && gb < 0)
        return 0;
    if (ga < 0) {
        int64_t t = fx_div_shl(ga, ga - gb, 40);
        a->x += vw_mul_shr(b->x - a->x, t, 40);
        a->z += vw_mul_shr(b->z - a->z, t, 40);
    } else if (gb < 0) {
        int64_t t = fx_div_shl(gb, gb - ga, 40);
        b->x += vw_mul_shr(a->x - b->x, t, 40);
        b->z += vw_mul_shr(a->z - b->z, t, 40);
    }
    return 1;
}

/* Row range of face f, or -1 when it is a back face or out of view. */
static int hsr_rows(struct fw *fw, const struct vw_view *v, unsigned f, int *y0, int *y1)
{
    struct scn_face *fc = scn_face(fw, f);
    struct scn_object *o = scn_object(fw, fc->object);
    uint16_t *vn = scn_face_verts(fc);
    unsigned nv = fc->nverts;
    if (nv < 3)
        return -1;
    struct scn_plane pl;
    struct fx_vec rel;
    scn_plane(fw, f, &pl);
    vw_rel_mm(v, scn_vertex(fw, o, vn[0]), &rel);
    if (-fx_dot(&pl.n, &rel) <= 0)
        return -1;
    int64_t mmin = INT64_MAX, mmax = INT64_MIN, kmin = INT64_MAX, kmax = INT64_MIN;
    int64_t px = 0, py = 0, pz = 0, fx0 = 0, fy0 = 0, fz0 = 0;
    int any = 0;
    for (unsigned e = 0; e <= nv; e++) {
        int64_t x, y, z;
        if (e < nv) {
            vw_rel_mm(v, scn_vertex(fw, o, vn[e]), &rel);
            vw_cam(v, &rel, &x, &y, &z);
        } else {
            x = fx0;
            y = fy0;
            z = fz0;
        }
        if (e == 0) {
            fx0 = x;
            fy0 = y;
            fz0 = z;
        }
        /* up to two points per step: the edge's crossing of the near plane,
         * and the vertex itself when in front */
        int64_t qx[2], qy[2], qz[2];
        int nq = 0;
        if (e > 0 && (pz < v->near_zf) != (z < v->near_zf)) {
            int64_t ga = pz - v->near_zf, gb = z - v->near_zf;
            int64_t t = fx_div_shl(ga, ga - gb, 40);
            qx[nq] = px + vw_mul_shr(x - px, t, 40);
            qy[nq] = py + vw_mul_shr(y - py, t, 40);
            qz[nq] = v->near_zf;
            nq++;
        }
        if (e < nv && z >= v->near_zf) {
            qx[nq] = x;
            qy[nq] = y;
            qz[nq] = z;
            nq++;
        }
        for (int q = 0; q < nq; q++) {
            int64_t k = fx_div_shl(qx[q], qz[q], 25); /* 512 x / z, Q16 */
            int64_t m = fx_div_shl(qy[q], qz[q], 25);
            k = fx_sat32(k);
            m = fx_sat32(m);
            if (k < kmin) kmin = k;
            if (k > kmax) kmax = k;
            if (m < mmin) mmin = m;
            if (m > mmax) mmax = m;
            any = 1;
        }
        px = x;
        py = y;
        pz = z;
    }
    if (!any)
        return -1;
    if (kmax < -((int64_t)HSR_SIDE << 16) || kmin > ((int64_t)HSR_SIDE << 16))
        return -1;
    /* row j's scan plane is m = 511 - 2j */
    int64_t a = ((int64_t)511 << 16) - mmax, b = ((int64_t)511 << 16) - mmin;
    int64_t j0 = (a >> 17) - 1;                 /* floor(a / 2) - 1 */
    int64_t j1 = -((-b) >> 17) + 1;             /* ceil(b / 2) + 1 */
    if (j0 < 0)
        j0 = 0;
    if (j1 > HW_DSP_HEIGHT - 1)
        j1 = HW_DSP_HEIGHT - 1;
    if (j0 > j1)
        return -1;
    *y0 = (int)j0;
    *y1 = (int)j1;
    return 0;
}


/* A face being drawn into a row (hsr_span): its vertices, the row. */
struct hsr_face {
    struct fw *fw;
    const struct vw_view *v;
    const struct scn_object *o;
    const uint16_t *vn;
    unsigned nv;
    int64_t m;           /* 511 - 2j */
};

/* The face's cuts with the scan plane: up to two points where an edge
 * changes side (edge of cut k from vertex cute[k] - 1), returned as their
 * count; and the vertices on the scan plane to the bases' rounding (the
 * first and the last, touch[0..1]), *ntouch = 1 when there is one. */
static int hsr_cuts(const struct hsr_face *hf, struct hsr_pt *cut, unsigned *cute,
                    struct hsr_pt *touch, int *ntouch)
{
    const struct vw_view *v = hf->v;
    int ncut = 0;
    int64_t px = 0, pz = 0, pw = 0, x0 = 0, z0 = 0, w0 = 0;
    *ntouch = 0;
    for (unsigned e = 0; e <= hf->nv; e++) {
        int64_t x, y, z, w;
        if (e < hf->nv) {
            struct fx_vec rel;
            vw_rel_mm(v, scn_vertex(hf->fw, hf->o, hf->vn[e]), &rel);
            vw_cam(v, &rel, &x, &y, &z);
            w = 512 * y - hf->m * z; /* > 0 above the scan plane */
            /* a vertex on the scan plane to the bases' rounding: the rows'
             * sample rays may meet the face there although no edge changes
             * side (a face whose edge lies along the row) */
            int64_t aw = w < 0 ? -w : w, ay = y < 0 ? -y : y, az = z < 0 ? -z : z;
            if (aw <= ((512 * ay + 512 * az) >> 20) && z >= v->near_zf) {
                touch[*ntouch ? 1 : 0].x = x;
                touch[*ntouch ? 1 : 0].z = z;
                if (!*ntouch)
                    touch[1] = touch[0];
                *ntouch = 1;
            }
        } else {
            x = x0;
            z = z0;
            w = w0;
        }
        if (e == 0) {
            x0 = x;
            z0 = z;
            w0 = w;
        } else if ((pw > 0) != (w > 0) && ncut < 2) {
            int64_t t = fx_div_shl(pw, pw - w, 40);
            cut[ncut].x = px + vw_mul_shr(x - px, t, 40);
            cut[ncut].z = pz + vw_mul_shr(z - pz, t, 40);
            cute[ncut] = e;
            ncut++;
        }
        px = x;
        pz = z;
        pw = w;
    }
    return ncut;
}

/* The span's pixel ends [*i0, *i1] decided exactly (docs/algorithm.md, "hsr.c"): at an
 * end that edge cute[side]'s cut gave (ea, eb), the estimate is within a
 * hair of the edge, so only the pixel at the end and the one beyond can
 * change; with a vertex on the scan plane (touch), every edge holds both
 * ends.  Not clamped to the row. */
static void hsr_ends(const struct hsr_face *hf, const unsigned *cute, int ea, int eb, int touch,
                     int64_t *i0, int64_t *i1)
{
    const struct vw_view *v = hf->v;
    const uint16_t *vn = hf->vn;
    unsigned nv = hf->nv;
    int j = (511 - (int)hf->m) / 2;
    for (int side = 0; side < 2; side++) {
        if (!(side ? eb : ea))
            continue;
        unsigned e = cute[side];
        int64_t n[3];
        hsr_edge_n(v, scn_vertex(hf->fw, hf->o, vn[e - 1]),
                   scn_vertex(hf->fw, hf->o, vn[e < nv ? e : 0]), n);
        int64_t *end = side ? i1 : i0;
        int64_t out = side ? *end + 1 : *end - 1; /* the pixel beyond the end */
        if (*end >= 0 && *end <= HW_DSP_WIDTH - 1 && !hsr_inside(v, (int)*end, j, n))
            *end = side ? *end - 1 : *end + 1;
        else if (out >= 0 && out <= HW_DSP_WIDTH - 1 && hsr_inside(v, (int)out, j, n))
            *end = out;
    }
    if (*i0 < 0)
        *i0 = 0;
    if (*i1 > HW_DSP_WIDTH - 1)
        *i1 = HW_DSP_WIDTH - 1;
    /* where a vertex lies on the scan plane to within 1e-6 of its distance
     * (the bases' rounding and the vertices' in camera coordinates are
     * 1e-8), an edge that does not cross it may bound the row too: then
     * every edge must hold both ends, hence (E is linear along the row)
     * every pixel between.  Elsewhere the two crossing edges bound it. */
    for (unsigned e = 0; touch && e < nv && *i0 <= *i1; e++) {
        int64_t n[3];
        hsr_edge_n(v, scn_vertex(hf->fw, hf->o, vn[e]),
                   scn_vertex(hf->fw, hf->o, vn[e + 1 < nv ? e + 1 : 0]), n);
        while (*i0 <= *i1 && !hsr_inside(v, (int)*i0, j, n))
            (*i0)++;
        while (*i0 <= *i1 && !hsr_inside(v, (int)*i1, j, n))
            (*i1)--;
    }
}

/* Face number fn into pixels i0 .. i1 (i0 <= i1) where its key of 1/z
 * (zv at i0, step per pixel) is the nearest so far. */
static void hsr_fill(uint16_t *fline, uint32_t *depth, uint16_t fn, int64_t i0, int64_t i1,
                     int64_t zv, int64_t step)
{
    /* the depth is linear along the span: when both ends are positive with
     * the same key shift, so is every pixel between (the exact end value,
     * in 128 bits, is below 2^63, so no partial sum overflows), and the
     * key is (zv >> sh) + (sh << 26) throughout */
    fx_i128 zend = fx_i128_add64(fx_smul128(step, i1 - i0), zv);
    if (zv > 0 && fx_i128_lt(fx_i128_of(0), zend) && fx_i128_lt(zend, fx_i128_pow2(63)) &&
        hsr_key_shift(zv) == hsr_key_shift(fx_i128_lo(zend))) {
        int sh = hsr_key_shift(zv);
        uint32_t kb = (uint32_t)sh << 26;
        for (int64_t i = i0; i <= i1; i++, zv += step) {
            uint32_t key = (uint32_t)((uint64_t)zv >> sh) + kb;
            if (key > depth[i] || (key == depth[i] && fn < fline[i])) {
                depth[i] = key;
                fline[i] = fn;
            }
        }
        return;
    }
    for (int64_t i = i0; i <= i1; i++, zv += step) {
        uint32_t key = hsr_key(zv);
        if (key > depth[i] || (key == depth[i] && fn < fline[i])) {
            depth[i] = key;
            fline[i] = fn;
        }
    }
}

/* Draw face f into row j's lines (m = 511 - 2j): its cuts with the scan
 * plane, clipped to the view, the ends decided, the depths compared. */
static void hsr_span(struct fw *fw, const struct vw_view *v, unsigned f, int64_t m,
                     uint16_t *fline, uint32_t *depth)
{
    struct scn_face *fc = scn_face(fw, f);
    struct hsr_face hf;
    hf.fw = fw;
    hf.v = v;
    hf.o = scn_object(fw, fc->object);
    hf.vn = scn_face_verts(fc);
    hf.nv = fc->nverts;
    hf.m = m;
    struct hsr_pt cut[2], touch[2];
    unsigned cute[2] = {0, 0}; /* the edge of each cut: from vertex cute - 1 */
    int ntouch;
    int from_edges = hsr_cuts(&hf, cut, cute, touch, &ntouch) == 2;
    if (!from_edges) { /* only the touching vertices: the edges decide below */
        if (!ntouch)
            return;
        cut[0] = touch[0];
        cut[1] = touch[1];
    }
    struct hsr_pt *a = &cut[0], *b = &cut[1];
    struct hsr_pt a0 = *a, b0 = *b;
    if (!hsr_clip(a, b, a->z - v->near_zf, b->z - v->near_zf))
        return;
    if (!hsr_clip(a, b, HSR_SIDE * a->z - 512 * a->x, HSR_SIDE * b->z - 512 * b->x))
        return;
    if (!hsr_clip(a, b, HSR_SIDE * a->z + 512 * a->x, HSR_SIDE * b->z + 512 * b->x))
        return;
    /* the near cut's rounding may leave a point a unit short of it */
    if (a->z < v->near_zf)
        a->z = v->near_zf;
    if (b->z < v->near_zf)
        b->z = v->near_zf;
    int64_t k1 = fx_div_shl(512 * a->x, a->z, 30), k2 = fx_div_shl(512 * b->x, b->z, 30);
    int64_t iz1 = fx_div_shl(v->sn, a->z, 58), iz2 = fx_div_shl(v->sn, b->z, 58);
    /* the ends that are edges' cuts (no clip moved them) */
    int ea = from_edges && a->x == a0.x && a->z == a0.z;
    int eb = from_edges && b->x == b0.x && b->z == b0.z;
    if (k1 > k2) {
        int t2 = ea;
        ea = eb;
        eb = t2;
        unsigned te = cute[0];
        cute[0] = cute[1];
        cute[1] = te;
        int64_t t = k1;
        k1 = k2;
        k2 = t;
        t = iz1;
        iz1 = iz2;
        iz2 = t;
    }
    /* pixel centres k = 2i - 511 in [k1, k2] */
    int64_t lo = k1 + ((int64_t)511 << 30), hi = k2 + ((int64_t)511 << 30);
    int64_t i0 = -((-lo) >> 31), i1 = hi >> 31;
    hsr_ends(&hf, cute, ea, eb, ntouch, &i0, &i1);
    if (i0 > i1)
        return;
    int64_t zv, step = 0;
    if (k2 > k1) {
        int64_t ks = (2 * i0 - 511) * ((int64_t)1 << 30);
        int64_t frac = fx_div_shl(ks - k1, k2 - k1, 62);
        zv = iz1 + vw_mul_shr(iz2 - iz1, frac, 62);
        if (i1 > i0)
            step = fx_div_shl(iz2 - iz1, k2 - k1, 31);
    } else {
        zv = iz1 > iz2 ? iz1 : iz2;
    }
    hsr_fill(fline, depth, (uint16_t)(f + 1), i0, i1, zv, step);
}

int hsr_face_rows(struct fw *fw, unsigned f, int *y0, int *y1)
{
    return hsr_rows(fw, vw_get(fw), f, y0, y1);
}

void hsr_pass1(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    const struct vw_view *v = vw_get(fw);
    unsigned nf = sc->nfaces;
    /* the tubes first, so that the row list is the newest block at the end */
    core_ix tubes = tube_setup(fw, v);
    /* the row list: count, then fill */
    unsigned n = 0;
    for (unsigned f = 0; f < nf; f++) {
        int y0, y1;
        if (hsr_rows(fw, v, f, &y0, &y1) == 0)
            n++;
    }
    core_ix rix = core_alloc(&fw->core, CORE_FRAME, 3 * (n ? n : 1), "pass 1 row list");
    struct hsr_row *rows = (struct hsr_row *)core_ptr(&fw->core, rix);
    unsigned k = 0;
    for (unsigned f = 0; f < nf && k < n; f++) {
        int y0, y1;
        if (hsr_rows(fw, v, f, &y0, &y1) == 0) {
            rows[k].face = (uint16_t)f;
            rows[k].y0 = (uint16_t)y0;
            rows[k].y1 = (uint16_t)y1;
            k++;
        }
    }
    /* sort by first row (shell sort, in place) so a line stops early */
    for (unsigned gap = n / 2; gap > 0; gap /= 2)
        for (unsigned a = gap; a < n; a++) {
            struct hsr_row t = rows[a];
            unsigned b = a;
            while (b >= gap && rows[b - gap].y0 > t.y0) {
                rows[b] = rows[b - gap];
                b -= gap;
            }
            rows[b] = t;
        }
    core_ix lix = core_alloc(&fw->core, CORE_LINE, HW_DSP_WIDTH, "pass 1 face line");
    core_ix dix = core_alloc(&fw->core, CORE_LINE, 2 * HW_DSP_WIDTH, "pass 1 depth line");
    uint16_t *fline = (uint16_t *)core_ptr(&fw->core, lix);
    uint32_t *depth = (uint32_t *)core_ptr(&fw->core, dix);
    hsr_u32a *fpair = (hsr_u32a *)core_ptr(&fw->core, lix);
    dsp_erase();
    for (int j = 0; j < HW_DSP_HEIGHT; j++) {
        /* the face line two pixels a store (core blocks are 32-bit aligned) */
        for (int i = 0; i < HW_DSP_WIDTH / 2; i++)
            fpair[i] = 0;
        for (int i = 0; i < HW_DSP_WIDTH; i++)
            depth[i] = 0;
        int64_t m = 511 - 2 * j;
        for (unsigned r = 0; r < n && rows[r].y0 <= j; r++)
            if (rows[r].y1 >= j)
                hsr_span(fw, v, rows[r].face, m, fline, depth);
        if (tubes)
            tube_row(fw, v, tubes, j, fline, depth);
        dsp_write_faces(j, lix);
    }
    core_release(&fw->core, CORE_LINE);
    /* the row list is the newest block again: pass 2 gets its words */
    core_shrink(&fw->core, rix, 0);
}
