/* test-objs: fw/fixed */
/*
 * test_fixed.c -- fixed.h against exact integer arithmetic (128-bit on the
 * host) and libm (long double), on edge and random inputs.  Each test
 * asserts the bound written in fixed.h.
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

#include "fixed.h"

#define RAND64_SEED 0x9e3779b97f4a7c15ULL
#include "rand64.h"
/* random int64 with a random bit length (so every magnitude is tried) */
static int64_t rnd_mag(int maxbits)
{
    int b = (int)(rnd() % (uint64_t)maxbits);
    int64_t v = (int64_t)(rnd() >> (64 - b - 1) >> 1);
    return (rnd() & 1) ? -v : v;
}
static long double urnd(void) { return (long double)(rnd() >> 11) / 9007199254740992.0L; }

static const long double Q30 = 1073741824.0L;
static const long double Q60 = 1152921504606846976.0L;

/* fx_div_shl's value in 128-bit arithmetic (b != 0) */
static int64_t div_shl_ref(int64_t a, int64_t b, int s)
{
    __int128 num = (__int128)a * ((__int128)1 << s);
    __int128 ab = num < 0 ? -num : num, bb = b < 0 ? -(__int128)b : b;
    __int128 q = ab / bb, r = ab % bb;
    if (2 * r >= bb)
        q++;
    int neg = (num < 0) != (b < 0);
    if (q > INT64_MAX)
        return neg ? -INT64_MAX : INT64_MAX;
    return neg ? -(int64_t)q : (int64_t)q;
}

static void test_fixed_div_shl_exact(void **st)
{
    (void)st;
    for (int i = 0; i < 200000; i++) {
        int64_t a = rnd_mag(63), b = rnd_mag(63);
        int s = (int)(rnd() % 63);
        if (b == 0)
            b = 1;
        assert_int_equal(fx_div_shl(a, b, s), div_shl_ref(a, b, s));
    }
    assert_int_equal(fx_div_shl(5, 0, 3), INT64_MAX);
    assert_int_equal(fx_div_shl(-5, 0, 3), -INT64_MAX);
    assert_int_equal(fx_div_shl(0, 0, 3), INT64_MAX);
    assert_int_equal(fx_div_shl(INT64_MIN, -1, 0), INT64_MAX);
    assert_int_equal(fx_div_shl(1, 3, 2), 1);  /* 4/3 = 1.33 */
    assert_int_equal(fx_div_shl(-1, 2, 0), -1); /* -0.5 rounds away from 0 */
    assert_int_equal(fx_recip(3, 30), 357913941);
}

/* the portable 128/64 division (the 68020's; the host's fx_div_shl uses
 * its divq) against __int128, every divisor length, quotients near 2^64 */
static void test_fixed_udiv128_64_exact(void **st)
{
    (void)st;
    for (int i = 0; i < 300000; i++) {
        uint64_t v = rnd() >> (rnd() % 64);
        if (v == 0)
            v = 1;
        uint64_t nh = v > 1 ? rnd() % v : 0, nl = rnd();
        if (i % 7 == 0)
            nh = v - 1; /* the largest quotients */
        unsigned __int128 n = (unsigned __int128)nh << 64 | nl;
        uint64_t r, q = fx_udiv128_64(nh, nl, v, &r);
        assert_true(q == (uint64_t)(n / v));
        assert_true(r == (uint64_t)(n % v));
    }
    uint64_t r;
    assert_true(fx_udiv128_64(0, 7, 2, &r) == 3 && r == 1);
    assert_true(fx_udiv128_64(UINT64_MAX - 1, UINT64_MAX, UINT64_MAX, &r) == UINT64_MAX &&
                r == UINT64_MAX - 1);
}

