/* test-objs: emu/machine emu/cpu_host emu/cpu_m68k emu/fwimage emu/dev_console emu/dev_reader emu/dev_printer emu/dev_panel emu/dev_clock emu/dev_display */
/*
 * test_machine.c -- the machine (emu/machine.c and the small devices): core
 * limits, the stack and its guard, halts and faults, the reader, console,
 * printer, panel, clock, DMA and the register tables.  Each test runs its
 * own entry function on the core stack (the machine's cfg.entry), so the
 * firmware is not linked.  Runs under ASan + UBSan.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dev_display.h"
#include "hw.h"
#include "machine.h"
#include "mach_rig.h"

/* --- harness: capture console and printer, run one entry -------------------- */


static struct mach_cfg cfg_for(void (*entry)(void))
{
    struct mach_cfg c;
    mach_cfg_default(&c);
    c.entry = entry;
    c.core_words = 16384;
    c.stack_words = 4096; /* ASan's own routines take ~1.2 kW of it */
    return c;
}

static int make(struct mach_cfg *c)
{
    char why[256];
    return rig_make(c, why, sizeof why);
}

static int run_cfg(struct mach_cfg *c)
{
    assert_int_equal(make(c), MACH_EXIT_OK);
    int rc = mach_run(M);
    fflush(con_f);
    fflush(lpt_f);
    return rc;
}

static int run(void (*entry)(void))
{
    struct mach_cfg c = cfg_for(entry);
    return run_cfg(&c);
}



static void puts_port(uint16_t port, const char *s)
{
    while (*s)
        hw_out(port, (uint8_t)*s++);
}

/* values the entries leave for the tests to check */
static uint32_t seen[64];
static volatile int depth_limit = 1 << 30;

/* --- entries ------------------------------------------------------------------ */

static void e_halt0(void) { hw_halt(0); }
static void e_halt1(void) { hw_halt(HW_HALT_USAGE); }
static void e_halt2(void) { hw_halt(HW_HALT_SCENE); }
static void e_halt3(void) { hw_halt(HW_HALT_CORE); }
static void e_halt5(void) { hw_halt(HW_HALT_BUG); }
static void e_halt9(void) { hw_halt(9); }
static void e_return(void) { }

static void e_sizes(void)
{
    uint16_t *core = hw_core();
    seen[0] = hw_core_words();
    seen[1] = hw_data_base();
    /* every heap word is usable, the last one included */
    for (uint32_t i = hw_data_base(); i < hw_core_words(); i++)
        core[i] = (uint16_t)i;
    seen[2] = core[hw_core_words() - 1];
    hw_halt(0);
}

static void e_uses_stack(void)
{
    volatile uint16_t buf[1000];
    for (int i = 0; i < 1000; i++)
        buf[i] = (uint16_t)i;
    seen[0] = buf[999];
    hw_halt(0);
}

static int deep(int n)
{
    volatile char buf[256];
    buf[0] = (char)n;
    if (n > depth_limit)
        return 0;
    return deep(n + 1) + buf[0];
}

static void e_overflow(void)
{
    seen[0] = (uint32_t)deep(0);
    hw_halt(0);
}

static void e_beyond_core(void)
{
    volatile uint16_t *core = hw_core();
    seen[0] = core[hw_core_words()]; /* core_words 6144: exactly 3 pages */
    hw_halt(0);
}

static void e_bad_in(void) { seen[0] = hw_in(0x30); hw_halt(0); }
static void e_bad_out(void) { hw_out(0x0123, 7); hw_halt(0); }
static void e_write_clock(void) { hw_out(HW_CLK_LO, 1); hw_halt(0); }
static void e_read_console(void) { seen[0] = hw_in(HW_CON_DATA); hw_halt(0); }
static void e_bad_unit(void) { hw_out(HW_RDR_UNIT, 2); hw_halt(0); }
static void e_bad_key(void) { hw_out(HW_PNL_KEY, 40); hw_halt(0); }
static void e_bad_phase(void) { hw_out(HW_PNL_PHASE, HW_PH_COUNT); hw_halt(0); }

