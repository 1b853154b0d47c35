/* test-objs: emu/machine emu/cpu_host emu/cpu_m68k emu/fwimage emu/dev_console emu/dev_reader emu/dev_printer emu/dev_panel emu/dev_clock emu/dev_display */
/*
 * test_display.c -- the display device (emu/dev_display.c) through its
 * ports, as the firmware drives it: every register, the three formats,
 * auto-increment, the write mask, erase, read-back, the pixel counters, the
 * out-of-range rules, and the observers' line / frame notifications and
 * their batching.  Each test runs its own entry on the machine.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dev_display.h"
#include "hw.h"
#include "machine.h"

static struct machine *M;
static uint32_t seen[64];

/* Register reg of the display (or another device), through the register
 * tables: the test sees the device as the framework does. */
static uint64_t reg_of(const char *dev, const char *r)
{
    uint64_t v = 0;
    if (mach_examine(M, dev, r, 0, &v) != 0)
        fail_msg("no register %s.%s", dev, r);
    return v;
}
#define DSP(r) reg_of("DSP", r)

/* --- observer that records what it hears ----------------------------------- */

struct note { char kind; int a, b; };
static struct note notes[4096];
static int nnotes;
static int row_ok; /* in line(): the row is already in the frame memory */
static void trace_add(char kind, int a);

static void on_line(void *ctx, int y)
{
    (void)ctx;
    trace_add('L', y);
    if (nnotes < 4096)
        notes[nnotes++] = (struct note){'L', y, 0};
    /* the change is visible when told of */
    if (y == 3 && dpy_frame(M)[3 * DPY_STRIDE] == 0x33)
        row_ok = 1;
}
static void on_begin(void *ctx, unsigned n)
{
    (void)ctx;
    notes[nnotes++] = (struct note){'B', (int)n, 0};
}
static void on_end(void *ctx, unsigned n, int complete)
{
    (void)ctx;
    notes[nnotes++] = (struct note){'E', (int)n, complete};
}

static int count_lines(int y)
{
    int n = 0;
    for (int i = 0; i < nnotes; i++)
        n += notes[i].kind == 'L' && (y < 0 || notes[i].a == y);
    return n;
}

static int run(void (*entry)(void))
{
    struct mach_cfg c;
    char why[256];
    static const struct dpy_listener lis = {NULL, on_line, on_begin, on_end};
    mach_cfg_default(&c);
    c.entry = entry;
    c.core_words = 16384;
    c.stack_words = 4096;
    nnotes = 0;
    row_ok = 0;
    memset(seen, 0, sizeof seen);
    assert_int_equal(mach_create(&M, &c, why, sizeof why), 0);
    assert_int_equal(dpy_listen(M, &lis), 0);
    return mach_run(M);
}

static int teardown(void **state)
{
    (void)state;
    mach_destroy(M);
    M = NULL;
    return 0;
}

static const uint8_t *px(int x, int y)
{
    return dpy_frame(M) + (size_t)y * DPY_STRIDE + (size_t)x * 3;
}

static void at(uint16_t x, uint16_t y)
{
    hw_out(HW_DSP_X, x);
    hw_out(HW_DSP_Y, y);
}

/* --- entries ------------------------------------------------------------------- */

static void e_reset_state(void)
{
    seen[0] = hw_in(HW_DSP_CSR);
    seen[1] = hw_in(HW_DSP_X);
    seen[2] = hw_in(HW_DSP_Y);
    seen[3] = hw_in(HW_DSP_MASK);
    hw_out(HW_DSP_CSR, 0xFFFF); /* only AUTOINC and FMT stick; ERASE acts */
    seen[4] = hw_in(HW_DSP_CSR);
    hw_out(HW_DSP_MASK, 0xFFFF);
    seen[5] = hw_in(HW_DSP_MASK);
    at(300, 400);
    seen[6] = hw_in(HW_DSP_X);
    seen[7] = hw_in(HW_DSP_Y);
    hw_halt(0);
}

static void e_rg16(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16 | HW_DSP_CSR_AUTOINC);
    at(510, 7);
    hw_out(HW_DSP_DATA, 0x1122);
    hw_out(HW_DSP_DATA, 0x3344);             /* x 511 */
    hw_out(HW_DSP_DATA, 0x5566);             /* wrapped: x 0, y 8 */
    seen[0] = hw_in(HW_DSP_X);
    seen[1] = hw_in(HW_DSP_Y);
    at(510, 7);
    seen[2] = hw_in(HW_DSP_DATA);
    seen[3] = hw_in(HW_DSP_DATA);
    seen[4] = hw_in(HW_DSP_DATA);
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16);     /* no autoinc: X stays */
    at(5, 5);
    hw_out(HW_DSP_DATA, 0xAAAA);
    hw_out(HW_DSP_DATA, 0xBBCC);
    seen[5] = hw_in(HW_DSP_X);
    seen[6] = hw_in(HW_DSP_DATA);
    hw_halt(0);
}