static void test_fixed_isqrt_exact(void **st)
{
    (void)st;
    assert_int_equal(fx_isqrt64(0), 0);
    assert_int_equal(fx_isqrt64(UINT64_MAX), 4294967295u);
    for (int i = 0; i < 200000; i++) {
        uint64_t v = (uint64_t)rnd_mag(64) * 2 + (rnd() & 1);
        uint64_t r = fx_isqrt64(v);
        assert_true((unsigned __int128)r * r <= v);
        assert_true((unsigned __int128)(r + 1) * (r + 1) > v);
        int f = (int)(rnd() % 63);
        uint64_t q = fx_sqrt_q(v >> 1, f);
        long double e = sqrtl((long double)(v >> 1) * ldexpl(1, f));
        assert_true(fabsl((long double)q - e) <= 0.5L + e * 1e-18L);
    }
    assert_int_equal(fx_sqrt_q((uint64_t)2 << 30, 30), 1518500250u); /* sqrt 2 Q30 */
}

static void test_fixed_recip_ratio_bound(void **st)
{
    (void)st;
    uint64_t worst = 0;
    for (int i = 0; i < 200000; i++) {
        uint64_t d = ((uint64_t)1 << 62) | (rnd() >> 2);
        if (i == 0)
            d = (uint64_t)1 << 62;
        if (i == 1)
            d = ((uint64_t)1 << 63) - 1;
        unsigned __int128 ex = ((unsigned __int128)1 << 124) / d;
        uint64_t r = fx_recip_norm(d);
        uint64_t err = r > ex ? (uint64_t)(r - ex) : (uint64_t)(ex - r);
        if (err > worst)
            worst = err;
        uint64_t den = rnd() >> (rnd() % 63);
        uint64_t num = den ? rnd() % den : 0;
        if (den) {
            unsigned __int128 e2 = ((unsigned __int128)num << 60) / den;
            uint64_t z = fx_ratio60(num, den);
            uint64_t err2 = z > e2 ? (uint64_t)(z - e2) : (uint64_t)(e2 - z);
            assert_true(err2 <= 3);
        }
    }
    assert_true(worst <= 2);
    assert_int_equal(fx_ratio60(7, 7), (uint64_t)1 << 60);
}

static void test_fixed_normalize_bound(void **st)
{
    (void)st;
    struct fx_vec o;
    assert_int_equal(fx_normalize64(0, 0, 0, &o), -1);
    assert_int_equal(fx_normalize64(5, 0, 0, &o), 0);
    assert_int_equal(o.x, FX_UNIT_ONE);
    for (int i = 0; i < 100000; i++) {
        int bits = 1 + (int)(rnd() % 62);
        int64_t v[3];
        for (int k = 0; k < 3; k++)
            v[k] = rnd_mag(bits + 1);
        if (!v[0] && !v[1] && !v[2])
            continue;
        assert_int_equal(fx_normalize64(v[0], v[1], v[2], &o), 0);
        long double n = sqrtl((long double)v[0] * v[0] + (long double)v[1] * v[1] +
                              (long double)v[2] * v[2]);
        int32_t got[3] = {o.x, o.y, o.z};
        for (int k = 0; k < 3; k++)
            assert_true(fabsl(got[k] - v[k] / n * Q30) <= 2.0L);
    }
}

static void test_fixed_vector_ops_saturate(void **st)
{
    (void)st;
    struct fx_vec a = {INT32_MAX, -INT32_MAX, 5}, b = {-10, 10, 3}, o;
    fx_sub(&a, &b, &o);
    assert_int_equal(o.x, INT32_MAX);
    assert_int_equal(o.y, -INT32_MAX);
    assert_int_equal(o.z, 2);
    struct fx_vec p = {1 << 29, 0, 0}, q = {0, 1 << 29, 0};
    fx_cross_shr(&p, &q, 0, &o); /* 2^58 does not fit int32 */
    assert_int_equal(o.z, INT32_MAX);
    fx_cross_shr(&p, &q, 30, &o);
    assert_int_equal(o.z, 1 << 28);
    struct fx_vec u = {FX_UNIT_ONE, FX_UNIT_ONE, FX_UNIT_ONE};
    assert_true(fx_dot(&u, &u) == 3 * ((int64_t)1 << 60));
}

