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
 *  - dpy_dma (the device's DMA fast path, mach_dev.dma) makes exactly the
 *    accesses dpy_in/dpy_out would make word by word: same frame memory, counters,
 *    X/Y, latches and half flip-flop, same notifications (the same rows, in
 *    the same order, with the state a listener sees), each word one machine
 *    event counted before it, stopping at the same word for the machine's
 *    work.  A run of pixels inside a row moves as one block that sets the
 *    counters once, to the values the words leave (and mid-way, where a
 *    listener may be called); tests/test_display.c compares it with the
 *    words one by one.
 */
#include <errno.h>
#include <string.h>
#include <sys/mman.h>

#include "dev_display.h"
#include "machine.h"

#define DPY_FB_BYTES ((size_t)HW_DSP_HEIGHT * DPY_STRIDE)

struct dpy {
    uint8_t *fb;              /* HW_DSP_WIDTH * HW_DSP_HEIGHT * 3, RGB row-major */
    uint16_t csr;             /* AUTOINC | FMT bits as written */
    uint16_t x, y, mask;
    uint16_t half;            /* RGB2: 1 after the first word of a pixel */
    uint16_t latch_rg, latch_b;
    int32_t dirty_row;        /* row with unannounced changes, -1: none */
    uint32_t frame;           /* frames begun */
    int32_t frame_open;
    uint64_t reads, writes;   /* pixels */
    uint64_t erases, range_errors;
    uint64_t line_notes;      /* line notifications sent */
    struct dpy_listener lis[DPY_LISTENERS];
    uint32_t nlis;
};

#define DPY_FMT(d) ((d)->csr & HW_DSP_CSR_FMT_MASK)

#define R(n, f, fl) MREG(struct dpy, n, f, fl)
static const struct mach_reg dpy_regs[] = {
    R("CSR", csr, 0),
    R("X", x, 0),
    R("Y", y, 0),
    R("MASK", mask, 0),
    R("HALF", half, 0),
    R("LATCH_RG", latch_rg, 0),
    R("LATCH_B", latch_b, 0),
    R("DIRTY_ROW", dirty_row, 0),
    R("FRAME", frame, MREG_RO),
    R("FRAME_OPEN", frame_open, MREG_RO),
    R("READS", reads, MREG_RO),
    R("WRITES", writes, MREG_RO),
    R("ERASES", erases, MREG_RO),
    R("RANGE_ERRORS", range_errors, MREG_RO),
    R("LINE_NOTES", line_notes, MREG_RO),
    MREG_END};

/* --- observers ----------------------------------------------------------------- */

static struct dpy *dpy_of(const struct machine *m)
{
    return mach_state(m, &dev_display);
}

const uint8_t *dpy_frame(const struct machine *m)
{
    return dpy_of(m)->fb;
}

uint8_t *dpy_frame_memory(struct machine *m)
{
    return dpy_of(m)->fb;
}

unsigned dpy_frames(const struct machine *m)
{
    return dpy_of(m)->frame;
}

int dpy_frame_open(const struct machine *m)
{
    return dpy_of(m)->frame_open;
}

int dpy_listen(struct machine *m, const struct dpy_listener *l)
{
    struct dpy *d = dpy_of(m);
    if (d->nlis >= DPY_LISTENERS)
        return -1;
    d->lis[d->nlis++] = *l;
    return 0;
}

static void dpy_note_line(struct dpy *d, int y)
{
    uint32_t i;
    d->line_notes++;
    for (i = 0; i < d->nlis; i++)
        if (d->lis[i].line)
            d->lis[i].line(d->lis[i].ctx, y);
}

static void dpy_flush_row(struct dpy *d)
{
    if (d->dirty_row >= 0) {
        int y = d->dirty_row;
        d->dirty_row = -1;
        dpy_note_line(d, y);
    }
}

void dpy_flush(struct machine *m)
{
    dpy_flush_row(dpy_of(m));
}

/* The address moved: announce the row it left, if changed. */
static void dpy_moved(struct dpy *d)
{
    if (d->dirty_row >= 0 && d->y != (uint16_t)d->dirty_row)
        dpy_flush_row(d);
}

/* The frame ends (complete: DONE was entered; 0: the firmware stopped first). */
static void dpy_end_frame(struct dpy *d, int complete)
{
    uint32_t i;
    d->frame_open = 0;
    for (i = 0; i < d->nlis; i++)
        if (d->lis[i].frame_end)
            d->lis[i].frame_end(d->lis[i].ctx, d->frame, complete);
}

/* mach_dev.phase: PASS1 begins a frame, DONE ends it. */
static void dpy_phase(struct machine *m, void *st, uint16_t phase)
{
    struct dpy *d = st;
    uint32_t i;
    (void)m;
    dpy_flush_row(d);
    if (phase == HW_PH_PASS1 && !d->frame_open) {
        d->frame++;
        d->frame_open = 1;
        for (i = 0; i < d->nlis; i++)
            if (d->lis[i].frame_begin)
                d->lis[i].frame_begin(d->lis[i].ctx, d->frame);
    } else if (phase == HW_PH_DONE && d->frame_open) {
        dpy_end_frame(d, 1);
    }
}

static int dpy_halt(struct machine *m, void *st)
{
    struct dpy *d = st;
    dpy_flush_row(d);
    if (d->frame_open)
        dpy_end_frame(d, m->exit_code == MACH_EXIT_OK);
    return MST_OK;
}

/* --- pixels ----------------------------------------------------------------------- */

static uint8_t *dpy_pixel(struct dpy *d)
{
    if (d->x >= HW_DSP_WIDTH || d->y >= HW_DSP_HEIGHT)
        return NULL;
    return d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
}

static void dpy_step(struct dpy *d)
{
    if (!(d->csr & HW_DSP_CSR_AUTOINC))
        return;
    if (d->x >= HW_DSP_WIDTH - 1) {
        d->x = 0;
        d->y++;
        dpy_moved(d);
    } else {
        d->x++;
    }
}

static void dpy_put(struct dpy *d, uint8_t r, uint8_t g, uint8_t b, unsigned planes)
{
    uint8_t *p = dpy_pixel(d);
    if (!p) {
        d->range_errors++;
    } else {
        unsigned changed = 0;
        d->writes++;
        if (planes & HW_DSP_R) { changed |= p[0] ^ r; p[0] = r; }
        if (planes & HW_DSP_G) { changed |= p[1] ^ g; p[1] = g; }
        if (planes & HW_DSP_B) { changed |= p[2] ^ b; p[2] = b; }
        if (changed && d->dirty_row != d->y) {
            dpy_flush_row(d);
            d->dirty_row = d->y;
        }
    }
    dpy_step(d);
}

/* Read the addressed pixel (zeros out of range) and count it. */
static const uint8_t *dpy_get(struct dpy *d)
{
    static const uint8_t zero[3];
    const uint8_t *p = dpy_pixel(d);
    if (!p) {
        d->range_errors++;
        return zero;
    }
    d->reads++;
    return p;
}

static void dpy_erase(struct dpy *d)
{
    unsigned y, x, c;
    dpy_flush_row(d);
    d->erases++;
    for (y = 0; y < HW_DSP_HEIGHT; y++) {
        uint8_t *row = d->fb + (size_t)y * DPY_STRIDE;
        unsigned changed = 0;
        if (d->mask == (HW_DSP_R | HW_DSP_G | HW_DSP_B)) {
            /* every plane: the row changes iff a byte of it is not 0 (and
             * a row of zeros needs no clearing) */
            uint64_t any = 0;
            for (x = 0; x < DPY_STRIDE; x += 8) {
                uint64_t v;
                memcpy(&v, row + x, sizeof v);
                any |= v;
            }
            if (any) {
                memset(row, 0, DPY_STRIDE);
                dpy_note_line(d, (int)y);
            }
            continue;
        }
        for (c = 0; c < 3; c++) {
            if (!(d->mask & (1u << c)))
                continue;
            for (x = 0; x < HW_DSP_WIDTH; x++) {
                changed |= row[x * 3 + c];
                row[x * 3 + c] = 0;
            }
        }
        if (changed)
            dpy_note_line(d, (int)y);
    }
}

static int dpy_reserved(struct machine *m)
{
    mach_fault(m, MACH_FAULT_DEVICE,
               "machine fault: display: DATA access with the reserved format 3 in the CSR");
    return MST_FAULT;
}

/* --- registers -------------------------------------------------------------------- */

/* The frame memory lives outside core, in one 2 MiB mapping aligned to
 * 2 MiB and offered to the kernel as a transparent huge page: every byte
 * of it is written in a frame, and one fault of a huge page costs less
 * than 192 faults of 4 KiB pages (fig7d's whole run 0.95x, with 188 page
 * faults fewer; docs/benchmarks.md).  Where the kernel gives no huge page
 * the loop below takes the small ones at once, as MAP_POPULATE did.  A
 * reset after the first keeps the memory and clears it. */
#define DPY_MAP_BYTES ((size_t)2 << 20) /* >= DPY_FB_BYTES */
static uint8_t *dpy_map(void)
{
    uint8_t *raw = mmap(NULL, 2 * DPY_MAP_BYTES, PROT_READ | PROT_WRITE,
                        MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED)
        return NULL;
    uintptr_t a = ((uintptr_t)raw + DPY_MAP_BYTES - 1) & ~(uintptr_t)(DPY_MAP_BYTES - 1);
    uint8_t *fb = (uint8_t *)a;
    /* keep [fb, fb + DPY_MAP_BYTES) of the 4 MiB */
    if (fb > raw)
        munmap(raw, (size_t)(fb - raw));
    if (fb + DPY_MAP_BYTES < raw + 2 * DPY_MAP_BYTES)
        munmap(fb + DPY_MAP_BYTES, (size_t)(raw + 2 * DPY_MAP_BYTES - (fb + DPY_MAP_BYTES)));
#ifdef MADV_HUGEPAGE
    (void)madvise(fb, DPY_MAP_BYTES, MADV_HUGEPAGE); /* a hint: may fail */
#endif
    for (size_t off = 0; off < DPY_FB_BYTES; off += 4096)
        fb[off] = 0;
    return fb;
}

static int dpy_reset(struct machine *m, void *st)
{
    struct dpy *d = st;
    uint8_t *fb = d->fb;
    if (!fb) {
        fb = dpy_map();
        if (!fb) {
            mach_fault(m, MACH_FAULT_NOMEM, "cannot allocate the machine: %s", strerror(errno));
            return MST_FAULT;
        }
    } else {
        memset(fb, 0, DPY_FB_BYTES);
    }
    memset(d, 0, sizeof *d);
    d->fb = fb;
    d->mask = HW_DSP_R | HW_DSP_G | HW_DSP_B;
    d->dirty_row = -1;
    return MST_OK;
}

static void dpy_close(struct machine *m, void *st)
{
    struct dpy *d = st;
    (void)m;
    if (d->fb)
        munmap(d->fb, DPY_MAP_BYTES);
    d->fb = NULL;
}

static int dpy_in(struct machine *m, void *st, uint16_t port, uint16_t *val)
{
    struct dpy *d = st;
    const uint8_t *p;
    switch (port) {
    case HW_DSP_CSR: *val = (uint16_t)(d->csr | HW_DSP_CSR_READY); return MST_OK;
    case HW_DSP_X: *val = d->x; return MST_OK;
    case HW_DSP_Y: *val = d->y; return MST_OK;
    case HW_DSP_MASK: *val = d->mask; return MST_OK;
    case HW_DSP_DATA:
        switch (DPY_FMT(d)) {
        case HW_DSP_FMT_RG16:
            p = dpy_get(d);
            *val = (uint16_t)(p[0] << 8 | p[1]);
            dpy_step(d);
            return MST_OK;
        case HW_DSP_FMT_RGB2:
            if (!d->half) {
                p = dpy_get(d);
                d->latch_rg = (uint16_t)(p[0] << 8 | p[1]);
                d->latch_b = p[2];
                d->half = 1;
                *val = d->latch_rg;
            } else {
                d->half = 0;
                *val = d->latch_b;
                dpy_step(d);
            }
            return MST_OK;
        case HW_DSP_FMT_PLANE:
            p = dpy_get(d);
            *val = (d->mask & HW_DSP_R) ? p[0] : (d->mask & HW_DSP_G) ? p[1]
                 : (d->mask & HW_DSP_B) ? p[2] : 0;
            dpy_step(d);
            return MST_OK;
        default:
            return dpy_reserved(m);
        }
    default:
        return MST_NXP;
    }
}

static int dpy_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct dpy *d = st;
    switch (port) {
    case HW_DSP_CSR:
        d->csr = val & (HW_DSP_CSR_AUTOINC | HW_DSP_CSR_FMT_MASK);
        d->half = 0;
        if (val & HW_DSP_CSR_ERASE)
            dpy_erase(d);
        return MST_OK;
    case HW_DSP_X: d->x = val; d->half = 0; return MST_OK;
    case HW_DSP_Y: d->y = val; d->half = 0; dpy_moved(d); return MST_OK;
    case HW_DSP_MASK: d->mask = val & (HW_DSP_R | HW_DSP_G | HW_DSP_B); return MST_OK;
    case HW_DSP_DATA:
        switch (DPY_FMT(d)) {
        case HW_DSP_FMT_RG16:
            dpy_put(d, (uint8_t)(val >> 8), (uint8_t)val, 0,
                    d->mask & (HW_DSP_R | HW_DSP_G));
            return MST_OK;
        case HW_DSP_FMT_RGB2:
            if (!d->half) {
                d->latch_rg = val;
                d->half = 1;
            } else {
                d->half = 0;
                d->latch_b = val & 0xFF;
                dpy_put(d, (uint8_t)(d->latch_rg >> 8), (uint8_t)d->latch_rg,
                        (uint8_t)val, d->mask);
            }
            return MST_OK;
        case HW_DSP_FMT_PLANE:
            dpy_put(d, (uint8_t)val, (uint8_t)val, (uint8_t)val, d->mask);
            return MST_OK;
        default:
            return dpy_reserved(m);
        }
    default:
        return MST_NXP;
    }
}