static void e_rgb2(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RGB2 | HW_DSP_CSR_AUTOINC);
    at(0, 1);
    hw_out(HW_DSP_DATA, 0x0102);
    seen[0] = hw_in(HW_DSP_X);               /* still 0 after one word */
    hw_out(HW_DSP_DATA, 0xFF03);             /* B = low byte */
    seen[1] = hw_in(HW_DSP_X);               /* 1 */
    hw_out(HW_DSP_DATA, 0x0405);
    hw_out(HW_DSP_DATA, 0x0006);
    at(0, 1);
    seen[2] = hw_in(HW_DSP_DATA);
    seen[3] = hw_in(HW_DSP_DATA);
    seen[4] = hw_in(HW_DSP_DATA);
    seen[5] = hw_in(HW_DSP_DATA);
    /* a half pixel is forgotten when the address is set again */
    hw_out(HW_DSP_DATA, 0x7777);
    at(9, 9);
    hw_out(HW_DSP_DATA, 0x0809);
    hw_out(HW_DSP_DATA, 0x000A);
    hw_halt(0);
}

static void e_plane_and_mask(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_FMT_PLANE);
    at(2, 2);
    hw_out(HW_DSP_MASK, HW_DSP_R | HW_DSP_B);
    hw_out(HW_DSP_DATA, 0x1234);             /* low byte to R and B */
    seen[0] = hw_in(HW_DSP_DATA);            /* lowest plane in mask: R */
    hw_out(HW_DSP_MASK, HW_DSP_G);
    hw_out(HW_DSP_DATA, 0x56);
    seen[1] = hw_in(HW_DSP_DATA);
    hw_out(HW_DSP_MASK, HW_DSP_B);
    seen[2] = hw_in(HW_DSP_DATA);
    hw_out(HW_DSP_MASK, 0);
    hw_out(HW_DSP_DATA, 0x99);               /* touches nothing */
    seen[3] = hw_in(HW_DSP_DATA);            /* 0 */
    /* the mask also guards RG16 and RGB2 writes; reads ignore it */
    hw_out(HW_DSP_MASK, HW_DSP_G);
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16);
    at(3, 2);
    hw_out(HW_DSP_DATA, 0xEEDD);
    hw_out(HW_DSP_MASK, HW_DSP_R | HW_DSP_B);
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RGB2);
    at(4, 2);
    hw_out(HW_DSP_DATA, 0xA1A2);
    hw_out(HW_DSP_DATA, 0x00A3);
    at(4, 2);
    seen[4] = hw_in(HW_DSP_DATA);
    seen[5] = hw_in(HW_DSP_DATA);
    hw_halt(0);
}

static void e_erase(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RGB2);
    at(0, 10);
    hw_out(HW_DSP_DATA, 0x1020);
    hw_out(HW_DSP_DATA, 0x0030);
    at(0, 20);
    hw_out(HW_DSP_DATA, 0x0000);
    hw_out(HW_DSP_DATA, 0x0040);
    hw_out(HW_DSP_MASK, HW_DSP_R | HW_DSP_G);
    hw_out(HW_DSP_CSR, HW_DSP_CSR_ERASE);    /* rows 10 only: row 20 has R=G=0 */
    seen[0] = hw_in(HW_DSP_CSR);             /* ERASE is not kept */
    hw_out(HW_DSP_MASK, 7);
    hw_out(HW_DSP_CSR, HW_DSP_CSR_ERASE | HW_DSP_FMT_PLANE);
    seen[1] = hw_in(HW_DSP_CSR);
    hw_halt(0);
}

static void e_range(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16 | HW_DSP_CSR_AUTOINC);
    at(511, 511);
    hw_out(HW_DSP_DATA, 0x0101);             /* the last pixel */
    seen[0] = hw_in(HW_DSP_X);               /* 0 */
    seen[1] = hw_in(HW_DSP_Y);               /* 512: off the frame */
    hw_out(HW_DSP_DATA, 0x0202);             /* dropped */
    at(600, 0);
    hw_out(HW_DSP_DATA, 0x0303);             /* dropped; steps to 0, 1 */
    seen[2] = hw_in(HW_DSP_X);
    seen[3] = hw_in(HW_DSP_Y);
    at(0, 0xFFFF);
    seen[4] = hw_in(HW_DSP_DATA);            /* 0 */
    hw_halt(0);
}

static void e_reserved(void)
{
    hw_out(HW_DSP_CSR, HW_DSP_CSR_FMT_MASK);
    hw_out(HW_DSP_DATA, 1);
    hw_halt(0);
}

static void e_no_such_register(void)
{
    seen[0] = hw_in(HW_DSP_DATA + 1);
    hw_halt(0);
}

