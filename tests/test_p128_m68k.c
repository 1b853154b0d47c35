/* test-objs: emu/machine emu/cpu_host emu/cpu_m68k emu/fwimage emu/dev_console emu/dev_reader emu/dev_printer emu/dev_panel emu/dev_clock emu/dev_display */
/*
 * test_p128_m68k.c -- fixed.h's wide products as the 68020 runs them: the
 * assembly of the firmware image (firmware/m68k/p128.S) and fixed128.c
 * built for the 68020, each in a small image (tests/m68k/p128drv.c) that
 * reads operands from the reader and prints results on the printer, on the
 * emulated CPU, against __int128 on the host: edge operands and random
 * ones of every bit length, every shift count, all four shapes.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "machine.h"

typedef unsigned __int128 u128;
typedef __int128 i128;

#define RAND64_SEED 0x6a09e667f3bcc909ULL
#include "rand64.h"

static uint64_t expect(int op, uint64_t a, uint64_t b, int s)
{
    u128 p = (u128)a * b;
    i128 q = (i128)(int64_t)a * (int64_t)b;
    switch (op) {
    case 0: return (uint64_t)(p >> s);
    case 1: return (uint64_t)((s ? p + ((u128)1 << (s - 1)) : p) >> s);
    case 2: return (uint64_t)(u128)(q >> s);
    default: return (uint64_t)(u128)((i128)((u128)q + (s ? (u128)1 << (s - 1) : 0)) >> s);
    }
}

#define NCASE 24000
#define REC 18

static void run_image(const char *which)
{
    static uint8_t tape[NCASE * REC];
    static uint64_t want[NCASE];
    static const uint64_t edge[] = {0, 1, 2, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF,
                                    0x100000000ULL, 0x7FFFFFFFFFFFFFFFULL,
                                    0x8000000000000000ULL, 0xFFFFFFFFFFFFFFFFULL};
    const unsigned ne = sizeof edge / sizeof edge[0];
    for (int k = 0; k < NCASE; k++) {
        int op = k % 4, s;
        uint64_t a, b;
        if (k < (int)(ne * ne * 4)) { /* every pair of edges, each op, shifts 0, 62, 64, 127 */
            a = edge[(k / 4) % ne];
            b = edge[(k / 4 / ne) % ne];
            s = (int[]){0, 62, 64, 127}[(k / 4 / ne / ne) % 4];
        } else {
            a = rnd64();
            b = rnd64();
            s = (int)(rnd() % 128);
        }
        if ((op == 1 || op == 3) && s == 0 && (rnd() & 1))
            s = 1;
        uint8_t *r = tape + (size_t)k * REC;
        r[0] = (uint8_t)op;
        r[1] = (uint8_t)s;
        for (int i = 0; i < 8; i++) {
            r[2 + i] = (uint8_t)(a >> (56 - 8 * i));
            r[10 + i] = (uint8_t)(b >> (56 - 8 * i));
        }
        want[k] = expect(op, a, b, s);
    }
    char path[4096], why[256], *out = NULL;
    size_t outlen = 0;
    const char *bd = getenv("BUILD");
    snprintf(path, sizeof path, "%s/m68k-tests/p128-%s.elf", bd && *bd ? bd : "build", which);
    struct mach_cfg c;
    mach_cfg_default(&c);
    c.cpu = MACH_CPU_M68020;
    c.image = path;
    c.core_words = 16384;
    c.stack_words = 1024;
    c.tape[0] = "operands";
    c.tape_mem[0] = tape;
    c.tape_len[0] = sizeof tape;
    c.max_insns = 200000000;
    FILE *lpt = open_memstream(&out, &outlen);
    c.printer = lpt;
    struct machine *m;
    if (mach_create(&m, &c, why, sizeof why) != MACH_EXIT_OK)
        fail_msg("%s: %s", which, why);
    int rc = mach_run(m);
    fflush(lpt);
    if (rc != MACH_EXIT_OK)
        fail_msg("%s: exit %d: %s", which, rc, mach_fault_msg(m));
    assert_int_equal(outlen, (size_t)NCASE * 8);
    int bad = 0;
    for (int k = 0; k < NCASE; k++) {
        uint64_t got = 0;
        for (int i = 0; i < 8; i++)
            got = got << 8 | (uint8_t)out[(size_t)k * 8 + i];
        if (got != want[k] && bad++ < 5)
            print_error("%s: case %d op %d s %d: 0x%016llx, want 0x%016llx\n", which, k, k % 4,
                        tape[(size_t)k * REC + 1], (unsigned long long)got,
                        (unsigned long long)want[k]);
    }
    mach_destroy(m);
    fclose(lpt);
    free(out);
    assert_int_equal(bad, 0);
}

static void test_p128_m68k_assembly_matches_int128(void **st)
{
    (void)st;
    run_image("asm");
}

static void test_p128_m68k_c_matches_int128(void **st)
{
    (void)st;
    run_image("c");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_p128_m68k_assembly_matches_int128),
        cmocka_unit_test(test_p128_m68k_c_matches_int128),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