static void test_fixed_atan_kernel_bound(void **st)
{
    (void)st;
    long double worst = 0, worst_rel = 0;
    for (int i = 0; i < 200000; i++) {
        int64_t z = (int64_t)(rnd() % ((uint64_t)FX_Q60_ONE + 1));
        if (i & 1)
            z >>= rnd() % 60;
        if (i < 33)
            z = (int64_t)i << 55;
        long double e = atanl(z / Q60) * Q60;
        long double err = fabsl(fx_atan_q60(z) - e);
        if (err > worst)
            worst = err;
        if (z > 0 && z < FX_Q60_ONE / 64 && (err - 0.5L) / e > worst_rel)
            worst_rel = (err - 0.5L) / e;
    }
    assert_true(worst <= 4.0L);
    assert_true(worst_rel <= ldexpl(1, -58));
}

static void test_fixed_atan_wide_bound(void **st)
{
    (void)st;
    long double worst = 0;
    for (int i = 0; i < 200000; i++) {
        int64_t u = rnd_mag(64);
        if (i == 0)
            u = INT64_MAX;
        if (i == 1)
            u = INT64_MIN;
        if (i == 2)
            u = (int64_t)1 << 32;
        long double e = atanl(u / 4294967296.0L) * Q30;
        long double err = fabsl(fx_atan(u) - e);
        if (err > worst)
            worst = err;
    }
    assert_true(worst <= 0.5L + 1e-6L);
    assert_true(fx_atan(0) == 0);
}

static void test_fixed_atan2_bound(void **st)
{
    (void)st;
    assert_true(fx_atan2(0, 0) == 0);
    assert_true(fx_atan2(0, -1) == (fx_ang)FX_PI_Q30);
    assert_true(fx_atan2(-1, 0) == -FX_PI_2_Q30);
    assert_true(fx_atan2(INT64_MIN, INT64_MIN) == -llroundl(0.75L * 3.14159265358979323846264338L * Q30));
    long double worst = 0;
    for (int i = 0; i < 200000; i++) {
        int64_t y = rnd_mag(64), x = rnd_mag(64);
        long double e = atan2l((long double)y, (long double)x) * Q30;
        long double err = fabsl(fx_atan2(y, x) - e);
        if (err > worst)
            worst = err;
        int64_t a60 = fx_atan2_q60(y, x);
        assert_true(fabsl(a60 - atan2l((long double)y, (long double)x) * Q60) <= 8.0L + 0.0L);
    }
    assert_true(worst <= 0.5L + 1e-6L);
}

static void test_fixed_sincos_bound(void **st)
{
    (void)st;
    long double worst = 0;
    for (int i = 0; i < 200000; i++) {
        fx_ang a = rnd_mag(51); /* |a| < 2^20 rad */
        if (i == 0)
            a = 0;
        if (i == 1)
            a = FX_PI_Q30;
        int32_t s, c;
        fx_sincos(a, &s, &c);
        long double x = a / Q30;
        long double es = sinl(x) * Q30, ec = cosl(x) * Q30;
        long double err = fmaxl(fabsl(s - es), fabsl(c - ec)) - fabsl(x) * ldexpl(1, -61) * Q30;
        if (err > worst)
            worst = err;
    }
    assert_true(worst <= 0.5L + 1e-6L);
}

static void test_fixed_tan_deg_bound(void **st)
{
    (void)st;
    assert_true(fx_tan_deg(0) == 0);
    assert_true(fx_tan_deg(45 << 16) == FX_UNIT_ONE);
    assert_true(fx_tan_deg(90 << 16) == INT64_MAX);
    assert_true(fx_tan_deg(20 << 16) == 390810063); /* tan 20 deg Q30 */
    for (int i = 0; i < 200000; i++) {
        int32_t d = (int32_t)rnd_mag(32);
        long double x = fmodl(d / 65536.0L, 180.0L) * 3.14159265358979323846264338L / 180.0L;
        long double e = tanl(x) * Q30;
        int64_t t = fx_tan_deg(d);
        if (fabsl(e) > 9e18L)
            continue;
        long double tol = 0.5L + fabsl(e) * 1e-15L + (e / Q30) * (e / Q30) * ldexpl(1, -30) + 1e-6L;
        if (!(fabsl(t - e) <= tol))
            print_message("tan d=%d got %lld want %Lf\n", d, (long long)t, e);
        assert_true(fabsl(t - e) <= tol);
    }
}