/* A frame as the renderer does it: rows by DMA, then a read-back pass. */
static void e_frame(void)
{
    uint16_t *core = hw_core();
    uint16_t b = (uint16_t)hw_data_base();
    hw_out(HW_PNL_PHASE, HW_PH_PASS1);
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16 | HW_DSP_CSR_AUTOINC);
    at(0, 0);
    for (int y = 0; y < 8; y++) {
        for (int x = 0; x < 512; x++)
            core[b + x] = (uint16_t)(y == 3 ? 0x3300 : (y + 1) << 8 | (x & 0xFF));
        hw_dma(HW_DSP_DATA, HW_DMA_OUT, b, 512);
        seen[y] = (uint32_t)count_lines(y); /* row y announced as the address left it */
    }
    at(0, 0);                                /* same values again: no change */
    hw_dma(HW_DSP_DATA, HW_DMA_OUT, b + 0, 0);
    for (int x = 0; x < 512; x++)
        core[b + x] = (uint16_t)(1 << 8 | (x & 0xFF));
    hw_dma(HW_DSP_DATA, HW_DMA_OUT, b, 512);
    seen[10] = (uint32_t)count_lines(0);     /* still 1 */
    /* scattered writes in one row: one notice, at the phase change */
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16);
    for (int x = 0; x < 512; x += 7) {
        at((uint16_t)x, 100);
        hw_out(HW_DSP_DATA, 0x4242);
    }
    seen[11] = (uint32_t)count_lines(100);   /* 0: the address never left row 100 */
    hw_out(HW_PNL_PHASE, HW_PH_PASS2);
    seen[12] = (uint32_t)count_lines(100);   /* 1 */
    hw_out(HW_DSP_CSR, HW_DSP_FMT_RG16 | HW_DSP_CSR_AUTOINC);
    at(0, 1);
    hw_dma(HW_DSP_DATA, HW_DMA_IN, (uint16_t)(b + 1000), 512);
    seen[13] = core[b + 1000 + 5];
    hw_out(HW_PNL_PHASE, HW_PH_DONE);
    hw_halt(0);
}

static void e_frame_unfinished(void)
{
    hw_out(HW_PNL_PHASE, HW_PH_PASS1);
    hw_out(HW_DSP_CSR, HW_DSP_FMT_PLANE);
    at(1, 50);
    hw_out(HW_DSP_DATA, 9);
    hw_halt(HW_HALT_CORE);
}

/* --- DMA against the same words one at a time ------------------------------------
 * e_dma_script makes one fixed list of transfers, each either by hw_dma
 * (the device's block path) or word by word through hw_out / hw_in
 * (dma_words); run_script runs it on a frame memory filled with a known
 * pattern and keeps everything an observer could see: the frame memory,
 * the words read into core, the counters, X/Y, the latches, and the state
 * at every line notice and every service call (the machine's work that
 * interrupts a block). */

static int dma_words;          /* 1: word by word; 0: hw_dma */
static uint16_t dma_ix;        /* the next free core word for a transfer */
static uint32_t dma_rng;

struct trace {
    char kind;                 /* 'L' line notice, 'S' service call */
    int a;                     /* the row told of */
    uint16_t x, y, half, latch_rg, latch_b;
    uint64_t events, reads, writes, range_errors;
    uint32_t row_hash;         /* the addressed row's bytes then */
};
#define TRACE_MAX 20000
static struct trace trace[TRACE_MAX];
static int ntrace;

static uint32_t row_hash(int y)
{
    uint32_t h = 2166136261u;
    if (y < 0 || y >= HW_DSP_HEIGHT)
        return 0;
    for (int i = 0; i < DPY_STRIDE; i++)
        h = (h ^ dpy_frame(M)[(size_t)y * DPY_STRIDE + (size_t)i]) * 16777619u;
    return h;
}

static void trace_add(char kind, int a)
{
    if (ntrace >= TRACE_MAX)
        return;
    trace[ntrace++] = (struct trace){kind, a, (uint16_t)DSP("X"), (uint16_t)DSP("Y"),
                                     (uint16_t)DSP("HALF"), (uint16_t)DSP("LATCH_RG"),
                                     (uint16_t)DSP("LATCH_B"), mach_events(M), DSP("READS"),
                                     DSP("WRITES"), DSP("RANGE_ERRORS"),
                                     row_hash(kind == 'L' ? a : (int)DSP("Y"))};
}

static int dma_poke; /* the service marks row 99 dirty (white box: a state
                        the ports cannot make, for the block's mid-way notice) */

static void on_service(void *ctx)
{
    (void)ctx;
    trace_add('S', 0);
    if (dma_poke)
        assert_int_equal(mach_deposit(M, "DSP", "DIRTY_ROW", 0, 99), 0);
}

/* the pattern the frame memory starts with */
static uint8_t pat(int x, int y, int c)
{
    return (uint8_t)(c == 0 ? x * 5 + y * 3 : c == 1 ? (x ^ (y * 7)) : (x + y) * 11);
}

static uint16_t rnd(void)
{
    dma_rng ^= dma_rng << 13;
    dma_rng ^= dma_rng >> 17;
    dma_rng ^= dma_rng << 5;
    return (uint16_t)dma_rng;
}

