/*
 * illum.c -- direct illuminance from a linear source (PAPER.md 3.5.1;
 * the interface is illum.h).
 *
 * Owns: the per-lamp factors (lum_lamp_init*), the per-point ones (struct
 * lum_point, lum_point_init*), the closed form LUM_EXACT and the paper's
 * numerics LUM_PAPER (lum_part), and the small binary floating point both
 * are computed in (struct lum_fl: a 62-bit mantissa and an exponent).
 * Invariants: Q1 and P are held in the fine unit (2^-16 mm), so d = P - Q1
 * is exact; P is moved onto the receiving plane before the lamp's height
 * over it is taken; every sum of the closed form has terms of one sign
 * (full relative precision at any scale); one divide instruction per part
 * at most; rho = 0 (P on the lamp's line) gives 0 off the segment and
 * LUM_SAT on it.
 * Error: LUM_EXACT <= 1e-9 E + 1e-12 Es + 2^-23 lux of eq. 8 (illum.h).
 * Derivation and budget: docs/algorithm.md, "illum.c: the closed form".
 */
#include "illum.h"

/* --- a small floating point: value = m * 2^e, 2^61 <= |m| < 2^62 or m = 0 --- */

struct lum_fl {
    int64_t m;
    int32_t e;
};

/* FL_INLINE: always inline on the host (the lamp kernel's speed); in the
 * 68020 image (FW_SMALL) the compiler's choice.  FL_INLINE_S: always inline
 * on both; in the 68020 image these are inlined only into their by-pointer
 * routines below. */
#define FL_INLINE_S static inline __attribute__((always_inline))
#ifdef FW_SMALL
#define FL_INLINE static
#else
#define FL_INLINE FL_INLINE_S
#endif

/* FL2(r, f, a, b): r = f(a, b), one lum_fl operation as a statement (FL1 for
 * one operand; a, b and r lvalues, r may be a or b).  On the host the
 * inline call by value; in the 68020 image a call of the operation's one
 * routine f_p, by pointer: the 68k passes a 12-byte struct by copying it
 * onto the stack and returns one through memory, so by value each call
 * costs about 25 words more (measured: docs/benchmarks.md, "The 68020
 * image's words").  FL_PTR2(f) / FL_PTR1(f) define f_p after f. */
#ifdef FW_SMALL
#define FL_PTR2(f)                                                                          \
    static __attribute__((noinline)) void f##_p(struct lum_fl *r, const struct lum_fl *a,  \
                                                const struct lum_fl *b)                     \
    {                                                                                       \
        *r = f(*a, *b);                                                                     \
    }
#define FL_PTR1(f)                                                                          \
    static __attribute__((noinline)) void f##_p(struct lum_fl *r, const struct lum_fl *a)  \
    {                                                                                       \
        *r = f(*a);                                                                         \
    }
#define FL2(r, f, a, b) f##_p(&(r), &(a), &(b))
#define FL1(r, f, a) f##_p(&(r), &(a))
#else
#define FL_PTR2(f)
#define FL_PTR1(f)
#define FL2(r, f, a, b) ((r) = f((a), (b)))
#define FL1(r, f, a) ((r) = f(a))
#endif

/* Any int64 m (also INT64_MIN): the top bit goes to 61, rounding to nearest
 * (ties away from zero) on the magnitude when m has to be shifted right. */
FL_INLINE struct lum_fl fl_make(int64_t m, int32_t e)
{
    struct lum_fl r;
    if (m == 0) {
        r.m = 0;
        r.e = 0;
        return r;
    }
    uint64_t a = m < 0 ? (uint64_t)0 - (uint64_t)m : (uint64_t)m;
    int k = __builtin_clzll(a) - 2; /* bring the top bit to 61 */
    if (__builtin_expect(k >= 0, 1)) {
        /* a left shift of m is the shift of its magnitude, negated */
        r.m = (int64_t)fx_shl64_body((uint64_t)m, k);
        r.e = e - k;
        return r;
    }
    int s = -k;
    a = fx_shr64_body(a, s) + (fx_shr64_body(a, s - 1) & 1);
    if (a >> 62) {
        a >>= 1;
        s++;
    }
    r.m = m < 0 ? -(int64_t)a : (int64_t)a;
    r.e = e + s;
    return r;
}

/* Product of two lum_fl (each normalised or zero; a zero's e is ignored):
 * fl_make(floor(a.m b.m / 2^62), a.e + b.e + 62), where the floored product
 * has magnitude in [2^60, 2^62) (|a.m b.m| in [2^122, 2^124), and the floor
 * of a negative one is at most 2^62 - 1 in magnitude since |m| <= 2^62 - 1),
 * so its normalisation is at most a one-bit left shift: exact, no rounding. */
FL_INLINE_S struct lum_fl fl_mul(struct lum_fl a, struct lum_fl b)
{
    int64_t q = fx_smul_sar(a.m, b.m, 62);
    uint64_t aq = q < 0 ? (uint64_t)0 - (uint64_t)q : (uint64_t)q;
    int sh = (int)(aq >> 61) ^ 1; /* 1 when the top bit is at 60 */
    struct lum_fl r;
    r.m = (int64_t)(sh ? (uint64_t)q << 1 : (uint64_t)q);
    r.e = q == 0 ? 0 : a.e + b.e + 62 - sh;
    return r;
}
FL_PTR2(fl_mul)

/* fl_mul whose zero result keeps an arbitrary exponent: for lum_exact,
 * where every consumer of a possibly zero product (fl_add, fl_add_0p,
 * fl_neg, fl_sign, fl_mul, fl_to_fixed) looks at m == 0 before e. */
FL_INLINE_S struct lum_fl fl_mul_z(struct lum_fl a, struct lum_fl b)
{
    int64_t q = fx_smul_sar(a.m, b.m, 62);
    uint64_t aq = q < 0 ? (uint64_t)0 - (uint64_t)q : (uint64_t)q;
    int sh = (int)(aq >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)(sh ? (uint64_t)q << 1 : (uint64_t)q);
    r.e = a.e + b.e + 62 - sh;
    return r;
}
FL_PTR2(fl_mul_z)

/* fl_mul for a, b > 0 (both normalised): the same floored product, which is
 * then positive, so no sign or zero handling is needed. */
FL_INLINE_S struct lum_fl fl_mul_pp(struct lum_fl a, struct lum_fl b)
{
    uint64_t q = fx_umul_shr((uint64_t)a.m, (uint64_t)b.m, 62);
    int sh = (int)(q >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)(sh ? q << 1 : q);
    r.e = a.e + b.e + 62 - sh;
    return r;
}
#ifdef FW_SMALL
/* in the 68020 image fl_mul, one routine: for a, b > 0 it gives the same bits
 * (the floor of a positive product is fx_smul_sar's as fx_umul_shr's, the
 * normalisation is the same, and q >= 2^60 is never 0) */
#define fl_mul_pp_p fl_mul_p
#else
FL_PTR2(fl_mul_pp)
#endif

/* fl_add for a, b > 0 (both normalised): fl_make(a.m + (b.m >> d), a.e) with
 * a the operand of larger exponent.  The sum lies in [2^61, 2^63), so
 * fl_make either keeps it or shifts it right one bit with rounding (ties up),
 * where only 2^63 - 1 rounds up to 2^62 and needs the second shift. */
FL_INLINE_S struct lum_fl fl_add_pp(struct lum_fl a, struct lum_fl b)
{
    if (a.e < b.e) {
        struct lum_fl t = a;
        a = b;
        b = t;
    }
    int d = a.e - b.e;
    if (d > 62)
        return a;
    uint64_t sum = (uint64_t)a.m + fx_shr64((uint64_t)b.m, d);
    uint64_t hi = sum >> 62; /* 0 or 1 */
    sum = (sum >> hi) + (sum & hi);
    uint64_t c = sum >> 62; /* carry: sum was 2^63 - 1 */
    struct lum_fl r;
    r.m = (int64_t)(sum >> c);
    r.e = a.e + (int32_t)hi + (int32_t)c;
    return r;
}
#ifdef FW_SMALL
/* in the 68020 image fl_add: for a, b > 0 the same bits (the same swap and
 * d > 62 case; fx_sar64 of a positive m is the shift right; fl_make of a sum
 * in [2^61, 2^63) keeps it or rounds it one bit right, ties up, and shifts
 * 2^62 once more, as the lines above) */
#define fl_add_pp_p fl_add_p
#else
FL_PTR2(fl_add_pp)
#endif

/* fl_add for a >= 0 (normalised or zero) and b > 0 (normalised) */
FL_INLINE_S struct lum_fl fl_add_0p(struct lum_fl a, struct lum_fl b)
{
    return a.m == 0 ? b : fl_add_pp(a, b);
}
#ifdef FW_SMALL /* in the 68020 image fl_add: a.m == 0 gives b there too */
#define fl_add_0p_p fl_add_p
#else
FL_PTR2(fl_add_0p)
#endif

/* fl_mul(a, a): the product is >= 0, so its floor needs no sign handling */
FL_INLINE_S struct lum_fl fl_sq(struct lum_fl a)
{
    uint64_t q = (uint64_t)fx_smul_sar(a.m, a.m, 62);
    int sh = (int)(q >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)(sh ? q << 1 : q);
    r.e = q == 0 ? 0 : a.e + a.e + 62 - sh;
    return r;
}
#ifdef FW_SMALL /* in the 68020 image fl_mul(a, a): the same bits (q >= 0: |q| = q) */
#define fl_sq_p(r, a) fl_mul_p((r), (a), (a))
#else
FL_PTR1(fl_sq)
#endif

