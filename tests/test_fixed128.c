/* test-objs: fw/fixed128 */
/*
 * test_fixed128.c -- fixed.h's portable 128-bit layer (the two-halves path
 * the 68020 build uses, forced here with FX_NO_INT128) against the host
 * compiler's __int128, operation by operation, on edge values and random
 * operands of every bit length.  The native path is __int128 itself, so
 * agreement here is agreement of the two paths.
 */
#define FX_NO_INT128 1
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "fixed.h"

#ifdef FX_INT128_NATIVE
#error "FX_NO_INT128 must select the portable path"
#endif

typedef unsigned __int128 u128;
typedef __int128 i128;

#define RAND64_SEED 0x243f6a8885a308d3ULL
#include "rand64.h"

static u128 to_u(fx_u128 v) { return (u128)fx_u128_hi(v) << 64 | fx_u128_lo(v); }
static i128 to_i(fx_i128 v) { return (i128)to_u(fx_i128_as_u(v)); }
static fx_u128 from_u(u128 v)
{
    return fx_u128_add(fx_u128_shl(fx_u128_of((uint64_t)(v >> 64)), 64), fx_u128_of((uint64_t)v));
}
static fx_i128 from_i(i128 v) { return fx_u128_as_i(from_u((u128)v)); }
static u128 rnd128(void) { return (u128)rnd64() << 64 | rnd64(); }

#define N 300000