static void test_fixed_log2_exp2_bound(void **st)
{
    (void)st;
    assert_true(fx_log2(0, 0) == INT64_MIN);
    assert_true(fx_log2(1, 0) == 0);
    assert_true(fx_log2(8, 0) == (int64_t)3 << 56);
    assert_true(fx_log2(1, 30) == -((int64_t)30 << 56));
    assert_true(fx_exp2(INT64_MAX, 0) == INT64_MAX);
    assert_true(fx_exp2(INT64_MIN, 62) == 0);
    assert_true(fx_exp2(0, 30) == FX_UNIT_ONE);
    assert_true(fx_exp2(-((int64_t)1 << 56), 62) == (int64_t)1 << 61);
    const long double Q56 = 72057594037927936.0L;
    for (int i = 0; i < 200000; i++) {
        uint64_t x = (uint64_t)rnd_mag(64);
        x = x ? x : 1;
        int f = (int)(rnd() % 64);
        long double e = log2l((long double)x) - f;
        if (!(fabsl(fx_log2(x, f) - e * Q56) <= 8.0L))
            print_message("log2 x=%llu f=%d got %lld want %Lf\n", (unsigned long long)x, f, (long long)fx_log2(x, f), e * Q56);
        assert_true(fabsl(fx_log2(x, f) - e * Q56) <= 8.0L);
        int64_t y = (int64_t)((urnd() * 120 - 60) * Q56);
        int g = (int)(rnd() % 63);
        long double ee = exp2l(y / Q56 + g);
        int64_t got = fx_exp2(y, g);
        if (ee >= ldexpl(1, 63))
            assert_true(got == INT64_MAX);
        else
            assert_true(fabsl(got - ee) <= 0.5L + ee * 1e-15L);
    }
}

static void test_fixed_pow_unit_bound(void **st)
{
    (void)st;
    assert_int_equal(fx_pow_unit(0, 1 << 16), 0);
    assert_int_equal(fx_pow_unit(FX_UNIT_ONE, 3 << 16), FX_UNIT_ONE);
    assert_int_equal(fx_pow_unit(FX_UNIT_ONE / 2, 1 << 16), FX_UNIT_ONE / 2);
    assert_int_equal(fx_pow_unit(FX_UNIT_ONE / 4, 1 << 15), FX_UNIT_ONE / 2);
    long double worst = 0;
    for (int i = 0; i < 200000; i++) {
        int32_t x = (int32_t)(rnd() % ((uint64_t)FX_UNIT_ONE + 1));
        if (i & 1)
            x >>= rnd() % 30;
        int32_t p = (int32_t)(rnd() % (12u << 16)) + 1;
        long double e = powl(x / Q30, p / 65536.0L) * Q30;
        long double err = fabsl(fx_pow_unit(x, p) - e);
        if (err > worst)
            worst = err;
    }
    assert_true(worst <= 0.5L + 1e-4L);
}

static void check_fmt(fx_lux v, const char *want)
{
    char b[40];
    int n = fx_format_lux(v, b, sizeof b);
    assert_string_equal(b, want);
    assert_int_equal(n, (int)strlen(want));
}

static void test_fixed_format_lux_examples(void **st)
{
    (void)st;
    check_fmt(0, "0");
    check_fmt(1, "5.960464e-08");
    check_fmt(FX_LUX_ONE, "1.000000");
    check_fmt(-FX_LUX_ONE / 2, "-0.5000000");
    check_fmt((fx_lux)1234567 << 24, "1234567");
    check_fmt((fx_lux)12345678 << 24, "12345678");
    check_fmt(INT64_MAX, "549755813888");
    check_fmt(INT64_MIN, "-549755813888");
    check_fmt((fx_lux)(123.4567 * 16777216.0 + 0.5), "123.4567");
    check_fmt(20713, "0.001234591");
    char small[4];
    assert_int_equal(fx_format_lux(FX_LUX_ONE, small, sizeof small), -1);
    assert_string_equal(small, "");
}

