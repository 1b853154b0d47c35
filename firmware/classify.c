/*
 * classify.c -- face classes against each lamp (PAPER.md 3.3; classify.h).
 *
 * F_S(Q) = n . Q - d for the face's plane (n outward, Q2.30; d Q16.16), in
 * Q18.46, exact.  Class a: F1 >= 0 and F2 >= 0, not both 0; b: F1 * F2 < 0;
 * c: otherwise.  For b the lit part is where F > 0 along the lamp: the
 * crossing s* = len F1 / (F1 - F2), rounded (error <= 1 unit of Q16.16 plus
 * len's floor), [0, s*] when Q1 is in front, [s*, len] otherwise.
 *
 * Storage (one CORE_LAMP block, found from the view, see view.h):
 *   nlamps x int32 (as two words) lamp lengths |q2 - q1|, Q16.16 (floor);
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

static void cls_dist(const struct scn_lamp *la, const struct fx_vec *n, int64_t d46, int64_t *f1,
                     int64_t *f2)
{
    *f1 = fx_dot(n, &la->q1) - d46;
    *f2 = fx_dot(n, &la->q2) - d46;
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
        const struct scn_lamp *la = scn_lamp(fw, l);
        int64_t dx = (int64_t)la->q2.x - la->q1.x, dy = (int64_t)la->q2.y - la->q1.y,
                dz = (int64_t)la->q2.z - la->q1.z;
        uint32_t len = fx_isqrt64((uint64_t)(dx * dx + dy * dy + dz * dz));
        b[2 + 2 * l] = (uint16_t)len;
        b[3 + 2 * l] = (uint16_t)(len >> 16);
    }
    uint16_t *bits = b + 2 + 2 * nl;
    for (unsigned l = 0; l < nl; l++) {
        const struct scn_lamp *la = scn_lamp(fw, l);
        for (unsigned f = 0; f < nf; f++) {
            struct scn_plane pl;
            int64_t f1, f2;
            int32_t s0, s1;
            scn_plane(fw, f, &pl);
            cls_dist(la, &pl.n, (int64_t)pl.d * FX_UNIT_ONE, &f1, &f2);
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
        struct scn_plane pl;
        int64_t f1, f2;
        scn_plane(fw, f, &pl);
        cls_dist(scn_lamp(fw, l), &pl.n, (int64_t)pl.d * FX_UNIT_ONE, &f1, &f2);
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
    cls_dist(scn_lamp(fw, l), n, fx_dot(n, p), &f1, &f2);
    return cls_of(f1, f2, cls_len(fw, l), s0, s1);
}