/* n words for a write from (x, y) on: wpp a pixel, the pattern's own
 * values for the first `same` pixels (no change), random after */
static uint16_t *dma_data(uint16_t n, int wpp, int x, int y, int same)
{
    uint16_t *w = hw_core() + dma_ix;
    for (int i = 0; i < n; i++) {
        int j = i / wpp;
        int px = (x + j) % 512, py = y + (x + j) / 512;
        if (j < same)
            w[i] = (wpp == 2 && i % 2) ? pat(px, py, 2) : (uint16_t)(pat(px, py, 0) << 8 | pat(px, py, 1));
        else
            w[i] = rnd();
    }
    return w;
}

/* Move n words between the DATA port and core at dma_ix (0: out, 1: in). */
static void dma_xfer(int dir, uint16_t n)
{
    uint16_t *core = hw_core();
    if (dir == HW_DMA_IN) /* hw_dma leaves 0 in the word a fault stops it at */
        memset(core + dma_ix, 0, (size_t)n * sizeof *core);
    if (!dma_words) {
        hw_dma(HW_DSP_DATA, dir, dma_ix, n);
    } else {
        for (uint16_t i = 0; i < n; i++) {
            if (dir == HW_DMA_OUT)
                hw_out(HW_DSP_DATA, core[dma_ix + i]);
            else
                core[dma_ix + i] = hw_in(HW_DSP_DATA);
        }
    }
    dma_ix = (uint16_t)(dma_ix + n);
}

static void dma_set(uint16_t csr, uint16_t mask, uint16_t x, uint16_t y)
{
    hw_out(HW_DSP_CSR, csr);
    hw_out(HW_DSP_MASK, mask);
    at(x, y);
}

#define RG16A (HW_DSP_FMT_RG16 | HW_DSP_CSR_AUTOINC)
#define RGB2A (HW_DSP_FMT_RGB2 | HW_DSP_CSR_AUTOINC)

static void e_dma_script(void)
{
    dma_ix = (uint16_t)hw_data_base();
    dma_rng = 12345;
    /* RG16 writes: a whole row, first change at pixel 300, off its end */
    dma_set(RG16A, 7, 0, 40);
    dma_data(512, 1, 0, 40, 300);
    dma_xfer(HW_DMA_OUT, 512);
    /* across the end of a row */
    dma_set(RG16A, 7, 500, 41);
    dma_data(40, 1, 500, 41, 3);
    dma_xfer(HW_DMA_OUT, 40);
    /* into the row already dirty (one pixel by the port first) */
    at(0, 43);
    hw_out(HW_DSP_DATA, 0x0102);
    at(10, 43);
    dma_data(20, 1, 10, 43, 0);
    dma_xfer(HW_DMA_OUT, 20);
    /* a row left as it was: no notice */
    dma_set(RG16A, 3, 0, 44);
    dma_data(512, 1, 0, 44, 512);
    dma_xfer(HW_DMA_OUT, 512);
    /* plane masks: R, G and B (of RG16 only G), B (nothing), none */
    dma_set(RG16A, HW_DSP_R, 200, 45);
    dma_data(30, 1, 200, 45, 5);
    dma_xfer(HW_DMA_OUT, 30);
    dma_set(RG16A, HW_DSP_G | HW_DSP_B, 490, 46);
    dma_data(30, 1, 490, 46, 0);
    dma_xfer(HW_DMA_OUT, 30);
    dma_set(RG16A, HW_DSP_B, 0, 47);
    dma_data(10, 1, 0, 47, 0);
    dma_xfer(HW_DMA_OUT, 10);
    dma_set(RG16A, 0, 0, 48);
    dma_data(10, 1, 0, 48, 0);
    dma_xfer(HW_DMA_OUT, 10);
    /* RGB2 writes: across a row's end and ending mid-pixel, then the rest */
    dma_set(RGB2A, 7, 505, 50);
    dma_data(31, 2, 505, 50, 4);
    dma_xfer(HW_DMA_OUT, 31);
    dma_data(5, 1, 0, 0, 0);
    dma_xfer(HW_DMA_OUT, 5);
    /* a whole row, R and B only, first change at pixel 200 */
    dma_set(RGB2A, HW_DSP_R | HW_DSP_B, 0, 52);
    dma_data(1024, 2, 0, 52, 200);
    dma_xfer(HW_DMA_OUT, 1024);
    dma_set(RGB2A, HW_DSP_G, 100, 53);
    dma_data(9, 2, 100, 53, 1);
    dma_xfer(HW_DMA_OUT, 9);
    dma_set(RGB2A, 7, 0, 54);               /* unchanged: no notice */
    dma_data(1024, 2, 0, 54, 512);
    dma_xfer(HW_DMA_OUT, 1024);
    dma_set(RGB2A, 7, 0, 55);               /* two rows and a bit */
    dma_data(2100, 2, 0, 55, 700);
    dma_xfer(HW_DMA_OUT, 2100);
    /* reads (the mask does not matter), across rows, ending mid-pixel */
    dma_set(RG16A, HW_DSP_R, 490, 40);
    dma_xfer(HW_DMA_IN, 50);
    dma_set(RGB2A, 7, 507, 50);
    dma_xfer(HW_DMA_IN, 21);
    dma_xfer(HW_DMA_IN, 3);
    dma_set(RGB2A, 7, 0, 55);
    dma_xfer(HW_DMA_IN, 1500);
    /* a write then a read inside one RGB2 pixel share the half flip-flop */
    dma_set(RGB2A, 7, 20, 60);
    hw_out(HW_DSP_DATA, 0x1234);
    dma_xfer(HW_DMA_IN, 4);
    /* off the frame: the last row and beyond, X out of range */
    dma_set(RG16A, 7, 0, 511);
    dma_data(516, 1, 0, 511, 0);
    dma_xfer(HW_DMA_OUT, 516);
    dma_set(RGB2A, 7, 509, 511);
    dma_xfer(HW_DMA_IN, 9);
    dma_set(RG16A, 7, 600, 61);
    dma_data(3, 1, 0, 0, 0);
    dma_xfer(HW_DMA_OUT, 3);
    /* no auto-increment: one pixel again and again */
    dma_set(HW_DSP_FMT_RG16, 7, 7, 62);
    dma_data(4, 1, 0, 0, 0);
    dma_xfer(HW_DMA_OUT, 4);
    dma_set(HW_DSP_FMT_RGB2, 7, 8, 62);
    dma_data(6, 1, 0, 0, 0);
    dma_xfer(HW_DMA_OUT, 6);
    dma_xfer(HW_DMA_IN, 3);
    /* PLANE: not the block path's, word by word in both */
    dma_set(HW_DSP_FMT_PLANE | HW_DSP_CSR_AUTOINC, HW_DSP_G, 505, 63);
    dma_data(10, 1, 0, 0, 0);
    dma_xfer(HW_DMA_OUT, 10);
    hw_halt(0);
}

