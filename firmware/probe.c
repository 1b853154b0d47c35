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

/* one copy for the lux meter and the grid (it is their whole cost anyway) */
static __attribute__((noinline)) fx_lux prb_reading(struct fw *fw, const struct fx_vec *p,
                                                   const struct fx_vec *n)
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
        lum_lamp_init_fine(&ll, &la->f1, &la->f2, la->len, la->lenr, la->intensity);
        lum_point_init(&pt, &ll, p, n, 0);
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

/* --- the work-plane grid ---------------------------------------------------- */

/* A millimetre value as "-X.YYY" on the printer. */
static void prb_print_mm(int32_t mm)
{
    uint32_t a = mm < 0 ? (uint32_t)-mm : (uint32_t)mm;
    if (mm < 0)
        io_putc(IO_PRINTER, '-');
    io_putu(IO_PRINTER, a / 1000);
    io_putc(IO_PRINTER, '.');
    a %= 1000;
    io_putc(IO_PRINTER, (char)('0' + a / 100));
    io_putc(IO_PRINTER, (char)('0' + a / 10 % 10));
    io_putc(IO_PRINTER, (char)('0' + a % 10));
}

/* round(mm 65536 / 1000), ties away from zero (there are none: 8192 mm /
 * 125 never ends in .5), as lex converts the decimal "X.YYY" */
static int32_t prb_mm_q16(int32_t mm)
{
    int64_t a = (int64_t)(mm < 0 ? -mm : mm) * 8192;
    int32_t q = (int32_t)((a + 62) / 125);
    return mm < 0 ? -q : q;
}

static void prb_con_lux(const char *label, fx_lux v)
{
    char buf[32];
    io_puts(IO_CONSOLE, label);
    if (fx_format_lux(v, buf, (int)sizeof buf) < 0)
        hw_halt(HW_HALT_BUG);
    io_puts(IO_CONSOLE, buf);
}

void prb_grid(struct fw *fw)
{
    int32_t g[6];
    for (int k = 0; k < 6; k++)
        g[k] = (int16_t)io_dial((uint16_t)(HW_DIAL_GRID_X0 + k));
    int32_t step = g[5];
    uint32_t nx = 0, ny = 0;
    if (step >= 1 && g[2] >= g[0] && g[3] >= g[1]) {
        nx = (uint32_t)(g[2] - g[0]) / (uint32_t)step + 1;
        ny = (uint32_t)(g[3] - g[1]) / (uint32_t)step + 1;
    }
    if (nx == 0 || (uint64_t)nx * ny > PRB_GRID_MAX) {
        io_puts(IO_CONSOLE, "grid: the dials make no grid (step >= 1 mm, x1 >= x0, y1 >= y0, at most ");
        io_putu(IO_CONSOLE, PRB_GRID_MAX);
        io_puts(IO_CONSOLE, " points)\n");
        hw_halt(HW_HALT_USAGE);
    }
    io_puts(IO_PRINTER, "x,y,z,lux\n");
    struct fx_vec p, n = {0, 0, FX_UNIT_ONE};
    p.z = prb_mm_q16(g[4]);
    fx_lux sum = 0, lo = 0, hi = 0;
    for (uint32_t j = 0; j < ny; j++) {
        int32_t y = g[1] + (int32_t)j * step;
        p.y = prb_mm_q16(y);
        for (uint32_t i = 0; i < nx; i++) {
            int32_t x = g[0] + (int32_t)i * step;
            p.x = prb_mm_q16(x);
            fx_lux e = prb_reading(fw, &p, &n);
            prb_print_mm(x);
            io_putc(IO_PRINTER, ',');
            prb_print_mm(y);
            io_putc(IO_PRINTER, ',');
            prb_print_mm(g[4]);
            io_putc(IO_PRINTER, ',');
            prb_print_lux(e);
            /* the sum saturates (never wraps): E < 2^46 lux is 2^70 Q24 */
            sum = e > INT64_MAX - sum ? INT64_MAX : sum + e;
            if ((i | j) == 0 || e < lo)
                lo = e;
            if ((i | j) == 0 || e > hi)
                hi = e;
        }
    }
    uint32_t np = nx * ny;
    fx_lux em = (fx_lux)(((uint64_t)sum + np / 2) / np);
    io_measure(HW_MK_GRID_POINTS, np);
    io_measure64(HW_MK_GRID_EM_LO, HW_MK_GRID_EM_HI, em);
    io_measure64(HW_MK_GRID_EMIN_LO, HW_MK_GRID_EMIN_HI, lo);
    io_measure64(HW_MK_GRID_EMAX_LO, HW_MK_GRID_EMAX_HI, hi);
    io_puts(IO_CONSOLE, "grid: ");
    io_putu(IO_CONSOLE, np);
    io_puts(IO_CONSOLE, " points (");
    io_putu(IO_CONSOLE, nx);
    io_puts(IO_CONSOLE, " x ");
    io_putu(IO_CONSOLE, ny);
    prb_con_lux("), Em ", em);
    prb_con_lux(" lx, Emin ", lo);
    prb_con_lux(" lx, Emax ", hi);
    /* U0 = Emin / Em in Q24, Emin <= Em */
    prb_con_lux(" lx, U0 ", em > 0 ? fx_div_shl(lo, em, FX_LUX_FRAC) : 0);
    io_putc(IO_CONSOLE, '\n');
}
