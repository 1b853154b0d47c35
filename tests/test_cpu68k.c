/* test-objs: emu/machine emu/cpu_host emu/cpu_m68k emu/fwimage emu/dev_console emu/dev_reader emu/dev_printer emu/dev_panel emu/dev_clock emu/dev_display */
/*
 * test_cpu68k.c -- the 68020 binding (emu/cpu_m68k.c, emu/fwimage.c): a
 * small image, tests/m68k/cputest.S (built to $BUILD/m68k-tests/
 * cputest.elf), runs one case per front-panel switch setting: the devices
 * through the port window, DMA, the SCU's settings, the drum's overlays,
 * and every fault -- bus error, illegal instruction, address error, divide
 * by zero, the instruction limit, stack overflow, an entry that returns,
 * halt codes, bad port and SCU accesses -- each an exit code and a message
 * naming the PC.  Plus images that do not load or do not fit.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hw.h"
#include "dev_display.h"
#include "machine.h"
#include "mach_rig.h"

static char image[4096];

static const char *img_path(void)
{
    const char *b = getenv("BUILD");
    snprintf(image, sizeof image, "%s/m68k-tests/cputest.elf", b && *b ? b : "build");
    return image;
}

static struct mach_cfg cfg_case(unsigned sw)
{
    struct mach_cfg c;
    mach_cfg_default(&c);
    c.cpu = MACH_CPU_M68020;
    c.image = img_path();
    c.core_words = 16384;
    c.stack_words = 1024;
    c.switches = (uint16_t)sw;
    c.max_insns = 10000000; /* every case halts long before */
    return c;
}


static int run_cfg(struct mach_cfg *c)
{
    char why[256];
    int rc = rig_make(c, why, sizeof why);
    if (rc != MACH_EXIT_OK)
        fail_msg("mach_create: %s", why);
    rc = mach_run(M);
    fflush(con_f);
    fflush(lpt_f);
    return rc;
}

static int run_case(unsigned sw)
{
    struct mach_cfg c = cfg_case(sw);
    return run_cfg(&c);
}



static uint32_t measure(unsigned k)
{
    assert_true(reg("PNL", "MEASURED", 0) & (1u << k));
    return (uint32_t)reg("PNL", "MEASURE", k);
}

static void expect_fault(unsigned sw, enum mach_fault f, const char *text)
{
    assert_int_equal(run_case(sw), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, f);
    if (!strstr(mach_fault_msg(M), text))
        fail_msg("fault message \"%s\" lacks \"%s\"", mach_fault_msg(M), text);
}

/* --- the devices ---------------------------------------------------------- */

static void test_cpu68k_ports_reach_every_device(void **st)
{
    (void)st;
    struct mach_cfg c = cfg_case(0);
    c.tape_mem[0] = "Zscene";
    c.tape_len[0] = 6;
    c.tape[0] = "mem";
    assert_int_equal(run_cfg(&c), MACH_EXIT_OK);
    assert_int_equal(M->halt_code, HW_HALT_OK);
    assert_int_equal(con_len, 3);
    assert_memory_equal(con_buf, "hi\n", 3);          /* console */
    assert_int_equal(lpt_len, 3);
    assert_memory_equal(lpt_buf, "P\nZ", 3);          /* printer, reader */
    assert_int_equal(measure(1), 0x12345678);         /* panel */
    /* the clock: the accesses before it and itself (switches 1, console 3,
     * printer 2, reader 2, printer 1, measurement 3, phase 1, CLK_LO 1) */
    assert_int_equal(measure(2), 14);
    assert_int_equal(mach_events(M), 14 + 1 + 3 + 4 + 4 + 1); /* + CLK_HI, key 2, display, DMA, phase */
    assert_int_equal(reg("PNL", "PHASE", 0), HW_PH_DONE);
    assert_int_equal(reg("PNL", "PHASE_ENTRIES", HW_PH_READ), 1);
    /* the DMA of 4 words to row 3, RG16: R = high byte, G = low */
    const uint8_t *fb = dpy_frame(M);
    for (int i = 0; i < 4; i++) {
        const uint8_t *px = fb + (size_t)3 * DPY_STRIDE + (size_t)i * 3;
        assert_int_equal(px[0], 2 * i + 1);
        assert_int_equal(px[1], 2 * i + 2);
        assert_int_equal(px[2], 0);
    }
    assert_int_equal(reg("DSP", "WRITES", 0), 4);
    /* the counted work: every access an event, every instruction counted */
    assert_true(mach_insns(M) > 50 && mach_insns(M) < 500);
    uint64_t sum = 0;
    for (int p = 0; p < HW_PH_COUNT; p++)
        sum += reg("PNL", "PHASE_INSNS", p);
    assert_true(sum == mach_insns(M)); /* the phases share out every one */
    assert_true(reg("PNL", "PHASE_INSNS", HW_PH_BOOT) > 0); /* to a block: the counts move at block starts */
}

