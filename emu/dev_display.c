/*
 * dev_display.c -- the display device, a reconstruction of the Graphica
 * M508R (docs/display.md): 512 x 512 pixels, planes R, G, B of 8 bits, its
 * own frame memory outside core, driven through five registers (CSR, X, Y,
 * MASK, DATA) in the manner of the IKONAS and Grinnell frame buffers.
 *
 * Invariants:
 *  - csr holds only AUTOINC and FMT bits; mask only R|G|B.
 *  - X and Y hold whatever was written (16 bits); a pixel access with
 *    X >= 512 or Y >= 512 touches nothing, reads 0 and counts in
 *    range_errors, not in reads/writes.  Auto-increment steps X, and from
 *    X >= 511 to X = 0, Y + 1 (so a stream past row 511 goes out of range).
 *  - reads/writes count pixels (an RGB2 pixel is two words, one count).
 *  - dirty_row is the one row with changes not yet announced; it is
 *    announced as soon as the address leaves it (auto-increment into the
 *    next row, a write of Y), at erase, at a phase change and at halt.
 *  - dsp_dma_run (the machine's DMA fast path) makes exactly the accesses
 *    dsp_in/dsp_out would make word by word: same counters, same steps,
 *    same notifications, each word one machine event counted before it.
 */
#include <string.h>

#include "machine.h"

#define DSP_FMT(d) ((d)->csr & HW_DSP_CSR_FMT_MASK)

static const struct mach_reg dsp_regs[] = {
    MREG("CSR", dsp.csr, 0),
    MREG("X", dsp.x, 0),
    MREG("Y", dsp.y, 0),
    MREG("MASK", dsp.mask, 0),
    MREG("HALF", dsp.half, 0),
    MREG("LATCH_RG", dsp.latch_rg, 0),
    MREG("LATCH_B", dsp.latch_b, 0),
    MREG("FRAME", dsp.frame, MREG_RO),
    MREG("READS", dsp.reads, MREG_RO),
    MREG("WRITES", dsp.writes, MREG_RO),
    MREG("ERASES", dsp.erases, MREG_RO),
    MREG("RANGE_ERRORS", dsp.range_errors, MREG_RO),
    MREG("LINE_NOTES", dsp.line_notes, MREG_RO),
    MREG_END};

/* --- observers ----------------------------------------------------------------- */

const uint8_t *dsp_frame(const struct machine *m)
{
    return m->dsp.fb;
}

unsigned dsp_frames(const struct machine *m)
{
    return m->dsp.frame;
}

int dsp_frame_open(const struct machine *m)
{
    return m->dsp.frame_open;
}

int dsp_listen(struct machine *m, const struct dsp_listener *l)
{
    if (m->dsp.nlis >= DSP_LISTENERS)
        return -1;
    m->dsp.lis[m->dsp.nlis++] = *l;
    return 0;
}

static void dsp_note_line(struct machine *m, int y)
{
    struct dsp_state *d = &m->dsp;
    uint32_t i;
    d->line_notes++;
    for (i = 0; i < d->nlis; i++)
        if (d->lis[i].line)
            d->lis[i].line(d->lis[i].ctx, y);
}

void dsp_flush(struct machine *m)
{
    struct dsp_state *d = &m->dsp;
    if (d->dirty_row >= 0) {
        int y = d->dirty_row;
        d->dirty_row = -1;
        dsp_note_line(m, y);
    }
}

/* The address moved: announce the row it left, if changed. */
static void dsp_moved(struct machine *m)
{
    struct dsp_state *d = &m->dsp;
    if (d->dirty_row >= 0 && d->y != (uint16_t)d->dirty_row)
        dsp_flush(m);
}

void dsp_phase(struct machine *m, uint16_t phase)
{
    struct dsp_state *d = &m->dsp;
    uint32_t i;
    dsp_flush(m);
    if (phase == HW_PH_PASS1 && !d->frame_open) {
        d->frame++;
        d->frame_open = 1;
        for (i = 0; i < d->nlis; i++)
            if (d->lis[i].frame_begin)
                d->lis[i].frame_begin(d->lis[i].ctx, d->frame);
    } else if (phase == HW_PH_DONE && d->frame_open) {
        d->frame_open = 0;
        for (i = 0; i < d->nlis; i++)
            if (d->lis[i].frame_end)
                d->lis[i].frame_end(d->lis[i].ctx, d->frame, 1);
    }
}

void dsp_halt(struct machine *m, int complete)
{
    struct dsp_state *d = &m->dsp;
    uint32_t i;
    dsp_flush(m);
    if (d->frame_open) {
        d->frame_open = 0;
        for (i = 0; i < d->nlis; i++)
            if (d->lis[i].frame_end)
                d->lis[i].frame_end(d->lis[i].ctx, d->frame, complete);
    }
}

