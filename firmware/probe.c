/*
 * probe.c -- the lux meter (probe.h).
 *
 * Invariants:
 *  - every reading is E = sum over lamps of the exact illuminance of the
 *    visible parts of the lamp (shd_visible_point: classify.h clips the lamp
 *    by the point's plane, shadow.h removes the hidden parts);
 *  - numbers come from lex.h, converted exactly, rounded once (Q16.16 for
 *    coordinates; the normal at the finest of three scales at which all its
 *    components fit, then normalised: it need not be unit in the file);
 *  - nothing is kept in core: one probe line at a time, on the stack.
 */
#include "probe.h"
#include "classify.h"
#include "fixed.h"
#include "fw.h"
#include "hw.h"
#include "illum.h"
#include "io.h"
#include "lex.h"
#include "scene.h"
#include "shadow.h"

#define PRB_COORD_MAX ((int64_t)2147418) /* 32.767 m in Q16.16 */

/* --- output ------------------------------------------------------------- */

/* Print v (lux Q40.24) with 7 significant digits (fx_format_lux). */
static void prb_print_lux(fx_lux v)
{
    char buf[32];
    if (fx_format_lux(v, buf, (int)sizeof buf) < 0)
        hw_halt(HW_HALT_BUG);
    io_puts(IO_PRINTER, buf);
    io_putc(IO_PRINTER, '\n');
}

/* --- the readings ------------------------------------------------------- */

static fx_lux prb_reading(struct fw *fw, const struct fx_vec *p, const struct fx_vec *n)
{
    struct scn_scene *sc = scn_get(fw);
    enum lum_mode mode = (fw->switches & HW_SW_SHADING_PAPER) ? LUM_PAPER : LUM_EXACT;
    fx_lux e = 0;
    for (unsigned l = 0; l < sc->nlamps; l++) {
        struct shd_part parts[SHD_MAX_PARTS];
        int np = 0;
        struct scn_lamp *la = scn_lamp(fw, l);
        struct lum_lamp ll;
        struct lum_point pt;
        enum shd_state st = shd_visible_point(fw, l, p, n, parts, &np);
        if (st == SHD_DARK || st == SHD_UMBRA || np == 0)
            continue;
        lum_lamp_init(&ll, &la->q1, &la->q2, la->intensity);
        lum_point_init(&pt, &ll, p, n);
        for (int k = 0; k < np; k++)
            e += lum_part(&pt, &ll, parts[k].s0, parts[k].s1, mode);
    }
    return e;
}

/* One normal component at the three scales prb_run may need:
 * v[0] = value 2^32 10^9, v[1] = value 2^32, v[2] = value (each with its
 * overflow flag). */
struct prb_ncomp {
    int64_t v[3];
    uint8_t ovf[3];
};

static void prb_normal_comp(struct lex *lx, struct prb_ncomp *c)
{
    static const int8_t bin[3] = {32, 32, 0}, dec[3] = {9, 0, 0};
    if (lx->kind != LEX_NUMBER)
        lex_error(lx, "expected 6 numbers \"x y z nx ny nz\" on the line");
    for (int k = 0; k < 3; k++) {
        c->v[k] = lex_value(lx, bin[k], dec[k]);
        c->ovf[k] = lx->overflow;
    }
    lex_next(lx);
}

void prb_run(struct fw *fw)
{
    struct lex lx;
    lex_open(&lx, 1);
    for (lex_skip_eols(&lx); !lex_at_eof(&lx); lex_skip_eols(&lx)) {
        int64_t pv[3];
        struct prb_ncomp nc[3];
        uint32_t nline = 0, ncol = 0;
        for (int k = 0; k < 3; k++) {
            if (lx.kind != LEX_NUMBER)
                lex_error(&lx, "expected 6 numbers \"x y z nx ny nz\" on the line");
            pv[k] = lex_value(&lx, FX_LEN_FRAC, 0);
            if (lx.overflow || pv[k] > PRB_COORD_MAX || pv[k] < -PRB_COORD_MAX)
                lex_error(&lx, "coordinate out of range (|x| <= 32.767 m)");
            lex_next(&lx);
        }
        nline = lx.tline;
        ncol = lx.tcol;
        for (int k = 0; k < 3; k++)
            prb_normal_comp(&lx, &nc[k]);
        if (!lex_at_eol(&lx))
            lex_error(&lx, "expected the end of the line after 6 numbers");
        /* the normal at the finest scale where all three components fit */
        int sc = 0;
        while (sc < 2 && (nc[0].ovf[sc] || nc[1].ovf[sc] || nc[2].ovf[sc]))
            sc++;
        struct fx_vec p, n;
        if (fx_normalize64(nc[0].v[sc], nc[1].v[sc], nc[2].v[sc], &n) != 0)
            lex_error_at(&lx, nline, ncol, "the normal is zero");
        p.x = (int32_t)pv[0];
        p.y = (int32_t)pv[1];
        p.z = (int32_t)pv[2];
        prb_print_lux(prb_reading(fw, &p, &n));
    }
}