static void test_fixed128_products(void **st)
{
    (void)st;
    static const uint64_t edge[] = {0, 1, 2, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF,
                                    0x100000000ULL, 0x7FFFFFFFFFFFFFFFULL,
                                    0x8000000000000000ULL, 0xFFFFFFFFFFFFFFFFULL};
    for (unsigned i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (unsigned j = 0; j < sizeof edge / sizeof edge[0]; j++) {
            uint64_t a = edge[i], b = edge[j];
            assert_true(to_u(fx_umul128(a, b)) == (u128)a * b);
            assert_true(to_i(fx_smul128((int64_t)a, (int64_t)b)) ==
                        (i128)(int64_t)a * (int64_t)b);
        }
    for (int k = 0; k < N; k++) {
        uint64_t a = rnd64(), b = rnd64();
        assert_true(to_u(fx_umul128(a, b)) == (u128)a * b);
        assert_true(to_i(fx_smul128((int64_t)a, (int64_t)b)) == (i128)(int64_t)a * (int64_t)b);
    }
}

static void test_fixed128_add_sub_neg(void **st)
{
    (void)st;
    for (int k = 0; k < N; k++) {
        u128 a = rnd128(), b = rnd128();
        assert_true(to_u(fx_u128_add(from_u(a), from_u(b))) == a + b);
        assert_true(to_u(fx_u128_sub(from_u(a), from_u(b))) == a - b);
        assert_true(to_u(fx_i128_as_u(fx_i128_add(from_i((i128)a), from_i((i128)b)))) == a + b);
        assert_true(to_u(fx_i128_as_u(fx_i128_sub(from_i((i128)a), from_i((i128)b)))) == a - b);
        assert_true(to_u(fx_i128_as_u(fx_i128_neg(from_i((i128)a)))) == (u128)0 - a);
        uint64_t c = rnd64();
        assert_true(to_u(fx_u128_add64(from_u(a), c)) == a + c);
        assert_true(to_u(fx_i128_as_u(fx_i128_add64(from_i((i128)a), (int64_t)c))) ==
                    a + (u128)(i128)(int64_t)c);
        assert_true(to_i(fx_i128_of((int64_t)c)) == (i128)(int64_t)c);
        assert_true(to_u(fx_u128_of(c)) == (u128)c);
    }
}

static void test_fixed128_shifts(void **st)
{
    (void)st;
    for (int s = 0; s < 128; s++) {
        assert_true(to_u(fx_u128_pow2(s)) == (u128)1 << s);
        assert_true(to_i(fx_i128_pow2(s)) == (i128)((u128)1 << s));
    }
    for (int k = 0; k < N; k++) {
        u128 a = rnd128();
        int s = (int)(rnd() % 128);
        assert_true(to_u(fx_u128_shr(from_u(a), s)) == a >> s);
        assert_true(to_u(fx_u128_shl(from_u(a), s)) == a << s);
        assert_true(to_i(fx_i128_sar(from_i((i128)a), s)) == (i128)a >> s);
        assert_true(fx_i128_sar64(from_i((i128)a), s) == (int64_t)(uint64_t)((i128)a >> s));
        assert_true(fx_u128_shr64(from_u(a), s) == (uint64_t)(a >> s));
    }
}

static void test_fixed128_compare_and_parts(void **st)
{
    (void)st;
    for (int k = 0; k < N; k++) {
        u128 a = rnd128(), b = (rnd() & 3) ? rnd128() : a + (rnd() % 3) - 1;
        assert_int_equal(fx_u128_lt(from_u(a), from_u(b)), a < b);
        assert_int_equal(fx_i128_lt(from_i((i128)a), from_i((i128)b)), (i128)a < (i128)b);
        assert_int_equal(fx_i128_neg_p(from_i((i128)a)), (i128)a < 0);
        assert_int_equal(fx_u128_nz(from_u(a)), a != 0);
        assert_true(fx_u128_lo(from_u(a)) == (uint64_t)a);
        assert_true(fx_u128_hi(from_u(a)) == (uint64_t)(a >> 64));
        assert_true(fx_i128_lo(from_i((i128)a)) == (int64_t)(uint64_t)a);
        assert_true(fx_i128_hi(from_i((i128)a)) == (int64_t)((i128)a >> 64));
    }
    assert_int_equal(fx_u128_nz(fx_u128_of(0)), 0);
}

/* the scalar shapes (fixed128.c on the portable path) */
static void test_fixed128_scalar_shapes(void **st)
{
    (void)st;
    for (int k = 0; k < N; k++) {
        uint64_t a = rnd64(), b = rnd64();
        int s = (int)(rnd() % 128), s1 = 1 + (int)(rnd() % 127);
        u128 p = (u128)a * b;
        i128 q = (i128)(int64_t)a * (int64_t)b;
        assert_true(fx_umul_shr(a, b, s) == (uint64_t)(p >> s));
        assert_true(fx_umul_shr_rnd(a, b, s1) == (uint64_t)((p + ((u128)1 << (s1 - 1))) >> s1));
        assert_true(fx_smul_sar((int64_t)a, (int64_t)b, s) == (int64_t)(uint64_t)(u128)(q >> s));
        assert_true(fx_mulq((int64_t)a, (int64_t)b, s1) ==
                    (int64_t)(uint64_t)(u128)((i128)((u128)q + ((u128)1 << (s1 - 1))) >> s1));
        assert_true(fx_mulq((int64_t)a, (int64_t)b, 0) == (int64_t)(uint64_t)(u128)q);
    }
}

/* fx_mulq, the one inline user in fixed.h: its rounding on both paths */
static void test_fixed128_mulq_rounding(void **st)
{
    (void)st;
    for (int k = 0; k < N; k++) {
        int64_t a = (int64_t)rnd64(), b = (int64_t)rnd64();
        int s = 1 + (int)(rnd() % 126);
        i128 p = (i128)a * b + ((i128)1 << (s - 1));
        assert_true(fx_mulq(a, b, s) == (int64_t)(uint64_t)(p >> s));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed128_products),
        cmocka_unit_test(test_fixed128_add_sub_neg),
        cmocka_unit_test(test_fixed128_shifts),
        cmocka_unit_test(test_fixed128_compare_and_parts),
        cmocka_unit_test(test_fixed128_mulq_rounding),
        cmocka_unit_test(test_fixed128_scalar_shapes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