/* What an observer could see after one run of the script. */
struct dma_seen {
    int exit;
    uint8_t fb[512 * DPY_STRIDE];
    uint16_t core[8192];
    struct {                   /* the display's registers */
        uint64_t x, y, csr, mask, half, latch_rg, latch_b, dirty_row, reads, writes,
            range_errors, line_notes;
    } dsp;
    uint64_t events;
    int ntrace;
    struct trace trace[TRACE_MAX];
};
static struct dma_seen by_dma, by_words;

static void run_script(struct dma_seen *s, int words, uint64_t every, uint64_t max_events,
                       int poke)
{
    struct mach_cfg c;
    char why[256];
    static const struct dpy_listener lis = {NULL, on_line, on_begin, on_end};
    if (M) {
        mach_destroy(M);
        M = NULL;
    }
    mach_cfg_default(&c);
    c.entry = e_dma_script;
    c.core_words = 16384;
    c.stack_words = 4096;
    c.max_events = max_events;
    nnotes = 0;
    ntrace = 0;
    dma_words = words;
    dma_poke = poke;
    assert_int_equal(mach_create(&M, &c, why, sizeof why), 0);
    assert_int_equal(dpy_listen(M, &lis), 0);
    for (int y = 0; y < 512; y++)
        for (int x = 0; x < 512; x++)
            for (int k = 0; k < 3; k++)
                dpy_frame_memory(M)[(size_t)y * DPY_STRIDE + (size_t)x * 3 + (size_t)k] =
                    pat(x, y, k);
    if (every)
        mach_set_service(M, on_service, NULL, every);
    s->exit = mach_run(M);
    memcpy(s->fb, dpy_frame(M), (size_t)512 * DPY_STRIDE);
    memcpy(s->core, M->core + c.stack_words, sizeof s->core);
    s->dsp.x = DSP("X");
    s->dsp.y = DSP("Y");
    s->dsp.csr = DSP("CSR");
    s->dsp.mask = DSP("MASK");
    s->dsp.half = DSP("HALF");
    s->dsp.latch_rg = DSP("LATCH_RG");
    s->dsp.latch_b = DSP("LATCH_B");
    s->dsp.dirty_row = DSP("DIRTY_ROW");
    s->dsp.reads = DSP("READS");
    s->dsp.writes = DSP("WRITES");
    s->dsp.range_errors = DSP("RANGE_ERRORS");
    s->dsp.line_notes = DSP("LINE_NOTES");
    s->events = mach_events(M);
    s->ntrace = ntrace;
    memcpy(s->trace, trace, sizeof trace);
}

#define SAME_FIELD(f) \
    do { \
        if (a->f != b->f) \
            fail_msg("%s: " #f " %llu by DMA, %llu word by word", what, \
                     (unsigned long long)a->f, (unsigned long long)b->f); \
    } while (0)

