/*
 * probe.c -- the lux meter (probe.h).
 *
 * Invariants:
 *  - every reading is E = sum over lamps of the exact illuminance of the
 *    visible parts of the lamp (shd_visible_point: classify.h clips the lamp
 *    by the point's plane, shadow.h removes the hidden parts);
 *  - numbers are converted from their decimal digits exactly, rounded once
 *    to nearest (Q16.16 for coordinates; the normal at whatever binary scale
 *    keeps its largest component in 2^40..2^62 before normalising);
 *  - nothing is kept in core: one probe line at a time, on the stack.
 */
#include "probe.h"
#include "classify.h"
#include "fixed.h"
#include "fw.h"
#include "hw.h"
#include "illum.h"
#include "io.h"
#include "scene.h"
#include "shadow.h"

#define PRB_DIGITS 40      /* significant decimal digits kept per number */
#define PRB_LINE_NUMS 6
#define PRB_COORD_MAX ((int64_t)2147418) /* 32.767 m in Q16.16 */

/* A decimal number as read: value = 0.d1 d2 ... dn * 10^point, sign. */
struct prb_dec {
    uint8_t dig[PRB_DIGITS];
    int ndig;     /* digits held (leading zeros stripped) */
    int point;    /* decimal exponent of the digit string as a fraction */
    int neg;
};

struct prb_rd {
    int ch;       /* current byte, or -1 at end of tape */
    unsigned line, col;
};

static void prb_next(struct prb_rd *r)
{
    if (r->ch == '\n') {
        r->line++;
        r->col = 1;
    } else if (r->ch >= 0) {
        r->col++;
    }
    uint16_t v = hw_in(HW_RDR_DATA);
    r->ch = v == HW_RDR_EOF ? -1 : (int)(v & 0xFF);
}

__attribute__((noreturn)) static void prb_error(unsigned line, unsigned col, const char *msg)
{
    hw_out(HW_RDR_UNIT, 1); /* rewinds the label */
    for (;;) {
        uint16_t c = hw_in(HW_RDR_NAME);
        if (c == 0)
            break;
        io_putc(IO_CONSOLE, (char)c);
    }
    io_putc(IO_CONSOLE, ':');
    io_putu(IO_CONSOLE, line);
    io_putc(IO_CONSOLE, ':');
    io_putu(IO_CONSOLE, col);
    io_puts(IO_CONSOLE, ": ");
    io_puts(IO_CONSOLE, msg);
    io_putc(IO_CONSOLE, '\n');
    hw_halt(HW_HALT_SCENE);
}

static int prb_isdigit(int c)
{
    return c >= '0' && c <= '9';
}

/* Read one number at r->ch (which starts it).  Syntax: [+-] digits [. digits]
 * [e [+-] digits], or [+-] . digits ...  */
static void prb_number(struct prb_rd *r, struct prb_dec *d)
{
    unsigned line = r->line, col = r->col;
    int seen = 0, exp = 0, eneg = 0;
    d->ndig = 0;
    d->point = 0;
    d->neg = 0;
    if (r->ch == '+' || r->ch == '-') {
        d->neg = r->ch == '-';
        prb_next(r);
    }
    while (prb_isdigit(r->ch)) {
        seen = 1;
        if (d->ndig || r->ch != '0') {
            if (d->ndig < PRB_DIGITS)
                d->dig[d->ndig++] = (uint8_t)(r->ch - '0');
            d->point++;
        }
        prb_next(r);
    }
    if (r->ch == '.') {
        prb_next(r);
        while (prb_isdigit(r->ch)) {
            seen = 1;
            if (d->ndig || r->ch != '0') {
                if (d->ndig < PRB_DIGITS)
                    d->dig[d->ndig++] = (uint8_t)(r->ch - '0');
            } else {
                d->point--;
            }
            prb_next(r);
        }
    }
    if (!seen)
        prb_error(line, col, "expected a number");
    if (r->ch == 'e' || r->ch == 'E') {
        prb_next(r);
        if (r->ch == '+' || r->ch == '-') {
            eneg = r->ch == '-';
            prb_next(r);
        }
        if (!prb_isdigit(r->ch))
            prb_error(r->line, r->col, "expected digits of the exponent");
        while (prb_isdigit(r->ch)) {
            if (exp < 10000)
                exp = exp * 10 + (r->ch - '0');
            prb_next(r);
        }
    }
    if (r->ch >= 0 && r->ch != ' ' && r->ch != '\t' && r->ch != '\r' && r->ch != '\n' &&
        r->ch != '#')
        prb_error(r->line, r->col, "unexpected character in a number");
    if (d->ndig == 0)
        d->point = 0;
    else
        d->point += eneg ? -exp : exp;
}

/* value * 2^frac rounded to nearest, into *out.  Returns 0, or -1 when
 * |result| would reach 2^62 (out of range). */