FL_INLINE struct lum_fl fl_recip(struct lum_fl a) /* a != 0 */
{
    uint64_t am = a.m < 0 ? (uint64_t)-a.m : (uint64_t)a.m;
    uint64_t r = fx_recip_norm(am << 1); /* 2^123 / |m| */
    return fl_make(a.m < 0 ? -(int64_t)r : (int64_t)r, -123 - a.e);
}
FL_PTR1(fl_recip)

/* fl_recip for a > 0, inline and with one Newton step: the 32-bit estimate
 * r0 = (2^63 / floor(d / 2^31)) 2^30 of 2^124 / d (d = 2 a.m in [2^62,
 * 2^63)) is low by a relative e0 < 2^-30 (d's truncation and the divide's,
 * each < 2^-31); one step r += r (1 - d r / 2^124) leaves e0^2 < 2^-60 plus
 * its rounding (2^-62 of r, and the truncated diff, 2^-62): relative
 * <= 2^-59.4, against fx_recip_norm's 2^-60 with two steps. */
FL_INLINE struct lum_fl fl_recip_pp(struct lum_fl a)
{
    uint64_t d = (uint64_t)a.m << 1;
    uint64_t r = (((uint64_t)1 << 63) / (d >> 31)) << 30;
    fx_i128 diff = fx_u128_as_i(fx_u128_sub(fx_u128_pow2(124), fx_umul128(d, r)));
    int64_t e = fx_i128_sar64(diff, 62); /* Q62 of 1 - d r / 2^124, |e| < 2^33 */
    r += (uint64_t)fx_mulq((int64_t)r, e, 62);
    return fl_make((int64_t)r, -123 - a.e); /* r <= 2^62 */
}
FL_PTR1(fl_recip_pp)

FL_INLINE struct lum_fl fl_div(struct lum_fl a, struct lum_fl b)
{
    return fl_mul(a, fl_recip(b));
}
FL_PTR2(fl_div)

FL_INLINE struct lum_fl fl_add(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return b;
    if (b.m == 0)
        return a;
    if (a.e < b.e) {
        struct lum_fl t = a;
        a = b;
        b = t;
    }
    int d = a.e - b.e;
    if (d > 62)
        return a;
    return fl_make(a.m + fx_sar64_body(b.m, d), a.e); /* |sum| < 2^63 */
}
FL_PTR2(fl_add)

static inline struct lum_fl fl_neg(struct lum_fl a)
{
    a.m = -a.m;
    return a;
}

static inline int fl_sign(struct lum_fl a)
{
    return (a.m > 0) - (a.m < 0);
}

/* 1/sqrt(1 + j/256) in Q60, j = 0..256, rounded */
static const int64_t lum_rsqrt_node[257] = {
    1152921504606846976LL, 1150676280461235097LL, 1148444122626057558LL, 1146224904856492778LL,
    1144018502608809113LL, 1141824793011007503LL, 1139643654834080986LL, 1137474968463875823LL,
    1135318615873539410LL, 1133174480596540563LL, 1131042447700248189LL, 1128922403760054721LL,
    1126814236834031104LL, 1124717836438100471LL, 1122633093521718011LL, 1120559900444044875LL,
    1118498150950604308LL, 1116447740150408508LL, 1114408564493545040LL, 1112380521749211931LL,
    1110363510984190871LL, 1108357432541748226LL, 1106362188020953859LL, 1104377680256408006LL,
    1102403813298366737LL, 1100440492393256762LL, 1098487623964570611LL, 1096545115594133437LL,
    1094612876003732931LL, 1092690815037104057LL, 1090778843642260544LL, 1088876873854165264LL,
    1086984818777731851LL, 1085102592571150095LL, 1083230110429527857LL, 1081367288568842420LL,
    1079514044210194392LL, 1077670295564357429LL, 1075835961816617250LL, 1074010963111893548LL,
    1072195220540138591LL, 1070388656122006443LL, 1068591192794786910LL, 1066802754398598435LL,
    1065023265662834340LL, 1063252652192856934LL, 1061490840456934146LL, 1059737757773413484LL,
    1057993332298128227LL, 1056257493012030914LL, 1054530169709049285LL, 1052811292984159963LL,
    1051100794221675284LL, 1049398605583738781LL, 1047704659999024946LL, 1046018891151638993LL,
    1044341233470212464LL, 1042671622117190592LL, 1041009992978307458LL, 1039356282652245064LL,
    1037710428440472531LL, 1036072368337261726LL, 1034442041019875718LL, 1032819385838926523LL,
    1031204342808898715LL, 1029596852598835519LL, 1027996856523184133LL, 1026404296532797039LL,
    1024819115206086201LL, 1023241255740327070LL, 1021670661943109415LL, 1020107278223932057LL,
    1018551049585938656LL, 1017001921617791755LL, 1015459840485682361LL, 1013924752925472400LL,
    1012396606234967438LL, 1010875348266317126LL, 1009360927418540883LL, 1007853292630176384LL,
    1006352393372048472LL, 1004858179640156175LL, 1003370601948675555LL, 1001889611323076157LL,
    1000415159293348902LL, 998947197887343276LL, 997485679624211760LL, 996030557507959447LL,
    994581785021096869LL, 993139316118394081LL, 991703105220734108LL, 990273107209063883LL,
    988849277418440852LL, 987431571632173475LL, 986019946076053870LL, 984614357412680889LL,
    983214762735871963LL, 981821119565162074LL, 980433385840388259LL, 979051519916358070LL,
    977675480557600467LL, 976305226933197634LL, 974940718611696247LL, 973581915556096763LL,
    972228778118919314LL, 970881267037344822LL, 969539343428429992LL, 968202968784394855LL,
    966872104967981564LL, 965546714207883173LL, 964226759094241161LL, 962912202574210469LL,
    961603007947590875LL, 960299138862523524LL, 959000559311251468LL, 957707233625943109LL,
    956419126474577420LL, 955136202856889892LL, 953858428100378130LL, 952585767856366081LL,
    951318188096125866LL, 950055655107056231LL, 948798135488916637LL, 947545596150116037LL,
    946298004304055405LL, 945055327465523098LL, 943817533447142148LL, 942584590355868610LL,
    941356466589540094LL, 940133130833473635LL, 938914552057112074LL, 937700699510718125LL,
    936491542722115343LL, 935287051493475193LL, 934087195898149465LL, 932891946277547267LL,
    931701273238055872LL, 930515147648004679LL, 929333540634671584LL, 928156423581331063LL,
    926983768124343276LL, 925815546150283527LL, 924651729793111415LL, 923492291431379034LL,
    922337203685477581LL, 921186439414921753LL, 920039971715671325LL, 918897773917489300LL,
    917759819581336048LL, 916626082496798858LL, 915496536679556328LL, 914371156368877049LL,
    913249916025152019LL, 912132790327460265LL, 911019754171167143LL, 909910782665554794LL,
    908805851131484250LL, 907704935099088701LL, 906608010305497415LL, 905515052692589847LL,
    904426038404779462LL, 903340943786826798LL, 902259745381681328LL, 901182419928351665LL,
    900108944359803677LL, 899039295800886069LL, 897973451566283032LL, 896911389158493510LL,
    895853086265836714LL, 894798520760483447LL, 893747670696512866LL, 892700514307994294LL,
    891657030007093690LL, 890617196382204407LL, 889580992196101882LL, 888548396384121881LL,
    887519388052361950LL, 886493946475905730LL, 885472051097069782LL, 884453681523672599LL,
    883438817527325457LL, 882427439041744796LL, 881419526161085804LL, 880415059138296887LL,
    879414018383494725LL, 878416384462359601LL, 877422138094550708LL, 876431260152141151LL,
    875443731658072330LL, 874459533784627456LL, 873478647851923885LL, 872501055326424022LL,
    871526737819464516LL, 870555677085803482LL, 869587855022185481LL, 868623253665924024LL,
    867661855193501323LL, 866703641919185054LL, 865748596293661890LL, 864796700902687560LL,
    863847938465753195LL, 862902291834767738LL, 861959743992756184LL, 861020278052573427LL,
    860083877255633490LL, 859150524970653932LL, 858220204692415201LL, 857292900040534739LL,
    856368594758255627LL, 855447272711249559LL, 854528917886433960LL, 853613514390803032LL,
    852701046450272558LL, 851791498408538251LL, 850884854725947470LL, 849981099978384125LL,
    849080218856166574LL, 848182196162958352LL, 847287016814691534LL, 846394665838502582LL,
    845505128371680486LL, 844618389660627046LL, 843734435059829120LL, 842853250030842678LL,
    841974820141288508LL, 841099131063859405LL, 840226168575338704LL, 839355918555629980LL,
    838488366986797801LL, 837623499952119341LL, 836761303635146750LL, 835901764318780112LL,
    835044868384350851LL, 834190602310715462LL, 833338952673359412LL, 832489906143511088LL,
    831643449487265653LL, 830799569564718680LL, 829958253329109440LL, 829119487825973716LL,
    828283260192306005LL, 827449557655731010LL, 826618367533684276LL, 825789677232601871LL,
    824963474247118972LL, 824139746159277268LL, 823318480637741043LL, 822499665437021834LL,
    821683288396711558LL, 820869337440723994LL, 820057800576544514LL, 819248665894487954LL,
    818441921566964531LL, 817637555847753689LL, 816835557071285782LL, 816035913651931492LL,
    815238614083298888LL,
};
#define LUM_RSQRT1_2_Q62 ((uint64_t)3260954456333195553ULL) /* 1/sqrt 2 in Q62 */