static void e_reader(void)
{
    uint32_t n = 0;
    uint16_t v;
    char name[64];
    int k = 0;
    hw_out(HW_RDR_UNIT, 0);
    while ((v = hw_in(HW_RDR_NAME)) != 0 && k < 63)
        name[k++] = (char)v;
    name[k] = 0;
    seen[0] = strcmp(name, "scene.scn") == 0;
    seen[1] = hw_in(HW_RDR_NAME); /* stays 0 */
    seen[2] = hw_in(HW_RDR_DATA); /* 'a' */
    hw_out(HW_RDR_UNIT, 1);
    while ((v = hw_in(HW_RDR_DATA)) != HW_RDR_EOF)
        seen[10 + n++] = v;
    seen[3] = n;
    seen[4] = hw_in(HW_RDR_DATA); /* EOF again */
    hw_out(HW_RDR_UNIT, 0);       /* unit 0 kept its place */
    seen[5] = hw_in(HW_RDR_DATA); /* 'b' */
    seen[6] = hw_in(HW_RDR_DATA); /* EOF */
    seen[7] = hw_in(HW_RDR_NAME); /* label rewound: 's' */
    hw_halt(0);
}

static void e_no_tape(void)
{
    hw_out(HW_RDR_UNIT, 1);
    seen[0] = hw_in(HW_RDR_DATA);
    seen[1] = hw_in(HW_RDR_NAME);
    hw_halt(0);
}

static void e_output(void)
{
    puts_port(HW_CON_DATA, "line one\npartial");
    puts_port(HW_LPT_DATA, "1.5\n2.25\n");
    hw_halt(0);
}

static void e_clock(void)
{
    for (int i = 0; i < 4; i++) {
        uint16_t lo = hw_in(HW_CLK_LO);
        uint16_t hi = hw_in(HW_CLK_HI);
        seen[i] = (uint32_t)hi << 16 | lo;
    }
    hw_out(HW_CON_DATA, 'x');
    seen[4] = hw_in(HW_CLK_LO);
    hw_halt(0);
}

static void measure(uint16_t key, uint32_t v)
{
    hw_out(HW_PNL_VAL_LO, (uint16_t)v);
    hw_out(HW_PNL_VAL_HI, (uint16_t)(v >> 16));
    hw_out(HW_PNL_KEY, key);
}

static void e_panel(void)
{
    seen[0] = hw_in(HW_PNL_SWITCHES);
    hw_out(HW_PNL_PHASE, HW_PH_READ);
    measure(HW_MK_OBJECTS, 3);
    measure(HW_MK_HEAP_PEAK, 123456);
    hw_out(HW_PNL_PHASE, HW_PH_PREPARE);
    hw_out(HW_PNL_PHASE, HW_PH_PASS1);
    hw_out(HW_PNL_PHASE, HW_PH_PASS2);
    hw_out(HW_PNL_PHASE, HW_PH_PASS1); /* entered twice */
    hw_out(HW_PNL_PHASE, HW_PH_DONE);
    seen[1] = hw_in(HW_PNL_PHASE);
    hw_halt(0);
}

static void e_dma(void)
{
    uint16_t *core = hw_core();
    uint16_t at = (uint16_t)hw_data_base();
    const char *s = "dma!\n";
    for (int i = 0; s[i]; i++)
        core[at + i] = (uint16_t)s[i];
    hw_dma(HW_LPT_DATA, HW_DMA_OUT, at, 5);
    hw_dma(HW_RDR_DATA, HW_DMA_IN, (uint16_t)(at + 10), 4); /* "xyz" + EOF */
    for (int i = 0; i < 4; i++)
        seen[i] = core[at + 10 + i];
    seen[4] = hw_in(HW_CLK_LO);
    hw_halt(0);
}

static void e_dma_direction(void)
{
    hw_dma(HW_LPT_DATA, 2, (uint16_t)hw_data_base(), 1);
    hw_halt(0);
}

static void e_dma_beyond(void)
{
    hw_dma(HW_LPT_DATA, HW_DMA_OUT, (uint16_t)(hw_core_words() - 2), 3);
    hw_halt(0);
}

