/*
 * fixed.c -- fixed-point primitives (see fixed.h for formats and bounds).
 * Integer only; no libc.  64-bit division is a single machine divide on the
 * host; 128-bit arithmetic is used for products only (inline code), never
 * for division (it would call libgcc).  Tables are const (ROM).
 *
 * Internal precision: dimensionless quantities in Q60 (int64, |v| < 8),
 * products through fx_mul60.  Every public function states its bound in
 * fixed.h; tests/test_fixed.c checks each against libm.
 */
#define FX_EMIT /* FX_OP's one definition each in the 68020 image (fixed.h) */
#include "fixed.h"

static uint64_t fx_abs64(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

static int fx_clz64(uint64_t v) /* v != 0 */
{
    return __builtin_clzll(v);
}

/* (nh:nl) / v for nh < v (the quotient < 2^64), remainder in *rem: two
 * 32-bit digits, each estimated from the top 32 bits of the normalised
 * divisor and corrected at most twice (Knuth D; Hacker's Delight divlu) --
 * two native divisions, where a shift loop takes one per 1-63 bits. */
static inline __attribute__((always_inline)) uint64_t fx_udiv2(uint64_t nh, uint64_t nl, uint64_t v,
                                                          uint64_t *rem)
{
    int sh = fx_clz64(v);
    v <<= sh;
    uint64_t vn1 = v >> 32, vn0 = v & 0xffffffffu;
    uint64_t un32 = sh ? nh << sh | nl >> (64 - sh) : nh;
    uint64_t un10 = nl << sh, un1 = un10 >> 32, un0 = un10 & 0xffffffffu;
    uint64_t q1 = un32 / vn1, rhat = un32 - q1 * vn1;
    while (q1 >> 32 || q1 * vn0 > (rhat << 32 | un1)) {
        q1--;
        rhat += vn1;
        if (rhat >> 32)
            break;
    }
    uint64_t un21 = (un32 << 32) + un1 - q1 * v;
    uint64_t q0 = un21 / vn1;
    rhat = un21 - q0 * vn1;
    while (q0 >> 32 || q0 * vn0 > (rhat << 32 | un0)) {
        q0--;
        rhat += vn1;
        if (rhat >> 32)
            break;
    }
    *rem = ((un21 << 32) + un0 - q0 * v) >> sh;
    return q1 << 32 | q0;
}

/* fx_udiv2 for the tests (gc'd from the 68020 image: fx_div_shl inlines it) */
uint64_t fx_udiv128_64(uint64_t nh, uint64_t nl, uint64_t v, uint64_t *rem)
{
    return fx_udiv2(nh, nl, v, rem);
}

int64_t fx_div_shl(int64_t a, int64_t b, int s)
{
    if (b == 0)
        return a < 0 ? -INT64_MAX : INT64_MAX;
    int neg = (a < 0) != (b < 0);
    uint64_t ua = fx_abs64(a), ub = fx_abs64(b);
    /* the dividend ua 2^s as two words nh:nl */
    uint64_t nh = s > 0 ? ua >> (64 - s) : 0, nl = ua << s;
    uint64_t q, r;
    if (nh == 0) {
        q = nl / ub;
        r = nl % ub;
    } else {
        if (nh >= ub) /* the quotient is 2^64 or more */
            return neg ? -INT64_MAX : INT64_MAX;
#if defined(__x86_64__) && !defined(FX_NO_INT128)
        /* the host's one instruction for it: the same quotient and
         * remainder (tests/test_fixed.c holds both to __int128) */
        __asm__("divq %4" : "=a"(q), "=d"(r) : "a"(nl), "d"(nh), "rm"(ub) : "cc");
#else
        q = fx_udiv2(nh, nl, ub, &r);
#endif
    }
    if (q > (uint64_t)INT64_MAX)
        return neg ? -INT64_MAX : INT64_MAX;
    if (r >= ub - r) /* remainder >= half the divisor: round away from zero */
        q++;
    if (q > (uint64_t)INT64_MAX)
        return neg ? -INT64_MAX : INT64_MAX;
    return neg ? -(int64_t)q : (int64_t)q;
}

uint32_t fx_isqrt64(uint64_t v)
{
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > v)
        bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

/* floor(sqrt(v)) for a 128-bit v; the same digit-by-digit method. */
static uint64_t fx_isqrt128(fx_u128 v)
{
    fx_u128 r = fx_u128_of(0), bit = fx_u128_pow2(126);
    while (fx_u128_lt(v, bit))
        bit = fx_u128_shr(bit, 2);
    while (fx_u128_nz(bit)) {
        fx_u128 rb = fx_u128_add(r, bit);
        if (!fx_u128_lt(v, rb)) {
            v = fx_u128_sub(v, rb);
            r = fx_u128_add(fx_u128_shr(r, 1), bit);
        } else {
            r = fx_u128_shr(r, 1);
        }
        bit = fx_u128_shr(bit, 2);
    }
    return fx_u128_lo(r);
}

int64_t fx_dot(const struct fx_vec *a, const struct fx_vec *b)
{
    return (int64_t)a->x * b->x + (int64_t)a->y * b->y + (int64_t)a->z * b->z;
}

#ifdef FW_SMALL
/* fixed.h's variable shifts in the 68020 image: one copy each */
uint64_t fx_shl64_call(uint64_t v, int s)
{
    return fx_shl64_body(v, s);
}
uint64_t fx_shr64_call(uint64_t v, int s)
{
    return fx_shr64_body(v, s);
}
int64_t fx_sar64_call(int64_t v, int s)
{
    return fx_sar64_body(v, s);
}
int64_t fx_shr_round_call(int64_t v, int s)
{
    return fx_shr_round_body(v, s);
}
#endif

int64_t fx_height(const struct fx_vec *n, const struct fx_vec *x, const struct fx_vec *v0)
{
    return ((int64_t)x->x - v0->x) * n->x + ((int64_t)x->y - v0->y) * n->y +
           ((int64_t)x->z - v0->z) * n->z;
}

void fx_cross_shr(const struct fx_vec *a, const struct fx_vec *b, int s, struct fx_vec *out)
{
    int64_t x = (int64_t)a->y * b->z - (int64_t)a->z * b->y;
    int64_t y = (int64_t)a->z * b->x - (int64_t)a->x * b->z;
    int64_t z = (int64_t)a->x * b->y - (int64_t)a->y * b->x;
    out->x = fx_sat32(fx_shr_round(x, s));
    out->y = fx_sat32(fx_shr_round(y, s));
    out->z = fx_sat32(fx_shr_round(z, s));
}

void fx_sub(const struct fx_vec *a, const struct fx_vec *b, struct fx_vec *out)
{
    out->x = fx_sat32((int64_t)a->x - b->x);
    out->y = fx_sat32((int64_t)a->y - b->y);
    out->z = fx_sat32((int64_t)a->z - b->z);
}

int fx_normalize64(int64_t x, int64_t y, int64_t z, struct fx_vec *out)
{
    uint64_t m = fx_abs64(x) | fx_abs64(y) | fx_abs64(z);
    if (m == 0)
        return -1;
    /* scale so the largest component lies in [2^29, 2^30]: the squared
     * length then fits comfortably (<= 3 * 2^60) and keeps 29+ bits */
    int sh = (64 - fx_clz64(m)) - 30;
    int64_t sx, sy, sz;
    if (sh > 0) {
        sx = fx_shr_round(x, sh);
        sy = fx_shr_round(y, sh);
        sz = fx_shr_round(z, sh);
    } else {
        int64_t f = (int64_t)1 << -sh;
        sx = x * f;
        sy = y * f;
        sz = z * f;
    }
    uint64_t n4 = (uint64_t)(sx * sx + sy * sy + sz * sz) << 2;
    /* twice the length, rounded to nearest: one extra bit of resolution */
    uint64_t len = fx_isqrt64(n4);
    if (n4 - len * len > len)
        len++;
    if (len == 0)
        return -1;
    out->x = (int32_t)fx_div_shl(sx, (int64_t)len, FX_UNIT_FRAC + 1);
    out->y = (int32_t)fx_div_shl(sy, (int64_t)len, FX_UNIT_FRAC + 1);
    out->z = (int32_t)fx_div_shl(sz, (int64_t)len, FX_UNIT_FRAC + 1);
    return 0;
}

/* --- reciprocal, divide, square root ------------------------------------- */

/* fx_mul60 for a, b >= 0 with a product below 2^123: the same
 * floor((a b + 2^59) / 2^60), in unsigned arithmetic */
static inline uint64_t fx_umul60(uint64_t a, uint64_t b)
{
    return fx_umul_shr_rnd(a, b, 60);
}

uint64_t fx_recip_norm(uint64_t d)
{
    /* 32-bit estimate: 2^124/d ~ (2^63 / (d >> 31)) << 30, relative error
     * < 2^-30; each Newton step r += r (1 - d r) squares the error. */
    uint64_t d32 = d >> 31; /* in [2^31, 2^32) */
    uint64_t r = (((uint64_t)1 << 63) / d32) << 30;
    for (int i = 0; i < 2; i++) {
        fx_i128 diff = fx_u128_as_i(fx_u128_sub(fx_u128_pow2(124), fx_umul128(d, r)));
        int64_t e = fx_i128_sar64(diff, 62); /* Q62 of 1 - d r / 2^124 */
        r += (uint64_t)fx_mulq((int64_t)r, e, 62);
    }
    return r;
}

uint64_t fx_ratio60(uint64_t num, uint64_t den)
{
    if (num == 0 || den == 0)
        return 0;
    if (num >= den)
        return (uint64_t)1 << 60;
    int k = fx_clz64(den);
    uint64_t d, n;
    if (k >= 1) {
        d = den << (k - 1);
        n = num << (k - 1);
    } else {
        d = den >> 1;
        n = num >> 1;
        if (d < ((uint64_t)1 << 62)) /* cannot happen: den >= 2^63 */
            d = (uint64_t)1 << 62;
    }
    /* n/d * 2^60 = n * (2^124/d) / 2^64, rounded */
    uint64_t r = fx_recip_norm(d);
    return fx_umul_shr_rnd(n, r, 64);
}

int64_t fx_recip(int64_t b, int s)
{
    return fx_div_shl(1, b, s);
}

uint64_t fx_sqrt_q(uint64_t v, int f)
{
    fx_u128 w = fx_u128_shl(fx_u128_of(v), f);
    uint64_t r = fx_isqrt128(w);
    /* round: sqrt(w) >= r + 1/2  <=>  w > r^2 + r */
    if (fx_u128_lt(fx_u128_of(r), fx_u128_sub(w, fx_umul128(r, r))))
        r++;
    return r;
}

/* --- angles ------------------------------------------------------------------ */

#define FX_PI_Q60 ((int64_t)3622009729038561421)
#define FX_PI_2_Q60 ((int64_t)1811004864519280711)

/* atan(j/32) in Q60, j = 0..32 */
static const int64_t fx_atan_tab[33] = {
    0LL, 36017075762092179LL, 71963988336308046LL, 107771391179165929LL,
    143371547418228444LL, 178699076908109195LL, 213691637384831045LL,
    248290523164185665LL, 282441168888798124LL, 316093550259101194LL,
    349202478169518835LL, 381727786923151991LL, 413634420977155108LL,
    444892427804133723LL, 475476866842033966LL, 505367646115625955LL,
    534549298976576474LL, 563010713602557427LL, 590744827526146019LL,
    617748298654635131LL, 644021163118254586LL, 669566488965224559LL,
    694390033311587746LL, 718499909137562143LL, 741906266566127762LL,
    764620992210472797LL, 786657429064354824LL, 808030118448481129LL,
    828754564720302567LL, 848847022799236904LL, 868324308043507300LL,
    887203627624102869LL, 905502432259640355LL};

int64_t fx_atan_q60(int64_t z)
{
    if (z <= 0)
        return 0;
    if (z > FX_Q60_ONE)
        z = FX_Q60_ONE;
    int j = (int)((z + ((int64_t)1 << 54)) >> 55); /* nearest j/32 */
    int64_t c = (int64_t)j << 55;
    int64_t num = z - c; /* |num| <= 2^54 */
    int64_t t;
    if (j == 0) {
        t = z;
    } else if (num == 0) {
        return fx_atan_tab[j];
    } else {
        /* t = (z - c) / (1 + z c), |t| <= 1/64 */
        int64_t den = FX_Q60_ONE + (int64_t)fx_umul60((uint64_t)z, (uint64_t)c); /* in [2^60, 2^61) */
        uint64_t r = fx_recip_norm((uint64_t)den << 2); /* 2^122 / den */
        t = fx_mulq(num, (int64_t)r, 62);
    }
    /* atan t = t (1 - t^2/3 + t^4/5 - t^6/7 + t^8/9); next term < 2^-66.
     * t^2 and every partial p are >= 0 (p >= 1/7 - 2^-12/9), so these
     * products are fx_mul60's, done unsigned. */
    uint64_t at = t < 0 ? (uint64_t)0 - (uint64_t)t : (uint64_t)t;
    uint64_t t2 = fx_umul60(at, at);
    uint64_t p = (uint64_t)(FX_Q60_ONE / 9);
    p = (uint64_t)(FX_Q60_ONE / 7) - fx_umul60(t2, p);
    p = (uint64_t)(FX_Q60_ONE / 5) - fx_umul60(t2, p);
    p = (uint64_t)(FX_Q60_ONE / 3) - fx_umul60(t2, p);
    p = (uint64_t)FX_Q60_ONE - fx_umul60(t2, p);
    return fx_atan_tab[j] + fx_mul60(t, (int64_t)p);
}

int64_t fx_atan2_q60(int64_t y, int64_t x)
{
    uint64_t ax = fx_abs64(x), ay = fx_abs64(y);
    if (ax == 0 && ay == 0)
        return 0;
    int64_t a;
    if (ay <= ax)
        a = fx_atan_q60((int64_t)fx_ratio60(ay, ax));
    else
        a = FX_PI_2_Q60 - fx_atan_q60((int64_t)fx_ratio60(ax, ay));
    if (x < 0)
        a = FX_PI_Q60 - a;
    return y < 0 ? -a : a;
}

static fx_ang fx_q60_to_q30(int64_t a)
{
    return fx_shr_round(a, 30);
}

fx_ang fx_atan(int64_t u)
{
    uint64_t au = fx_abs64(u);
    int64_t a;
    if (au <= ((uint64_t)1 << 32)) {
        a = fx_atan_q60((int64_t)(au << 28));
    } else {
        /* 1/u in Q60 = 2^92 / au; au = d / 2^(n-1) with d normalised */
        int n = fx_clz64(au);
        uint64_t r = fx_recip_norm(n ? au << (n - 1) : au >> 1); /* 2^124 / d */
        int sh = 33 - n; /* >= 2 */
        uint64_t w = (r + ((uint64_t)1 << (sh - 1))) >> sh;
        a = FX_PI_2_Q60 - fx_atan_q60((int64_t)w);
    }
    return fx_q60_to_q30(u < 0 ? -a : a);
}

fx_ang fx_atan2(int64_t y, int64_t x)
{
    return fx_q60_to_q30(fx_atan2_q60(y, x));
}

/* 1/k! in Q60, k = 0..18 */
static const int64_t fx_inv_fact[19] = {
    1152921504606846976LL, 1152921504606846976LL, 576460752303423488LL,
    192153584101141163LL, 48038396025285291LL, 9607679205057058LL,
    1601279867509510LL, 228754266787073LL, 28594283348384LL, 3177142594265LL,
    317714259426LL, 28883114493LL, 2406926208LL, 185148170LL, 13224869LL,
    881658LL, 55104LL, 3241LL, 180LL};

/* sin and cos of r in Q60, |r| <= pi/4 + 2^-50: Taylor to degree 17/18. */
static void fx_sincos_q60(int64_t r, int64_t *s, int64_t *c)
{
    int64_t r2 = fx_mul60(r, r);
    int64_t ps = fx_inv_fact[17], pc = fx_inv_fact[18];
    for (int k = 15; k >= 1; k -= 2)
        ps = fx_inv_fact[k] - fx_mul60(r2, ps);
    for (int k = 16; k >= 0; k -= 2)
        pc = fx_inv_fact[k] - fx_mul60(r2, pc);
    *s = fx_mul60(r, ps);
    *c = pc;
}

void fx_sincos(fx_ang a, int32_t *s, int32_t *c)
{
    /* k = round(a / (pi/2)) by 64-bit division on the Q30 angle, then the
     * remainder in Q60 with a 128-bit product of k and pi/2 (Q60) */
    int64_t k = a / FX_PI_2_Q30;
    fx_i128 r = fx_i128_sub(fx_smul128(a, (int64_t)1 << 30), fx_smul128(k, FX_PI_2_Q60));
    while (fx_i128_lt(fx_i128_of(FX_PI_2_Q60 / 2), r)) {
        r = fx_i128_add64(r, -FX_PI_2_Q60);
        k++;
    }
    while (fx_i128_lt(r, fx_i128_of(-(FX_PI_2_Q60 / 2)))) {
        r = fx_i128_add64(r, FX_PI_2_Q60);
        k--;
    }
    int64_t sr, cr, so, co;
    fx_sincos_q60(fx_i128_lo(r), &sr, &cr);
    switch ((int)(k & 3)) {
    case 0: so = sr; co = cr; break;
    case 1: so = cr; co = -sr; break;
    case 2: so = -sr; co = -cr; break;
    default: so = -cr; co = sr; break;
    }
    *s = (int32_t)fx_shr_round(so, 30);
    *c = (int32_t)fx_shr_round(co, 30);
}

#define FX_PI_180_Q64 ((int64_t)321956420358983237) /* pi/180 * 2^64 */

/* d degrees (Q16.16, 0 <= d <= 45 deg) in radians Q60, rounded */
static int64_t fx_deg_q60(int32_t d)
{
    return fx_mulq(d, FX_PI_180_Q64, 20);
}

int64_t fx_tan_deg(int32_t deg)
{
    const int32_t d180 = 180 * FX_LEN_ONE, d90 = 90 * FX_LEN_ONE, d45 = 45 * FX_LEN_ONE;
    int32_t d = deg % d180; /* tan has period 180 deg: exact in Q16.16 */
    if (d < 0)
        d += d180;
    int neg = 0;
    if (d > d90) {
        d = d180 - d;
        neg = 1;
    }
    /* d in [0, 90] deg: sin, cos of d, or cos, sin of 90 - d */
    int64_t s, c;
    if (d <= d45) {
        fx_sincos_q60(fx_deg_q60(d), &s, &c);
    } else {
        fx_sincos_q60(fx_deg_q60(d90 - d), &c, &s);
    }
    int64_t t = fx_div_shl(s, c, 30);
    return neg ? -t : t;
}

/* --- logarithm, exponential, power -------------------------------------- */

#define FX_SQRT2_Q61 ((int64_t)1630477228166597777LL * 2) /* sqrt 2 in Q61 */

/* 2 / ((2k+1) ln 2) in Q60, k = 0..11 */
static const int64_t fx_log2_c[12] = {
    3326628274461080623LL, 1108876091487026874LL, 665325654892216125LL,
    475232610637297232LL, 369625363829008958LL, 302420752223734602LL,
    255894482650852356LL, 221775218297405375LL, 195684016144769448LL,
    175085698655846349LL, 158410870212432411LL, 144636011933090462LL};

int64_t fx_log2(uint64_t x, int f)
{
    if (x == 0)
        return INT64_MIN;
    int b = 63 - fx_clz64(x); /* x in [2^b, 2^(b+1)) */
    int e = b - f;
    /* mantissa m in Q61, value in [1, 2) */
    uint64_t m = b <= 61 ? x << (61 - b) : (x >> (b - 61)) + ((x >> (b - 62)) & 1);
    if (m >= ((uint64_t)1 << 62)) { /* rounding carried into 2 */
        m >>= 1;
        e++;
    }
    int64_t num, den;
    if ((int64_t)m > FX_SQRT2_Q61) { /* use m/2 in [0.707, 1): t = (m-2)/(m+2) */
        num = (int64_t)m - ((int64_t)1 << 62);
        den = (int64_t)m + ((int64_t)1 << 62);
        e++;
    } else {
        num = (int64_t)m - ((int64_t)1 << 61);
        den = (int64_t)m + ((int64_t)1 << 61);
    }
    /* t = num/den in Q60, |t| <= 0.1716; den < 2^63 */
    int neg = num < 0;
    uint64_t t = fx_ratio60(neg ? (uint64_t)-num : (uint64_t)num, (uint64_t)den);
    int64_t st = neg ? -(int64_t)t : (int64_t)t;
    /* log2 m = (2/ln2) sum t^(2k+1)/(2k+1); t^24 < 2^-61 */
    int64_t t2 = fx_mul60(st, st);
    int64_t p = fx_log2_c[11];
    for (int k = 10; k >= 0; k--)
        p = fx_log2_c[k] + fx_mul60(t2, p);
    int64_t l = fx_mul60(st, p); /* Q60, |l| <= 0.5 */
    return (int64_t)e * ((int64_t)1 << 56) + fx_shr_round(l, 4);
}

/* (ln 2)^k / k! in Q60, k = 0..15 */
static const int64_t fx_exp2_c[16] = {
    1152921504606846976LL, 799144290325165979LL, 276962305849733589LL,
    63991880473708028LL, 11088947882269934LL, 1537254591994316LL,
    177590614373948LL, 17585204806744LL, 1523641891421LL, 117345342358LL,
    8133759321LL, 512535667LL, 29605221LL, 1578521LL, 78153LL, 3611LL};

int64_t fx_exp2(int64_t y, int f)
{
    if (y > ((int64_t)70 << 56))
        return INT64_MAX;
    if (y < -((int64_t)127 << 56))
        return 0;
    /* y = n + r, n = round(y), r in [-1/2, 1/2] */
    int64_t n = (y + ((int64_t)1 << 55)) >> 56;
    int64_t r = (y - n * ((int64_t)1 << 56)) * 16; /* Q60 */
    int64_t sh = n + f - 60; /* result = 2^r (Q60) * 2^sh */
    if (sh >= 4)
        return INT64_MAX; /* 2^r >= 0.7 and 2^(sh+60) >= 2^64: does not fit */
    if (sh < -63)
        return 0;
    int64_t p = fx_exp2_c[15];
    for (int k = 14; k >= 0; k--)
        p = fx_exp2_c[k] + fx_mul60(r, p); /* 2^r in Q60, in [0.707, 1.415] */
    if (sh >= 0) {
        if (p > (INT64_MAX >> sh))
            return INT64_MAX;
        return p << sh;
    }
    return fx_shr_round(p, (int)-sh);
}

int32_t fx_pow_unit(int32_t x, int32_t p)
{
    if (p <= 0)
        return FX_UNIT_ONE;
    if (x <= 0)
        return 0;
    if (x >= FX_UNIT_ONE)
        return FX_UNIT_ONE;
    int64_t l = fx_log2((uint64_t)x, FX_UNIT_FRAC); /* in [-30, 0) Q56 */
    /* y = p l; below -40 the result is under half a Q30 unit */
    fx_i128 y = fx_i128_sar(fx_smul128(l, p), FX_LEN_FRAC);
    if (fx_i128_lt(y, fx_i128_of(-((int64_t)40 << 56))))
        return 0;
    return (int32_t)fx_exp2(fx_i128_lo(y), FX_UNIT_FRAC);
}

/* --- printing ------------------------------------------------------------------ */

/* round(v * 10^D / 2^24) for v >= 0, with ties away from zero; the caller
 * keeps it below 2^63 */
static const uint64_t fx_pow10[20] = {
    1ULL, 10ULL, 100ULL, 1000ULL, 10000ULL, 100000ULL, 1000000ULL, 10000000ULL,
    100000000ULL, 1000000000ULL, 10000000000ULL, 100000000000ULL,
    1000000000000ULL, 10000000000000ULL, 100000000000000ULL,
    1000000000000000ULL, 10000000000000000ULL, 100000000000000000ULL,
    1000000000000000000ULL, 10000000000000000000ULL};

static uint64_t fx_scaled_dec(uint64_t v, int d)
{
    fx_u128 p = fx_u128_add64(fx_umul128(v, fx_pow10[d]), (uint64_t)1 << (FX_LUX_FRAC - 1));
    return fx_u128_shr64(p, FX_LUX_FRAC);
}

int fx_format_lux(fx_lux val, char *buf, int bufsize)
{
    char tmp[32];
    int n = 0;
    uint64_t v = fx_abs64(val);
    if (val < 0)
        tmp[n++] = '-';
    if (v == 0) {
        tmp[n++] = '0';
    } else {
        /* D decimals so that round(v 10^D) has 7 digits (or more for big
         * values, D = 0) */
        int d = 0;
        uint64_t N;
        if ((v >> FX_LUX_FRAC) >= 1000000) {
            d = 0;
        } else {
            /* smallest D with v 10^D >= 10^6 (exactly, before rounding):
             * v 10^D / 2^24 >= 10^6 <=> v 10^D >= 10^6 2^24 */
            fx_u128 lim = fx_u128_of((uint64_t)1000000 << FX_LUX_FRAC);
            while (fx_u128_lt(fx_umul128(v, fx_pow10[d]), lim))
                d++;
        }
        N = fx_scaled_dec(v, d);
        if (d > 0 && N >= 10000000) { /* rounded up to 10^7: one decimal less */
            d--;
            N = fx_scaled_dec(v, d);
        }
        char dg[24];
        int nd = 0;
        for (uint64_t q = N; q; q /= 10)
            dg[nd++] = (char)('0' + q % 10);
        /* dg holds the digits, least significant first; value = N 10^-d */
        int exp10 = nd - 1 - d; /* position of the leading digit */
        if (exp10 < -4) {
            tmp[n++] = dg[nd - 1];
            tmp[n++] = '.';
            for (int i = nd - 2; i >= 0; i--)
                tmp[n++] = dg[i];
            tmp[n++] = 'e';
            tmp[n++] = '-';
            int ex = -exp10;
            tmp[n++] = (char)('0' + ex / 10);
            tmp[n++] = (char)('0' + ex % 10);
        } else if (exp10 < 0) {
            tmp[n++] = '0';
            tmp[n++] = '.';
            for (int i = 0; i < -exp10 - 1; i++)
                tmp[n++] = '0';
            for (int i = nd - 1; i >= 0; i--)
                tmp[n++] = dg[i];
        } else {
            for (int i = nd - 1; i >= 0; i--) {
                tmp[n++] = dg[i];
                if (i == d && d > 0)
                    tmp[n++] = '.';
            }
        }
    }
    if (n + 1 > bufsize) {
        if (bufsize > 0)
            buf[0] = '\0';
        return -1;
    }
    for (int i = 0; i < n; i++)
        buf[i] = tmp[i];
    buf[n] = '\0';
    return n;
}
