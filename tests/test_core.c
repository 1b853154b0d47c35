/* test-objs: fw/core fw/io tests/hw_double emu/dev_display */
/*
 * test_core.c -- the lifetime-stack allocator (firmware/core.c) on the
 * hw_double machine.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "hw.h"
#include "hw_double.h"

static struct core C;

static void boot(uint32_t words, uint32_t stack)
{
    hwd_reset(words, stack);
    core_init(&C, hw_core(), hw_core_words(), hw_data_base());
}

static void test_core_lifetimes_nest_and_release(void **state)
{
    (void)state;
    boot(4096, 256);
    assert_int_equal(C.base, 256);
    core_ix s = core_alloc(&C, CORE_SCENE, 10, "scene");
    core_ix l = core_alloc(&C, CORE_LAMP, 20, "lamp");
    core_ix f = core_alloc(&C, CORE_FRAME, 30, "frame");
    core_ix n = core_alloc(&C, CORE_LINE, 40, "line");
    assert_true(s < l && l < f && f < n);
    assert_int_equal(core_check(&C), 0);
    uint32_t free_before_frame = 4096 - (f - CORE_HDR_WORDS);
    core_release(&C, CORE_FRAME);
    assert_int_equal(core_check(&C), 0);
    assert_int_equal(core_free_words(&C), free_before_frame);
    assert_int_equal(C.last + CORE_HDR_WORDS, l);
    /* the newest survivor can grow again */
    core_grow(&C, l, 5, "lamp more");
    assert_int_equal(core_size(&C, l), 25);
    core_ix f2 = core_alloc(&C, CORE_FRAME, 1, "frame2");
    assert_int_equal(core_check(&C), 0);
    core_release(&C, CORE_LAMP);
    assert_int_equal(C.last + CORE_HDR_WORDS, s);
    assert_int_equal(core_check(&C), 0);
    core_release(&C, CORE_SCENE);
    assert_int_equal(C.top, C.base);
    assert_int_equal(C.last, 0);
    assert_int_equal(core_check(&C), 0);
    (void)f2;
}

static void test_core_alignment_and_zeroing(void **state)
{
    (void)state;
    boot(8192, 3); /* odd stack: base rounds up to 4 */
    assert_int_equal(C.base, 4);
    for (uint32_t w = 0; w < 40; w++) {
        core_ix b = core_alloc(&C, CORE_SCENE, w, "odd");
        assert_int_not_equal(b, CORE_NIL);
        assert_int_equal(b % 2, 0);
        assert_int_equal(core_size(&C, b), w);
        uint16_t *p = core_ptr(&C, b);
        for (uint32_t i = 0; i < w; i++) {
            assert_int_equal(p[i], 0);
            p[i] = 0xFFFF;
        }
        assert_int_equal(core_check(&C), 0);
    }
    core_release(&C, CORE_SCENE);
    core_ix b = core_alloc(&C, CORE_LAMP, 2000, "again");
    uint16_t *p = core_ptr(&C, b);
    for (uint32_t i = 0; i < 2000; i++)
        assert_int_equal(p[i], 0);
}

static void test_core_grow_keeps_contents_and_zeroes_tail(void **state)
{
    (void)state;
    boot(4096, 64);
    core_ix b = core_alloc(&C, CORE_SCENE, 3, "x");
    uint16_t *p = core_ptr(&C, b);
    p[0] = 1, p[1] = 2, p[2] = 3;
    p[3] = 0x7777; /* the pad word: grow must zero it */
    core_grow(&C, b, 4, "x");
    p = core_ptr(&C, b);
    assert_int_equal(core_size(&C, b), 7);
    assert_int_equal(p[0], 1);
    assert_int_equal(p[2], 3);
    for (int i = 3; i < 7; i++)
        assert_int_equal(p[i], 0);
    core_shrink(&C, b, 2);
    assert_int_equal(core_size(&C, b), 2);
    assert_int_equal(C.top, b + 2);
    assert_int_equal(core_check(&C), 0);
    core_grow(&C, b, 0, "x");
    assert_int_equal(core_check(&C), 0);
}

static void grow_old(void *arg)
{
    (void)arg;
    core_ix a = core_alloc(&C, CORE_SCENE, 4, "a");
    core_alloc(&C, CORE_SCENE, 4, "b");
    core_grow(&C, a, 1, "a");
}

static void test_core_grow_of_old_block_is_a_bug(void **state)
{
    (void)state;
    boot(4096, 64);
    assert_int_equal(hwd_run(grow_old, NULL), HW_HALT_BUG);
    assert_non_null(strstr(hwd_console(), "not the newest"));
}

static void order_violation(void *arg)
{
    (void)arg;
    core_alloc(&C, CORE_FRAME, 4, "frame thing");
    core_alloc(&C, CORE_LAMP, 4, "lamp thing");
}

