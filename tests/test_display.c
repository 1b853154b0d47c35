/* test-objs: emu/machine emu/dev_console emu/dev_reader emu/dev_printer emu/dev_panel emu/dev_clock emu/dev_display */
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

/* --- observer that records what it hears ----------------------------------- */

struct note { char kind; int a, b; };
static struct note notes[4096];
static int nnotes;
static int row_ok; /* in line(): the row is already in the frame memory */

static void on_line(void *ctx, int y)
{
    (void)ctx;
    if (nnotes < 4096)
        notes[nnotes++] = (struct note){'L', y, 0};
    /* the change is visible when told of */
    if (y == 3 && dsp_frame(M)[3 * DSP_STRIDE] == 0x33)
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
    static const struct dsp_listener lis = {NULL, on_line, on_begin, on_end};
    mach_cfg_default(&c);
    c.entry = entry;
    c.core_words = 16384;
    c.stack_words = 4096;
    nnotes = 0;
    row_ok = 0;
    memset(seen, 0, sizeof seen);
    assert_int_equal(mach_create(&M, &c, why, sizeof why), 0);
    assert_int_equal(dsp_listen(M, &lis), 0);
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
    return dsp_frame(M) + (size_t)y * DSP_STRIDE + (size_t)x * 3;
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
    uint16_t b = (uint16_t)hw_stack_words();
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
    for (size_t i = 0; i < (size_t)512 * DSP_STRIDE; i++)
        if (dsp_frame(M)[i])
            fail_msg("frame memory not clear at %zu", i);
    assert_int_equal(M->dsp.erases, 1);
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
    assert_int_equal(M->dsp.writes, 5);
    assert_int_equal(M->dsp.reads, 4);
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
    assert_int_equal(M->dsp.writes, 3);
    assert_int_equal(M->dsp.reads, 2);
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
    assert_int_equal(M->dsp.erases, 2);
    assert_int_equal(M->dsp.writes, 2); /* erase is not counted as pixel writes */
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
    assert_int_equal(M->dsp.writes, 1);
    assert_int_equal(M->dsp.reads, 0);
    assert_int_equal(M->dsp.range_errors, 3);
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
    assert_int_equal(M->dsp.line_notes, 9);
    assert_int_equal(M->dsp.writes, 8 * 512 + 512 + 74);
    assert_int_equal(M->dsp.reads, 512);
    /* frame begin first, end last, complete */
    assert_int_equal(notes[0].kind, 'B');
    assert_int_equal(notes[0].a, 1);
    assert_int_equal(notes[nnotes - 1].kind, 'E');
    assert_int_equal(notes[nnotes - 1].a, 1);
    assert_int_equal(notes[nnotes - 1].b, 1);
    assert_int_equal(dsp_frames(M), 1);
    assert_false(dsp_frame_open(M));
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
    struct dsp_listener l = {NULL, NULL, NULL, NULL};
    mach_cfg_default(&c);
    c.entry = e_reset_state;
    assert_int_equal(mach_create(&M, &c, why, sizeof why), 0);
    for (int i = 0; i < DSP_LISTENERS; i++)
        assert_int_equal(dsp_listen(M, &l), 0);
    assert_int_equal(dsp_listen(M, &l), -1);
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
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