static int prb_to_fixed(const struct prb_dec *d, int frac, int64_t *out)
{
    *out = 0;
    if (d->ndig == 0)
        return 0;
    if (d->point > 19)
        return -1;
    /* integer part: the first `point` digits (zeros past ndig) */
    uint64_t ip = 0;
    int k;
    for (k = 0; k < d->point; k++) {
        ip = ip * 10 + (k < d->ndig ? d->dig[k] : 0);
    }
    /* fraction digits: from index max(point, 0), with -point leading zeros */
    uint8_t fr[PRB_DIGITS + 64];
    int nf = 0;
    for (k = d->point; k < 0 && nf < (int)sizeof fr; k++)
        fr[nf++] = 0;
    for (k = d->point > 0 ? d->point : 0; k < d->ndig && nf < (int)sizeof fr; k++)
        fr[nf++] = d->dig[k];
    if (frac < 0) {
        /* coarse scale: shift the integer part right, rounding */
        int s = -frac;
        if (s > 62) {
            *out = 0;
            return 0;
        }
        int up = (ip & ((uint64_t)1 << (s - 1))) != 0; /* half up, fraction ignored */
        ip = (ip >> s) + (uint64_t)up;
        *out = d->neg ? -(int64_t)ip : (int64_t)ip;
        return 0;
    }
    if (frac > 62 || (ip >> (62 - frac)) != 0)
        return -1;
    uint64_t v = ip << frac;
    /* binary digits of the fraction: double the decimal fraction frac+1
     * times, the carry out of the top digit is the next bit */
    uint64_t bits = 0;
    for (int b = 0; b <= frac; b++) {
        int carry = 0;
        for (k = nf - 1; k >= 0; k--) {
            int t = fr[k] * 2 + carry;
            fr[k] = (uint8_t)(t % 10);
            carry = t / 10;
        }
        bits = (bits << 1) | (uint64_t)carry;
    }
    v += (bits >> 1) + (bits & 1); /* round half up on the magnitude */
    if (v >> 62)
        return -1;
    *out = d->neg ? -(int64_t)v : (int64_t)v;
    return 0;
}

/* Skip blanks; then at '#' skip to the end of the line. */
static void prb_skip_blank(struct prb_rd *r)
{
    while (r->ch == ' ' || r->ch == '\t' || r->ch == '\r')
        prb_next(r);
    if (r->ch == '#')
        while (r->ch >= 0 && r->ch != '\n')
            prb_next(r);
}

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

void prb_run(struct fw *fw)
{
    struct prb_rd r;
    struct prb_dec d;
    io_phase(HW_PH_PROBE);
    hw_out(HW_RDR_UNIT, 1);
    r.ch = '\n';
    r.line = 0;
    r.col = 1;
    prb_next(&r); /* line 1, col 1 */
    for (;;) {
        prb_skip_blank(&r);
        if (r.ch < 0)
            break;
        if (r.ch == '\n') {
            prb_next(&r);
            continue;
        }
        int64_t pv[3], nv[3];
        struct prb_dec nd[3];
        unsigned line = r.line, ncol[3] = {0, 0, 0};
        for (int k = 0; k < PRB_LINE_NUMS; k++) {
            prb_skip_blank(&r);
            if (r.ch < 0 || r.ch == '\n')
                prb_error(r.line, r.col, k ? "expected 6 numbers \"x y z nx ny nz\" on the line"
                                           : "expected a number");
            unsigned col = r.col;
            if (k < 3) {
                prb_number(&r, &d);
                if (prb_to_fixed(&d, FX_LEN_FRAC, &pv[k]) || pv[k] > PRB_COORD_MAX ||
                    pv[k] < -PRB_COORD_MAX)
                    prb_error(line, col, "coordinate out of range (|x| <= 32.767 m)");
            } else {
                prb_number(&r, &nd[k - 3]);
                ncol[k - 3] = col;
            }
        }
        prb_skip_blank(&r);
        if (r.ch >= 0 && r.ch != '\n')
            prb_error(r.line, r.col, "expected the end of the line after 6 numbers");
        /* the normal: the finest binary scale at which every component fits */
        int frac, ok = 0;
        for (frac = 60; frac >= -60; frac -= 10) {
            int bad = 0;
            for (int k = 0; k < 3; k++)
                if (prb_to_fixed(&nd[k], frac, &nv[k]) ||
                    nv[k] > ((int64_t)1 << 60) || nv[k] < -((int64_t)1 << 60))
                    bad = 1;
            if (!bad) {
                ok = 1;
                break;
            }
        }
        struct fx_vec p, n;
        if (!ok || fx_normalize64(nv[0], nv[1], nv[2], &n) != 0)
            prb_error(line, ncol[0], "the normal is zero or out of range");
        p.x = (int32_t)pv[0];
        p.y = (int32_t)pv[1];
        p.z = (int32_t)pv[2];
        prb_print_lux(prb_reading(fw, &p, &n));
    }
}