/* --- tests ---------------------------------------------------------------------- */

static void test_machine_core_size_limits(void **state)
{
    (void)state;
    struct mach_cfg c;
    char why[256];
    struct machine *m;
    const uint32_t bad[][2] = {{0, 256}, {65537, 256}, {0, 0}, {4096, 255},
                               {4096, 65536}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        c = cfg_for(e_halt0);
        c.core_words = bad[i][0];
        c.stack_words = bad[i][1];
        why[0] = 0;
        assert_int_equal(mach_create(&m, &c, why, sizeof why), MACH_EXIT_USAGE);
        assert_null(m);
        assert_true(strstr(why, "--core-words") || strstr(why, "--stack-words"));
    }
    c = cfg_for(NULL);
    assert_int_equal(mach_create(&m, &c, why, sizeof why), MACH_EXIT_USAGE);
    /* a core too small for the stack is exhausted, not a usage error */
    const uint32_t small[][2] = {{4096, 4096}, {4096, 5000}, {1000, 4096}, {1, 256}};
    for (size_t i = 0; i < sizeof small / sizeof small[0]; i++) {
        c = cfg_for(e_halt0);
        c.core_words = small[i][0];
        c.stack_words = small[i][1];
        assert_int_equal(mach_create(&m, &c, why, sizeof why), MACH_EXIT_FAULT);
        assert_null(m);
        assert_non_null(strstr(why, "core exhausted: stack needs"));
    }

    mach_cfg_default(&c);
    assert_int_equal(c.core_words, 49152);
    assert_int_equal(c.stack_words, MACH_STACK_DEFAULT);
}

static void test_machine_core_extremes_run(void **state)
{
    struct mach_cfg c = cfg_for(e_sizes);
    c.core_words = 4097;
    c.stack_words = 4096;
    assert_int_equal(run_cfg(&c), 0);
    assert_int_equal(seen[0], 4097);
    assert_int_equal(seen[1], 4096);
    assert_int_equal(seen[2], 4096);
    teardown(state);

    c = cfg_for(e_sizes);
    c.core_words = 65536;
    c.stack_words = 4096;
    assert_int_equal(run_cfg(&c), 0);
    assert_int_equal(seen[0], 65536);
    assert_int_equal(seen[2], 65535);
    assert_int_equal(M->heap_touched, 65536 - 4096); /* e_sizes wrote every word */
    assert_int_equal(mach_core_peak(M), M->stack_peak); /* no heap peak reported */
}

static void test_machine_stack_painted_and_peak_measured(void **state)
{
    assert_int_equal(run(e_halt0), 0);
    uint32_t idle = M->stack_peak;
    assert_true(idle > 0);
    assert_true(idle < 2048); /* 44 words unsanitized, ~1.2 kW under ASan */
    /* untouched words keep the paint, all of core */
    assert_int_equal(M->core[0], MACH_STACK_PAINT);
    assert_int_equal(M->core[M->cfg.core_words - 1], MACH_STACK_PAINT);
    assert_int_equal(M->heap_touched, 0);
    teardown(state);

    assert_int_equal(run(e_uses_stack), 0);
    assert_int_equal(seen[0], 999);
    assert_true(M->stack_peak >= 1000);
    assert_true(M->stack_peak < 4096);
    assert_true(M->stack_peak > idle);
}

static void test_machine_stack_overflow_is_a_fault(void **state)
{
    assert_int_equal(run(e_overflow), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_STACK);
    assert_non_null(strstr(mach_fault_msg(M),
                           "machine fault: stack overflow: firmware stack needs more than "
                           "4096 words (--stack-words)"));
    assert_int_equal(M->stack_peak, 4096);
    teardown(state);

    /* the machine is whole again: the next run works, and overflows again */
    assert_int_equal(run(e_uses_stack), 0);
    teardown(state);
    assert_int_equal(run(e_overflow), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_STACK);
}