static void seen_compare(const struct dma_seen *a, const struct dma_seen *b, const char *what)
{
    SAME_FIELD(exit);
    SAME_FIELD(events);
    SAME_FIELD(dsp.x);
    SAME_FIELD(dsp.y);
    SAME_FIELD(dsp.csr);
    SAME_FIELD(dsp.mask);
    SAME_FIELD(dsp.half);
    SAME_FIELD(dsp.latch_rg);
    SAME_FIELD(dsp.latch_b);
    SAME_FIELD(dsp.dirty_row);
    SAME_FIELD(dsp.reads);
    SAME_FIELD(dsp.writes);
    SAME_FIELD(dsp.range_errors);
    SAME_FIELD(dsp.line_notes);
    SAME_FIELD(ntrace);
    for (size_t i = 0; i < (size_t)512 * DPY_STRIDE; i++)
        if (a->fb[i] != b->fb[i])
            fail_msg("%s: frame memory differs at row %zu, byte %zu", what, i / DPY_STRIDE,
                     i % DPY_STRIDE);
    for (size_t i = 0; i < sizeof a->core / sizeof a->core[0]; i++)
        if (a->core[i] != b->core[i])
            fail_msg("%s: core word %zu: 0x%04X by DMA, 0x%04X word by word", what, i,
                     a->core[i], b->core[i]);
    for (int i = 0; i < a->ntrace; i++) {
        const struct trace *p = &a->trace[i], *q = &b->trace[i];
        if (p->kind != q->kind || p->a != q->a || p->x != q->x || p->y != q->y ||
            p->half != q->half || p->latch_rg != q->latch_rg || p->latch_b != q->latch_b ||
            p->events != q->events || p->reads != q->reads || p->writes != q->writes ||
            p->range_errors != q->range_errors || p->row_hash != q->row_hash)
            fail_msg("%s: observation %d (%c %d) differs: DMA: x %u y %u half %u latches "
                     "0x%04X 0x%04X events %llu reads %llu writes %llu range %llu row 0x%08X; "
                     "word by word: x %u y %u half %u latches 0x%04X 0x%04X events %llu "
                     "reads %llu writes %llu range %llu row 0x%08X",
                     what, i, p->kind, p->a, p->x, p->y, p->half, p->latch_rg, p->latch_b,
                     (unsigned long long)p->events, (unsigned long long)p->reads,
                     (unsigned long long)p->writes, (unsigned long long)p->range_errors,
                     p->row_hash, q->x, q->y, q->half, q->latch_rg, q->latch_b,
                     (unsigned long long)q->events, (unsigned long long)q->reads,
                     (unsigned long long)q->writes, (unsigned long long)q->range_errors,
                     q->row_hash);
    }
}

static int count_trace(const struct dma_seen *s, char kind)
{
    int n = 0;
    for (int i = 0; i < s->ntrace; i++)
        n += s->trace[i].kind == kind;
    return n;
}

/* --- tests ---------------------------------------------------------------------- */

static void test_display_reset_state_and_register_readback(void **state)
{
    (void)state;
    assert_int_equal(run(e_reset_state), 0);
    assert_int_equal(seen[0], HW_DSP_CSR_READY);
    assert_int_equal(seen[1], 0);
    assert_int_equal(seen[2], 0);
    assert_int_equal(seen[3], 7);
    assert_int_equal(seen[4], HW_DSP_CSR_READY | HW_DSP_CSR_AUTOINC | HW_DSP_CSR_FMT_MASK);
    assert_int_equal(seen[5], 7);
    assert_int_equal(seen[6], 300);
    assert_int_equal(seen[7], 400);
    for (size_t i = 0; i < (size_t)512 * DPY_STRIDE; i++)
        if (dpy_frame(M)[i])
            fail_msg("frame memory not clear at %zu", i);
    assert_int_equal(DSP("ERASES"), 1);
}

static void test_display_rg16_autoinc_wraps_and_reads_back(void **state)
{
    (void)state;
    assert_int_equal(run(e_rg16), 0);
    assert_memory_equal(px(510, 7), "\x11\x22\x00", 3);
    assert_memory_equal(px(511, 7), "\x33\x44\x00", 3);
    assert_memory_equal(px(0, 8), "\x55\x66\x00", 3);
    assert_int_equal(seen[0], 1);
    assert_int_equal(seen[1], 8);
    assert_int_equal(seen[2], 0x1122);
    assert_int_equal(seen[3], 0x3344);
    assert_int_equal(seen[4], 0x5566);
    assert_int_equal(seen[5], 5);
    assert_int_equal(seen[6], 0xBBCC);
    assert_int_equal(DSP("WRITES"), 5);
    assert_int_equal(DSP("READS"), 4);
}