/* 1/sqrt(a) for a > 0.  Seed: linear interpolation between the nodes
 * 1/sqrt(1 + j/256) at the top 10 bits of the position within the interval:
 * the chord's error <= h^2/8 max|f''| = 2^-16/8 * 3/4 = 2^-19.4, the
 * position's truncation <= 2^-10 h max|f'| = 2^-19, plus the nodes' 0.5 unit:
 * relative e0 <= 2^-17.7 (f >= 0.707).  Two Newton steps y (1 + e/2), e = 1 -
 * M y^2, the first in 64-bit products on 31-bit operands, the second with one
 * 128-bit product (M y1^2, where y1^2 is exact in 64 bits):
 *   step 1: a = y0 in Q31; M and a^2 rounded to Q31 (relative 2^-32, 2^-31),
 *     so e within 1.5 2^-31 (moves y by 2^-31.4); e rounded to Q31 (2^-33 in
 *     y); b = y1 rounded to Q31 (2^-31.5 relative); Newton itself 1.5 e0^2 =
 *     2^-34.8: b within d1 <= 1.78 2^-31 = 2^-30.2 relative;
 *   step 2: exact Newton 1.5 d1^2 = 2^-59.8; M b^2 truncated (2^-63 in y),
 *     e1 to Q60 (2^-61), y2 to Q61 (2^-60.5): <= 2^-58.8;
 *   odd exponents: times 1/sqrt 2 in Q62 (0.5 unit each of the constant and
 *     the product, 2^-62.5), and the input's dropped last bit (M = m / 2,
 *     2^-62 of y): relative error < 2^-58.  Measured against __float128 on
 *     44 M random and edge mantissas (node points, interval ends, both
 *     exponent parities): 2^-59.2 even, 2^-58.6 odd, as the Q60 steps before
 *     (2^-59.2, 2^-58.6).  (One step fewer than needed would leave 2^-30,
 *     which D - sin D below amplifies 1500-fold.) */
FL_INLINE struct lum_fl fl_rsqrt(struct lum_fl a)
{
    uint64_t M = (uint64_t)a.m >> 1; /* Q60 value in [1, 2) */
    int32_t E = a.e + 61;
    int odd = E & 1;
    uint64_t f = M - (uint64_t)FX_Q60_ONE; /* [0, 2^60) */
    int j = (int)(f >> 52);
    int64_t fr = (int64_t)((f >> 42) & 1023); /* the position in the interval, 10 bits */
    int64_t y = lum_rsqrt_node[j];
    int64_t dy = y - lum_rsqrt_node[j + 1]; /* in (0, 2^51) */
    y -= (dy * fr) >> 10; /* dy fr < 2^61; y in (0.707, 1] in Q60 */
    /* step 1, Q31 operands: ya <= 2^31, mq < 2^32, s <= 2^62, s31 <= 2^31 */
    uint64_t ya = ((uint64_t)y + ((uint64_t)1 << 28)) >> 29;
    uint64_t mq = (M + ((uint64_t)1 << 28)) >> 29;
    uint64_t s = ya * ya;
    uint64_t s31 = (s + ((uint64_t)1 << 30)) >> 31;
    int64_t e = (int64_t)(((uint64_t)1 << 62) - mq * s31); /* Q62, |e| < 2^46 */
    int64_t e31 = (e + ((int64_t)1 << 30)) >> 31;           /* Q31, |e31| < 2^15 */
    int64_t y1 = (int64_t)(ya << 31) + (((int64_t)ya * e31) >> 1); /* Q62 */
    uint64_t b = (uint64_t)((y1 + ((int64_t)1 << 30)) >> 31); /* Q31, ~<= 2^31 */
    /* step 2: b^2 exact in Q62 (< 2^62.1), M b^2 in Q62 from one 128-bit product */
    uint64_t s2 = b * b;
    uint64_t p62 = fx_umul_shr(M, s2, 60);
    int64_t e1 = (int64_t)(((uint64_t)1 << 62) - p62) >> 2; /* Q60, |e1| < 2^31 */
    uint64_t y2 = (b << 30) + (uint64_t)(((int64_t)b * e1) >> 31); /* Q61, (0.707, 1] */
    int32_t ey = -61 - (E >> 1);
    if (odd) { /* times 1/sqrt 2 (Q62): (0.5, 0.708] in Q61 */
        y2 = fx_umul_shr(y2, LUM_RSQRT1_2_Q62, 62);
    }
    int k = __builtin_clzll(y2) - 2; /* y2 in (2^59, 2^61 + 2^32): k in [0, 3] */
    struct lum_fl r;
    r.m = (int64_t)fx_shl64_body(y2, k);
    r.e = ey - k;
    return r;
}

/* fl_rsqrt out of line, for lum_point_init (once per point) */
#ifdef FW_SMALL
FL_INLINE_S struct lum_fl fl_rsqrt_call(struct lum_fl a)
{
    return fl_rsqrt(a);
}
FL_PTR1(fl_rsqrt_call)
#define fl_rsqrt_p fl_rsqrt_call_p /* one routine for both */
#else
static __attribute__((noinline)) struct lum_fl fl_rsqrt_call(struct lum_fl a)
{
    return fl_rsqrt(a);
}
#endif

/* value * 2^frac as int64, saturating at +-lim (lim > 0), rounded */
FL_INLINE int64_t fl_to_fixed(struct lum_fl a, int frac, int64_t lim)
{
    if (a.m == 0)
        return 0;
    int s = a.e + frac;
    int64_t v;
    if (s >= 1) {
        return a.m < 0 ? -lim : lim; /* |value| >= 2^62 */
    } else if (s == 0) {
        v = a.m;
    } else if (s < -63) {
        v = 0;
    } else {
        v = fx_shr_round(a.m, -s);
    }
    return v > lim ? lim : v < -lim ? -lim : v;
}
#ifdef FW_SMALL
static __attribute__((noinline)) int64_t fl_to_fixed_p(const struct lum_fl *a, int frac, int64_t lim)
{
    return fl_to_fixed(*a, frac, lim);
}
#define FL_TO_FIXED(a, frac, lim) fl_to_fixed_p(&(a), frac, lim)
#else
#define FL_TO_FIXED(a, frac, lim) fl_to_fixed(a, frac, lim)
#endif

#ifndef FW_SMALL
/* fl_to_fixed for a > 0 (normalised): fx_shr_round of a positive value is
 * (v + half) >> s, and only the upper limit can apply */
FL_INLINE int64_t fl_to_fixed_pos(struct lum_fl a, int frac, int64_t lim)
{
    int s = a.e + frac;
    int64_t v;
    if (s >= 1)
        return lim;
    if (s == 0)
        v = a.m;
    else if (s < -63)
        v = 0;
    else
        v = (int64_t)fx_shr64((uint64_t)a.m + ((uint64_t)1 << (-s - 1)), -s);
    return v > lim ? lim : v;
}
#endif
#ifdef FW_SMALL /* in the 68020 image fl_to_fixed: for a > 0 its every branch is this one's */
#define FL_TO_FIXED_POS(a, frac, lim) FL_TO_FIXED(a, frac, lim)
#else
#define FL_TO_FIXED_POS(a, frac, lim) fl_to_fixed_pos(a, frac, lim)
#endif

/* a <= b for a, b >= 0 */
FL_INLINE_S int fl_le_pos(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return 1;
    if (b.m == 0)
        return 0;
    return a.e != b.e ? a.e < b.e : a.m <= b.m;
}
#ifdef FW_SMALL
static __attribute__((noinline)) int fl_le_pos_p(const struct lum_fl *a, const struct lum_fl *b)
{
    return fl_le_pos(*a, *b);
}
#define FL_LE_POS(a, b) fl_le_pos_p(&(a), &(b))
#else
#define FL_LE_POS(a, b) fl_le_pos(a, b)
#endif

static inline struct lum_fl fl_q60(int64_t v) { return fl_make(v, -60); }

/* --- set-up --------------------------------------------------------------------- */

/* An exact non-negative 128-bit value v * 2^e as a lum_fl, rounded to
 * nearest (ties up) on its 62-bit mantissa: relative error <= 2^-62. */
FL_INLINE struct lum_fl fl_make_u128(fx_u128 v, int32_t e)
{
    uint64_t hi = fx_u128_hi(v), lo = fx_u128_lo(v);
    int bits = hi ? 128 - __builtin_clzll(hi) : 64 - __builtin_clzll(lo); /* v != 0 */
    if (bits <= 62)
        return fl_make((int64_t)lo, e); /* an exact left shift */
    int s = bits - 62;
    uint64_t m = fx_u128_shr64(fx_u128_add(v, fx_u128_pow2(s - 1)), s);
    uint64_t c = m >> 62; /* rounded up to 2^62 */
    struct lum_fl r;
    r.m = (int64_t)(m >> c);
    r.e = e + s + (int32_t)c;
    return r;
}

/* 10^-3 and 10^-6 as lum_fl (rounded: relative 2^-62): the fine unit
 * (2^-16 mm) to metres */
static const struct lum_fl lum_k3 = {2361183241434822607LL, -71 - 16};
static const struct lum_fl lum_k6 = {2417851639229258349LL, -81 - 32};

static void lum_put64(int32_t *w, int64_t v)
{
    w[0] = (int32_t)(uint32_t)((uint64_t)v >> 32);
    w[1] = (int32_t)(uint32_t)(uint64_t)v;
}

static int64_t lum_get64(const int32_t *w)
{
    return (int64_t)((uint64_t)(uint32_t)w[0] << 32 | (uint32_t)w[1]);
}

