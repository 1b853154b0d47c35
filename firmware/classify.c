/*
 * classify.c -- face classes against each lamp (PAPER.md 3.3; classify.h).
 *
 * F_S(Q) = n . (Q - V0) for the face's plane through its first vertex V0
 * (n outward, Q2.30; Q and V0 in Q16.16 mm: the lamp's ends as read, the
 * vertex exactly), in units of 2^-46 mm, exact: a lamp 20 um from a wall is
 * on the side it was given, never on the side of a rounded plane.  Class a: F1 >= 0 and F2 >= 0, not both 0; b: F1 * F2 < 0;
 * c: otherwise.  For b the lit part is where F > 0 along the lamp: the
 * crossing s* = len F1 / (F1 - F2) in Q8.24 metres (fixed.h's lamp
 * parameter; len < 2^30.9 and the ratio Q30, so the product < 2^61),
 * rounded: error <= len 2^-30 + 1/2 unit (105 nm for the longest lamp,
 * 61 nm for a 1 m one), [0, s*] when Q1 is in front, [s*, len] otherwise.
 *
 * Storage (one CORE_LAMP block, found from the view, see view.h):
 *   nlamps x int32 (as two words) lamp lengths, Q8.24: the scene's len
 *   (scene.h), as illum.h and the shadows have it, so a lit range that
 *   ends at the lamp's end is taken by lum_part as that end exactly;
 *   then 2 bits per (lamp, face), index l * nfaces + f, 8 to a word.
 */
#include "classify.h"
#include "core.h"
#include "fw.h"
#include "scene.h"
#include "view.h"


static uint16_t *cls_block(struct fw *fw)
{
    return (uint16_t *)core_ptr(&fw->core, vw_get(fw)->cls);
}

static int32_t cls_len(struct fw *fw, unsigned l)
{
    uint16_t *b = cls_block(fw) + 2 + 2 * l;
    return (int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 16);
}

/* Class from the two signed distances, and the lit range. */
static enum cls_class cls_of(int64_t f1, int64_t f2, int32_t len, int32_t *s0, int32_t *s1)
{
    if (f1 >= 0 && f2 >= 0 && (f1 | f2) != 0) {
        *s0 = 0;
        *s1 = len;
        return CLS_A;
    }
    if ((f1 > 0 && f2 < 0) || (f1 < 0 && f2 > 0)) {
        int64_t t = fx_div_shl(f1, f1 - f2, 30); /* in (0, 1) */
        int32_t s = (int32_t)fx_shr_round((int64_t)len * t, 30);
        if (f1 > 0) {
            *s0 = 0;
            *s1 = s;
        } else {
            *s0 = s;
            *s1 = len;
        }
        return CLS_B;
    }
    *s0 = *s1 = 0;
    return CLS_C;
}

static void cls_dist(const struct scn_lamp *la, const struct fx_vec *n, const struct fx_vec *v0,
                     int64_t *f1, int64_t *f2)
{
    *f1 = fx_height(n, &la->f1, v0);
    *f2 = fx_height(n, &la->f2, v0);
}

static void cls_face_dist(struct fw *fw, unsigned l, unsigned f, int64_t *f1, int64_t *f2)
{
    struct scn_plane pl;
    struct fx_vec v0;
    scn_plane(fw, f, &pl);
    scn_plane_point(fw, f, &v0);
    cls_dist(scn_lamp(fw, l), &pl.n, &v0, f1, f2);
}

void cls_prepare(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    unsigned nl = sc->nlamps, nf = sc->nfaces;
    uint32_t bits_words = ((uint32_t)nl * nf + 7) / 8;
    core_ix ix = core_alloc(&fw->core, CORE_LAMP, 2 + 2 * nl + bits_words, "face classes");
    vw_get(fw)->cls = ix;
    uint16_t *b = cls_block(fw);
    b[0] = (uint16_t)nl;
    b[1] = (uint16_t)nf;
    for (unsigned l = 0; l < nl; l++) {
        uint32_t len = (uint32_t)scn_lamp(fw, l)->len;
        b[2 + 2 * l] = (uint16_t)len;
        b[3 + 2 * l] = (uint16_t)(len >> 16);
    }
    uint16_t *bits = b + 2 + 2 * nl;
    for (unsigned l = 0; l < nl; l++) {
        for (unsigned f = 0; f < nf; f++) {
            int64_t f1, f2;
            int32_t s0, s1;
            cls_face_dist(fw, l, f, &f1, &f2);
            uint32_t c = (uint32_t)cls_of(f1, f2, 0, &s0, &s1);
            uint32_t k = l * nf + f;
            bits[k >> 3] = (uint16_t)(bits[k >> 3] | c << (2 * (k & 7)));
        }
    }
}

enum cls_class cls_face(struct fw *fw, unsigned l, unsigned f, int32_t *s0, int32_t *s1)
{
    uint16_t *b = cls_block(fw);
    unsigned nl = b[0], nf = b[1];
    uint32_t k = l * nf + f;
    enum cls_class c = (enum cls_class)((b[2 + 2 * nl + (k >> 3)] >> (2 * (k & 7))) & 3);
    int32_t len = cls_len(fw, l);
    switch (c) {
    case CLS_A:
        *s0 = 0;
        *s1 = len;
        return c;
    case CLS_B: {
        int64_t f1, f2;
        cls_face_dist(fw, l, f, &f1, &f2);
        return cls_of(f1, f2, len, s0, s1);
    }
    default:
        *s0 = *s1 = 0;
        return CLS_C;
    }
}

enum cls_class cls_clip(struct fw *fw, unsigned l, const struct fx_vec *p, const struct fx_vec *n,
                        int32_t *s0, int32_t *s1)
{
    int64_t f1, f2;
    struct fx_vec pf = {p->x * 1000, p->y * 1000, p->z * 1000}; /* Q16.16 mm, exact */
    cls_dist(scn_lamp(fw, l), n, &pf, &f1, &f2);
    return cls_of(f1, f2, cls_len(fw, l), s0, s1);
}