static void test_machine_access_beyond_core_is_a_fault(void **state)
{
    struct mach_cfg c = cfg_for(e_beyond_core);
    c.core_words = 6144; /* 3 pages: the high guard is right after it */
    c.stack_words = 4096;
    assert_int_equal(run_cfg(&c), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_BOUNDS);
    assert_non_null(strstr(mach_fault_msg(M), "beyond word 6143"));
    (void)state;
}

static volatile uintptr_t wild = 64;
static void e_wild_pointer(void)
{
    volatile uint16_t *p = (volatile uint16_t *)wild;
    seen[0] = *p;
    hw_halt(0);
}

/* A SIGSEGV that is not the guard's is not swallowed as a machine fault:
 * the previous handler (here the default: death by SIGSEGV) still gets it. */
static void test_machine_other_crashes_are_not_faults(void **state)
{
    (void)state;
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct rlimit no_core = {0, 0};
        setrlimit(RLIMIT_CORE, &no_core);
        signal(SIGSEGV, SIG_DFL); /* not cmocka's or ASan's: plain death */
        int rc = run(e_wild_pointer);
        _exit(rc == MACH_EXIT_FAULT ? 100 : 101); /* never reached */
    }
    int st;
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFSIGNALED(st));
    assert_int_equal(WTERMSIG(st), SIGSEGV);
}

static void test_machine_halt_codes_map_to_exit_codes(void **state)
{
    struct { void (*e)(void); int rc; enum mach_fault f; } t[] = {
        {e_halt0, 0, MACH_FAULT_NONE}, {e_halt1, 1, MACH_FAULT_NONE},
        {e_halt2, 2, MACH_FAULT_NONE}, {e_halt3, 3, MACH_FAULT_NONE},
        {e_halt5, 3, MACH_FAULT_BUG}, {e_halt9, 3, MACH_FAULT_HALT},
        {e_return, 3, MACH_FAULT_RETURN}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        assert_int_equal(run(t[i].e), t[i].rc);
        assert_int_equal(M->fault, t[i].f);
        assert_int_equal(M->exit_code, t[i].rc);
        if (t[i].f != MACH_FAULT_NONE)
            assert_non_null(strstr(mach_fault_msg(M), "machine fault: "));
        else
            assert_string_equal(mach_fault_msg(M), "");
        teardown(state);
    }
    assert_int_equal(run(e_halt5), 3);
    assert_non_null(strstr(mach_fault_msg(M), "firmware bug"));
    teardown(state);
    assert_int_equal(run(e_return), 3);
    assert_non_null(strstr(mach_fault_msg(M), "returned"));
}

static void test_machine_runs_once(void **state)
{
    (void)state;
    assert_int_equal(run(e_halt0), 0);
    assert_int_equal(mach_run(M), MACH_EXIT_FAULT);
}

static void test_machine_unknown_port_is_a_fault(void **state)
{
    assert_int_equal(run(e_bad_in), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_PORT);
    assert_non_null(strstr(mach_fault_msg(M), "no device at port 0x0030 (read)"));
    teardown(state);

    assert_int_equal(run(e_bad_out), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "no device at port 0x0123"));
    teardown(state);

    assert_int_equal(run(e_write_clock), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "port 0x0020 (CLK +0) cannot be written"));
    teardown(state);

    assert_int_equal(run(e_read_console), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "(CON +0) cannot be read"));
    teardown(state);

    assert_int_equal(run(e_bad_unit), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "reader: no unit 2"));
    teardown(state);

    assert_int_equal(run(e_bad_key), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "measurement key 40"));
    teardown(state);

    assert_int_equal(run(e_bad_phase), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "no phase"));
}

static void test_machine_reader_units_and_eof(void **state)
{
    (void)state;
    char path[] = "/tmp/test_machine_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "12\n", 3), 3);
    close(fd);

    struct mach_cfg c = cfg_for(e_reader);
    c.tape[0] = "scene.scn";
    c.tape_mem[0] = "ab";
    c.tape_len[0] = 2;
    c.tape[1] = path;
    assert_int_equal(run_cfg(&c), 0);
    unlink(path);
    assert_int_equal(seen[0], 1);
    assert_int_equal(seen[1], 0);
    assert_int_equal(seen[2], 'a');
    assert_int_equal(seen[3], 3);
    assert_int_equal(seen[10], '1');
    assert_int_equal(seen[12], '\n');
    assert_int_equal(seen[4], HW_RDR_EOF);
    assert_int_equal(seen[5], 'b');
    assert_int_equal(seen[6], HW_RDR_EOF);
    assert_int_equal(seen[7], 's');
}