static void lum_put_fl(int32_t *w, struct lum_fl a)
{
    lum_put64(w, a.m);
    w[2] = a.e;
}

static struct lum_fl lum_get_fl(const int32_t *w)
{
    struct lum_fl a;
    a.m = lum_get64(w);
    a.e = w[2];
    return a;
}

/* The direction and the per-lamp factors of lum_point_init. */
static void lum_lamp_set(struct lum_lamp *l, int64_t dx, int64_t dy, int64_t dz)
{
    for (int i = 0; i < 3; i++)
        l->k6[i] = l->k3[i] = 0;
    l->iq[0] = l->iq[1] = l->iqk[0] = l->iqk[1] = 0;
    if (fx_normalize64(dx, dy, dz, &l->dir) != 0) {
        l->dir.x = l->dir.y = l->dir.z = 0;
        l->len = 0;
        l->lenr = 0;
        return;
    }
    const struct fx_vec *L = &l->dir;
    /* L is unit to 4e-9; its exact length is divided out (lum_point_init)
     * so that the geometry is the stored direction's, whatever its
     * rounding.  1/|L| in Q60 (iq): L2 = 2^60 (1 + eps) with |eps| < 2^-27
     * for a Q2.30 unit vector, so 1 - eps/2 + 3 eps^2/8 is exact to
     * |eps|^3 < 2^-81, i.e. within 1.5 units of Q60 (fl_rsqrt otherwise:
     * relative 2^-58) */
    int64_t L2 = (int64_t)L->x * L->x + (int64_t)L->y * L->y + (int64_t)L->z * L->z;
    int64_t iq;
    int64_t eps = L2 - FX_Q60_ONE; /* Q60 */
    if (eps > -((int64_t)1 << 34) && eps < ((int64_t)1 << 34)) {
        int64_t e2 = fx_mul60(eps, eps);
        iq = FX_Q60_ONE - eps / 2 + (3 * e2) / 8;
    } else {
        struct lum_fl a = fl_make(L2, -60);
        FL1(a, fl_rsqrt_call, a);
        iq = FL_TO_FIXED(a, 60, INT64_MAX);
    }
    struct lum_fl iL = fl_make(iq, -60), iL2, k;
    FL2(iL2, fl_mul_pp, iL, iL);
    lum_put64(l->iq, iq);
    /* t0 2^-30 u = t0 2^-46 / 1000 m: Q50 is t0 0.016 / |L| (0.016 in Q62
     * rounded: 2^-60 relative; the product 2^-62) */
    lum_put64(l->iqk, fx_mulq(iq, 73786976294838206LL, 62));
    FL2(k, fl_mul_pp, iL2, lum_k6);
    lum_put_fl(l->k6, k);
    FL2(k, fl_mul_pp, iL2, lum_k3);
    lum_put_fl(l->k3, k);
}

void lum_lamp_init(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                   int32_t intensity)
{
    int64_t dx = (int64_t)q2->x - q1->x, dy = (int64_t)q2->y - q1->y,
            dz = (int64_t)q2->z - q1->z;
    l->q1.x = q1->x * 1000; /* Q16.16 m -> Q16.16 mm, exact */
    l->q1.y = q1->y * 1000;
    l->q1.z = q1->z * 1000;
    l->intensity = intensity;
    /* |q2 - q1| < 2^23 in Q16.16 (128 m), so the square fits in 2^47; its
     * root in Q8.24 (fx_sqrt_q's Q16 of the Q32 square): < 2^31, rounded */
    l->len = (int32_t)fx_sqrt_q((uint64_t)(dx * dx + dy * dy + dz * dz), 16);
    l->lenr = 0;
    lum_lamp_set(l, dx, dy, dz);
}

void lum_lamp_init_fine(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                        int32_t len, int32_t lenr, int32_t intensity)
{
    l->q1 = *q1;
    l->intensity = intensity;
    l->len = len;
    l->lenr = lenr;
    lum_lamp_set(l, (int64_t)q2->x - q1->x, (int64_t)q2->y - q1->y, (int64_t)q2->z - q1->z);
}

/* t0 and g as given, every other field 0 (rho_m = 0: lum_part's "on the
 * lamp's line") */
static void lum_point_clear(struct lum_point *pt, int64_t t0, int64_t g)
{
    pt->t0 = t0;
    pt->g = g;
    pt->rho_m = pt->rho2_m = pt->ei_m = pt->eta = pt->ea_m = pt->gi_m = 0;
    pt->rho_e = pt->rho2_e = pt->ei_e = pt->ea_e = pt->gi_e = 0;
    pt->pad[0] = pt->pad[1] = pt->pad[2] = 0;
}

/* d (the fine unit) scaled down by 2^ks to below 2^32 in every component,
 * rounding; returns ks (0 within the scene's limits). */
static int lum_point_scale(int64_t *d)
{
    uint64_t big = 0;
    int ks = 0;
    for (int i = 0; i < 3; i++)
        big |= d[i] < 0 ? (uint64_t)0 - (uint64_t)d[i] : (uint64_t)d[i];
    while ((big >> ks) >= ((uint64_t)1 << 32))
        ks++;
    if (ks)
        for (int i = 0; i < 3; i++)
            d[i] = fx_shr_round(d[i], ks);
    return ks;
}

/* P onto the receiving plane through v0: e = n . (P - V0) (u 2^-30,
 * exact) is P's distance off it; P - e n moves d by -e n, so t0 by -e g
 * and c = d x L by -e m (g = N . L, m = N x L in Q60; each product rounded
 * to the unit, 2^-30 u).  Then lum_point_core's h is the lamp's height
 * over that plane whatever P's rounding, which near the plane is what E
 * scales with.  Only within 64 mm of the plane. */
static void lum_point_onto(const int64_t *P, const struct fx_vec *n, const struct fx_vec *v0,
                           int64_t g, const int64_t *m, int64_t *t0, int64_t *c)
{
    int64_t ev[3] = {P[0] - v0->x, P[1] - v0->y, P[2] - v0->z};
    int64_t e = ev[0] * n->x + ev[1] * n->y + ev[2] * n->z;
    if (e == 0 || e <= -((int64_t)1 << 52) || e >= ((int64_t)1 << 52))
        return;
    /* in native products: e (u 2^-30) brought below 2^31 by a shift sh (0
     * for a point within 2 u of the plane, as pass 2's are; at most 21,
     * 2^-9 u), g and m in Q30 (<= 2^31): each product <= 2^62, then to u
     * 2^-30 */
    uint64_t ae = e < 0 ? (uint64_t)0 - (uint64_t)e : (uint64_t)e;
    int sh = 0;
    while ((ae >> sh) >= ((uint64_t)1 << 31))
        sh++;
    int64_t es = fx_shr_round(e, sh);
    *t0 -= fx_shr_round(es * fx_shr_round(g, 30), 30 - sh);
    for (int i = 0; i < 3; i++)
        c[i] -= fx_shr_round(es * fx_shr_round(m[i], 30), 30 - sh);
}

