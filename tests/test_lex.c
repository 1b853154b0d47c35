/* test-objs: fw/lex fw/io tests/hw_double emu/dev_display */
/*
 * test_lex.c -- the tape tokenizer (firmware/lex.c): tokens, positions,
 * comments, errors, and exact decimal-to-fixed conversion checked against an
 * exact 128-bit reference and against strtod.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hw.h"
#include "hw_double.h"
#include "lex.h"

/* --- helpers --------------------------------------------------------------- */

struct tok {
    int kind;
    uint32_t line, col;
    char text[40];
    int64_t value;
    int inexact, overflow;
};

static struct {
    int bin, dec;
    struct tok toks[64];
    int n;
} R;

static void collect(void *arg)
{
    (void)arg;
    struct lex lx;
    lex_open(&lx, 0);
    R.n = 0;
    for (;;) {
        struct tok *t = &R.toks[R.n++];
        memset(t, 0, sizeof *t);
        t->kind = lx.kind;
        t->line = lx.tline;
        t->col = lx.tcol;
        if (lx.kind == LEX_WORD)
            snprintf(t->text, sizeof t->text, "%s", lx.text);
        if (lx.kind == LEX_NUMBER) {
            t->value = lex_value(&lx, R.bin, R.dec);
            t->inexact = lx.inexact;
            t->overflow = lx.overflow;
        }
        if (lx.kind == LEX_EOF || R.n == 64)
            break;
        lex_next(&lx);
    }
}

/* Tokenize `text`; returns the halt code (-1 = ran to the end). */
static int lex_text(const char *text, int bin, int dec)
{
    hwd_reset(64, 8);
    hwd_set_tape_text(0, "t.scn", text);
    R.bin = bin;
    R.dec = dec;
    return hwd_run(collect, NULL);
}

static int64_t one_number(const char *s, int bin, int dec)
{
    int rc = lex_text(s, bin, dec);
    if (rc != -1 || R.toks[0].kind != LEX_NUMBER) {
        fprintf(stderr, "'%s': rc %d, console: %s\n", s, rc, hwd_console());
        fail();
    }
    return R.toks[0].value;
}

/* Exact reference: parse the decimal string into M * 10^E (M < 10^30). */
typedef __int128 i128;
static int64_t exact_ref(const char *s, int bin, int dec)
{
    int neg = 0;
    i128 m = 0;
    int e = 0, digits = 0;
    if (*s == '-' || *s == '+')
        neg = *s++ == '-';
    for (; *s >= '0' && *s <= '9'; s++)
        m = m * 10 + (*s - '0'), digits++;
    if (*s == '.')
        for (s++; *s >= '0' && *s <= '9'; s++)
            m = m * 10 + (*s - '0'), e--, digits++;
    if (*s == 'e' || *s == 'E')
        e += atoi(s + 1);
    assert_true(digits <= 30);
    e += dec;
    i128 num = m << bin;
    i128 q;
    if (e >= 0) {
        q = num;
        for (int i = 0; i < e; i++)
            q *= 10;
    } else {
        i128 den = 1;
        for (int i = 0; i < -e; i++)
            den *= 10;
        q = num / den;
        if (2 * (num % den) >= den)
            q++;
    }
    return (int64_t)(neg ? -q : q);
}

/* --- tokens ---------------------------------------------------------------- */

static void test_lex_tokens_lines_and_columns(void **state)
{
    (void)state;
    assert_int_equal(lex_text("senko 1\n  box b-1_x 2.5 # note 1 2\n\n# only\n\tend", 16, 0), -1);
    struct tok *t = R.toks;
    assert_int_equal(t[0].kind, LEX_WORD);
    assert_string_equal(t[0].text, "senko");
    assert_int_equal(t[0].line, 1), assert_int_equal(t[0].col, 1);
    assert_int_equal(t[1].kind, LEX_NUMBER);
    assert_int_equal(t[1].value, 65536);
    assert_int_equal(t[1].col, 7);
    assert_int_equal(t[2].kind, LEX_EOL);
    assert_int_equal(t[3].kind, LEX_WORD);
    assert_string_equal(t[3].text, "box");
    assert_int_equal(t[3].line, 2), assert_int_equal(t[3].col, 3);
    assert_string_equal(t[4].text, "b-1_x");
    assert_int_equal(t[4].col, 7);
    assert_int_equal(t[5].value, 5 * 32768);
    assert_int_equal(t[5].col, 13);
    assert_int_equal(t[6].kind, LEX_EOL); /* the comment ends at the newline */
    assert_int_equal(t[6].line, 2);
    assert_int_equal(t[7].kind, LEX_EOL);
    assert_int_equal(t[7].line, 3);
    assert_int_equal(t[8].kind, LEX_EOL);
    assert_int_equal(t[8].line, 4);
    assert_int_equal(t[9].kind, LEX_WORD);
    assert_string_equal(t[9].text, "end");
    assert_int_equal(t[9].line, 5), assert_int_equal(t[9].col, 2);
    assert_int_equal(t[10].kind, LEX_EOF);
}

