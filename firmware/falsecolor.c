/*
 * falsecolor.c -- the false-colour view (see falsecolor.h).
 *
 * Invariants: the state's two rows hold, for row j - 1 (row j & 1 ^ 1) and
 * row j so far (row j & 1), each pixel's face (FC_FACE_NONE where there is
 * none) and band; every pixel of a row goes through fc_pixel before the
 * next row begins.  Colours come only from fc_ramp and the constants here.
 */
#include "falsecolor.h"
#include "core.h"
#include "fw.h"
#include "hw.h"
#include "io.h"
#include "scene.h"

struct fc_state {
    int32_t scale;                  /* S, lux Q16.16 */
    uint16_t n, pad;                /* N */
    uint16_t face[2][HW_DSP_WIDTH];
    uint8_t band[2][HW_DSP_WIDTH];
};

/* navy .. yellow: CIELAB L* 17 + 73 k/63, hue 300 - 200 k/63 degrees,
 * chroma 50 - 22 sin(pi k/63) + 50 (k/63)^3 brought into the sRGB gamut,
 * rounded; the luminance rises strictly from each colour to the next */
static const uint8_t fc_ramp_rgb[FC_RAMP_N][3] = {
    {28, 32, 105}, {20, 37, 109}, {9, 41, 112}, {0, 45, 113}, {1, 50, 112}, {0, 53, 112},
    {1, 57, 112}, {0, 60, 112}, {1, 64, 113}, {2, 67, 114}, {0, 70, 115}, {2, 74, 116},
    {0, 77, 118}, {2, 80, 119}, {1, 83, 121}, {2, 87, 122}, {3, 90, 124}, {1, 93, 126},
    {2, 97, 127}, {1, 100, 129}, {3, 103, 130}, {1, 106, 132}, {3, 110, 134}, {1, 113, 135},
    {3, 116, 137}, {1, 120, 138}, {3, 123, 140}, {5, 127, 141}, {2, 130, 142}, {3, 134, 143},
    {5, 137, 144}, {1, 141, 145}, {3, 144, 146}, {1, 148, 147}, {4, 151, 147}, {3, 155, 147},
    {3, 158, 147}, {4, 162, 146}, {17, 166, 145}, {26, 169, 144}, {34, 172, 143}, {41, 176, 141},
    {48, 179, 139}, {55, 183, 137}, {62, 186, 134}, {70, 190, 131}, {77, 193, 128}, {84, 196, 124},
    {92, 199, 120}, {100, 202, 115}, {108, 205, 110}, {116, 208, 105}, {125, 211, 99}, {133, 214, 92},
    {142, 217, 85}, {152, 219, 77}, {162, 222, 68}, {172, 224, 59}, {182, 226, 47}, {193, 228, 32},
    {205, 229, 3}, {217, 230, 2}, {230, 231, 1}, {242, 231, 2},
};

/* 5 x 7 glyphs, a byte a row (bit 4 the left column): 0-9 . l u x */
static const uint8_t fc_font[14][7] = {
    {14, 17, 19, 21, 25, 17, 14}, {4, 12, 4, 4, 4, 4, 14},     {14, 17, 1, 2, 4, 8, 31},
    {31, 2, 4, 2, 1, 17, 14},     {2, 6, 10, 18, 31, 2, 2},    {31, 16, 30, 1, 1, 17, 14},
    {6, 8, 16, 30, 17, 17, 14},   {31, 1, 2, 4, 8, 8, 8},      {14, 17, 17, 14, 17, 17, 14},
    {14, 17, 17, 15, 1, 2, 12},   {0, 0, 0, 0, 0, 12, 12},     {12, 4, 4, 4, 4, 4, 14},
    {0, 0, 17, 17, 17, 19, 13},   {0, 0, 17, 10, 4, 10, 17},
};

#define FC_BOX 0x2020u  /* the legend's grey, R<<8|G (B the same) */
#define FC_INK 0xF0F0u  /* its text and ticks */

core_ix fc_setup(struct fw *fw)
{
    uint16_t n = io_dial(HW_DIAL_FC_CONTOURS);
    if (n > FC_CONTOURS_MAX) {
        io_puts(IO_CONSOLE, "false colour: at most 20 isolux lines\n");
        hw_halt(HW_HALT_USAGE);
    }
    core_ix ix = core_alloc(&fw->core, CORE_FRAME, (uint32_t)(sizeof(struct fc_state) / 2),
                            "false colour rows");
    struct fc_state *s = (struct fc_state *)core_ptr(&fw->core, ix);
    s->scale = (int32_t)((uint32_t)io_dial(HW_DIAL_FC_SCALE_HI) << 16 | io_dial(HW_DIAL_FC_SCALE_LO));
    if (s->scale <= 0)
        s->scale = scn_get(fw)->exposure;
    s->n = n;
    for (int r = 0; r < 2; r++)
        for (int i = 0; i < HW_DSP_WIDTH; i++)
            s->face[r][i] = FC_FACE_NONE;
    return ix;
}