/* --- the DMA fast path ---------------------------------------------------------
 * mach_dev.dma, which mach_dma calls instead of one port dispatch a word: on
 * the DATA port (0 words on any other), up to n words in RG16 (either
 * direction) or RGB2, each counted as a machine event (m->events) just
 * before its access, as mach_tick does.
 * It stops before the event on which the machine has work (m->tick_next:
 * the serial service, the event limit), which machine.c then makes through
 * the ordinary port path, and does nothing for the other formats.  Returns
 * the words done.
 *
 * A run of whole pixels in one row (AUTOINC, Y < 512, X < 512, no half
 * RGB2 pixel pending, all its words before m->tick_next) is one block:
 * dpy_block_out / dpy_block_in move it in one loop and set the counters,
 * X and the latches once, to the values the words one by one leave.  The
 * one listener call a block can make mid-way (the old dirty row, at the
 * block's first change when the row is not yet dirty) sees the state as it
 * is at that word; the step off the row's end (X = 511 to 0, Y + 1) comes
 * after the block's last pixel, as dpy_step does.  Any other word (the
 * second half of a pending RGB2 pixel, a half pixel left at the end,
 * X or Y out of range, no AUTOINC) goes through dpy_in / dpy_out itself. */

/* One pixel's R, G from an RG word; R << 8 | G of one pixel. */
static inline void dpy_put_rg(uint8_t *q, uint16_t v)
{
    q[0] = (uint8_t)(v >> 8);
    q[1] = (uint8_t)v;
}
static inline uint16_t dpy_get_rg(const uint8_t *q)
{
    return (uint16_t)(q[0] << 8 | q[1]);
}

