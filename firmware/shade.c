/*
 * shade.c -- pass 2 (see shade.h).
 *
 * Invariants:
 *  - the point P of pixel (i, j) on face f is eye + t D(i, j) with
 *    t = h / (-n . D): h = n . (eye - P0) (Q8.24 x Q2.30, exact), n . D
 *    from n . fc, n . rs, n . us rounded to Q2.30 (so n . D is off by < 800
 *    units of 2^-30 in 2^39: relative 2e-9 for a ray not grazing the face),
 *    t (Q20.44) to a relative 2^-29 (shade_t: one native division), so P
 *    is off by < 2e-9 of its distance before its rounding to Q16.16
 *    (7.6 um);
 *  - per row, face data (plane, eye height, n . D) and the per-lamp lit
 *    ranges are computed once per run of pixels of one face;
 *  - lamp parts given to lum_part lie within [0, len] of the illum.h lamp;
 *  - levels are computed by shade_level only.
 */
#include "shade.h"
#include "classify.h"
#include "core.h"
#include "display.h"
#include "fw.h"
#include "hw.h"
#include "illum.h"
#include "scene.h"
#include "shadow.h"
#include "view.h"

/* ---- levels -------------------------------------------------------------- */

int shade_level(uint32_t rho, fx_lux e, int32_t exposure, const int64_t *tab)
{
    if (e <= 0 || rho == 0)
        return 0;
    int64_t full = (int64_t)exposure * ((int64_t)1 << 20); /* Q36, < 2^51 */
    if (e >= ((int64_t)1 << 51))
        return 255;                    /* rho e >= 2^51 > full (rho >= 1) */
    int64_t x = (int64_t)rho * e;      /* Q36 lux, exact */
    if (x >= full)
        return 255;
    if (!tab)                          /* gamma 1: floor(255 x / X + 1/2) */
        return (int)((510 * x + full) / (2 * full));
    /* the count of tab[n] <= x (tab increasing), searched within x's bucket */
    const uint8_t *start = (const uint8_t *)(tab + 255);
    int sh = (int)tab[SHADE_TAB_LEN - 1];
    int b = (int)(x >> sh);
    int lo = start[b], hi = b < 255 ? start[b + 1] : 255;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (tab[mid] <= x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* log2(y), y in (0, 1] Q0.62, as Q8.56: exact to 2^-55. */
static int64_t shade_log2(int64_t y)
{
    int e = 2;                       /* y = m 2^-e with m in [1, 2) Q4.60 */
    while (y < ((int64_t)1 << 60)) {
        y <<= 1;
        e++;
    }
    while (y >= ((int64_t)1 << 61)) {
        y >>= 1;
        e--;
    }
    int64_t frac = 0;
    for (int b = 55; b >= 0; b--) {
        y = vw_mul_shr(y, y, 60);    /* [1, 4) */
        if (y >= ((int64_t)1 << 61)) {
            y >>= 1;
            frac |= (int64_t)1 << b;
        }
    }
    return frac - (int64_t)e * ((int64_t)1 << 56);
}

/* 2^z for z <= 0 (Q8.56), as Q0.62. */
static int64_t shade_exp2(int64_t z)
{
    int64_t ip = z >> 56;                          /* floor */
    int64_t f = z - ip * ((int64_t)1 << 56);       /* [0, 1) Q0.56 */
    const int64_t ln2 = 799144290325165979LL;      /* ln 2 in Q0.60 */
    int64_t a = vw_mul_shr(f, ln2, 56);            /* f ln 2, Q0.60 */
    int64_t term = (int64_t)1 << 60, sum = term;
    for (int n = 1; n < 24; n++) {
        term = vw_mul_shr(term, a, 60) / n;
        sum += term;
    }
    /* sum = 2^f in Q1.60, < 2^61; result = sum * 2^(ip + 2) in Q0.62 */
    int sh = (int)(-ip) - 2;
    if (sh < 0)
        return sum << (-sh);
    if (sh > 62)
        return 0;
    return fx_shr_round(sum, sh);
}

void shade_thresholds(int32_t gamma, int32_t exposure, int64_t *tab)
{
    int64_t full = (int64_t)exposure * ((int64_t)1 << 20);
    for (int n = 1; n <= 255; n++) {
        /* level >= n iff x >= ((n - 1/2) / 255)^gamma */
        int64_t y = fx_div_shl(2 * n - 1, 510, 62);
        int64_t z = vw_mul_shr(shade_log2(y), gamma, 16);
        int64_t t = shade_exp2(z);                 /* Q0.62 */
        int64_t th = vw_mul_shr(t, full, 62);
        tab[n - 1] = th; /* x >= th, up to the 1e-15 rounding of t */
    }
    /* buckets of x: 256 of 2^sh each cover [0, full); start[b] = count of
     * thresholds <= b 2^sh */
    int sh = 0;
    while ((full >> sh) >= 256)
        sh++;
    uint8_t *start = (uint8_t *)(tab + 255);
    int c = 0;
    for (int b = 0; b < 256; b++) {
        int64_t xb = (int64_t)b << sh;
        while (c < 255 && tab[c] <= xb)
            c++;
        start[b] = (uint8_t)c;
    }
    tab[SHADE_TAB_LEN - 1] = sh;
}

/* ---- pass 2 ---------------------------------------------------------------- */

struct shade_lamp {     /* per lamp, for the current face */
    int32_t s0, s1;
    int32_t cls;
};

struct shade_face {     /* the current face on the current row */
    int f;
    struct fx_vec n;
    int64_t hq;         /* eye's height over the plane, Q34.30 metres */
    int64_t hqn;        /* hq << hqa, in [2^62, 2^63) */
    int hqa, sd, tsh;   /* t = (hqn / (den >> sd)) << tsh (>> -tsh) */
    int64_t base, nrs;  /* n . D = base + k nrs, units of 2^-30 */
    const uint16_t *rgb;
};

static void shade_face_set(struct fw *fw, const struct vw_view *v, int f, int64_t m,
                           struct shade_face *sf, struct shade_lamp *lamps, unsigned nl)
{
    struct scn_face *fc = scn_face(fw, (unsigned)f);
    struct scn_object *o = scn_object(fw, fc->object);
    struct scn_plane pl;
    struct fx_vec rel;
    scn_plane(fw, (unsigned)f, &pl);
    vw_rel_mm(v, scn_vertex(fw, o, scn_face_verts(fc)[0]), &rel);
    sf->f = f;
    sf->n = pl.n;
    int64_t h = -fx_dot(&pl.n, &rel);
    sf->hq = fx_shr_round(h, 24);
    if (sf->hq < 1)
        sf->hq = 1;
    int64_t nfc = fx_shr_round(fx_dot(&pl.n, &v->fc), 30);
    int64_t nus = fx_shr_round(fx_dot(&pl.n, &v->us), 30);
    sf->nrs = fx_shr_round(fx_dot(&pl.n, &v->rs), 30);
    sf->base = 512 * nfc + m * nus;
    sf->hqa = __builtin_clzll((uint64_t)sf->hq) - 1;
    sf->hqn = sf->hq << sf->hqa;
    sf->sd = -1; /* divisor scale: set at the first pixel */
    sf->rgb = o->rgb;
    for (unsigned l = 0; l < nl; l++)
        lamps[l].cls = (int32_t)cls_face(fw, l, (unsigned)f, &lamps[l].s0, &lamps[l].s1);
}

/* t = hq 2^44 / den (Q20.44) in one native division: hq normalised to
 * [2^62, 2^63), den scaled to about 2^31 (chosen at the face's first pixel
 * on the row, again when den grows past 2^33 of the scale).  Relative
 * error < 2^-29 (den's scaling 2^-31, the quotient's >= 31 bits). */
static int64_t shade_t(struct shade_face *sf, int64_t den)
{
    int64_t dn = 0;
    if (sf->sd >= 0) {
        dn = sf->sd ? (den + ((int64_t)1 << (sf->sd - 1))) >> sf->sd : den;
        if (dn >= ((int64_t)1 << 33))
            sf->sd = -1;
    }
    if (sf->sd < 0) {
        int bits = 64 - __builtin_clzll((uint64_t)den);
        sf->sd = bits > 31 ? bits - 31 : 0;
        sf->tsh = 44 - sf->hqa - sf->sd;
        dn = sf->sd ? (den + ((int64_t)1 << (sf->sd - 1))) >> sf->sd : den;
    }
    if (dn < 1)
        dn = 1;
    uint64_t q = (uint64_t)sf->hqn / (uint64_t)dn;
    if (sf->tsh >= 0)
        return (int64_t)(q << sf->tsh);
    return (int64_t)((q + ((uint64_t)1 << (-sf->tsh - 1))) >> -sf->tsh);
}

/* eye + d t in Q16.16 (d from vw_ray, t Q20.44), within +-2^30 of Q8.24 of
 * the eye (64 m) */
static int32_t shade_at(int32_t eye, int64_t d, int64_t tau)
{
    int64_t rel = vw_mul_shr(d, tau, 50); /* Q8.24 */
    if (rel > ((int64_t)1 << 30))
        rel = (int64_t)1 << 30;
    if (rel < -((int64_t)1 << 30))
        rel = -((int64_t)1 << 30);
    return eye + (int32_t)fx_shr_round(rel, 8);
}

void shade_pass2(struct fw *fw)
{
    struct scn_scene *sc = scn_get(fw);
    const struct vw_view *v = vw_get(fw);
    unsigned nl = sc->nlamps;
    enum lum_mode mode = (fw->switches & HW_SW_SHADING_PAPER) ? LUM_PAPER : LUM_EXACT;
    int noshadows = (fw->switches & HW_SW_NO_SHADOWS) != 0;
    /* per frame: lamps in illum.h form, thresholds */
    uint32_t lw = (uint32_t)(sizeof(struct lum_lamp) / 2);
    core_ix llix = core_alloc(&fw->core, CORE_FRAME, lw * (nl ? nl : 1), "pass 2 lamps");
    struct lum_lamp *ll = (struct lum_lamp *)core_ptr(&fw->core, llix);
    for (unsigned l = 0; l < nl; l++) {
        const struct scn_lamp *la = scn_lamp(fw, l);
        lum_lamp_init(&ll[l], &la->q1, &la->q2, la->intensity);
    }
    const int64_t *tab = 0;
    if (sc->gamma != FX_LEN_ONE) {
        core_ix tix = core_alloc(&fw->core, CORE_FRAME, 4 * SHADE_TAB_LEN + 2,
                                 "pass 2 level thresholds");
        int64_t *t = (int64_t *)vw_align64(core_ptr(&fw->core, tix));
        shade_thresholds(sc->gamma, sc->exposure, t);
        tab = t;
    }
    uint16_t bg0 = (uint16_t)(sc->background[0] << 8 | sc->background[1]);
    uint16_t bg1 = sc->background[2];
    fx_lux ambient = (fx_lux)sc->ambient * 256; /* Q16.16 -> Q40.24 */
    for (int j = 0; j < HW_DSP_HEIGHT; j++) {
        /* one line of 1024 words: the faces are read into its upper half,
         * pixel i's colour goes to words 2i, 2i+1 -- which only ever
         * overwrites faces of pixels already done (512 + i' <= 2i + 1
         * means i' <= i) */
        core_ix cix = core_alloc(&fw->core, CORE_LINE, 2 * HW_DSP_WIDTH, "pass 2 line");
        core_ix fix = (core_ix)(cix + HW_DSP_WIDTH);
        core_ix lix = core_alloc(&fw->core, CORE_LINE,
                                 (uint32_t)(sizeof(struct shade_lamp) / 2) * (nl ? nl : 1),
                                 "pass 2 lamp ranges");
        uint16_t *fline = (uint16_t *)core_ptr(&fw->core, fix);
        uint16_t *cline = (uint16_t *)core_ptr(&fw->core, cix);
        struct shade_lamp *lamps = (struct shade_lamp *)core_ptr(&fw->core, lix);
        dsp_read_faces(j, fix);
        if (!noshadows)
            shd_line(fw, j);
        int64_t m = 511 - 2 * j;
        struct shade_face sf;
        sf.f = -1;
        for (int i = 0; i < HW_DSP_WIDTH; i++) {
            unsigned fn = fline[i]; /* read before cline[2i], cline[2i+1] */
            if (fn == 0 || fn > sc->nfaces) {
                cline[2 * i] = bg0;
                cline[2 * i + 1] = bg1;
                continue;
            }
            int f = (int)fn - 1;
            if (f != sf.f)
                shade_face_set(fw, v, f, m, &sf, lamps, nl);
            /* the point on the face */
            int64_t k = 2 * i - 511;
            int64_t den = -(sf.base + k * sf.nrs);
            /* a ray grazing the face (pass 1 gave it the pixel by rounding):
             * keep t bounded so every number below stays in range */
            if (den < (sf.hq >> 17) + 1)
                den = (sf.hq >> 17) + 1;
            int64_t tau = shade_t(&sf, den); /* t, Q20.44 */
            int64_t d[3];
            vw_ray(v, i, j, d);
            struct fx_vec p;
            p.x = shade_at(v->eye.x, d[0], tau);
            p.y = shade_at(v->eye.y, d[1], tau);
            p.z = shade_at(v->eye.z, d[2], tau);
            fx_lux e[3] = {ambient, ambient, ambient};
            int pen = 0, could = 0, hidden = 0;
            for (unsigned l = 0; l < nl; l++) {
                if (lamps[l].cls == CLS_C || lamps[l].s1 <= lamps[l].s0)
                    continue;
                struct shd_part parts[SHD_MAX_PARTS];
                int np;
                enum shd_state st;
                if (noshadows) {
                    parts[0].s0 = lamps[l].s0;
                    parts[0].s1 = lamps[l].s1;
                    np = 1;
                    st = SHD_LIT;
                } else {
                    st = shd_visible(fw, l, (unsigned)f, i, &p, parts, &np);
                }
                if (st == SHD_DARK)
                    continue;
                could++;
                if (st == SHD_PENUMBRA)
                    pen = 1;
                if (st == SHD_UMBRA)
                    hidden++;
                if (np <= 0)
                    continue;
                struct lum_point pt;
                lum_point_init(&pt, &ll[l], &p, &sf.n);
                fx_lux el = 0;
                for (int q = 0; q < np && q < SHD_MAX_PARTS; q++) {
                    int32_t s0 = parts[q].s0 < 0 ? 0 : parts[q].s0;
                    int32_t s1 = parts[q].s1 > ll[l].len ? ll[l].len : parts[q].s1;
                    if (s1 > s0)
                        el += lum_part(&pt, &ll[l], s0, s1, mode);
                }
                if (el > ((fx_lux)1 << 46))
                    el = (fx_lux)1 << 46; /* 4e6 lux: saturates every level */
                const uint16_t *lc = scn_lamp(fw, l)->rgb;
                for (int c = 0; c < 3; c++)
                    e[c] += (el * lc[c]) >> 12;
            }
            if (pen)
                fw->pixels_penumbra++;
            else if (could > 0 && hidden == could)
                fw->pixels_umbra++;
            else
                fw->pixels_lit++;
            int lv[3];
            for (int c = 0; c < 3; c++)
                lv[c] = shade_level(sf.rgb[c], e[c], sc->exposure, tab);
            cline[2 * i] = (uint16_t)(lv[0] << 8 | lv[1]);
            cline[2 * i + 1] = (uint16_t)lv[2];
        }
        dsp_write_rgb(j, cix);
        core_release(&fw->core, CORE_LINE);
    }
}