static void test_cpu68k_scu_reports_the_settings(void **st)
{
    (void)st;
    assert_int_equal(run_case(14), MACH_EXIT_OK);
    struct mach_cpu_info ci;
    mach_cpu_info(M, &ci);
    assert_int_equal(measure(3), 16384 - 1);
    assert_int_equal(measure(4), M->image_words + 1024); /* data above image and stack */
    assert_int_equal(measure(5), 1024);
    assert_int_equal(measure(6), (M->image_words + 1024) * 2u); /* SP at start */
    assert_int_equal(M->data_base, M->image_words + 1024);
    assert_int_equal(ci.image_words, M->image_words);
    assert_int_equal(M->image_words, 2048); /* cputest.ld: a page */
    /* the stack peak and the image are in the core peak */
    assert_int_equal(mach_core_peak(M), M->image_words + M->stack_peak);
}

static void test_cpu68k_drum_loads_overlays(void **st)
{
    (void)st;
    assert_int_equal(run_case(15), MACH_EXIT_OK);
    assert_int_equal(measure(7), 0xB); /* the second overlay ran last */
    assert_int_equal(measure(8), 1);   /* and is the one in core */
    struct mach_cpu_info ci;
    mach_cpu_info(M, &ci);
    assert_int_equal(ci.noverlays, 2);
    assert_string_equal(ci.ovl[0].name, "a");
    assert_string_equal(ci.ovl[1].name, "b");
    assert_int_equal(ci.ovl[0].loads, 1);
    assert_int_equal(ci.ovl[1].loads, 1);
    assert_int_equal(ci.overlay_loads, 2);
    assert_int_equal(ci.overlay_words_loaded, ci.ovl[0].words + ci.ovl[1].words);
    assert_int_equal(ci.overlay_words, ci.ovl[1].words); /* the region fits the larger */
}

/* --- faults -------------------------------------------------------------------- */

static void test_cpu68k_bus_error_names_pc_and_address(void **st)
{
    (void)st;
    expect_fault(1, MACH_FAULT_BUS, "bus error: read of 2 bytes at 0x00F00000");
    assert_non_null(strstr(mach_fault_msg(M), "PC 0x"));
    assert_non_null(strstr(mach_fault_msg(M), "c_bus"));
}

static void test_cpu68k_illegal_instruction(void **st)
{
    (void)st;
    expect_fault(2, MACH_FAULT_CPU, "illegal instruction (exception vector 4) at PC 0x");
    assert_non_null(strstr(mach_fault_msg(M), "c_illegal"));
}

static void test_cpu68k_divide_by_zero(void **st)
{
    (void)st;
    expect_fault(3, MACH_FAULT_CPU, "divide by zero (exception vector 5)");
}

static void test_cpu68k_address_error_on_odd_pc(void **st)
{
    (void)st;
    expect_fault(10, MACH_FAULT_CPU, "address error");
}

static void test_cpu68k_instruction_limit_stops_a_runaway(void **st)
{
    (void)st;
    struct mach_cfg c = cfg_case(4);
    c.max_insns = 100000;
    assert_int_equal(run_cfg(&c), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_INSNS);
    assert_non_null(strstr(mach_fault_msg(M), "more than 100000 instructions (--max-insns)"));
    assert_true(mach_insns(M) > 100000 && mach_insns(M) < 100100); /* to the block */
}

static void test_cpu68k_stack_overflow(void **st)
{
    (void)st;
    expect_fault(5, MACH_FAULT_STACK, "stack overflow: firmware stack needs more than 1024 words");
    assert_int_equal(M->stack_peak, 1024);
}

static void test_cpu68k_entry_that_returns(void **st)
{
    (void)st;
    expect_fault(6, MACH_FAULT_RETURN, "returned from its entry point");
}

static void test_cpu68k_halt_codes(void **st)
{
    (void)st;
    assert_int_equal(run_case(7), MACH_EXIT_SCENE);
    assert_int_equal(M->halt_code, HW_HALT_SCENE);
    teardown(NULL);
    expect_fault(8, MACH_FAULT_BUG, "firmware bug");
    teardown(NULL);
    expect_fault(9, MACH_FAULT_HALT, "halt with unknown code 77");
}