/* Store the planes pl of k pixels at q from the words at s, wpp a pixel
 * (1: RG16, 2: RGB2).  The renderer's two cases (RG16 with R and G, RGB2
 * with all three) have loops of their own (RG16's four pixels a turn; an
 * unrolled RGB2 loop is slower: the compiler merges its stores). */
static void dpy_store(uint8_t *restrict q, const uint16_t *restrict s, size_t k, unsigned wpp,
                      unsigned pl)
{
    if (wpp == 1 && pl == (HW_DSP_R | HW_DSP_G)) {
        for (; k >= 4; k -= 4, q += 12, s += 4) {
            dpy_put_rg(q, s[0]);
            dpy_put_rg(q + 3, s[1]);
            dpy_put_rg(q + 6, s[2]);
            dpy_put_rg(q + 9, s[3]);
        }
        for (; k > 0; k--, q += 3, s++)
            dpy_put_rg(q, s[0]);
    } else if (wpp == 2 && pl == (HW_DSP_R | HW_DSP_G | HW_DSP_B)) {
        for (; k > 0; k--, q += 3, s += 2) {
            dpy_put_rg(q, s[0]);
            q[2] = (uint8_t)s[1];
        }
    } else {
        for (; k > 0; k--, q += 3, s += wpp) {
            if (pl & HW_DSP_R)
                q[0] = (uint8_t)(s[0] >> 8);
            if (pl & HW_DSP_G)
                q[1] = (uint8_t)s[0];
            if (wpp == 2 && (pl & HW_DSP_B))
                q[2] = (uint8_t)s[1];
        }
    }
}