static void test_core_lifetime_order_violation_halts(void **state)
{
    (void)state;
    boot(4096, 64);
    assert_int_equal(hwd_run(order_violation, NULL), HW_HALT_BUG);
    assert_string_equal(hwd_console(), "core: lifetime order violated: lamp thing asks for LAMP "
                                       "while FRAME blocks are held\n");
}

static void exhaust2(void *arg)
{
    (void)arg;
    core_alloc(&C, CORE_SCENE, 1500, "scene");
    core_alloc(&C, CORE_FRAME, 1000, "span buffer");
}

static void exhaust_grow(void *arg)
{
    (void)arg;
    core_ix b = core_alloc(&C, CORE_SCENE, 100, "scene");
    for (;;)
        core_grow(&C, b, 100, "scene objects");
}

static void exhaust_huge(void *arg)
{
    (void)arg;
    core_alloc(&C, CORE_SCENE, 70000, "a table");
}

static void report_run(void *arg)
{
    (void)arg;
    core_alloc(&C, CORE_SCENE, 10, "scene");
    core_alloc(&C, CORE_FRAME, 19, "frame");
    core_release(&C, CORE_FRAME);
    core_report(&C);
}

static void test_core_exhaustion_message_names_numbers(void **state)
{
    (void)state;
    boot(2048, 40);
    assert_int_equal(hwd_run(exhaust2, NULL), HW_HALT_CORE);
    assert_string_equal(hwd_console(),
                        "core exhausted: span buffer needs 1002 words, 506 available (core 2048 words)\n");
    boot(2048, 48);
    assert_int_equal(hwd_run(exhaust_grow, NULL), HW_HALT_CORE);
    /* 48 + 2 + 1900 = 1950 used, 98 free, next grow needs 100 */
    assert_string_equal(hwd_console(),
                        "core exhausted: scene objects needs 100 words, 98 available (core 2048 words)\n");
    assert_int_equal(core_check(&C), 0);
}

/* What a --stats of the dead run shows: the front panel holds the
 * high-water mark it died at, the lifetimes' peaks and the failed request,
 * recorded before the halt (a run that dies never reaches fw_main's end). */
static void test_core_exhaustion_reports_peak_and_request(void **state)
{
    (void)state;
    boot(2048, 40);
    assert_int_equal(hwd_run(exhaust2, NULL), HW_HALT_CORE);
    assert_true(hwd_measured(HW_MK_HEAP_PEAK));
    assert_int_equal(hwd_measure(HW_MK_HEAP_PEAK), 1502);   /* 2 + 1500, the scene block */
    assert_int_equal(hwd_measure(HW_MK_CORE_SCENE), 1502);
    assert_true(hwd_measured(HW_MK_CORE_FRAME));
    assert_int_equal(hwd_measure(HW_MK_CORE_FRAME), 0);
    assert_int_equal(hwd_measure(HW_MK_CORE_NEED), 1002);
    assert_int_equal(hwd_measure(HW_MK_CORE_FREE), 506);
    boot(2048, 48);
    assert_int_equal(hwd_run(exhaust_grow, NULL), HW_HALT_CORE);
    assert_int_equal(hwd_measure(HW_MK_HEAP_PEAK), 1902);
    assert_int_equal(hwd_measure(HW_MK_CORE_NEED), 100);
    assert_int_equal(hwd_measure(HW_MK_CORE_FREE), 98);
    /* a block beyond any core: the request is its size */
    boot(2048, 40);
    assert_int_equal(hwd_run(exhaust_huge, NULL), HW_HALT_CORE);
    assert_int_equal(hwd_measure(HW_MK_CORE_NEED), 70000);
    assert_int_equal(hwd_measure(HW_MK_HEAP_PEAK), 0);
}

static void test_core_report_at_the_end_of_a_run(void **state)
{
    (void)state;
    boot(4096, 64);
    assert_int_equal(hwd_run(report_run, NULL), -1);
    assert_int_equal(hwd_measure(HW_MK_HEAP_PEAK), 12 + 22);
    assert_int_equal(hwd_measure(HW_MK_CORE_SCENE), 12);
    assert_int_equal(hwd_measure(HW_MK_CORE_LAMP), 0);
    assert_int_equal(hwd_measure(HW_MK_CORE_FRAME), 22);
    assert_int_equal(hwd_measure(HW_MK_CORE_LINE), 0);
    assert_false(hwd_measured(HW_MK_CORE_NEED));
}