static void test_machine_reader_missing_file_or_tape(void **state)
{
    struct mach_cfg c = cfg_for(e_no_tape);
    char why[256];
    struct machine *m;
    c.tape[0] = "/nonexistent/scene.scn";
    assert_int_equal(mach_create(&m, &c, why, sizeof why), MACH_EXIT_SCENE);
    assert_non_null(strstr(why, "cannot read scene file /nonexistent/scene.scn"));

    c = cfg_for(e_no_tape); /* no tape on unit 1: EOF at once, empty label */
    assert_int_equal(run_cfg(&c), 0);
    assert_int_equal(seen[0], HW_RDR_EOF);
    assert_int_equal(seen[1], 0);
    (void)state;
}

static void test_machine_console_and_printer_captured(void **state)
{
    (void)state;
    assert_int_equal(run(e_output), 0);
    assert_string_equal(con_buf, "line one\npartial");
    assert_string_equal(lpt_buf, "1.5\n2.25\n");
}

static void test_machine_clock_counts_events_deterministically(void **state)
{
    uint32_t first[5];
    assert_int_equal(run(e_clock), 0);
    /* each access counts before it is done: the first CLK_LO is event 1 */
    assert_int_equal(seen[0], 1);
    assert_int_equal(seen[1], 3);
    assert_int_equal(seen[3], 7);
    assert_int_equal(seen[4], 10);
    assert_int_equal(mach_events(M), 10);
    memcpy(first, seen, sizeof first);
    teardown(state);
    memset(seen, 0, sizeof seen);
    assert_int_equal(run(e_clock), 0);
    assert_memory_equal(first, seen, sizeof first);
}

static void test_machine_panel_switches_phases_measurements(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_panel);
    c.switches = HW_SW_PROBE | HW_SW_NO_SHADOWS;
    assert_int_equal(run_cfg(&c), 0);
    assert_int_equal(seen[0], HW_SW_PROBE | HW_SW_NO_SHADOWS);
    assert_int_equal(seen[1], HW_PH_DONE);
    assert_int_equal(reg("PNL", "MEASURE", HW_MK_OBJECTS), 3);
    assert_true(reg("PNL", "MEASURED", 0) & (1u << HW_MK_OBJECTS));
    assert_false(reg("PNL", "MEASURED", 0) & (1u << HW_MK_FACES));
    assert_int_equal(mach_heap_peak(M), 123456);
    assert_int_equal(mach_core_peak(M), M->stack_peak + 123456);
    assert_int_equal(reg("PNL", "PHASE_ENTRIES", HW_PH_PASS1), 2);
    assert_int_equal(reg("PNL", "PHASE_ENTRIES", HW_PH_DONE), 1);
    /* READ spans the two measurements: 6 events + the PREPARE write */
    assert_int_equal(reg("PNL", "PHASE_EVENTS", HW_PH_READ), 7);
    uint64_t total = 0, ns = 0;
    for (unsigned p = 0; p < HW_PH_COUNT; p++) {
        total += reg("PNL", "PHASE_EVENTS", p);
        ns += reg("PNL", "PHASE_NS", p);
    }
    assert_int_equal(total, mach_events(M));
    assert_true(ns <= M->run_ns);
    assert_int_equal(dpy_frames(M), 1); /* PASS1 twice: still one frame */
}

static void test_machine_dma_moves_words_in_order(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_dma);
    c.tape_mem[0] = "xyz";
    c.tape_len[0] = 3;
    assert_int_equal(run_cfg(&c), 0);
    assert_string_equal(lpt_buf, "dma!\n");
    assert_int_equal(seen[0], 'x');
    assert_int_equal(seen[2], 'z');
    assert_int_equal(seen[3], HW_RDR_EOF);
    assert_int_equal(seen[4], 10); /* 9 DMA words, then this read */
}