static void test_fixed_format_lux_correctly_rounded(void **st)
{
    (void)st;
    for (int i = 0; i < 200000; i++) {
        fx_lux v = rnd_mag(64);
        char mine[40], want[64];
        assert_true(fx_format_lux(v, mine, sizeof mine) > 0);
        long double x = (long double)v / 16777216.0L; /* exact */
        /* the expected digits, by string arithmetic on the exact expansion
         * (v / 2^24 has at most 36 significant digits) */
        char ex[80];
        snprintf(ex, sizeof ex, "%.40Le", fabsl(x));
        int E = atoi(strchr(ex, 'e') + 1);
        int k = fabsl(x) >= 1e7L ? E + 1 : 7;
        char dg[64];
        int nd = 0;
        for (const char *c = ex; *c != 'e'; c++)
            if (*c >= '0' && *c <= '9')
                dg[nd++] = *c;
        unsigned long long N = 0;
        for (int j = 0; j < k; j++)
            N = N * 10 + (unsigned)(dg[j] - '0');
        if (dg[k] >= '5') /* ties away from zero */
            N++;
        snprintf(want, sizeof want, "%s%lluE%d", v < 0 ? "-" : "", N, E - k + 1);
        if (v == 0)
            snprintf(want, sizeof want, "0");
        if (strtold(mine, NULL) != strtold(want, NULL))
            print_message("fmt v=%lld mine=%s want=%s\n", (long long)v, mine, want);
        assert_true(strtold(mine, NULL) == strtold(want, NULL));
        /* 7 significant digits at least */
        int lead = 1;
        nd = 0;
        for (const char *c = mine; *c && *c != 'e'; c++) {
            if (*c >= '1' && *c <= '9')
                lead = 0;
            if (*c >= '0' && *c <= '9' && !lead)
                nd++;
        }
        assert_true(v == 0 || nd >= 7);
    }
}

/* Golden values of the atan kernels and the reciprocal, computed before
 * fx_atan2_q60 inlined its helpers (perf-lum): the results must stay bit for
 * bit the same (illum.c's pictures depend on them). */
static const int64_t golden_atan2[16][3] = {
    {84825977010LL, 145416773924LL, 608825581043552431LL},
    {-59807267333LL, 8927852962099011342LL, -7723366965LL},
    {62314650416LL, -63927053851872098LL, 3622008605196679342LL},
    {-523435232176687315LL, -2027221337154LL, -1811009329688857607LL},
    {0LL, 14547279748429246LL, 0LL},
    {-845218911217LL, 0LL, -1811004864519280711LL},
    {389523883LL, -32627283787614435LL, 3622009715274300069LL},
    {-47110395LL, -587688823LL, -3529786275752379419LL},
    {17248883713LL, 404302742LL, 1783986073207760366LL},
    {-30608782668LL, 10242693904621524LL, -3445336168032LL},
    {4934094LL, -12124308588543053LL, 3622009728569369876LL},
    {-265889200LL, -349128856914605227LL, -3622009728160520633LL},
    {12776034088784LL, 2619575357206675LL, 5622914269636599LL},
    {-306525732162361889LL, 130003614LL, -1811004864030303942LL},
    {49093874811LL, -74309298LL, 1812749944176567920LL},
    {-858442538147LL, -4881613535717LL, -3421317875232655240LL},
};
static const uint64_t golden_kern[12][4] = { /* z, atan_q60(z), den, recip_norm(den) */
    {342470964159748225ULL, 332899971452348001ULL, 7282272367670195836ULL, 2920468620066565007ULL},
    {2071186276562266ULL, 2071184048455978ULL, 8791829092383256589ULL, 2419024267769688689ULL},
    {11217616455704ULL, 11217616455350ULL, 5014326514701548976ULL, 4241376757218311540ULL},
    {11331900991ULL, 11331900991ULL, 8814968177560091110ULL, 2412674385677176619ULL},
    {876216028084148758ULL, 749246880898914762ULL, 7699044121836735784ULL, 2762375120339601422ULL},
    {2285828639982406ULL, 2285825644896725ULL, 4992417236626451585ULL, 4259990085870694727ULL},
    {14882677387575ULL, 14882677386748ULL, 8956468521877523793ULL, 2374557324754641810ULL},
    {67009871270ULL, 67009871270ULL, 8103439138679962832ULL, 2624521214831153717ULL},
    {609739928645542631ULL, 560864184116925550ULL, 9170445066803657688ULL, 2319151118362399701ULL},
    {2706011275040242ULL, 2706006306067257ULL, 6444187050083153334ULL, 3300284080407663576ULL},
    {5054016506068ULL, 5054016506036ULL, 7983318946936859838ULL, 2664010804769223514ULL},
    {66217628265ULL, 66217628265ULL, 4813664425204070981ULL, 4418182501713760640ULL},
};