static void test_display_rgb2_two_words_a_pixel(void **state)
{
    (void)state;
    assert_int_equal(run(e_rgb2), 0);
    assert_int_equal(seen[0], 0);
    assert_int_equal(seen[1], 1);
    assert_memory_equal(px(0, 1), "\x01\x02\x03", 3);
    assert_memory_equal(px(1, 1), "\x04\x05\x06", 3);
    assert_int_equal(seen[2], 0x0102);
    assert_int_equal(seen[3], 0x03);
    assert_int_equal(seen[4], 0x0405);
    assert_int_equal(seen[5], 0x06);
    assert_memory_equal(px(9, 9), "\x08\x09\x0A", 3);
    assert_memory_equal(px(2, 1), "\x00\x00\x00", 3); /* the forgotten half */
    assert_int_equal(DSP("WRITES"), 3);
    assert_int_equal(DSP("READS"), 2);
}

static void test_display_plane_format_and_write_mask(void **state)
{
    (void)state;
    assert_int_equal(run(e_plane_and_mask), 0);
    assert_memory_equal(px(2, 2), "\x34\x56\x34", 3);
    assert_int_equal(seen[0], 0x34);
    assert_int_equal(seen[1], 0x56);
    assert_int_equal(seen[2], 0x34);
    assert_int_equal(seen[3], 0);
    assert_memory_equal(px(3, 2), "\x00\xDD\x00", 3);
    assert_memory_equal(px(4, 2), "\xA1\x00\xA3", 3);
    assert_int_equal(seen[4], 0xA100);
    assert_int_equal(seen[5], 0xA3);
}

static void test_display_erase_clears_masked_planes(void **state)
{
    (void)state;
    assert_int_equal(run(e_erase), 0);
    assert_int_equal(seen[0], HW_DSP_CSR_READY);
    assert_int_equal(seen[1], HW_DSP_CSR_READY | HW_DSP_FMT_PLANE);
    assert_memory_equal(px(0, 10), "\x00\x00\x00", 3);
    assert_memory_equal(px(0, 20), "\x00\x00\x00", 3);
    assert_int_equal(DSP("ERASES"), 2);
    assert_int_equal(DSP("WRITES"), 2); /* erase is not counted as pixel writes */
    /* rows 10 and 20 announced after being written (the address left row 10;
     * erase flushed row 20), row 10 again by the first erase (R, G changed),
     * both by the second (B) */
    assert_int_equal(count_lines(10), 3);
    assert_int_equal(count_lines(20), 2);
    assert_int_equal(count_lines(-1), 5);
}

static void test_display_out_of_range_is_dropped_and_counted(void **state)
{
    (void)state;
    assert_int_equal(run(e_range), 0);
    assert_memory_equal(px(511, 511), "\x01\x01\x00", 3);
    assert_int_equal(seen[0], 0);
    assert_int_equal(seen[1], 512);
    assert_int_equal(seen[2], 0);
    assert_int_equal(seen[3], 1);
    assert_int_equal(seen[4], 0);
    assert_memory_equal(px(0, 0), "\x00\x00\x00", 3);
    assert_int_equal(DSP("WRITES"), 1);
    assert_int_equal(DSP("READS"), 0);
    assert_int_equal(DSP("RANGE_ERRORS"), 3);
}

static void test_display_reserved_format_and_bad_port_fault(void **state)
{
    assert_int_equal(run(e_reserved), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "reserved format"));
    teardown(state);
    assert_int_equal(run(e_no_such_register), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "port 0x0045 (DSP +5) cannot be read"));
}

static void test_display_line_notices_batched_per_row(void **state)
{
    (void)state;
    assert_int_equal(run(e_frame), 0);
    for (int y = 0; y < 8; y++)
        assert_int_equal(seen[y], 1);        /* each row once, as soon as it was done */
    assert_true(row_ok);
    assert_int_equal(seen[10], 1);
    assert_int_equal(seen[11], 0);
    assert_int_equal(seen[12], 1);
    assert_int_equal(seen[13], 2 << 8 | 5); /* row 1 */
    assert_int_equal(count_lines(-1), 9);
    assert_int_equal(DSP("LINE_NOTES"), 9);
    assert_int_equal(DSP("WRITES"), 8 * 512 + 512 + 74);
    assert_int_equal(DSP("READS"), 512);
    /* frame begin first, end last, complete */
    assert_int_equal(notes[0].kind, 'B');
    assert_int_equal(notes[0].a, 1);
    assert_int_equal(notes[nnotes - 1].kind, 'E');
    assert_int_equal(notes[nnotes - 1].a, 1);
    assert_int_equal(notes[nnotes - 1].b, 1);
    assert_int_equal(dpy_frames(M), 1);
    assert_false(dpy_frame_open(M));
}

static void test_display_unfinished_frame_ends_incomplete_at_halt(void **state)
{
    (void)state;
    assert_int_equal(run(e_frame_unfinished), MACH_EXIT_FAULT);
    assert_int_equal(nnotes, 3);
    assert_int_equal(notes[0].kind, 'B');
    assert_int_equal(notes[1].kind, 'L');
    assert_int_equal(notes[1].a, 50);
    assert_int_equal(notes[2].kind, 'E');
    assert_int_equal(notes[2].b, 0);
}