/* After a block of k pixels from X = x0: X, or the step off the row's end. */
static void dpy_block_end(struct dpy *d, uint16_t x0, uint32_t k)
{
    if (x0 + k >= HW_DSP_WIDTH) { /* the last pixel was X = 511 */
        d->x = 0;
        d->y++;
        dpy_moved(d);
    } else {
        d->x = (uint16_t)(x0 + k);
    }
}

/* Write k > 0 pixels of wpp words each at X, Y with the planes pl (RG16:
 * those of R, G in MASK; RGB2: MASK); w holds k * wpp words. */
static void dpy_block_out(struct machine *m, struct dpy *d, const uint16_t *w, uint32_t k,
                          unsigned wpp,
                          unsigned pl)
{
    uint8_t *q = d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
    const uint64_t e0 = m->events, wr0 = d->writes;
    const uint16_t x0 = d->x;
    uint32_t j = 0;
    if (d->dirty_row != d->y) {
        /* up to the first pixel that changes (those before it stay as they
         * are: no store needed) */
        const unsigned mr = pl & HW_DSP_R ? 0xFF : 0, mg = pl & HW_DSP_G ? 0xFF : 0,
                       mb = wpp == 2 && (pl & HW_DSP_B) ? 0xFF : 0;
        const uint8_t *p = q;
        const uint16_t *s = w;
        for (; j < k; j++, p += 3, s += wpp) {
            unsigned c = ((p[0] ^ (unsigned)(s[0] >> 8)) & mr) | ((p[1] ^ (unsigned)s[0]) & mg);
            if (wpp == 2)
                c |= (p[2] ^ (unsigned)s[1]) & mb;
            if (c)
                break;
        }
        if (j < k) {
            /* pixel j changes: store it, then announce the old dirty row
             * with the state as the word-by-word path has it then */
            dpy_store(q + 3 * (size_t)j, s, 1, wpp, pl);
            m->events = e0 + (uint64_t)(j + 1) * wpp;
            d->writes = wr0 + j + 1;
            d->x = (uint16_t)(x0 + j);
            if (wpp == 2) {
                d->latch_rg = s[0];
                d->latch_b = s[1] & 0xFF;
            }
            dpy_flush_row(d);
            d->dirty_row = d->y;
            j++;
        }
    }
    /* the row is the dirty row now: the rest are plain stores */
    dpy_store(q + 3 * (size_t)j, w + (size_t)j * wpp, k - j, wpp, pl);
    m->events = e0 + (uint64_t)k * wpp;
    d->writes = wr0 + k;
    if (wpp == 2) {
        d->latch_rg = w[2 * (size_t)(k - 1)];
        d->latch_b = w[2 * (size_t)(k - 1) + 1] & 0xFF;
    }
    dpy_block_end(d, x0, k);
}