static void test_machine_dma_beyond_core_is_a_fault(void **state)
{
    assert_int_equal(run(e_dma_beyond), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_DMA);
    assert_non_null(strstr(mach_fault_msg(M), "past the end of core"));
    assert_int_equal(lpt_len, 0);
    teardown(state);
    assert_int_equal(run(e_dma_direction), MACH_EXIT_FAULT);
    assert_non_null(strstr(mach_fault_msg(M), "DMA direction 2"));
}

static uint64_t svc_at[8];
static int svc_n;
static void svc(void *ctx)
{
    assert_ptr_equal(ctx, &svc_n);
    if (svc_n < 8)
        svc_at[svc_n] = mach_events(M);
    svc_n++;
}

static void test_machine_service_runs_every_n_events(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_clock); /* 10 events */
    assert_int_equal(make(&c), 0);
    svc_n = 0;
    mach_set_service(M, svc, &svc_n, 3);
    assert_int_equal(mach_run(M), 0);
    assert_int_equal(svc_n, 3);
    assert_int_equal(svc_at[0], 3);
    assert_int_equal(svc_at[1], 6);
    assert_int_equal(svc_at[2], 9);
    assert_int_equal(mach_finish(M), 0); /* no serial line added: nothing to serve */
}

static void test_machine_event_limit_is_a_fault(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_clock); /* 10 events */
    c.max_events = 10;
    assert_int_equal(run_cfg(&c), 0);
    teardown(state);
    c = cfg_for(e_clock);
    c.max_events = 9;
    assert_int_equal(make(&c), 0);
    svc_n = 0;
    mach_set_service(M, svc, &svc_n, 4); /* the limit and the service together */
    assert_int_equal(mach_run(M), MACH_EXIT_FAULT);
    assert_int_equal(M->fault, MACH_FAULT_EVENTS);
    assert_non_null(strstr(mach_fault_msg(M), "more than 9 port accesses (--max-events)"));
    assert_int_equal(mach_events(M), 10);
    assert_int_equal(svc_n, 2);
    fflush(con_f);
    assert_string_equal(con_buf, "x"); /* event 9 was done */
}

static void test_machine_register_tables_examine_and_deposit(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_clock);
    uint64_t v;
    assert_int_equal(run_cfg(&c), 0);
    assert_int_equal(mach_examine(M, "CLK", "EVENTS", 0, &v), 0);
    assert_int_equal(v, 10);
    assert_int_equal(mach_examine(M, "clk", "events", 0, &v), 0);
    assert_int_equal(mach_deposit(M, "DSP", "X", 0, 77), 0);
    assert_int_equal(reg("DSP", "X", 0), 77);
    assert_int_equal(mach_deposit(M, "DSP", "WRITES", 0, 1), -1); /* read-only */
    assert_int_equal(mach_examine(M, "DSP", "NOPE", 0, &v), -1);
    assert_int_equal(mach_examine(M, "PNL", "MEASURE", 31, &v), 0);
    assert_int_equal(mach_examine(M, "PNL", "MEASURE", 32, &v), -1);
    /* every device is in the one list, with a name, a register table and
     * its state */
    for (unsigned k = 0; k < M->ndevs; k++) {
        assert_non_null(M->dev[k]->name);
        assert_non_null(M->dev[k]->regs);
        assert_int_equal(M->dev[k]->base % 8, 0);
        assert_ptr_equal(mach_state(M, M->dev[k]), M->st[k]);
    }
    assert_int_equal(M->ndevs, 6); /* the standard ones: CON RDR LPT PNL CLK DSP */
    char *dump;
    size_t len;
    FILE *f = open_memstream(&dump, &len);
    mach_dump_regs(M, f);
    fclose(f);
    assert_non_null(strstr(dump, "CLK.EVENTS=10\n"));
    assert_non_null(strstr(dump, "DSP.MASK=7\n"));
    free(dump);
}