/* lum_point_init at P in the fine unit (Q16.16 mm, any int64 value) */
static void lum_point_core(struct lum_point *pt, const struct lum_lamp *l, const int64_t *P,
                           const struct fx_vec *n, const struct fx_vec *v0)
{
    /* d = P - Q1 in the fine unit u = 2^-16 mm: exact, |d_i| < 2^32 for
     * points and lamps within the scene's limits; beyond them (tests of
     * the kernel alone) d is scaled down by 2^ks to that size */
    int64_t d[3] = {P[0] - l->q1.x, P[1] - l->q1.y, P[2] - l->q1.z};
    int ks = lum_point_scale(d);
    const struct fx_vec *L = &l->dir;
    if (l->iq[0] == 0 && l->iq[1] == 0) { /* no lamp: lum_part returns 0 (rho_m = 0) */
        lum_point_clear(pt, 0, 0);
        return;
    }
    int64_t iq = lum_get64(l->iq); /* 1/|L|, Q60 (lum_lamp_set) */
    /* |d| < 2^32.8, |L| <= 2^30 + 2: every dot and cross product below is
     * exact in int64 (each partial sum is bounded by |d| |L| < 2^62.8) */
    int64_t t0 = d[0] * L->x + d[1] * L->y + d[2] * L->z; /* u 2^-30 */
    int64_t c[3] = {d[1] * L->z - d[2] * L->y, d[2] * L->x - d[0] * L->z,
                    d[0] * L->y - d[1] * L->x}; /* u 2^-30 */
    /* m = N x L in Q60, exact */
    int64_t m[3] = {(int64_t)n->y * L->z - (int64_t)n->z * L->y,
                    (int64_t)n->z * L->x - (int64_t)n->x * L->z,
                    (int64_t)n->x * L->y - (int64_t)n->y * L->x};
    int64_t g = (int64_t)n->x * L->x + (int64_t)n->y * L->y + (int64_t)n->z * L->z;
    /* g / |L| in Q60 (0.5 unit + 2^-59.4 relative); |g| <= |N| <= 1 + 4e-9,
     * so the clamp at 2 never acts (a clamp at 1 would cut up to 4e-9 off a
     * normal parallel to the lamp) */
    int64_t gq = fx_mulq(g, iq, 60);
    gq = gq > 2 * FX_Q60_ONE ? 2 * FX_Q60_ONE : gq < -2 * FX_Q60_ONE ? -2 * FX_Q60_ONE : gq;
    if (v0 && !ks)
        lum_point_onto(P, n, v0, g, m, &t0, c);
    /* t0 / |L| in Q50 metres: t0 2^-30 u = t0 2^-46 / 1000 m, so Q50 is
     * t0 2^4 / 1000 = t0 0.016 / |L|: one product with iq 0.016 (Q60, to
     * 2^-54 relative); |t0| < 2^57 in Q50 (113 m) */
    t0 = fx_mulq(t0, lum_get64(l->iqk), 60 - ks);
    if (c[0] == 0 && c[1] == 0 && c[2] == 0) { /* on the lamp's line: rho_m = 0 */
        lum_point_clear(pt, t0, gq);
        return;
    }
    pt->t0 = t0;
    pt->g = gq;
    pt->pad[0] = pt->pad[1] = pt->pad[2] = 0;
    /* rho^2 = |c|^2 / |L|^2: |c|^2 exact in 128 bits (u^2 2^-60, < 2^126),
     * one rounding (2^-62), times the lamp's k6 = |L|^-2 10^-6 2^-32 (u^2
     * to m^2; 2^-58.4 from iq, 2^-61 each product) */
    fx_u128 cc = fx_u128_add(fx_u128_add(fx_i128_as_u(fx_smul128(c[0], c[0])),
                                         fx_i128_as_u(fx_smul128(c[1], c[1]))),
                             fx_i128_as_u(fx_smul128(c[2], c[2])));
    struct lum_fl rho2 = fl_make_u128(cc, 2 * ks - 60), k = lum_get_fl(l->k6), irho, rho;
    FL2(rho2, fl_mul_pp, rho2, k); /* > 0 */
    FL1(irho, fl_rsqrt_call, rho2);
    FL2(rho, fl_mul_pp, rho2, irho);
    /* h = -c.m / |L|^2: 128-bit sum of exact products (u 2^-90, < 2^123) */
    fx_i128 hm = fx_i128_add(fx_i128_add(fx_smul128(c[0], m[0]), fx_smul128(c[1], m[1])),
                             fx_smul128(c[2], m[2]));
    fx_u128 ah = fx_i128_as_u(fx_i128_neg_p(hm) ? fx_i128_neg(hm) : hm);
    uint64_t hi = fx_u128_hi(ah), lo = fx_u128_lo(ah);
    int bits = hi ? 128 - __builtin_clzll(hi) : lo ? 64 - __builtin_clzll(lo) : 0;
    int sh = bits > 62 ? bits - 62 : 0;
    struct lum_fl h = fl_make(-fx_i128_sar64(hm, sh), sh + ks - 90), etaf;
    k = lum_get_fl(l->k3);
    FL2(h, fl_mul, h, k);
    /* |eta| <= |N| <= 1 + 4e-9: the clamp at 2 never acts */
    FL2(etaf, fl_mul, h, irho); /* h = 0 gives m = 0, e = 0 */
    int64_t eta = FL_TO_FIXED(etaf, 60, 2 * FX_Q60_ONE);
    pt->rho_m = rho.m;
    pt->rho_e = (int16_t)rho.e;
    pt->rho2_m = rho2.m;
    pt->rho2_e = (int16_t)rho2.e;
    pt->eta = eta;
    /* lum_exact's three per-point factors, each with the intensity folded
     * in (I2 = I / 2 exact; I <= 0 never reaches lum_exact): fl_mul's 2^-61
     * per product; a zero (eta = 0 or g = 0) has m = 0 and some e in
     * [-300, 300] (fl_mul_z; lum_exact's consumers look at m first) */
    struct lum_fl I2 = fl_make(l->intensity, -17), eA, ei, gI = fl_make(gq, -60);
    FL2(eA, fl_mul_z, I2, etaf); /* I2 eta */
    FL2(ei, fl_mul_z, eA, irho); /* I2 eta / rho */
    FL2(gI, fl_mul_z, gI, rho);
    FL2(gI, fl_mul_z, gI, I2); /* I2 g rho */
    pt->ei_m = ei.m;
    pt->ei_e = (int16_t)ei.e;
    pt->ea_m = eA.m;
    pt->ea_e = (int16_t)eA.e;
    pt->gi_m = gI.m;
    pt->gi_e = (int16_t)gI.e;
}

void lum_point_init(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *p,
                    const struct fx_vec *n, const struct fx_vec *v0)
{
    int64_t P[3] = {(int64_t)p->x * 1000, (int64_t)p->y * 1000, (int64_t)p->z * 1000};
    lum_point_core(pt, l, P, n, v0);
}

void lum_point_init_fine(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *pf,
                         const struct fx_vec *n, const struct fx_vec *v0)
{
    int64_t P[3] = {pf->x, pf->y, pf->z};
    lum_point_core(pt, l, P, n, v0);
}

/* --- the closed form -------------------------------------------------------- */

/* Series coefficients of (atan z - z/sqrt(1+z^2)) / z^3 in z^2, Q60 */
static const int64_t lum_dms_c[6] = {
    (int64_t)(1152921504606846976LL / 6), -(int64_t)(1152921504606846976LL / 40 * 7),
    (int64_t)(1152921504606846976LL / 112 * 19), -(int64_t)(1152921504606846976LL / 1152 * 187),
    (int64_t)(1152921504606846976LL / 2816 * 437), -(int64_t)(1152921504606846976LL / 13312 * 1979)};

/* --- D from its sine and cosine, without a divide ------------------------------ */