static void test_display_listener_list_is_bounded(void **state)
{
    (void)state;
    struct mach_cfg c;
    char why[256];
    struct dpy_listener l = {NULL, NULL, NULL, NULL};
    mach_cfg_default(&c);
    c.entry = e_reset_state;
    assert_int_equal(mach_create(&M, &c, why, sizeof why), 0);
    for (int i = 0; i < DPY_LISTENERS; i++)
        assert_int_equal(dpy_listen(M, &l), 0);
    assert_int_equal(dpy_listen(M, &l), -1);
}

static void test_display_dma_is_the_words_one_by_one(void **state)
{
    (void)state;
    struct dma_seen *a = &by_dma, *b = &by_words;
    run_script(a, 0, 0, 0, 0);
    run_script(b, 1, 0, 0, 0);
    assert_int_equal(a->exit, 0);
    seen_compare(a, b, "no service");
    /* the script did what it means to: rows told of as the address left
     * them, a row written unchanged not told of, pixels out of range */
    assert_true(count_trace(a, 'L') >= 10);
    for (int i = 0; i < a->ntrace; i++)
        assert_false(a->trace[i].a == 44 || a->trace[i].a == 54);
    assert_int_equal(a->trace[0].a, 40);
    assert_int_equal(a->trace[0].x, 0);       /* announced by the step off row 40 */
    assert_int_equal(a->trace[0].y, 41);
    /* 4 past (511, 511) in RG16; 2 pixels (first words) past it in RGB2;
     * the one at X = 600 before it steps to (0, 62) */
    assert_int_equal(a->dsp.range_errors, 4 + 2 + 1);
    assert_int_equal(a->events, 7580);      /* the script's length, for the next test */
    assert_memory_equal(a->fb + 40 * DPY_STRIDE, b->fb + 40 * DPY_STRIDE, DPY_STRIDE);
}

static void test_display_dma_stops_at_the_machines_work(void **state)
{
    (void)state;
    /* the service every `every` events: it sees the device as the words one
     * by one leave it, and the transfer goes on after it */
    static const uint64_t every[] = {1, 2, 3, 7, 100, 511, 513, 1023};
    for (size_t i = 0; i < 2 * sizeof every / sizeof every[0]; i++) {
        struct dma_seen *a = &by_dma, *b = &by_words;
        char what[64];
        int poke = i >= sizeof every / sizeof every[0];
        uint64_t e = every[i % (sizeof every / sizeof every[0])];
        snprintf(what, sizeof what, "service every %llu%s", (unsigned long long)e,
                 poke ? ", row 99 dirty" : "");
        run_script(a, 0, e, 0, poke);
        run_script(b, 1, e, 0, poke);
        assert_int_equal(a->exit, 0);
        assert_true(count_trace(a, 'S') >= (int)(a->events / e) - 1 ||
                    a->ntrace == TRACE_MAX);
        seen_compare(a, b, what);
    }
}

static void test_display_dma_event_limit_mid_block(void **state)
{
    (void)state;
    /* the limit falls all along the script (7580 events), inside blocks of
     * each kind: the same word is the last one made, the same state left */
    for (uint64_t lim = 1; lim < 7580; lim += 59) {
        struct dma_seen *a = &by_dma, *b = &by_words;
        char what[64];
        snprintf(what, sizeof what, "event limit %llu", (unsigned long long)lim);
        run_script(a, 0, 0, lim, 0);
        run_script(b, 1, 0, lim, 0);
        assert_int_equal(a->exit, MACH_EXIT_FAULT);
        assert_int_equal(a->events, lim + 1);
        seen_compare(a, b, what);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_display_reset_state_and_register_readback, teardown),
        cmocka_unit_test_teardown(test_display_rg16_autoinc_wraps_and_reads_back, teardown),
        cmocka_unit_test_teardown(test_display_rgb2_two_words_a_pixel, teardown),
        cmocka_unit_test_teardown(test_display_plane_format_and_write_mask, teardown),
        cmocka_unit_test_teardown(test_display_erase_clears_masked_planes, teardown),
        cmocka_unit_test_teardown(test_display_out_of_range_is_dropped_and_counted, teardown),
        cmocka_unit_test_teardown(test_display_reserved_format_and_bad_port_fault, teardown),
        cmocka_unit_test_teardown(test_display_line_notices_batched_per_row, teardown),
        cmocka_unit_test_teardown(test_display_unfinished_frame_ends_incomplete_at_halt,
                                  teardown),
        cmocka_unit_test_teardown(test_display_listener_list_is_bounded, teardown),
        cmocka_unit_test_teardown(test_display_dma_is_the_words_one_by_one, teardown),
        cmocka_unit_test_teardown(test_display_dma_stops_at_the_machines_work, teardown),
        cmocka_unit_test_teardown(test_display_dma_event_limit_mid_block, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