static void test_lex_crlf_and_empty(void **state)
{
    (void)state;
    assert_int_equal(lex_text("a\r\nb\r\n", 0, 0), -1);
    assert_int_equal(R.toks[0].kind, LEX_WORD);
    assert_int_equal(R.toks[1].kind, LEX_EOL);
    assert_string_equal(R.toks[2].text, "b");
    assert_int_equal(R.toks[2].line, 2);
    assert_int_equal(lex_text("", 0, 0), -1);
    assert_int_equal(R.toks[0].kind, LEX_EOF);
    assert_int_equal(lex_text("# just a comment, no newline", 0, 0), -1);
    assert_int_equal(R.toks[0].kind, LEX_EOF);
}

static void expect_error(const char *text, const char *msg)
{
    int rc = lex_text(text, 16, 0);
    if (rc != HW_HALT_SCENE || strcmp(hwd_console(), msg) != 0) {
        fprintf(stderr, "input '%s': rc %d\n  got:  %s  want: %s\n", text, rc, hwd_console(), msg);
        fail();
    }
}

static void test_lex_malformed_numbers(void **state)
{
    (void)state;
    expect_error("1.2.3", "t.scn:1:1: malformed number: unexpected '.'\n");
    expect_error("x 1e", "t.scn:1:3: malformed number: no digits in the exponent\n");
    expect_error("1e+ 3", "t.scn:1:1: malformed number: no digits in the exponent\n");
    expect_error("--1", "t.scn:1:1: malformed number: unexpected '-'\n");
    expect_error("1x", "t.scn:1:1: malformed number: unexpected 'x' (a name starts with a letter)\n");
    expect_error(" .", "t.scn:1:2: malformed number: no digits\n");
    expect_error("-", "t.scn:1:1: malformed number: no digits\n");
    expect_error("+\n", "t.scn:1:1: malformed number: no digits\n");
    expect_error("1.5e3.2", "t.scn:1:1: malformed number: unexpected '.'\n");
    expect_error("0x10", "t.scn:1:1: malformed number: unexpected 'x' (a name starts with a letter)\n");
    expect_error("\n\n  1,5", "t.scn:3:3: malformed number: unexpected ','\n");
}

static void test_lex_bad_characters_and_names(void **state)
{
    (void)state;
    expect_error("a $", "t.scn:1:3: unexpected character '$'\n");
    expect_error("a\n\x01", "t.scn:2:1: unexpected character byte 0x01\n");
    expect_error("ab.c", "t.scn:1:3: a name has only letters, digits, '_' and '-': unexpected '.'\n");
    expect_error("_a", "t.scn:1:1: unexpected character '_'\n");
    expect_error("abcdefghijabcdefghijabcdefghijab",
                 "t.scn:1:1: name too long (at most 31 characters)\n");
    assert_int_equal(lex_text("abcdefghijabcdefghijabcdefghija", 0, 0), -1);
    assert_int_equal(strlen(R.toks[0].text), 31);
    /* the label is read from the tape: any name */
    hwd_reset(64, 8);
    hwd_set_tape_text(0, "dir/scene one.scn", "\n\n   ?");
    assert_int_equal(hwd_run(collect, NULL), HW_HALT_SCENE);
    assert_string_equal(hwd_console(), "dir/scene one.scn:3:4: unexpected character '?'\n");
}

static void expect_word(void *arg)
{
    (void)arg;
    struct lex lx;
    lex_open(&lx, 1);
    lex_expect(&lx, "eye");
    lex_next_number(&lx, 16, 0, "eye x");
    lex_next_number(&lx, 16, 0, "eye y");
}