/* asin(j/256) in Q60, j = 0..181, rounded */
static const int64_t lum_asin_tab[182] = {
    0LL, 4503611080695263LL, 9007290883226647LL, 13511108138868660LL,
    18015131597776176LL, 22519430038433631LL, 27024072277115024LL, 31529127177358354LL,
    36034663659458113LL, 40540750709979488LL, 45047457391297910LL, 49554852851167650LL,
    54063006332323146LL, 58571987182116782LL, 63081864862196889LL, 67592708958229726LL,
    72104589189669268LL, 76617575419578656LL, 81131737664507181LL, 85647146104426761LL,
    90163871092731860LL, 94681983166306902LL, 99201553055665234LL, 103722651695163788LL,
    108245350233297634LL, 112769720043078661LL, 117295832732502726LL, 121823760155109640LL,
    126353574420640471LL, 130885347905796685LL, 135419153265105747LL, 139955063441897893LL,
    144493151679398849LL, 149033491531943398LL, 153576156876314751LL, 158121221923214831LL,
    162668761228870641LL, 167218849706782014LL, 171771562639616178LL, 176326975691254644LL,
    180885164918998108LL, 185446206785935135LL, 190010178173480579LL, 194577156394089793LL,
    199147219204154867LL, 203720444817089260LL, 208296911916607376LL, 212876699670205786LL,
    217459887742852982LL, 222046556310894730LL, 226636786076182270LL, 231230658280430834LL,
    235828254719816117LL, 240429657759816599LL, 245034950350309796LL, 249644216040930779LL,
    254257538996701524LL, 258875004013939916LL, 263496696536457487LL, 268122702672055248LL,
    272753109209327232LL, 277388003634781709LL, 282027474150290276LL, 286671609690875402LL,
    291320499942847304LL, 295974235362301391LL, 300632907193987864LL, 305296607490565439LL,
    309965429132251556LL, 314639465846881830LL, 319318812230391924LL, 324003563767735488LL,
    328693816854252227LL, 333389668817500674LL, 338091217939570730LL, 342798563479891537LL,
    347511805698550825LL, 352231045880142407LL, 356956386358159098LL, 361687930539948951LL,
    366425782932253339LL, 371170049167346076LL, 375920836029793479LL, 380678251483855989LL,
    385442404701552740LL, 390213406091411245LL, 394991367327925216LL, 399776401381744382LL,
    404568622550621085LL, 409368146491139378LL, 414175090251253341LL, 418989572303662348LL,
    423811712580052137LL, 428641632506231612LL, 433479455038196548LL, 438325304699152569LL,
    443179307617531073LL, 448041591566033160LL, 452912286001738015LL, 457791522107313701LL,
    462679432833369883LL, 467576152941993641LL, 472481819051511245LL, 477396569682520571LL,
    482320545305240733LL, 487253888388227484LL, 492196743448505036LL, 497149257103167119LL,
    502111578122502430LL, 507083857484702007LL, 512066248432208633LL, 517058906529771038LL,
    522061989724268468LL, 527075658406374180LL, 532100075474129497LL, 537135406398503375LL,
    542181819291015867LL, 547239484973507521LL, 552308577050140585LL, 557389271981721944LL,
    562481749162441976LL, 567586190999128047LL, 572702782993116087LL, 577831713824848749LL,
    582973175441313949LL, 588127363146443207LL, 593294475694595131LL, 598474715387255694LL,
    603668288173093570LL, 608875403751515866LL, 614096275679877010LL, 619331121484501490LL,
    624580162775689486LL, 629843625366883343LL, 635121739398182253LL, 640414739464402532LL,
    645722864747891496LL, 651046359156314276LL, 656385471465644874LL, 661740455468605606LL,
    667111570128812624LL, 672499079740899750LL, 677903254096908243LL, 683324368659246605LL,
    688762704740542081LL, 694218549690724216LL, 699692197091700856LL, 705183946960008344LL,
    710694105957840489LL, 716222987612885341LL, 721770912547424967LL, 727338208717181395LL,
    732925211660421972LL, 738532264757869516LL, 744159719503997244LL, 749807935790325501LL,
    755477282201377221LL, 761168136323991869LL, 766880885070743775LL, 772615925018260400LL,
    778373662761289593LL, 784154515283422646LL, 789958910345442179LL, 795787286892331221LL,
    801640095480052535LL, 807517798723285919LL, 813420871765396394LL, 819349802771998491LL,
    825305093449581970LL, 831287259590772975LL, 837296831647922719LL, 843334355336844213LL,
    849400392272657355LL, 855495520639855038LL, 861620335898869053LL, 867775451531596036LL,
    873961499828541911LL, 880179132720460295LL, 886429022657597904LL, 892711863539920589LL,
    899028371701979694LL, 905379286956392825LL,
};
#ifndef FW_SMALL
/* sqrt(1 - (j/256)^2) = cos asin(j/256) in Q62, j = 0..181, rounded */
static const int64_t lum_cosa_tab[182] = {
    4611686018427387904LL, 4611650833921080320LL, 4611545278791483389LL, 4611369348206205888LL,
    4611123034110033280LL, 4610806325223083288LL, 4610419207038222311LL, 4609961661817741306LL,
    4609433668589289360LL, 4608835203141062778LL, 4608166238016247097LL, 4607426742506709062LL,
    4606616682645935163LL, 4605736021201212944LL, 4604784717665050878LL, 4603762728245832171LL,
    4602670005857697455LL, 4601506500109650898LL, 4600272157293883814LL, 4598966920373309439LL,
    4597590728968302076LL, 4596143519342633384LL, 4594625224388598099LL, 4593035773611321028LL,
    4591375093112236694LL, 4589643105571732498LL, 4587839730230945796LL, 4585964882872704781LL,
    4584018475801602549LL, 4582000417823193203LL, 4579910614222298325LL, 4577748966740411584LL,
    4575515373552188711LL, 4573209729241009482LL, 4570831924773597784LL, 4568381847473685209LL,
    4565859380994703053LL, 4563264405291486918LL, 4560596796590977497LL, 4557856427361900450LL,
    4555043166283407594LL, 4552156878212660922LL, 4549197424151340260LL, 4546164661211054611LL,
    4543058442577636467LL, 4539878617474297610LL, 4536625031123624065LL, 4533297524708387075LL,
    4529895935331146080LL, 4526420095972618779LL, 4522869835448792478LL, 4519244978366749931LL,
    4515545345079181917LL, 4511770751637557802LL, 4507921009743924254LL, 4503995926701301216LL,
    4499995305362643126LL, 4495918944078332195LL, 4491766636642169377LL, 4487538172235827403LL,
    4483233335371728982LL, 4478851905834311923LL, 4474393658619641575LL, 4469858363873329520LL,
    4465245786826716003LL, 4460555687731272013LL, 4455787821791175364LL, 4450941939094013434LL,
    4446017784539563533LL, 4441015097766600063LL, 4435933613077675783LL, 4430773059361822566LL,
    4425533160015115039LL, 4420213632859038403LL, 4414814190056599563LL, 4409334538026118475LL,
    4403774377352634218LL, 4398133402696857933LL, 4392411302701602165LL, 4386607759895613549LL,
    4380722450594733001LL, 4374755044800304726LL, 4368705206094752356LL, 4362572591534237410LL,
    4356356851538312051LL, 4350057629776474681LL, 4343674563051533433LL, 4337207281179678882LL,
    4330655406867163495LL, 4324018555583481289LL, 4317296335430936976LL, 4310488347010489511LL,
    4303594183283750344LL, 4296613429431011915LL, 4289545662705176916LL, 4282390452281453604LL,
    4275147359102676972LL, 4267815935720109860LL, 4260395726129572072LL, 4252886265602739301LL,
    4245287080513447055LL, 4237597688158827912LL, 4229817596575103178LL, 4221946304347842463LL,
    4213983300416496725LL, 4205928063873002013LL, 4197780063754242385LL, 4189538758828151284LL,
    4181203597373221029LL, 4172774016951179927LL, 4164249444172585895LL, 4155629294455074257LL,
    4146912971773985650LL, 4138099868405087573LL, 4129189364659090108LL, 4120180828607642617LL,
    4111073615800483806LL, 4101867068973402325LL, 4092560517746649061LL, 4083153278313425388LL,
    4073644653118053828LL, 4064033930523418780LL, 4054320384467245155LL, 4044503274106761805LL,
    4034581843451274520LL, 4024555320982149993LL, 4014422919259687474LL, 4004183834516328658LL,
    3993837246235628775LL, 3983382316716382523LL, 3972818190621267567LL, 3962143994509335461LL,
    3951358836351645079LL, 3940461805029296766LL, 3929451969813086246LL, 3918328379823955856LL,
    3907090063473376503LL, 3895736027882746926LL, 3884265258280847042LL, 3872676717378329164LL,
    3860969344718174543LL, 3849142056000982696LL, 3837193742383897072LL, 3825123269751902496LL,
    3812929477960157259LL, 3800611180045945194LL, 3788167161408750433LL, 3775596178956869167LL,
    3762896960218878348LL, 3750068202418180315LL, 3737108571508734293LL, 3724016701169970071LL,
    3710791191758755222LL, 3697430609216154407LL, 3683933483926576777LL, 3670298309526754510LL,
    3656523541661831164LL, 3642607596685661882LL, 3628548850302237444LL, 3614345636144939568LL,
    3599996244290114501LL, 3585498919701214299LL, 3570851860599498875LL, 3556053216757015050LL,
    3541101087707269721LL, 3525993520868690753LL, 3510728509575618991LL, 3495303991011195436LL,
    3479717844036096273LL, 3463967886906622035LL, 3448051874875162252LL, 3431967497665529764LL,
    3415712376815085067LL, 3399284062874946093LL, 3382680032458897285LL, 3365897685130867946LL,
    3348934340120037002LL, 3331787232851732242LL, 3314453511281318538LL, 3296930232017202273LL,
    3279214356217907878LL, 3261302745246895347LL,
};
#endif

/* the sign of a b - nh 2^64 (a b as 128 bits) */
static int lum_cmp_hi(uint64_t a, uint64_t b, uint64_t nh)
{
    fx_u128 q = fx_umul128(a, b);
    uint64_t h = fx_u128_hi(q);
    if (h != nh)
        return h > nh ? 1 : -1;
    return fx_u128_lo(q) != 0;
}

/* cos asin(j/256) = sqrt(1 - j^2 / 2^16) in Q62, rounded, j = 0..181:
 * round(sqrt(N)), N = M 2^108, M = 2^16 - j^2 in [32775, 65536].  The host
 * reads lum_cosa_tab; the 68020 image computes it (the table would be 728
 * words of its core, for about 3% of fig7d's instructions): y0 =
 * floor(sqrt(M 2^46)) >= 2^30.5 and its exact remainder r = M 2^46 - y0^2
 * <= 2 y0 give y = 2^31 y0 + floor(2^30 r / y0),
 * the Newton step from 2^31 y0, within 2 units of sqrt(N) (the step's
 * error is below 2^28 r^2 / y0^3 <= 2^30 / y0 < 1 unit, its floor 1); the
 * loops make y = floor(sqrt(N)) exactly and the last step rounds as the
 * table (sqrt(N) >= y + 1/2 <=> N - y^2 > y; N is an integer: no ties).
 * tests/test_illum.c holds it to the correctly rounded root for every j
 * (and the 68020's pictures to the host's, which reads the table). */
int64_t lum_cosa_calc(int j)
{
    uint32_t M = 65536 - (uint32_t)(j * j), v14 = M << 14; /* <= 2^30 */
    uint64_t m46 = (uint64_t)M << 46, nh = (uint64_t)M << 44; /* N = nh 2^64 */
    /* y0 = floor(sqrt(m46)) from z = floor(sqrt(M 2^14)) (16 digits) and its
     * Newton step, 32-bit: z 2^16 + r1 2^15 / z (r1 = v14 - z^2 <= 2 z, so
     * r1 2^15 < 2^32) is at most 2 above y0 for every j (checked when
     * written; the loop makes it exact whatever it is) */
    uint32_t z = fx_isqrt64(v14), r1 = v14 - z * z;
    uint32_t y0 = (z << 16) + (r1 << 15) / z;
    while ((uint64_t)y0 * y0 > m46)
        y0--;
    uint64_t y = ((uint64_t)y0 << 31) + ((m46 - (uint64_t)y0 * y0) << 30) / y0;
    while (lum_cmp_hi(y, y, nh) > 0)
        y--;
    while (lum_cmp_hi(y + 1, y + 1, nh) <= 0)
        y++;
    return (int64_t)(y + (lum_cmp_hi(y, y + 1, nh) < 0)); /* y (y + 1) < N: round up */
}

#ifdef FW_SMALL
#define lum_cosa(j) lum_cosa_calc(j)
#else
#define lum_cosa(j) lum_cosa_tab[j]
#endif
#define LUM_PI_Q60 ((int64_t)3622009729038561421LL)   /* pi, rounded */
#define LUM_PI_2_Q60 ((int64_t)1811004864519280711LL) /* pi/2, rounded */

/* The angle D in [0, pi] with sin D = s > 0 and cos D = c (both Q60, s^2 +
 * c^2 = 1 to a relative 2^-55 or better, |c| <= 1).  D = base +- phi with
 * |phi| <= pi/4 given by S = sin phi, C = cos phi >= |S| (a rotation of (s, c)
 * by 0, pi/2 or pi, exact).  Nearest table angle a_j = asin(j/256), j =
 * round(256 |S|) <= 181; then r = |S| cos a_j - C j/256 = sin(|phi| - a_j)
 * times |(S, C)|, |r| <= (1/512) / cos(pi/4) = 0.002763, and |phi| = a_j +
 * asin r with asin r = r + r^3/6 + 3 r^5/40 (next terms < 0.045 r^7 <
 * 2^-64.1).
 * Error of D, beyond that of (s, c) (the exact atan2 of the rounded inputs):
 * a_j 0.5 unit, cos a_j 0.5 unit of Q62 (0.1 unit in r), r's rounding 0.5
 * unit, the series' products 1.5 units, truncation 0.1 unit, and the radius
 * |(S, C)| = 1 + d (|d| <= 2^-56) scaling r: |r d| < 0.01 unit: <= 3.3 units
 * of Q60 (2^-58.3).  The inputs' own absolute errors (each <= 2^-57.4) move
 * atan2 by at most their sum: D within 2^-55.5 of the true angle. */