/* --- pixels ----------------------------------------------------------------------- */

static uint8_t *dsp_pixel(struct dsp_state *d)
{
    if (d->x >= HW_DSP_WIDTH || d->y >= HW_DSP_HEIGHT)
        return NULL;
    return d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
}

static void dsp_step(struct machine *m)
{
    struct dsp_state *d = &m->dsp;
    if (!(d->csr & HW_DSP_CSR_AUTOINC))
        return;
    if (d->x >= HW_DSP_WIDTH - 1) {
        d->x = 0;
        d->y++;
        dsp_moved(m);
    } else {
        d->x++;
    }
}

static void dsp_put(struct machine *m, uint8_t r, uint8_t g, uint8_t b, unsigned planes)
{
    struct dsp_state *d = &m->dsp;
    uint8_t *p = dsp_pixel(d);
    if (!p) {
        d->range_errors++;
    } else {
        unsigned changed = 0;
        d->writes++;
        if (planes & HW_DSP_R) { changed |= p[0] ^ r; p[0] = r; }
        if (planes & HW_DSP_G) { changed |= p[1] ^ g; p[1] = g; }
        if (planes & HW_DSP_B) { changed |= p[2] ^ b; p[2] = b; }
        if (changed && d->dirty_row != d->y) {
            dsp_flush(m);
            d->dirty_row = d->y;
        }
    }
    dsp_step(m);
}

/* Read the addressed pixel (zeros out of range) and count it. */
static const uint8_t *dsp_get(struct dsp_state *d)
{
    static const uint8_t zero[3];
    const uint8_t *p = dsp_pixel(d);
    if (!p) {
        d->range_errors++;
        return zero;
    }
    d->reads++;
    return p;
}

static void dsp_erase(struct machine *m)
{
    struct dsp_state *d = &m->dsp;
    unsigned y, x, c;
    dsp_flush(m);
    d->erases++;
    for (y = 0; y < HW_DSP_HEIGHT; y++) {
        uint8_t *row = d->fb + (size_t)y * DSP_STRIDE;
        unsigned changed = 0;
        for (c = 0; c < 3; c++) {
            if (!(d->mask & (1u << c)))
                continue;
            for (x = 0; x < HW_DSP_WIDTH; x++) {
                changed |= row[x * 3 + c];
                row[x * 3 + c] = 0;
            }
        }
        if (changed)
            dsp_note_line(m, (int)y);
    }
}

static int dsp_reserved(struct machine *m)
{
    mach_fault(m, MACH_FAULT_DEVICE,
               "machine fault: display: DATA access with the reserved format 3 in the CSR");
    return MST_FAULT;
}

/* --- registers -------------------------------------------------------------------- */

static int dsp_reset(struct machine *m)
{
    struct dsp_state *d = &m->dsp;
    uint8_t *fb = d->fb;
    memset(d, 0, sizeof *d);
    d->fb = fb;
    memset(fb, 0, (size_t)HW_DSP_HEIGHT * DSP_STRIDE);
    d->mask = HW_DSP_R | HW_DSP_G | HW_DSP_B;
    d->dirty_row = -1;
    return MST_OK;
}

static int dsp_in(struct machine *m, uint16_t port, uint16_t *val)
{
    struct dsp_state *d = &m->dsp;
    const uint8_t *p;
    switch (port) {
    case HW_DSP_CSR: *val = (uint16_t)(d->csr | HW_DSP_CSR_READY); return MST_OK;
    case HW_DSP_X: *val = d->x; return MST_OK;
    case HW_DSP_Y: *val = d->y; return MST_OK;
    case HW_DSP_MASK: *val = d->mask; return MST_OK;
    case HW_DSP_DATA:
        switch (DSP_FMT(d)) {
        case HW_DSP_FMT_RG16:
            p = dsp_get(d);
            *val = (uint16_t)(p[0] << 8 | p[1]);
            dsp_step(m);
            return MST_OK;
        case HW_DSP_FMT_RGB2:
            if (!d->half) {
                p = dsp_get(d);
                d->latch_rg = (uint16_t)(p[0] << 8 | p[1]);
                d->latch_b = p[2];
                d->half = 1;
                *val = d->latch_rg;
            } else {
                d->half = 0;
                *val = d->latch_b;
                dsp_step(m);
            }
            return MST_OK;
        case HW_DSP_FMT_PLANE:
            p = dsp_get(d);
            *val = (d->mask & HW_DSP_R) ? p[0] : (d->mask & HW_DSP_G) ? p[1]
                 : (d->mask & HW_DSP_B) ? p[2] : 0;
            dsp_step(m);
            return MST_OK;
        default:
            return dsp_reserved(m);
        }
    default:
        return MST_NXP;
    }
}

