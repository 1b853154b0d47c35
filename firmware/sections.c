/*
 * sections.c -- shadow sections on a scan line (PAPER.md 3.5.2).  See
 * sections.h.
 *
 * Invariant: a pixel outside an entry's penumbra section is not shadowed by
 * that entry's object (the penumbra loop holds the face's shadow, the band
 * covers any rounding of the pixel's point, and SEC_MARGIN covers the
 * loop's rounding); a pixel inside its umbra section sees none of the lamp
 * (the umbra section is taken where the whole band is inside, narrowed by
 * SEC_MARGIN).
 */
#include "sections.h"
#include "fw.h"
#include "loops.h"
#include "scene.h"

core_ix sec_line(struct fw *fw, core_ix lists, int j)
{
    core_ix bb = loop_band_of(fw, lists);
    const uint16_t *bp = (const uint16_t *)core_ptr(&fw->core, bb);
    const struct loop_band *bh = (const struct loop_band *)bp;
    unsigned np = bh->npairs, nl = scn_get(fw)->nlamps, nrec = bh->nrec;
    core_ix sb = core_alloc(&fw->core, CORE_LINE, 4u * np + bh->maxlist + 2u, "shadow sections");
    int16_t *s = (int16_t *)core_ptr(&fw->core, sb);
    int yc = LOOP_SUB * j + LOOP_SUB / 2, y0 = yc - SEC_BAND, y1 = yc + SEC_BAND;
    for (unsigned k = 0; k < np; k++) {
        s[4 * k] = 1;
        s[4 * k + 1] = 0;
        s[4 * k + 2] = 1;
        s[4 * k + 3] = 0;
    }
    uint32_t at = (uint32_t)(sizeof(struct loop_band) / 2);
    for (unsigned r = 0; r < nrec; r++) {
        const uint16_t *rec = bp + at;
        at += rec[1];
        for (unsigned l = 0; l < nl; l++) {
            unsigned n = rec[2 + 2 * l];
            const struct loop_entry *e = (const struct loop_entry *)(rec + rec[3 + 2 * l]);
            for (unsigned k = 0; k < n; k++, e++) {
                const struct loop_head *h = (const struct loop_head *)(bp + e->data);
                if (h->ymax < y0 || h->ymin > y1)
                    continue;
                const int16_t *pts = (const int16_t *)(h + 1);
                int ccw = (e->flags & LOOP_CCW) != 0;
                int32_t x0, x1;
                int16_t *d = s + 4 * e->pair;
                if (loop_section(pts, h->np, ccw, y0, y1, 1, &x0, &x1) != 0)
                    continue;
                x0 -= SEC_MARGIN;
                x1 += SEC_MARGIN;
                d[0] = (int16_t)(x0 < -32767 ? -32767 : x0);
                d[1] = (int16_t)(x1 > 32767 ? 32767 : x1);
                if ((e->flags & LOOP_NO_UMBRA) || h->nu < 3)
                    continue;
                ccw = (e->flags & LOOP_UCCW) != 0;
                if (loop_section(pts + 2 * h->np, h->nu, ccw, y0, y1, 0, &x0, &x1) != 0)
                    continue;
                x0 += SEC_MARGIN;
                x1 -= SEC_MARGIN;
                if (x0 > x1)
                    continue;
                d[2] = (int16_t)x0;
                d[3] = (int16_t)x1;
            }
        }
    }
    return sb;
}

int sec_pixel(struct fw *fw, core_ix sb, unsigned pair, int i, int *umbra)
{
    const int16_t *d = (const int16_t *)core_ptr(&fw->core, sb) + 4 * pair;
    int x = LOOP_SUB * i + LOOP_SUB / 2;
    *umbra = d[2] <= x && x <= d[3];
    return d[0] <= x && x <= d[1];
}

uint16_t *sec_scratch(struct fw *fw, core_ix sb, core_ix lists)
{
    const struct loop_band *bh =
        (const struct loop_band *)core_ptr(&fw->core, loop_band_of(fw, lists));
    return (uint16_t *)core_ptr(&fw->core, sb) + 4u * bh->npairs;
}