static void test_cpu68k_port_window_takes_words(void **st)
{
    (void)st;
    expect_fault(11, MACH_FAULT_BUS, "write of 1 bytes at 0xFFFF8000: the port window takes 16-bit words");
}

static void test_cpu68k_unknown_port_is_a_fault_with_pc(void **st)
{
    (void)st;
    expect_fault(12, MACH_FAULT_PORT, "no device at port 0x0180 (read) (PC 0x");
}

static void test_cpu68k_unknown_scu_register(void **st)
{
    (void)st;
    expect_fault(13, MACH_FAULT_BUS, "no such SCU register");
}

static void test_cpu68k_drum_transfer_outside_the_region(void **st)
{
    (void)st;
    expect_fault(16, MACH_FAULT_DEVICE, "outside the drum or the overlay region");
}

/* --- images that cannot run ------------------------------------------------ */

static void test_cpu68k_image_too_large_for_core(void **st)
{
    (void)st;
    char why[256];
    struct mach_cfg c = cfg_case(0);
    c.core_words = 2048 + 1024; /* image 2048 + stack 1024: nothing left */
    assert_int_equal(rig_make(&c, why, sizeof why), MACH_EXIT_FAULT);
    assert_null(M);
    assert_non_null(strstr(why, "core exhausted: the firmware image needs 2048 words and its "
                                "stack 1024"));
    teardown(NULL);
    c.core_words = 2048 + 1024 + 1;
    assert_int_equal(rig_make(&c, why, sizeof why), MACH_EXIT_OK);
}

static void test_cpu68k_bad_images_are_refused(void **st)
{
    (void)st;
    char why[256];
    static const char junk[] = "\x7f" "ELF not really an executable at all..........................";
    struct mach_cfg c = cfg_case(0);
    c.image_mem = "hello";
    c.image_len = 5;
    assert_int_equal(rig_make(&c, why, sizeof why), MACH_EXIT_USAGE);
    assert_non_null(strstr(why, "not an ELF file"));
    teardown(NULL);
    c.image_mem = junk;
    c.image_len = sizeof junk;
    assert_int_equal(rig_make(&c, why, sizeof why), MACH_EXIT_USAGE);
    assert_non_null(strstr(why, "not a 32-bit big-endian 68k executable"));
    teardown(NULL);
    c.image_mem = NULL;
    c.image = "/nonexistent/senko-fw.elf";
    assert_int_equal(rig_make(&c, why, sizeof why), MACH_EXIT_USAGE);
    assert_non_null(strstr(why, "No such file"));
    teardown(NULL);
    /* every truncation of the real test image is refused or runs cleanly */
    FILE *f = fopen(img_path(), "rb");
    assert_non_null(f);
    static uint8_t buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    assert_true(n > 1000);
    for (size_t cut = 0; cut < n; cut += 97) {
        c.image_mem = buf;
        c.image_len = cut;
        int rc = rig_make(&c, why, sizeof why);
        assert_true(rc == MACH_EXIT_USAGE || rc == MACH_EXIT_OK);
        teardown(NULL);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_cpu68k_ports_reach_every_device, teardown),
        cmocka_unit_test_teardown(test_cpu68k_scu_reports_the_settings, teardown),
        cmocka_unit_test_teardown(test_cpu68k_drum_loads_overlays, teardown),
        cmocka_unit_test_teardown(test_cpu68k_bus_error_names_pc_and_address, teardown),
        cmocka_unit_test_teardown(test_cpu68k_illegal_instruction, teardown),
        cmocka_unit_test_teardown(test_cpu68k_divide_by_zero, teardown),
        cmocka_unit_test_teardown(test_cpu68k_address_error_on_odd_pc, teardown),
        cmocka_unit_test_teardown(test_cpu68k_instruction_limit_stops_a_runaway, teardown),
        cmocka_unit_test_teardown(test_cpu68k_stack_overflow, teardown),
        cmocka_unit_test_teardown(test_cpu68k_entry_that_returns, teardown),
        cmocka_unit_test_teardown(test_cpu68k_halt_codes, teardown),
        cmocka_unit_test_teardown(test_cpu68k_port_window_takes_words, teardown),
        cmocka_unit_test_teardown(test_cpu68k_unknown_port_is_a_fault_with_pc, teardown),
        cmocka_unit_test_teardown(test_cpu68k_unknown_scu_register, teardown),
        cmocka_unit_test_teardown(test_cpu68k_drum_transfer_outside_the_region, teardown),
        cmocka_unit_test_teardown(test_cpu68k_image_too_large_for_core, teardown),
        cmocka_unit_test_teardown(test_cpu68k_bad_images_are_refused, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