static void test_fixed_atan_recip_golden(void **st)
{
    (void)st;
    for (int i = 0; i < 16; i++)
        assert_true(fx_atan2_q60(golden_atan2[i][0], golden_atan2[i][1]) == golden_atan2[i][2]);
    for (int i = 0; i < 12; i++) {
        assert_true((uint64_t)fx_atan_q60((int64_t)golden_kern[i][0]) == golden_kern[i][1]);
        assert_true(fx_recip_norm(golden_kern[i][2]) == golden_kern[i][3]);
    }
}

/* fx_div_shl's two-word path (Knuth D) against 128-bit arithmetic: every
 * divisor size and shift, b = +-1 and INT64_MIN, a near 2^63, quotients
 * at the int64 limits and just past them, and ties. */
static void test_fixed_div_shl_edges(void **state)
{
    (void)state;
    srand(11);
    for (int eb = 0; eb < 64; eb++)
        for (int s = 0; s <= 62; s++)
            for (int n = 0; n < 12; n++) {
                uint64_t ub = eb == 63 ? (uint64_t)1 << 63
                                       : ((uint64_t)1 << eb) | ((uint64_t)rand() << 31 ^ (uint64_t)rand()) % ((uint64_t)1 << eb);
                int64_t b = (int64_t)ub; /* INT64_MIN when eb == 63 */
                if (eb < 63 && (n & 1))
                    b = -b;
                /* |a| 2^s / |b| close to the largest quotient that fits */
                __int128 qmax = ((__int128)1 << 63) + 1 - (n % 5);
                __int128 a2 = qmax * (__int128)ub >> s;
                if (n & 2)
                    a2 -= rand() % 3;
                if (a2 < 0)
                    a2 = 0;
                if (n >= 8)
                    a2 = ((__int128)rand() << 31 ^ rand()) % (a2 + 1);
                if (a2 > INT64_MAX)
                    a2 = INT64_MAX;
                int64_t a = (int64_t)a2;
                if (n & 4)
                    a = -a;
                assert_int_equal(fx_div_shl(a, b, s), div_shl_ref(a, b, s));
            }
    /* exact ties round away from zero */
    assert_true(fx_div_shl(3, 2, 0) == 2);
    assert_true(fx_div_shl(-3, 2, 0) == -2);
    assert_true(fx_div_shl(1, (int64_t)1 << 40, 39) == 1);
    assert_true(fx_div_shl(INT64_MAX, INT64_MIN, 0) == -1);
    assert_true(fx_div_shl(INT64_MIN, INT64_MIN, 62) == (int64_t)1 << 62);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_div_shl_exact),
        cmocka_unit_test(test_fixed_udiv128_64_exact),
        cmocka_unit_test(test_fixed_div_shl_edges),
        cmocka_unit_test(test_fixed_isqrt_exact),
        cmocka_unit_test(test_fixed_recip_ratio_bound),
        cmocka_unit_test(test_fixed_normalize_bound),
        cmocka_unit_test(test_fixed_vector_ops_saturate),
        cmocka_unit_test(test_fixed_atan_kernel_bound),
        cmocka_unit_test(test_fixed_atan_wide_bound),
        cmocka_unit_test(test_fixed_atan2_bound),
        cmocka_unit_test(test_fixed_atan_recip_golden),
        cmocka_unit_test(test_fixed_sincos_bound),
        cmocka_unit_test(test_fixed_tan_deg_bound),
        cmocka_unit_test(test_fixed_log2_exp2_bound),
        cmocka_unit_test(test_fixed_pow_unit_bound),
        cmocka_unit_test(test_fixed_format_lux_examples),
        cmocka_unit_test(test_fixed_format_lux_correctly_rounded),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