static void test_lex_expect_messages_and_unit_1(void **state)
{
    (void)state;
    hwd_reset(64, 8);
    hwd_set_tape_text(0, "scene.scn", "wrong tape");
    hwd_set_tape_text(1, "probes.txt", "eye 1 look");
    assert_int_equal(hwd_run(expect_word, NULL), HW_HALT_SCENE);
    assert_string_equal(hwd_console(), "probes.txt:1:7: expected eye y (a number), found 'look'\n");
    hwd_reset(64, 8);
    hwd_set_tape_text(1, "p", "ey");
    assert_int_equal(hwd_run(expect_word, NULL), HW_HALT_SCENE);
    assert_string_equal(hwd_console(), "p:1:1: expected 'eye', found 'ey'\n");
    hwd_reset(64, 8);
    hwd_set_tape_text(1, "p", "eye 2\n");
    assert_int_equal(hwd_run(expect_word, NULL), HW_HALT_SCENE);
    assert_string_equal(hwd_console(), "p:1:6: expected eye y (a number), found end of line\n");
}

/* --- numbers --------------------------------------------------------------- */

static void test_lex_number_forms(void **state)
{
    (void)state;
    assert_int_equal(one_number("-1.25", 16, 0), -81920);
    assert_int_equal(one_number("3", 0, 0), 3);
    assert_int_equal(one_number("2e-1", 16, 0), 13107);   /* 13107.2 */
    assert_int_equal(one_number(".5", 16, 0), 32768);
    assert_int_equal(one_number("1e+3", 0, 0), 1000);
    assert_int_equal(one_number("+7.", 0, 0), 7);
    assert_int_equal(one_number("1E2", 0, 0), 100);
    assert_int_equal(one_number("-0", 16, 0), 0);
    assert_int_equal(one_number("000012.500", 0, 0), 13); /* tie: away from zero */
    assert_int_equal(one_number("-2.5", 0, 0), -3);
    assert_int_equal(one_number("1.2345", 0, 3), 1235);   /* mm: tie away */
    assert_int_equal(one_number("-1.2345", 0, 3), -1235);
    assert_int_equal(one_number("1.23449999999999999999999999999999999", 0, 3), 1234);
    assert_int_equal(one_number("0.0001220703125", 12, 0), 1); /* exactly 0.5 / 4096 */
    assert_int_equal(one_number("0.00012207031249999999999999999999999999999999999999999999999", 12, 0),
                     0);
    assert_int_equal(one_number("0.000122070312500000000000000000000000000000000000000000000000001", 12,
                                0),
                     1);
    assert_int_equal(one_number("1e-100000000", 30, 0), 0);
    assert_true(R.toks[0].inexact);
    assert_int_equal(one_number("0.000000000000000000000000000000000000000000000000000000000001e60", 0, 0),
                     1);
    assert_int_equal(one_number("1000000000000000000000000000000000000000000000000000000000000e-60", 30,
                                0),
                     1 << 30);
    assert_false(R.toks[0].inexact);
}

static void test_lex_inexact_and_overflow_flags(void **state)
{
    (void)state;
    one_number("1.234", 0, 3);
    assert_false(R.toks[0].inexact);
    one_number("1.2341", 0, 3);
    assert_true(R.toks[0].inexact);
    one_number("1.234000000000000000000000000000000000000000000000000000000000000000000001", 0, 3);
    assert_true(R.toks[0].inexact); /* a digit beyond every window still counts */
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_DOWN);
    /* the direction: of the signed value, so a bound can be checked exactly */
    one_number("1.2345", 0, 3);
    assert_int_equal(R.toks[0].value, 1235);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_UP);
    one_number("-1.2345", 0, 3);
    assert_int_equal(R.toks[0].value, -1235);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_DOWN);
    one_number("-0.0001", 12, 0);
    assert_int_equal(R.toks[0].value, 0);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_UP);
    one_number("1.0001", 12, 0);
    assert_int_equal(R.toks[0].value, 4096);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_DOWN);
    one_number("0.99999", 12, 0);
    assert_int_equal(R.toks[0].value, 4096);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_UP);
    one_number("-1.00001", 12, 0);
    assert_int_equal(R.toks[0].value, -4096);
    assert_int_equal(R.toks[0].inexact, LEX_ROUNDED_UP); /* -4096 is above -4096.04 */
    one_number("1e30", 16, 0);
    assert_true(R.toks[0].overflow);
    assert_int_equal(R.toks[0].value, LEX_VALUE_MAX);
    one_number("-1e99999999999999", 0, 0);
    assert_true(R.toks[0].overflow);
    assert_int_equal(R.toks[0].value, -LEX_VALUE_MAX);
    one_number("4611686018427387904", 0, 0); /* 2^62: the limit itself */
    assert_false(R.toks[0].overflow);
    one_number("4611686018427387905", 0, 0);
    assert_true(R.toks[0].overflow);
    one_number("32767.99999", 16, 0);
    assert_false(R.toks[0].overflow);
    assert_int_equal(R.toks[0].value, 2147483647); /* 2147483647.34 */
}