/* --- a device added by the front end (as senko-emu adds the serial line) ---- */

#define TST_PORT 0x30
struct tst {
    uint16_t last;            /* the last word written */
    uint32_t outs, dma_words, dma_calls, phases[HW_PH_COUNT];
    int halted, finished;
};
static struct tst *tst_seen; /* the state mach_add_device gave */
static int tst_closes;

static int tst_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct tst *t = st;
    (void)m;
    if (port != TST_PORT)
        return MST_NXP;
    t->last = val;
    t->outs++;
    return MST_OK;
}

/* takes a run of 4 words or more whole, counting each word as an event;
 * shorter ones the machine's word-by-word path serves */
static uint32_t tst_dma(struct machine *m, void *st, uint16_t port, int out, uint16_t *w,
                        uint32_t n)
{
    struct tst *t = st;
    t->dma_calls++;
    if (port != TST_PORT || !out || n < 4)
        return 0;
    m->events += n;
    t->dma_words += n;
    t->last = w[n - 1];
    return n;
}

static void tst_phase(struct machine *m, void *st, uint16_t p)
{
    (void)m;
    ((struct tst *)st)->phases[p]++;
}

static int tst_halt(struct machine *m, void *st)
{
    (void)m;
    ((struct tst *)st)->halted++;
    return MST_OK;
}

static int tst_finish(struct machine *m, void *st)
{
    (void)m;
    ((struct tst *)st)->finished++;
    return 4;
}

static void tst_close(struct machine *m, void *st)
{
    (void)m;
    assert_ptr_equal(st, tst_seen);
    tst_closes++;
}

static const struct mach_reg tst_regs[] = {
    MREG(struct tst, "LAST", last, MREG_RO),
    MREG(struct tst, "OUTS", outs, MREG_RO),
    MREG_END};
static const struct mach_dev dev_test = {
    .name = "TST", .base = TST_PORT, .nports = 8, .regs = tst_regs, .size = sizeof(struct tst),
    .out = tst_out, .dma = tst_dma, .phase = tst_phase, .halt = tst_halt,
    .finish = tst_finish, .close = tst_close,
};

static void e_test_device(void)
{
    uint16_t *core = hw_core();
    uint32_t base = hw_data_base();
    for (unsigned i = 0; i < 8; i++)
        core[base + i] = (uint16_t)(100 + i);
    hw_out(TST_PORT, 7);
    hw_out(HW_PNL_PHASE, HW_PH_READ);
    hw_dma(TST_PORT, HW_DMA_OUT, (uint16_t)base, 8);     /* the fast path, whole */
    hw_dma(TST_PORT, HW_DMA_OUT, (uint16_t)base, 3);     /* word by word */
    hw_out(HW_PNL_PHASE, HW_PH_PASS1);
    hw_out(HW_PNL_PHASE, HW_PH_DONE);
    seen[0] = hw_in(HW_CLK_LO);
    hw_halt(HW_HALT_OK);
}

static void test_machine_added_device_hears_phases_and_takes_dma(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_test_device);
    char why[128];
    assert_int_equal(make(&c), 0);
    struct tst *t = tst_seen = mach_add_device(M, &dev_test, why, sizeof why);
    assert_non_null(t);
    assert_ptr_equal(mach_state(M, &dev_test), t);
    assert_int_equal(mach_run(M), 0);
    assert_int_equal(t->outs, 1 + 3);                /* one port write, 3 DMA words */
    assert_int_equal(t->dma_words, 8);
    assert_int_equal(t->last, 102);
    assert_int_equal(reg("TST", "OUTS", 0), 4);
    assert_int_equal(t->phases[HW_PH_READ], 1);
    assert_int_equal(t->phases[HW_PH_PASS1], 1);
    assert_int_equal(t->phases[HW_PH_DONE], 1);
    assert_int_equal(t->phases[HW_PH_BOOT], 0);
    /* 1 + 1 + 8 + 3 + 1 + 1 port accesses and DMA words, then the clock's read */
    assert_int_equal(seen[0], 16);
    assert_int_equal(t->halted, 1);
    assert_int_equal(mach_finish(M), 4);             /* the worst of the devices' */
    assert_int_equal(t->finished, 1);
    /* the display heard of the same phases */
    assert_int_equal(dpy_frames(M), 1);
    tst_closes = 0;
    mach_destroy(M);
    M = NULL;
    assert_int_equal(tst_closes, 1);
}