static int dsp_out(struct machine *m, uint16_t port, uint16_t val)
{
    struct dsp_state *d = &m->dsp;
    switch (port) {
    case HW_DSP_CSR:
        d->csr = val & (HW_DSP_CSR_AUTOINC | HW_DSP_CSR_FMT_MASK);
        d->half = 0;
        if (val & HW_DSP_CSR_ERASE)
            dsp_erase(m);
        return MST_OK;
    case HW_DSP_X: d->x = val; d->half = 0; return MST_OK;
    case HW_DSP_Y: d->y = val; d->half = 0; dsp_moved(m); return MST_OK;
    case HW_DSP_MASK: d->mask = val & (HW_DSP_R | HW_DSP_G | HW_DSP_B); return MST_OK;
    case HW_DSP_DATA:
        switch (DSP_FMT(d)) {
        case HW_DSP_FMT_RG16:
            dsp_put(m, (uint8_t)(val >> 8), (uint8_t)val, 0,
                    d->mask & (HW_DSP_R | HW_DSP_G));
            return MST_OK;
        case HW_DSP_FMT_RGB2:
            if (!d->half) {
                d->latch_rg = val;
                d->half = 1;
            } else {
                d->half = 0;
                d->latch_b = val & 0xFF;
                dsp_put(m, (uint8_t)(d->latch_rg >> 8), (uint8_t)d->latch_rg,
                        (uint8_t)val, d->mask);
            }
            return MST_OK;
        case HW_DSP_FMT_PLANE:
            dsp_put(m, (uint8_t)val, (uint8_t)val, (uint8_t)val, d->mask);
            return MST_OK;
        default:
            return dsp_reserved(m);
        }
    default:
        return MST_NXP;
    }
}

/* --- the DMA fast path ---------------------------------------------------------
 * Called by machine.c's DMA on the DATA port instead of one port dispatch a
 * word: up to n words in RG16 (either direction) or RGB2, each counted as a
 * machine event (m->clk.events) just before its access, as mach_tick does.
 * It stops before the event on which the machine has work (m->tick_next:
 * the serial service, the event limit), which machine.c then makes through
 * the ordinary port path, and does nothing for the other formats.  Returns
 * the words done.  (Declared here and in machine.c: the one caller.) */
