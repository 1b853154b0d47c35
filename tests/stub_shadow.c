/*
 * stub_shadow.c -- shadow.h without shadows, for the renderer's tests:
 * every lit range is wholly visible (SHD_LIT), class c is SHD_DARK.
 */
#include "shadow.h"
#include "classify.h"
#include "fw.h"

static enum shd_state whole(enum cls_class c, int32_t s0, int32_t s1, struct shd_part *parts,
                            int *nparts)
{
    if (c == CLS_C || s1 <= s0) {
        *nparts = 0;
        return SHD_DARK;
    }
    parts[0].s0 = s0;
    parts[0].s1 = s1;
    *nparts = 1;
    return SHD_LIT;
}

void shd_prepare(struct fw *fw)
{
    fw->shadow = CORE_NIL;
}

void shd_line(struct fw *fw, int j)
{
    (void)fw;
    (void)j;
}

void shd_run_range(struct fw *fw, unsigned f, int i0, int i1)
{
    (void)fw;
    (void)f;
    (void)i0;
    (void)i1;
}

enum shd_state shd_visible(struct fw *fw, unsigned l, unsigned f, int i, const struct fx_vec *p,
                           const struct fx_vec *pf, struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    (void)i;
    (void)p;
    (void)pf;
    enum cls_class c = cls_face(fw, l, f, &s0, &s1);
    return whole(c, s0, s1, parts, nparts);
}

int shd_lit_until(struct fw *fw, unsigned l, unsigned f, int i)
{
    int32_t s0, s1;
    enum cls_class c = cls_face(fw, l, f, &s0, &s1);
    return c == CLS_C || s1 <= s0 ? i - 1 : 32767;
}

int shd_lit_sections(struct fw *fw, unsigned l, unsigned f, int i, int *nosec, int *resume)
{
    *nosec = 0;
    *resume = i + 1;
    return shd_lit_until(fw, l, f, i);
}

enum shd_state shd_visible_point(struct fw *fw, unsigned l, const struct fx_vec *p,
                                 const struct fx_vec *n, struct shd_part *parts, int *nparts)
{
    int32_t s0, s1;
    enum cls_class c = cls_clip(fw, l, p, n, &s0, &s1);
    return whole(c, s0, s1, parts, nparts);
}