static int brk_reset(struct machine *m, void *st)
{
    (void)st;
    mach_fault(m, MACH_FAULT_DEVICE, "machine fault: BRK would not reset");
    return MST_FAULT;
}
static void brk_close(struct machine *m, void *st)
{
    (void)m;
    (void)st;
    tst_closes++;
}
static const struct mach_dev wont_reset = {.name = "BRK", .size = 64, .reset = brk_reset,
                                           .close = brk_close};

static void test_machine_added_device_refused(void **state)
{
    (void)state;
    struct mach_cfg c = cfg_for(e_clock);
    char why[128];
    static const struct mach_dev on_display = {.name = "BAD", .base = HW_DSP_CSR, .nports = 8};
    static const struct mach_dev portless = {.name = "NIL"};
    assert_int_equal(make(&c), 0);
    assert_null(mach_add_device(M, &on_display, why, sizeof why));
    assert_string_equal(why, "cannot add device BAD: port 0x0040 is DSP's");
    while (M->ndevs < MACH_MAX_DEVS)
        assert_non_null(mach_add_device(M, &portless, why, sizeof why));
    assert_null(mach_add_device(M, &portless, why, sizeof why));
    assert_non_null(strstr(why, "room for 16"));
    assert_int_equal(mach_run(M), 0); /* devices without routines are no trouble */
    /* a device whose reset fails: refused with its reason, still freed at
     * destroy (its close runs: ASan would see the leak) */
    teardown(NULL);
    assert_int_equal(make(&c), 0);
    tst_closes = 0;
    assert_null(mach_add_device(M, &wont_reset, why, sizeof why));
    assert_string_equal(why, "machine fault: BRK would not reset");
    mach_destroy(M);
    M = NULL;
    assert_int_equal(tst_closes, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_teardown(test_machine_core_size_limits, teardown),
        cmocka_unit_test_teardown(test_machine_core_extremes_run, teardown),
        cmocka_unit_test_teardown(test_machine_stack_painted_and_peak_measured, teardown),
        cmocka_unit_test_teardown(test_machine_stack_overflow_is_a_fault, teardown),
        cmocka_unit_test_teardown(test_machine_access_beyond_core_is_a_fault, teardown),
        cmocka_unit_test_teardown(test_machine_other_crashes_are_not_faults, teardown),
        cmocka_unit_test_teardown(test_machine_halt_codes_map_to_exit_codes, teardown),
        cmocka_unit_test_teardown(test_machine_runs_once, teardown),
        cmocka_unit_test_teardown(test_machine_unknown_port_is_a_fault, teardown),
        cmocka_unit_test_teardown(test_machine_reader_units_and_eof, teardown),
        cmocka_unit_test_teardown(test_machine_reader_missing_file_or_tape, teardown),
        cmocka_unit_test_teardown(test_machine_console_and_printer_captured, teardown),
        cmocka_unit_test_teardown(test_machine_clock_counts_events_deterministically, teardown),
        cmocka_unit_test_teardown(test_machine_panel_switches_phases_measurements, teardown),
        cmocka_unit_test_teardown(test_machine_dma_moves_words_in_order, teardown),
        cmocka_unit_test_teardown(test_machine_dma_beyond_core_is_a_fault, teardown),
        cmocka_unit_test_teardown(test_machine_service_runs_every_n_events, teardown),
        cmocka_unit_test_teardown(test_machine_event_limit_is_a_fault, teardown),
        cmocka_unit_test_teardown(test_machine_register_tables_examine_and_deposit, teardown),
        cmocka_unit_test_teardown(test_machine_added_device_hears_phases_and_takes_dma, teardown),
        cmocka_unit_test_teardown(test_machine_added_device_refused, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