void fc_ramp(int64_t t, uint8_t *rgb)
{
    int k = t <= 0 ? 0 : t >= ((int64_t)1 << 20) ? FC_RAMP_N - 1 : (int)((t * FC_RAMP_N) >> 20);
    for (int c = 0; c < 3; c++)
        rgb[c] = fc_ramp_rgb[k][c];
}

void fc_pixel(struct fw *fw, core_ix st, int j, int i, unsigned f, fx_lux e, uint16_t *out)
{
    struct fc_state *s = (struct fc_state *)core_ptr(&fw->core, st);
    int cur = j & 1;
    s->face[cur][i] = (uint16_t)f;
    if (f == FC_FACE_NONE)
        return;
    /* t = E / S in Q20 */
    int64_t t = e <= 0 ? 0 : fx_div_shl(e, (int64_t)s->scale << 8, 20);
    if (t > ((int64_t)1 << 20))
        t = (int64_t)1 << 20;
    unsigned b = (unsigned)((t * s->n) >> 20);
    s->band[cur][i] = (uint8_t)b;
    uint8_t rgb[3] = {0, 0, 0};
    if (!s->n || !((i > 0 && s->face[cur][i - 1] == f && s->band[cur][i - 1] != b) ||
                   (j > 0 && s->face[cur ^ 1][i] == f && s->band[cur ^ 1][i] != b)))
        fc_ramp(t, rgb);
    out[0] = (uint16_t)(rgb[0] << 8 | rgb[1]);
    out[1] = rgb[2];
}

int fc_label(int32_t v, int d, char *buf)
{
    int64_t p = 1;
    for (int k = 0; k < d; k++)
        p *= 10;
    int64_t x = ((int64_t)v * p + 32768) >> 16;
    char tmp[24];
    int n = 0;
    for (int k = 0; k <= d || x; k++) {
        tmp[n++] = (char)('0' + x % 10);
        x /= 10;
        if (k + 1 == d)
            tmp[n++] = '.';
    }
    int len = 0;
    while (n > 0)
        buf[len++] = tmp[--n];
    if (d > 0) {
        while (buf[len - 1] == '0')
            len--;
        if (buf[len - 1] == '.')
            len--;
    }
    buf[len] = 0;
    return len;
}

/* The glyph of character ch. */
static const uint8_t *fc_glyph(char ch)
{
    if (ch >= '0' && ch <= '9')
        return fc_font[ch - '0'];
    return fc_font[ch == '.' ? 10 : ch == 'l' ? 11 : ch == 'u' ? 12 : 13];
}

/* Row r (0..6) of text s at column x of line. */
static void fc_text(uint16_t *line, int x, int r, const char *s)
{
    for (; *s; s++, x += 6) {
        uint8_t bits = fc_glyph(*s)[r];
        for (int c = 0; c < 5; c++)
            if (bits & (16 >> c)) {
                line[2 * (x + c)] = FC_INK;
                line[2 * (x + c) + 1] = FC_INK & 0xFF;
            }
    }
}

void fc_legend_row(struct fw *fw, core_ix st, int j, uint16_t *line)
{
    if (j >= FC_LEGEND_H)
        return;
    const struct fc_state *s = (const struct fc_state *)core_ptr(&fw->core, st);
    for (int i = 0; i < FC_LEGEND_W; i++) {
        line[2 * i] = FC_BOX;
        line[2 * i + 1] = FC_BOX & 0xFF;
    }
    if (j >= 5 && j < 12)
        fc_text(line, 6, j - 5, "lux");
    int y = j - FC_BAR_TOP;
    if (y >= 0 && y < FC_BAR_H) {
        /* E at the bar's row centres, S at the top: t = (2 (H - 1 - y) + 1) / 2H */
        int64_t t = ((int64_t)(2 * (FC_BAR_H - 1 - y) + 1) << 20) / (2 * FC_BAR_H);
        int64_t tu = ((int64_t)(2 * (FC_BAR_H - y) + 1) << 20) / (2 * FC_BAR_H);
        uint8_t rgb[3];
        fc_ramp(t, rgb);
        int tick = s->n && y > 0 && ((t * s->n) >> 20) != ((tu * s->n) >> 20);
        for (int i = 6; i < 18; i++) {
            line[2 * i] = tick ? 0 : (uint16_t)(rgb[0] << 8 | rgb[1]);
            line[2 * i + 1] = tick ? 0 : rgb[2];
        }
        for (int i = 18; tick && i < 22; i++) {
            line[2 * i] = FC_INK;
            line[2 * i + 1] = FC_INK & 0xFF;
        }
    }
    /* the values: level k of nd beside the bar where its line is */
    int nd = s->n ? s->n : 1;
    int32_t step = (int32_t)(s->scale / nd);
    int d = step >= (100 << 16) ? 0 : step >= (10 << 16) ? 1 : step >= (1 << 16) ? 2 : 3;
    for (int k = 0; k <= nd; k++) {
        int yk = FC_BAR_TOP + FC_BAR_H - (k * FC_BAR_H + nd / 2) / nd;
        if (j >= yk - 3 && j < yk + 4) {
            char buf[24];
            fc_label((int32_t)(((int64_t)s->scale * k + nd / 2) / nd), d, buf);
            fc_text(line, 24, j - (yk - 3), buf);
        }
    }
}