static inline int64_t lum_angle(int64_t s, int64_t c)
{
    int64_t ac = c < 0 ? -c : c;
    int64_t S, C, base;
    int neg; /* D = base - phi instead of base + phi */
    if (ac >= s) { /* D <= pi/4 (c > 0) or D >= 3 pi/4 (c < 0) */
        S = s;
        C = ac;
        base = c >= 0 ? 0 : LUM_PI_Q60;
        neg = c < 0;
    } else { /* pi/4 < D < 3 pi/4: phi = D - pi/2, sin phi = -c, cos phi = s */
        S = -c;
        C = s;
        base = LUM_PI_2_Q60;
        neg = 0;
    }
    int64_t aS = S < 0 ? -S : S; /* <= C <= 2^60 */
    int j = (int)((aS + ((int64_t)1 << 51)) >> 52); /* round(256 |S|) */
    if (j > 181) /* only for inputs off the unit circle */
        j = 181;
    /* Q122 products: |S| cos a_j < 2^122, C j/256 < 2^60 181 2^54 < 2^122 */
    fx_i128 pr = fx_i128_sub(fx_smul128(aS, lum_cosa(j)), fx_smul128(C, (int64_t)j << 54));
    int64_t r = fx_i128_sar64(fx_i128_add(pr, fx_i128_pow2(61)), 62); /* Q60 */
    int64_t t = fx_mul60(r, r); /* <= 2^-16.9 */
    int64_t p = (int64_t)(FX_Q60_ONE / 6) + fx_mul60(t, (int64_t)(3 * (FX_Q60_ONE / 40)));
    int64_t phi = lum_asin_tab[j] + r + fx_mul60(fx_mul60(r, t), p);
    if (S < 0)
        phi = -phi;
    return neg ? base - phi : base + phi;
}

struct lum_geo { /* one part, as lum_fl, from lum_point and s0, s1 */
    struct lum_fl rho, irho, rho2, x1, x2, dx, I2; /* I2 = I / 2 in lux m;
                                                       irho, I2: LUM_PAPER only */
    struct lum_fl xs; /* fl_add(x1, x2), made directly from x1 + x2 */
    int64_t eta, g; /* Q60 */
    struct lum_fl ei, eA, gI; /* I2 eta / rho, I2 eta, I2 g rho (lum_exact only) */
};

static struct lum_fl lum_exact(const struct lum_geo *q)
{
    struct lum_fl x1s, x2s, r1s, r2s, RR, iR, R, x12, W, t;
    FL1(x1s, fl_sq, q->x1);
    FL1(x2s, fl_sq, q->x2);
    FL2(r1s, fl_add_0p, x1s, q->rho2);
    FL2(r2s, fl_add_0p, x2s, q->rho2);
    FL2(RR, fl_mul_pp, r1s, r2s);
    FL1(iR, fl_rsqrt, RR);
    FL2(R, fl_mul_pp, RR, iR);
    FL2(x12, fl_mul_z, q->x1, q->x2);
    /* W = T2 / R = dx / R^2 (> 0) */
    FL2(t, fl_mul_pp, iR, iR);
    FL2(W, fl_mul_pp, q->dx, t);
    struct lum_fl Anum; /* R - x1 x2 + rho^2 */
    if (fl_sign(x12) > 0) {
        /* x1, x2 != 0 here, so x1s, x2s > 0: Anum = rho^2 s / (R + x1 x2) + rho^2 */
        struct lum_fl s, ir;
        FL2(s, fl_add_pp, x1s, x2s);
        FL2(s, fl_add_pp, s, q->rho2);
        FL2(ir, fl_add_pp, R, x12);
        FL1(ir, fl_recip_pp, ir);
        FL2(t, fl_mul_pp, q->rho2, s);
        FL2(t, fl_mul_pp, t, ir);
        FL2(Anum, fl_add_pp, t, q->rho2);
    } else {
        t = fl_neg(x12);
        FL2(t, fl_add_0p, t, R);
        FL2(Anum, fl_add_pp, t, q->rho2);
    }
    /* tan D = num / den */
    struct lum_fl num, den, T1;
    FL2(num, fl_mul_pp, q->rho, q->dx);
    FL2(den, fl_add, q->rho2, x12);
    struct lum_fl den16 = den;
    den16.e -= 4;
    if (fl_sign(den) > 0 && FL_LE_POS(num, den16)) {
        /* T1 = z^3 p(z^2) I2 eta / rho, z = num / den */
        struct lum_fl z, zn;
        FL2(z, fl_div, num, den);
        FL2(zn, fl_mul_z, z, z);
        int64_t tz = FL_TO_FIXED(zn, 60, FX_Q60_ONE); /* <= 2^-8 */
        int64_t p = lum_dms_c[5];
        for (int k = 4; k >= 0; k--)
            p = lum_dms_c[k] + fx_mul60(tz, p);
        FL2(zn, fl_mul_z, z, zn);
        t = fl_q60(p);
        FL2(zn, fl_mul_z, zn, t);
        FL2(T1, fl_mul_z, zn, q->ei);
    } else {
        /* D >= atan(1/16): D - sin D >= 4.06e-5, computed in Q60 from
         * sin D = num / R and cos D = den / R (no divide: lum_angle).
         * Error of sD: num, iR and the product are relative 2^-61, 2^-58,
         * 2^-61, plus 0.5 unit of rounding: <= 2^-57.4 absolute.  cD: den =
         * rho^2 + x1 x2 is within 2^-61 (rho^2 + |x1 x2|) <= 2^-61 R (Cauchy-
         * Schwarz), so cD is within 2^-57.4 absolute too.  D then within
         * 2^-55.5 (lum_angle), so D - sD within 2^-55.2 absolute: relative
         * <= 2^-55.2 / 4.06e-5 = 2^-40.6 (the old atan2 path: 2^-41.3). */
        FL2(t, fl_mul_pp, num, iR);
        int64_t sD = FL_TO_FIXED_POS(t, 60, FX_Q60_ONE);
        FL2(t, fl_mul_z, den, iR);
        int64_t cD = FL_TO_FIXED(t, 60, FX_Q60_ONE);
        int64_t D = lum_angle(sD, cD);
        t = fl_q60(D - sD);
        FL2(T1, fl_mul_z, t, q->ei);
    }
    /* I2 [eta T1 + (eta A + g sin S) T2] = I2 eta (T1 + Anum W) + I2 g rho
     * (x1 + x2) W, T1 here already times I2 eta: the first sum adds two terms
     * of eta's sign; only the last sum may cancel (the 1e-12 Es of the
     * bound) */
    struct lum_fl u, v;
    FL2(t, fl_mul_pp, Anum, W);
    FL2(t, fl_mul_z, t, q->eA);
    FL2(u, fl_add, T1, t);
    FL2(v, fl_mul_z, q->gI, q->xs);
    FL2(v, fl_mul_z, v, W);
    /* a zero result may carry any exponent (fl_mul_z): fl_to_fixed gives 0 */
    FL2(u, fl_add, u, v);
    return u;
}

/* --- the paper's numerics (LUM_PAPER) ------------------------------------------
 *
 * Paths, by the point's geometry:
 *   |g| <= LUM_FLAT (2^-20): the normal is perpendicular to the lamp; eq. 12,
 *     E = (I/rho) eta [e(u2) - e(u1)], u = x/rho, e(u) by eq. 11:
 *       |u| <= LUM_U1 = 0.012:   e(u) = u             (rel. error <= 2/3 u^2 <= 1e-4)
 *       |u| <= LUM_U2 = 0.34:    e(u) = u (1 - 2/3 u^2 + 3/5 u^4 - 4/7 u^6)
 *                                                      (rel. error <= 5/9 u^8 <= 1e-4)
 *       beyond:                  e(u) = (atan u + u/(1+u^2)) / 2, exact.
 *     The neglected g term is below 2^-20 of the eta term's scale.
 *   |eta| <= LUM_FLAT: the normal is parallel to the lamp; eq. 13,
 *     E = (I rho |g| / 2) |1/r1^2 - 1/r2^2| = (I rho |g|/2) |dx (x1+x2)| / (r1^2 r2^2).
 *   otherwise, and also when eq. 12's difference e(u2) - e(u1) is smaller than
 *     500 times the branch errors of its two ends (a tiny part, where eq. 11's
 *     1e-4 would not survive the subtraction): eq. 14, Simpson's rule on
 *     E = I rho Int (h + g x) / (x^2 + rho^2)^2 dx with panels whose width grows
 *     with the distance: a panel starting at x is LUM_STEP * max(|x|, rho)
 *     wide (the paper's step growing with min(r1, r2)/L, applied panel by
 *     panel), at most LUM_PANELS panels.  Error <= 0.5% (tests: <= 0.1%).
 */
#define LUM_FLAT ((int64_t)1 << 40)        /* 2^-20 in Q60 */
#define LUM_U1 ((int64_t)13835058055282164LL)  /* 0.012 in Q60 */
#define LUM_U2 ((int64_t)391993311566327972LL) /* 0.34 in Q60 */
#define LUM_STEP_SH 2                      /* LUM_STEP = 1/4 */
#define LUM_PANELS 4096