static void test_core_checker_detects_corruption(void **state)
{
    (void)state;
    boot(4096, 64);
    core_ix a = core_alloc(&C, CORE_SCENE, 7, "a");
    core_ix b = core_alloc(&C, CORE_LAMP, 5, "b");
    core_alloc(&C, CORE_FRAME, 9, "c");
    assert_int_equal(core_check(&C), 0);
    uint16_t *m = hw_core();
    /* overrun of a by one word (past its pad) smashes b's header */
    uint16_t save = m[a + 8];
    m[a + 8] = 0;
    assert_int_not_equal(core_check(&C), 0);
    m[a + 8] = save;
    assert_int_equal(core_check(&C), 0);
    save = m[b - 1];
    m[b - 1] ^= 3; /* lifetime bits of b */
    assert_int_not_equal(core_check(&C), 0);
    m[b - 1] = save;
    C.top += 2; /* top past the newest block: the walk finds garbage there */
    assert_int_not_equal(core_check(&C), 0);
    C.top -= 2;
    C.peak = 1;
    assert_int_equal(core_check(&C), CORE_ERR_PEAK);
    C.peak = C.top - C.base;
    C.life_start[1] += 2;
    assert_int_not_equal(core_check(&C), 0);
    C.life_start[1] -= 2;
    C.last = 0;
    assert_int_equal(core_check(&C), CORE_ERR_LAST);
}

static void test_core_peaks(void **state)
{
    (void)state;
    boot(8192, 100);
    core_alloc(&C, CORE_SCENE, 100, "s");
    for (int i = 0; i < 5; i++) {
        core_alloc(&C, CORE_FRAME, 300 + 10 * i, "f");
        core_alloc(&C, CORE_LINE, 50, "l");
        core_release(&C, CORE_FRAME);
    }
    assert_int_equal(C.peak, 102 + 342 + 52);
    assert_int_equal(C.life_peak[CORE_SCENE], 102);
    assert_int_equal(C.life_peak[CORE_LAMP], 0);
    assert_int_equal(C.life_peak[CORE_FRAME], 342);
    assert_int_equal(C.life_peak[CORE_LINE], 52);
    assert_int_equal(C.top - C.base, 102);
}

static void bad_init(void *arg)
{
    (void)arg;
    core_init(&C, hw_core(), 4096, 1);
}

static void test_core_stack_reservation_at_least_two(void **state)
{
    (void)state;
    hwd_reset(4096, 1);
    assert_int_equal(hwd_run(bad_init, NULL), HW_HALT_USAGE);
}

static void test_core_full_address_space(void **state)
{
    (void)state;
    boot(65536, 2);
    core_ix b = core_alloc(&C, CORE_SCENE, CORE_BLOCK_MAX, "all");
    assert_int_equal(b, 4);
    assert_int_equal(core_free_words(&C), 0);
    assert_int_equal(core_check(&C), 0);
}

/* random operations against a simple model */
static void test_core_random_against_model(void **state)
{
    (void)state;
    srand(12345);
    boot(20000, 500);
    for (int it = 0; it < 20000; it++) {
        int op = rand() % 10;
        unsigned cur = 0; /* the longest lifetime allowed now */
        for (unsigned l = 0; l < CORE_NLIFE; l++)
            if (C.life_last[l])
                cur = l;
        if (op < 5) {
            unsigned life = cur + (unsigned)rand() % (CORE_NLIFE - cur);
            uint32_t w = (uint32_t)rand() % 60;
            if (w + 2 + 1 > core_free_words(&C)) {
                core_release(&C, CORE_SCENE);
                continue;
            }
            core_ix b = core_alloc(&C, life, w, "r");
            assert_int_equal(b % 2, 0);
            uint16_t *p = core_ptr(&C, b);
            for (uint32_t i = 0; i < w; i++)
                assert_int_equal(p[i], 0), p[i] = (uint16_t)rand();
        } else if (op < 7) {
            core_release(&C, (enum core_life)(rand() % CORE_NLIFE));
        } else if (C.last) {
            core_ix b = (core_ix)(C.last + CORE_HDR_WORDS);
            uint32_t sz = core_size(&C, b);
            if (op < 9 && core_free_words(&C) > 20)
                core_grow(&C, b, (uint32_t)rand() % 10, "g");
            else
                core_shrink(&C, b, sz ? (uint32_t)rand() % sz : 0);
        }
        assert_int_equal(core_check(&C), 0);
        assert_true(C.peak >= C.top - C.base);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_core_lifetimes_nest_and_release),
        cmocka_unit_test(test_core_alignment_and_zeroing),
        cmocka_unit_test(test_core_grow_keeps_contents_and_zeroes_tail),
        cmocka_unit_test(test_core_grow_of_old_block_is_a_bug),
        cmocka_unit_test(test_core_lifetime_order_violation_halts),
        cmocka_unit_test(test_core_exhaustion_message_names_numbers),
        cmocka_unit_test(test_core_exhaustion_reports_peak_and_request),
        cmocka_unit_test(test_core_report_at_the_end_of_a_run),
        cmocka_unit_test(test_core_checker_detects_corruption),
        cmocka_unit_test(test_core_peaks),
        cmocka_unit_test(test_core_stack_reservation_at_least_two),
        cmocka_unit_test(test_core_full_address_space),
        cmocka_unit_test(test_core_random_against_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