/* Read k > 0 pixels at X, Y into w (k * wpp words).  RG16 reads leave the
 * latches alone, as dpy_in does; RGB2 reads leave the last pixel in them. */
static void dpy_block_in(struct machine *m, struct dpy *d, uint16_t *restrict w, uint32_t k,
                         unsigned wpp)
{
    const uint8_t *restrict q = d->fb + ((size_t)d->y * HW_DSP_WIDTH + d->x) * 3;
    uint16_t *s = w;
    size_t r = k;
    if (wpp == 1) {
        for (; r >= 4; r -= 4, q += 12, s += 4) {
            s[0] = dpy_get_rg(q);
            s[1] = dpy_get_rg(q + 3);
            s[2] = dpy_get_rg(q + 6);
            s[3] = dpy_get_rg(q + 9);
        }
        for (; r > 0; r--, q += 3, s++)
            s[0] = dpy_get_rg(q);
    } else {
        for (; r > 0; r--, q += 3, s += 2) {
            s[0] = dpy_get_rg(q);
            s[1] = q[2];
        }
        d->latch_rg = w[2 * (size_t)(k - 1)];
        d->latch_b = w[2 * (size_t)(k - 1) + 1];
    }
    m->events += (uint64_t)k * wpp;
    d->reads += k;
    dpy_block_end(d, d->x, k);
}