/* e(u) of eq. 11 in Q60, and a bound on its branch error (Q60) */
static int64_t lum_e11(struct lum_fl u, int64_t *err)
{
    struct lum_fl au = u;
    if (au.m < 0)
        au.m = -au.m;
    int64_t uq = FL_TO_FIXED(u, 60, INT64_MAX / 2);
    int64_t a = uq < 0 ? -uq : uq;
    struct lum_fl f = fl_q60(LUM_U1);
    if (FL_LE_POS(au, f)) {
        *err = fx_mul60(2 * (FX_Q60_ONE / 3), fx_mul60(a, fx_mul60(a, a))) + 2;
        return uq;
    }
    if (a <= LUM_U2) {
        int64_t t = fx_mul60(uq, uq);
        int64_t p = -(4 * FX_Q60_ONE / 7);
        p = 3 * (FX_Q60_ONE / 5) + fx_mul60(t, p);
        p = -(2 * (FX_Q60_ONE / 3)) + fx_mul60(t, p);
        p = FX_Q60_ONE + fx_mul60(t, p);
        int64_t t4 = fx_mul60(t, t);
        *err = fx_mul60(5 * (FX_Q60_ONE / 9), fx_mul60(a, fx_mul60(t4, t4))) + 4;
        return fx_mul60(uq, p);
    }
    *err = 16;
    /* exact: for |u| <= 1 directly, else with w = 1/u:
     * atan u = sign pi/2 - atan w, u/(1+u^2) = w/(1+w^2) */
    struct lum_fl one = fl_q60(FX_Q60_ONE), w;
    int big = !FL_LE_POS(au, one);
    if (big)
        FL1(w, fl_recip, au);
    else
        w = au;
    /* q = w / (1 + w^2) */
    FL2(f, fl_mul, w, w);
    FL2(f, fl_add, one, f);
    FL2(f, fl_div, w, f);
    int64_t q = FL_TO_FIXED(f, 60, FX_Q60_ONE);
    int64_t at = big ? 1811004864519280711LL - fx_atan_q60(FL_TO_FIXED(w, 60, FX_Q60_ONE))
                     : fx_atan_q60(a);
    int64_t e = (at + q) / 2;
    return fl_sign(u) < 0 ? -e : e;
}

/* (h + g x) / (x^2 + rho^2)^2, in units of 1/m^3 */
static struct lum_fl lum_f14(const struct lum_geo *q, const struct lum_fl *h,
                             const struct lum_fl *g, const struct lum_fl *x)
{
    struct lum_fl r2, n;
    FL2(r2, fl_mul, *x, *x);
    FL2(r2, fl_add, r2, q->rho2);
    FL2(r2, fl_mul, r2, r2);
    FL2(n, fl_mul, *g, *x);
    FL2(n, fl_add, *h, n);
    FL2(n, fl_div, n, r2);
    return n;
}

static struct lum_fl lum_simpson(const struct lum_geo *q)
{
    struct lum_fl h = fl_q60(q->eta), g = fl_q60(q->g);
    FL2(h, fl_mul, h, q->rho);
    struct lum_fl x = q->x1, fa = lum_f14(q, &h, &g, &x), sum = {0, 0}, t;
    struct lum_fl arho = q->rho;
    int n = 0;
    for (;;) {
        struct lum_fl ax = x;
        if (ax.m < 0)
            ax.m = -ax.m;
        struct lum_fl H = FL_LE_POS(ax, arho) ? arho : ax;
        H.e -= LUM_STEP_SH;
        struct lum_fl rest = fl_neg(x);
        FL2(rest, fl_add, q->x2, rest);
        int last = FL_LE_POS(rest, H) || ++n >= LUM_PANELS;
        if (last)
            H = rest;
        struct lum_fl hh = H;
        hh.e -= 1;
        struct lum_fl xm, xb;
        FL2(xm, fl_add, x, hh);
        if (last)
            xb = q->x2;
        else
            FL2(xb, fl_add, x, H);
        struct lum_fl fm = lum_f14(q, &h, &g, &xm), fb = lum_f14(q, &h, &g, &xb);
        /* H/6 (fa + 4 fm + fb) */
        struct lum_fl fm4 = fm;
        fm4.e += 2;
        FL2(t, fl_add, fa, fm4);
        FL2(t, fl_add, t, fb);
        FL2(t, fl_mul, H, t);
        FL2(sum, fl_add, sum, t);
        if (last)
            break;
        x = xb;
        fa = fb;
    }
    /* E = I rho sum / 6 = I2 rho sum / 3 */
    struct lum_fl r;
    FL2(r, fl_mul, q->I2, q->rho);
    t = fl_q60(FX_Q60_ONE / 3);
    FL2(t, fl_mul, sum, t);
    FL2(r, fl_mul, r, t);
    return r;
}

static struct lum_fl lum_paper(const struct lum_geo *q)
{
    int64_t ag = q->g < 0 ? -q->g : q->g, ae = q->eta < 0 ? -q->eta : q->eta;
    if (ag <= LUM_FLAT) { /* eq. 12 */
        int64_t er1, er2;
        struct lum_fl u;
        FL2(u, fl_mul, q->x1, q->irho);
        int64_t e1 = lum_e11(u, &er1);
        FL2(u, fl_mul, q->x2, q->irho);
        int64_t e2 = lum_e11(u, &er2);
        int64_t de = e2 - e1;
        if (de > 0 && (de >> 9) >= er1 + er2) {
            struct lum_fl t = fl_q60(q->eta);
            FL2(u, fl_mul, q->I2, q->irho);
            FL2(u, fl_mul, u, t);
            t = fl_make(de, -59);
            FL2(u, fl_mul, u, t);
            return u;
        }
    } else if (ae <= LUM_FLAT) { /* eq. 13 */
        struct lum_fl r1s, r2s, v, t;
        FL2(r1s, fl_mul, q->x1, q->x1);
        FL2(r1s, fl_add, r1s, q->rho2);
        FL2(r2s, fl_mul, q->x2, q->x2);
        FL2(r2s, fl_add, r2s, q->rho2);
        FL2(r1s, fl_mul, r1s, r2s);
        FL2(v, fl_add, q->x1, q->x2);
        FL2(v, fl_mul, q->dx, v);
        FL2(v, fl_div, v, r1s);
        if (v.m < 0)
            v.m = -v.m;
        FL2(t, fl_mul, q->I2, q->rho);
        r2s = fl_q60(ag);
        FL2(t, fl_mul, t, r2s);
        FL2(t, fl_mul, t, v);
        return t;
    }
    return lum_simpson(q); /* eq. 14 */
}

/* Error bound: illum.h; the budget behind it is in docs/algorithm.md,
 * "illum.c: the closed form".  tests/test_illum.c asserts both modes'. */
fx_lux lum_part(const struct lum_point *pt, const struct lum_lamp *l, int32_t s0, int32_t s1,
                enum lum_mode mode)
{
    if (s1 <= s0 || l->intensity <= 0)
        return 0;
    /* Q8.24 to Q50, exact: s <= len < 2^31 units (a lamp under 128 m), so
     * s 2^26 < 2^57, and |t0| < 2^59: |x1|, |x2| < 2^59.1, |x1 + x2| < 2^60.1 */
    int64_t x1 = (int64_t)s0 * ((int64_t)1 << 26) - pt->t0;
    int64_t x2 = (int64_t)s1 * ((int64_t)1 << 26) - pt->t0;
    if (s1 >= l->len) /* the lamp's own end */
        x2 = (int64_t)l->len * ((int64_t)1 << 26) + (int64_t)l->lenr * 8 - pt->t0;
    if (pt->rho_m == 0) /* on the lamp's line: LUM_SAT on the segment, else 0 */
        return (x1 < 0 && x2 > 0) ? LUM_SAT : 0;
    struct lum_geo q;
    q.rho.m = pt->rho_m;
    q.rho.e = pt->rho_e;
    q.rho2.m = pt->rho2_m;
    q.rho2.e = pt->rho2_e;
    q.ei.m = pt->ei_m;
    q.ei.e = pt->ei_e;
    q.eA.m = pt->ea_m;
    q.eA.e = pt->ea_e;
    q.gI.m = pt->gi_m;
    q.gI.e = pt->gi_e;
    q.eta = pt->eta;
    q.g = pt->g;
    q.x1 = fl_make(x1, -50);
    q.x2 = fl_make(x2, -50);
    /* fl_add(q.x1, q.x2) == fl_make(x1 + x2, -50): each fl_make above is an
     * exact left shift by k1, k2 bits; fl_add shifts the one of larger k back
     * by |k1 - k2|, which loses nothing, so its sum is exactly (x1 + x2) <<
     * min(k1, k2), and fl_make of a value with zero low bits rounds as that
     * of the value. */
    q.xs = fl_make(x1 + x2, -50);
    q.dx = fl_make(x2 - x1, -50); /* the part's length, exact */
    struct lum_fl e;
    if (mode == LUM_PAPER) {
        /* the same 1/rho as lum_point_init's (the same fl_rsqrt of the same rho^2) */
        FL1(q.irho, fl_rsqrt_call, q.rho2);
        q.I2 = fl_make(l->intensity, -17);
        e = lum_paper(&q);
    } else {
        e = lum_exact(&q);
    }
    int64_t v = FL_TO_FIXED(e, FX_LUX_FRAC, LUM_SAT);
    return v < 0 ? 0 : v;
}