static void random_decimal(char *buf, size_t n, int maxint, int maxfrac, int allow_exp)
{
    char *p = buf;
    int ni = rand() % (maxint + 1), nf = rand() % (maxfrac + 1);
    if (ni == 0 && nf == 0)
        ni = 1;
    if (rand() % 2)
        *p++ = '-';
    else if (rand() % 8 == 0)
        *p++ = '+';
    for (int i = 0; i < ni; i++)
        *p++ = (char)('0' + rand() % 10);
    if (nf || rand() % 4 == 0) {
        *p++ = '.';
        for (int i = 0; i < nf; i++)
            *p++ = (char)('0' + rand() % 10);
    }
    if (allow_exp && rand() % 3 == 0) {
        int e = rand() % 7 - 4;
        p += snprintf(p, n - (size_t)(p - buf), "%c%s%d", rand() % 2 ? 'e' : 'E',
                      e >= 0 && rand() % 2 ? "+" : "", e);
    }
    *p = 0;
}

static void test_lex_random_numbers_exact_vs_reference_and_strtod(void **state)
{
    (void)state;
    srand(20261214);
    static const int bins[] = {0, 12, 16, 30};
    int checked = 0, strtod_checked = 0;
    for (int it = 0; it < 6000; it++) {
        char s[80];
        int bin = bins[it % 4];
        int maxint = bin == 30 ? 0 : bin == 16 ? 4 : 5;
        random_decimal(s, sizeof s, maxint, 12, bin != 30);
        if (bin == 30 && fabs(strtod(s, NULL)) >= 1.9)
            continue;
        int64_t got = one_number(s, bin, 0);
        int64_t want = exact_ref(s, bin, 0);
        if (got != want) {
            fprintf(stderr, "'%s' bin %d: got %lld want %lld\n", s, bin, (long long)got,
                    (long long)want);
            fail();
        }
        checked++;
        /* strtod: the double is exact to 2^-53 relative, far finer than any
         * of these formats, and none of these strings is a tie */
        double d = strtod(s, NULL);
        int64_t viad = llround(ldexp(d, bin));
        assert_int_equal(got, viad);
        strtod_checked++;
        /* the same digits scaled to millimetres and micro-units */
        int dec = 1 + it % 6;
        assert_int_equal(one_number(s, 0, dec), exact_ref(s, 0, dec));
    }
    assert_true(checked > 5000);
    assert_true(strtod_checked > 5000);
}

static void test_lex_random_long_digit_strings(void **state)
{
    (void)state;
    srand(77);
    for (int it = 0; it < 2000; it++) {
        char s[80];
        random_decimal(s, sizeof s, 3, 26, 0);
        int bin = it % 3 == 0 ? 30 : 16;
        if (bin == 30 && fabs(strtod(s, NULL)) >= 1.9)
            continue;
        assert_int_equal(one_number(s, bin, 0), exact_ref(s, bin, 0));
        assert_int_equal(one_number(s, 0, 3), exact_ref(s, 0, 3));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lex_tokens_lines_and_columns),
        cmocka_unit_test(test_lex_crlf_and_empty),
        cmocka_unit_test(test_lex_malformed_numbers),
        cmocka_unit_test(test_lex_bad_characters_and_names),
        cmocka_unit_test(test_lex_expect_messages_and_unit_1),
        cmocka_unit_test(test_lex_number_forms),
        cmocka_unit_test(test_lex_inexact_and_overflow_flags),
        cmocka_unit_test(test_lex_random_numbers_exact_vs_reference_and_strtod),
        cmocka_unit_test(test_lex_random_long_digit_strings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