uint32_t dsp_dma_run(struct machine *m, int out, uint16_t *w, uint32_t n);
uint32_t dsp_dma_run(struct machine *m, int out, uint16_t *w, uint32_t n)
{
    struct dsp_state *d = &m->dsp;
    unsigned fmt = DSP_FMT(d);
    uint32_t i;
    if (fmt != HW_DSP_FMT_RG16 && fmt != HW_DSP_FMT_RGB2)
        return 0;
    for (i = 0; i < n; i++) {
        const uint8_t *p;
        uint16_t v;
        if (m->clk.events + 1 >= m->tick_next)
            break;
        if ((d->csr & HW_DSP_CSR_AUTOINC) && d->x < HW_DSP_WIDTH - 1 && d->y < HW_DSP_HEIGHT &&
            (fmt == HW_DSP_FMT_RG16 || !d->half)) {
            /* whole pixels inside a row (X stays below 511), within the
             * words left and the events before the machine's next work */
            uint32_t wpp = fmt == HW_DSP_FMT_RG16 ? 1 : 2, k = HW_DSP_WIDTH - 1 - d->x;
            uint64_t room = (m->tick_next - m->clk.events - 1) / wpp;
            if ((n - i) / wpp < k)
                k = (n - i) / wpp;
            if (room < k)
                k = (uint32_t)room;
            if (k > 0) {
                uint8_t *q = d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
                unsigned pl = fmt == HW_DSP_FMT_RG16 ? d->mask & (HW_DSP_R | HW_DSP_G) : d->mask;
                for (uint32_t j = 0; j < k; j++, q += 3) {
                    m->clk.events += wpp;
                    if (!out) {
                        d->reads++;
                        d->latch_rg = (uint16_t)(q[0] << 8 | q[1]);
                        w[i++] = d->latch_rg;
                        if (wpp == 2) {
                            d->latch_b = q[2];
                            w[i++] = d->latch_b;
                        }
                    } else {
                        uint16_t rg = w[i++];
                        unsigned changed = 0;
                        d->writes++;
                        if (pl & HW_DSP_R) { changed |= q[0] ^ (uint8_t)(rg >> 8); q[0] = (uint8_t)(rg >> 8); }
                        if (pl & HW_DSP_G) { changed |= q[1] ^ (uint8_t)rg; q[1] = (uint8_t)rg; }
                        if (wpp == 2) {
                            uint8_t b = (uint8_t)w[i++];
                            d->latch_rg = rg;
                            d->latch_b = b;
                            if (pl & HW_DSP_B) { changed |= q[2] ^ b; q[2] = b; }
                        }
                        if (changed && d->dirty_row != d->y) {
                            d->x = (uint16_t)(d->x + j); /* where the word-by-word path is */
                            dsp_flush(m);
                            d->dirty_row = d->y;
                            d->x = (uint16_t)(d->x - j);
                        }
                    }
                }
                d->x = (uint16_t)(d->x + k);
                i--; /* the loop's i++ */
                continue;
            }
        }
        m->clk.events++;
        if ((d->csr & HW_DSP_CSR_AUTOINC) && d->x < HW_DSP_WIDTH - 1 && d->y < HW_DSP_HEIGHT) {
            /* inside a row: dsp_put / dsp_get and a step of X, inline */
            uint8_t *q = d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
            unsigned changed = 0, pl;
            if (!out) {
                if (fmt == HW_DSP_FMT_RG16) {
                    d->reads++;
                    w[i] = (uint16_t)(q[0] << 8 | q[1]);
                    d->x++;
                } else if (!d->half) {
                    d->reads++;
                    d->latch_rg = (uint16_t)(q[0] << 8 | q[1]);
                    d->latch_b = q[2];
                    d->half = 1;
                    w[i] = d->latch_rg;
                } else {
                    d->half = 0;
                    w[i] = d->latch_b;
                    d->x++;
                }
                continue;
            }
            v = w[i];
            if (fmt == HW_DSP_FMT_RGB2 && !d->half) {
                d->latch_rg = v;
                d->half = 1;
                continue;
            }
            d->writes++;
            if (fmt == HW_DSP_FMT_RG16) {
                pl = d->mask & (HW_DSP_R | HW_DSP_G);
                if (pl & HW_DSP_R) { changed |= q[0] ^ (uint8_t)(v >> 8); q[0] = (uint8_t)(v >> 8); }
                if (pl & HW_DSP_G) { changed |= q[1] ^ (uint8_t)v; q[1] = (uint8_t)v; }
            } else {
                uint16_t rg = d->latch_rg;
                d->half = 0;
                d->latch_b = v & 0xFF;
                pl = d->mask;
                if (pl & HW_DSP_R) { changed |= q[0] ^ (uint8_t)(rg >> 8); q[0] = (uint8_t)(rg >> 8); }
                if (pl & HW_DSP_G) { changed |= q[1] ^ (uint8_t)rg; q[1] = (uint8_t)rg; }
                if (pl & HW_DSP_B) { changed |= q[2] ^ (uint8_t)v; q[2] = (uint8_t)v; }
            }
            if (changed && d->dirty_row != d->y) {
                dsp_flush(m);
                d->dirty_row = d->y;
            }
            d->x++;
            continue;
        }
        if (out) {
            v = w[i];
            if (fmt == HW_DSP_FMT_RG16) {
                dsp_put(m, (uint8_t)(v >> 8), (uint8_t)v, 0, d->mask & (HW_DSP_R | HW_DSP_G));
            } else if (!d->half) {
                d->latch_rg = v;
                d->half = 1;
            } else {
                d->half = 0;
                d->latch_b = v & 0xFF;
                dsp_put(m, (uint8_t)(d->latch_rg >> 8), (uint8_t)d->latch_rg, (uint8_t)v,
                        d->mask);
            }
        } else if (fmt == HW_DSP_FMT_RG16) {
            p = dsp_get(d);
            w[i] = (uint16_t)(p[0] << 8 | p[1]);
            dsp_step(m);
        } else if (!d->half) {
            p = dsp_get(d);
            d->latch_rg = (uint16_t)(p[0] << 8 | p[1]);
            d->latch_b = p[2];
            d->half = 1;
            w[i] = d->latch_rg;
        } else {
            d->half = 0;
            w[i] = d->latch_b;
            dsp_step(m);
        }
    }
    return i;
}

static int dsp_halt_dev(struct machine *m)
{
    dsp_halt(m, m->exit_code == MACH_EXIT_OK);
    return MST_OK;
}

const struct mach_dev dev_display = {
    "DSP", HW_DSP_CSR, 8, dsp_regs, dsp_reset, dsp_in, dsp_out, dsp_halt_dev, NULL, NULL};