static uint32_t dpy_dma(struct machine *m, void *st, uint16_t port, int out, uint16_t *w,
                        uint32_t n)
{
    struct dpy *d = st;
    const unsigned fmt = DPY_FMT(d);
    const unsigned wpp = fmt == HW_DSP_FMT_RGB2 ? 2 : 1;
    uint32_t i = 0;
    if (port != HW_DSP_DATA || (fmt != HW_DSP_FMT_RG16 && fmt != HW_DSP_FMT_RGB2))
        return 0;
    while (i < n) {
        if (m->events + 1 >= m->tick_next)
            break;
        if ((d->csr & HW_DSP_CSR_AUTOINC) && d->x < HW_DSP_WIDTH && d->y < HW_DSP_HEIGHT &&
            !d->half) {
            /* whole pixels to the row's end, within the words left and the
             * events before the machine's next work */
            uint32_t k = (uint32_t)(HW_DSP_WIDTH - d->x);
            uint64_t room = (m->tick_next - m->events - 1) / wpp;
            if ((n - i) / wpp < k)
                k = (n - i) / wpp;
            if (room < k)
                k = (uint32_t)room;
            if (k > 0) {
                if (!out)
                    dpy_block_in(m, d, w + i, k, wpp);
                else
                    dpy_block_out(m, d, w + i, k, wpp,
                                  wpp == 1 ? d->mask & (HW_DSP_R | HW_DSP_G) : d->mask);
                i += k * wpp;
                continue;
            }
        }
        /* one word, through the port path's own code */
        m->events++;
        if (out)
            (void)dpy_out(m, d, HW_DSP_DATA, w[i]);
        else
            (void)dpy_in(m, d, HW_DSP_DATA, &w[i]);
        i++;
    }
    return i;
}

const struct mach_dev dev_display = {
    .name = "DSP", .base = HW_DSP_CSR, .nports = 8, .regs = dpy_regs,
    .size = sizeof(struct dpy), .reset = dpy_reset, .in = dpy_in, .out = dpy_out,
    .dma = dpy_dma, .phase = dpy_phase, .halt = dpy_halt, .close = dpy_close,
};
