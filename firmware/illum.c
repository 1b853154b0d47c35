/*
 * illum.c -- direct illuminance from a linear source (PAPER.md 3.5.1).
 *
 * Geometry (lum_point_init, once per point and lamp).  d = P - Q1, L the
 * lamp's unit direction, N the unit normal.  The foot of the perpendicular
 * is F = Q1 + t0 L with t0 = d.L; c = d x L is exact in Q46 and |c| = rho.
 * (The geometry divides by the stored direction's length |L| = 1 +- 4e-9.)
 * P - F = L x c, so h = N.(F - P) = -c.(N x L), eta = h / rho, g = N.L.
 * A lamp point s metres from Q1 is at x = s - t0 along L from F.
 *
 * The closed form (LUM_EXACT).  With alpha = atan(x / rho) the integral is
 *   E = (I / rho) Int (eta cos^2 a + g sin a cos a) da
 *     = (I / 2) [ eta T1 + (eta A + g sin S) T2 ]
 * where D = a2 - a1, S = a1 + a2, r_i^2 = x_i^2 + rho^2, R = r1 r2 and
 *   T2 = sin D / rho = (x2 - x1) / R          (no cancellation: x2 - x1 is
 *                                              the part's length, exact)
 *   sin S = rho (x1 + x2) / R
 *   A = 1 + cos S = (R - x1 x2 + rho^2) / R, and when x1 x2 > 0 (both ends on
 *       one side of F) R - x1 x2 = rho^2 (x1^2 + x2^2 + rho^2) / (R + x1 x2)
 *   T1 = (D - sin D) / rho, tan D = rho (x2 - x1) / (rho^2 + x1 x2); for
 *       tan D <= 1/16 by the series z^3 (1/6 - 7 z^2/40 + ...), else atan2.
 * Every quantity is a sum of terms of one sign, so it keeps full relative
 * precision whatever the scale: rho -> 0, u = x/rho up to any size, tiny
 * parts, far points.  (Algebraically identical to PAPER.md's
 * [(h/2rho^2)(rho x/(x^2+rho^2) + atan(x/rho)) - g rho/(2(x^2+rho^2))].)
 * The arithmetic is a small binary floating point (struct lum_fl: a 62-bit
 * integer mantissa and an exponent) built on fixed.h's 128-bit products and
 * Newton reciprocals; no divide instruction is needed per part except inside
 * fx_recip_norm.
 *
 * rho == 0 (P on the lamp's line): every element sees P along its own axis,
 * where a diffuse tube emits nothing (I sin(theta) = 0), so E = 0 outside
 * the segment; a point on the segment itself gets LUM_SAT (the integral
 * diverges).  rho > 0 but tiny gives the right limit continuously.
 *
 * LUM_PAPER: see lum_paper() below for eq. 11-14 and their thresholds.
 *
 * lum_point fields:
 *   v[0] t0, Q50 metres (int64)       v[1], w[0]  rho      (lum_fl m, e)
 *   v[2], w[1] 1/rho  (lum_fl)        v[3], w[2]  rho^2    (lum_fl)
 *   v[4] eta = h/rho, Q60             v[5] g = N.L, Q60 (both |.| <= 1 + 4e-9)
 *   v[6], w[3] g rho (lum_fl)         v[7] unused (0)
 *   v[1] == 0 when rho == 0 (P on the lamp's line).
 */
#include "illum.h"

/* --- a small floating point: value = m * 2^e, 2^61 <= |m| < 2^62 or m = 0 --- */

struct lum_fl {
    int64_t m;
    int32_t e;
};

#define FL_INLINE static inline __attribute__((always_inline))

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
        r.m = (int64_t)((uint64_t)m << k);
        r.e = e - k;
        return r;
    }
    int s = -k;
    a = (a >> s) + ((a >> (s - 1)) & 1);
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
FL_INLINE struct lum_fl fl_mul(struct lum_fl a, struct lum_fl b)
{
    __int128 p = (__int128)a.m * b.m;
    int64_t q = (int64_t)(p >> 62);
    uint64_t aq = q < 0 ? (uint64_t)0 - (uint64_t)q : (uint64_t)q;
    int sh = (int)(aq >> 61) ^ 1; /* 1 when the top bit is at 60 */
    struct lum_fl r;
    r.m = (int64_t)((uint64_t)q << sh);
    r.e = q == 0 ? 0 : a.e + b.e + 62 - sh;
    return r;
}

/* fl_mul whose zero result keeps an arbitrary exponent: for lum_exact,
 * where every consumer of a possibly zero product (fl_add, fl_add_0p,
 * fl_neg, fl_sign, fl_mul, fl_to_fixed) looks at m == 0 before e. */
FL_INLINE struct lum_fl fl_mul_z(struct lum_fl a, struct lum_fl b)
{
    __int128 p = (__int128)a.m * b.m;
    int64_t q = (int64_t)(p >> 62);
    uint64_t aq = q < 0 ? (uint64_t)0 - (uint64_t)q : (uint64_t)q;
    int sh = (int)(aq >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)((uint64_t)q << sh);
    r.e = a.e + b.e + 62 - sh;
    return r;
}

/* fl_mul for a, b > 0 (both normalised): the same floored product, which is
 * then positive, so no sign or zero handling is needed. */
FL_INLINE struct lum_fl fl_mul_pp(struct lum_fl a, struct lum_fl b)
{
    uint64_t q = (uint64_t)(((unsigned __int128)(uint64_t)a.m * (uint64_t)b.m) >> 62);
    int sh = (int)(q >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)(q << sh);
    r.e = a.e + b.e + 62 - sh;
    return r;
}

/* fl_add for a, b > 0 (both normalised): fl_make(a.m + (b.m >> d), a.e) with
 * a the operand of larger exponent.  The sum lies in [2^61, 2^63), so
 * fl_make either keeps it or shifts it right one bit with rounding (ties up),
 * where only 2^63 - 1 rounds up to 2^62 and needs the second shift. */
FL_INLINE struct lum_fl fl_add_pp(struct lum_fl a, struct lum_fl b)
{
    if (a.e < b.e) {
        struct lum_fl t = a;
        a = b;
        b = t;
    }
    int d = a.e - b.e;
    if (d > 62)
        return a;
    uint64_t sum = (uint64_t)a.m + ((uint64_t)b.m >> d);
    uint64_t hi = sum >> 62; /* 0 or 1 */
    sum = (sum >> hi) + (sum & hi);
    uint64_t c = sum >> 62; /* carry: sum was 2^63 - 1 */
    struct lum_fl r;
    r.m = (int64_t)(sum >> c);
    r.e = a.e + (int32_t)hi + (int32_t)c;
    return r;
}

/* fl_add for a >= 0 (normalised or zero) and b > 0 (normalised) */
FL_INLINE struct lum_fl fl_add_0p(struct lum_fl a, struct lum_fl b)
{
    return a.m == 0 ? b : fl_add_pp(a, b);
}

/* fl_mul(a, a): the product is >= 0, so its floor needs no sign handling */
FL_INLINE struct lum_fl fl_sq(struct lum_fl a)
{
    uint64_t q = (uint64_t)(((__int128)a.m * a.m) >> 62);
    int sh = (int)(q >> 61) ^ 1;
    struct lum_fl r;
    r.m = (int64_t)(q << sh);
    r.e = q == 0 ? 0 : a.e + a.e + 62 - sh;
    return r;
}

/* fl_add for a, b >= 0 (normalised or zero) */
FL_INLINE struct lum_fl fl_add_00(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return b;
    if (b.m == 0)
        return a;
    return fl_add_pp(a, b);
}

FL_INLINE struct lum_fl fl_recip(struct lum_fl a) /* a != 0 */
{
    uint64_t am = a.m < 0 ? (uint64_t)-a.m : (uint64_t)a.m;
    uint64_t r = fx_recip_norm(am << 1); /* 2^123 / |m| */
    return fl_make(a.m < 0 ? -(int64_t)r : (int64_t)r, -123 - a.e);
}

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
    __int128 diff = ((__int128)1 << 124) - (__int128)((unsigned __int128)d * r);
    int64_t e = (int64_t)(diff >> 62); /* Q62 of 1 - d r / 2^124, |e| < 2^33 */
    r += (uint64_t)(((__int128)(int64_t)r * e + ((__int128)1 << 61)) >> 62);
    return fl_make((int64_t)r, -123 - a.e); /* r <= 2^62 */
}

FL_INLINE struct lum_fl fl_div(struct lum_fl a, struct lum_fl b)
{
    return fl_mul(a, fl_recip(b));
}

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
    return fl_make(a.m + (b.m >> d), a.e); /* |sum| < 2^63 */
}

static inline struct lum_fl fl_neg(struct lum_fl a)
{
    a.m = -a.m;
    return a;
}

static inline int fl_sign(struct lum_fl a)
{
    return (a.m > 0) - (a.m < 0);
}

/* 1/sqrt(1 + (j + 1/2)/256) in Q60 */
static const int64_t lum_rsqrt_tab[256] = {
    1151797251287670926LL, 1149558576185360996LL, 1147332904056579015LL, 1145120109510757203LL,
    1142920068843660960LL, 1140732660008341883LL, 1138557762586699965LL, 1136395257761639937LL,
    1134245028289807149LL, 1132106958474888766LL, 1129980934141466500LL, 1127866842609407452LL,
    1125764572668780027LL, 1123674014555282243LL, 1121595059926170121LL, 1119527601836674154LL,
    1117471534716892228LL, 1115426754349147627LL, 1113393157845801134LL, 1111370643627506483LL,
    1109359111401898730LL, 1107358462142705408LL, 1105368598069270577LL, 1103389422626482159LL,
    1101420840465093212LL, 1099462757422428030LL, 1097515080503464214LL, 1095577717862282078LL,
    1093650578783872998LL, 1091733573666298522LL, 1089826614003192275LL, 1087929612366596898LL,
    1086042482390128478LL, 1084165138752461098LL, 1082297497161124342LL, 1080439474336606774LL,
    1078590987996758578LL, 1076751956841486736LL, 1074922300537736278LL, 1073101939704751306LL,
    1071290795899609650LL, 1069488791603025187LL, 1067695850205411962LL, 1065911895993204461LL,
    1064136854135428454LL, 1062370650670517028LL, 1060613212493366525LL, 1058864467342627241LL,
    1057124343788223887LL, 1055392771219100890LL, 1053669679831187793LL, 1051955000615580079LL,
    1050248665346930877LL, 1048550606572049130LL, 1046860757598699884LL, 1045179052484602487LL,
    1043505426026622577LL, 1041839813750153832LL, 1040182151898685565LL, 1038532377423552324LL,
    1036890427973861764LL, 1035256241886597134LL, 1033629758176890814LL, 1032010916528465412LL,
    1030399657284239039LL, 1028795921437091418LL, 1027199650620787596LL, 1025610787101056090LL,
    1024029273766818359LL, 1022455054121566597LL, 1020888072274886876LL, 1019328272934124759LL,
    1017775601396190555LL, 1016230003539501477LL, 1014691425816057983LL, 1013159815243651685LL,
    1011635119398202253LL, 1010117286406220779LL, 1008606264937397167LL, 1007102004197309127LL,
    1005604453920250426LL, 1004113564362176100LL, 1002629286293762382LL, 1001151570993579137LL,
    999680370241372670LL, 998215636311456789LL, 996757321966210082LL, 995305380449677385LL,
    993859765481273475LL, 992420431249587078LL, 990987332406283282LL, 989560424060102540LL,
    988139661770954446LL, 986725001544104515LL, 985316399824452261LL, 983913813490898861LL,
    982517199850802768LL, 981126516634521645LL, 979741721990039041LL, 978362774477674257LL,
    976989633064873890LL, 975622257121083549LL, 974260606412698322LL, 972904641098090532LL,
    971554321722713418LL, 970209609214279354LL, 968870464878011282LL, 967536850391966041LL,
    966208727802428312LL, 964886059519373923LL, 963568808312001281LL, 962256937304329723LL,
    960950409970863618LL, 959649190132321040LL, 958353241951425898LL, 957062529928762408LL,
    955777018898690804LL, 954496674025323247LL, 953221460798558861LL, 951951345030176889LL,
    950686292849986959LL, 949426270702035471LL, 948171245340867155LL, 946921183827840835LL,
    945676053527498489LL, 944435822103986690LL, 943200457517529531LL, 941969928020952173LL,
    940744202156254156LL, 939523248751231620LL, 938307036916147633LL, 937095536040449811LL,
    935888715789534427LL, 934686546101556255LL, 933488997184283359LL, 932296039511996114LL,
    931107643822429693LL, 929923781113759324LL, 928744422641627603LL, 927569539916213172LL,
    926399104699340086LL, 925233089001627195LL, 924071465079676906LL, 922914205433302662LL,
    921761282802794523LL, 920612670166222228LL, 919468340736775134LL, 918328267960138432LL,
    917192425511905069LL, 916060787295022783LL, 914933327437275713LL, 913810020288800011LL,
    912690840419632935LL, 911575762617294865LL, 910464761884403755LL, 909357813436321467LL,
    908254892698831528LL, 907155975305847777LL, 906061037097153446LL, 904970054116170177LL,
    903883002607756530LL, 902799859016035494LL, 901720599982250584LL, 900645202342650048LL,
    899573643126398773LL, 898505899553517453LL, 897441949032848598LL, 896381769160048973LL,
    895325337715608069LL, 894272632662892198LL, 893223632146213824LL, 892178314488925750LL,
    891136658191539785LL, 890098641929869508LL, 889064244553196779LL, 888033445082461637LL,
    887006222708475220LL, 885982556790155383LL, 884962426852784653LL, 883945812586290204LL,
    882932693843545515LL, 881923050638693390LL, 880916863145490022LL, 879914111695669799LL,
    878914776777330529LL, 877918839033338801LL, 876926279259755169LL, 875937078404278887LL,
    874951217564711888LL, 873968677987441745LL, 872989441065943327LL, 872013488339298880LL,
    871040801490736266LL, 870071362346185099LL, 869105152872850521LL, 868142155177804352LL,
    867182351506593388LL, 866225724241864574LL, 865272255902006831LL, 864321929139809284LL,
    863374726741135675LL, 862430631623614714LL, 861489626835346146LL, 860551695553622324LL,
    859616821083665048LL, 858684986857377474LL, 857756176432110873LL, 856830373489446024LL,
    855907561833989054LL, 854987725392181509LL, 854070848211124455LL, 853156914457416437LL,
    852245908416005065LL, 851337814489052085LL, 850432617194811701LL, 849530301166522004LL,
    848630851151309305LL, 847734252009105205LL, 846840488711576220LL, 845949546341065794LL,
    845061410089548536LL, 844176065257596503LL, 843293497253357369LL, 842413691591544328LL,
    841536633892437562LL, 840662309880897117LL, 839790705385387041LL, 838921806337010630LL,
    838055598768556626LL, 837192068813556232LL, 836331202705350787LL, 835472986776169971LL,
    834617407456220390LL, 833764451272784405LL, 832914104849329077LL, 832066354904625085LL,
    831221188251875485LL, 830378591797854193LL, 829538552542054042LL, 828701057575844314LL,
    827866094081637598LL, 827033649332065871LL, 826203710689165670LL, 825376265603572239LL,
    824551301613722542LL, 823728806345067017LL, 822908767509289959LL, 822091172903538430LL,
    821276010409659574LL, 820463267993446240LL, 819652933703890792LL, 818844995672447021LL,
    818039442112300032LL, 817236261317644028LL, 816435441662967871LL, 815636971602348331LL,
};
/* fx_mul60(y, y) of each lum_rsqrt_tab entry y: the first Newton step's
 * square, exactly as it would be computed */
static const int64_t lum_rsqrt_sq[256] = {
    1150674094266482751LL, 1146205457007195440LL, 1141771393343724665LL, 1137371503581321102LL,
    1133005394162582825LL, 1128672677550106408LL, 1124372972111820290LL, 1120105902008929130LL,
    1115871097086400098LL, 1111668192765924015LL, 1107496829941286401LL, 1103356654876085329LL,
    1099247319103734919LL, 1095168479329695086LL, 1091119797335869967LL, 1087100939887119063LL,
    1083111578639826884LL, 1079151390052478340LL, 1075220055298188800LL, 1071317260179139114LL,
    1067442695042867364LL, 1063596054700370544LL, 1059777038345970650LL, 1055985349478900988LL,
    1052220695826569790LL, 1048482789269459417LL, 1044771345767620623LL, 1041086085288722490LL,
    1037426731737619775LL, 1033793012887400440LL, 1030184660311877228LL, 1026601409319488090LL,
    1023042998888571320LL, 1019509171603982128LL, 1015999673595018333LL, 1012514254474623759LL,
    1009052667279838721LL, 1005614668413467890LL, 1002200017586936590LL, 998808477764307364LL,
    995439815107429429LL, 992093798922194373LL, 988770201605872113LL, 985468798595501922LL,
    982189368317313896LL, 978931692137156967LL, 975695554311910169LL, 972480741941854450LL,
    969287044923983008LL, 966114255906228562LL, 962962170242586707LL, 959830585949114881LL,
    956719303660787118LL, 953628126589185221LL, 950556860481007492LL, 947505313577376648LL,
    944473296573929043LL, 941460622581667705LL, 938467107088562244LL, 935492567921879005LL,
    932536825211225359LL, 929599701352292364LL, 926681020971280459LL, 923780610889993196LL,
    920898300091584481LL, 918033919686945026LL, 915187302881714188LL, 912358284943903635LL,
    909546703172119649LL, 906752396864371201LL, 903975207287451227LL, 901214977646878858LL,
    898471553057390641LL, 895744780513969122LL, 893034508863397356LL, 890340588776328283LL,
    887662872719858123LL, 885001214930593182LL, 882355471388199778LL, 879725499789427200LL,
    877111159522593836LL, 874512311642526891LL, 871928818845946310LL, 869360545447283728LL,
    866807357354927536LL, 864269122047885288LL, 861745708552854966LL, 859236987421696728LL,
    856742830709297027LL, 854263111951817152LL, 851797706145318401LL, 849346489724756333LL,
    846909340543336660LL, 844486137852225539LL, 842076762280607207LL, 839681095816082008LL,
    837299021785398087LL, 834930424835510115LL, 832575190914958607LL, 830233207255563504LL,
    827904362354425880LL, 825588545956231680LL, 823285649035851676LL, 820995563781231782LL,
    818718183576568172LL, 816453402985761621LL, 814201117736145727LL, 811961224702483703LL,
    809733621891228603LL, 807518208425041931LL, 805314884527565692LL, 803123551508443063LL,
    800944111748582973LL, 798776468685663940LL, 796620526799872674LL, 794476191599873018LL,
    792343369609000875LL, 790221968351680926LL, 788111896340060950LL, 786013063060859722LL,
    783925378962424505LL, 781848755441994241LL, 779783104833164666LL, 777728340393551584LL,
    775684376292648688LL, 773651127599876346LL, 771628510272817846LL, 769616441145639702LL,
    767614837917692655LL, 765623619142290081LL, 763642704215660610LL, 761672013366071809LL,
    759711467643121816LL, 757760988907195959LL, 755820499819085342LL, 753889923829764562LL,
    751969185170325672LL, 750058208842065632LL, 748156920606724527LL, 746265246976871873LL,
    744383115206438401LL, 742510453281390757LL, 740647189910546614LL, 738793254516527724LL,
    736948577226848504LL, 735113088865137798LL, 733286720942491494LL, 731469405648953719LL,
    729661075845124415LL, 727861665053891062LL, 726071107452282475LL, 724289337863442517LL,
    722516291748721728LL, 720751905199884800LL, 718996114931431976LL, 717248858273032384LL,
    715510073162067457LL, 713779698136282529LL, 712057672326544816LL, 710343935449705958LL,
    708638427801567409LL, 706941090249946888LL, 705251864227844267LL, 703570691726705187LL,
    701897515289780798LL, 700232278005582030LL, 698574923501426807LL, 696925395937078692LL,
    695283639998475444LL, 693649600891546007LL, 692023224336114481LL, 690404456559889651LL,
    688793244292538683LL, 687189534759843599LL, 685593275677939200LL, 684004415247631115LL,
    682422902148792661LL, 680848685534839276LL, 679281715027279232LL, 677721940710339440LL,
    676169313125665122LL, 674623783267092174LL, 673085302575491051LL, 671553822933681060LL,
    670029296661413906LL, 668511676510425427LL, 667000915659554408LL, 665496967709927454LL,
    663999786680208832LL, 662509327001914312LL, 661025543514787964LL, 659548391462240951LL,
    658077826486851340LL, 656613804625923972LL, 655156282307109492LL, 653705216344081564LL,
    652260563932271438LL, 650822282644658932LL, 649390330427618979LL, 647964665596822889LL,
    646545246833193485LL, 645132033178913281LL, 643724984033484898LL, 642324059149842929LL,
    640929218630516452LL, 639540422923841443LL, 638157632820222327LL, 636780809448441912LL,
    635409914272019000LL, 634044909085612945LL, 632685756011474438LL, 631332417495941874LL,
    629984856305982552LL, 628643035525778117LL, 627306918553353509LL, 625976469097248836LL,
    624651651173233494LL, 623332429101061934LL, 622018767501270445LL, 620710631292014355LL,
    619407985685945069LL, 618110796187126337LL, 616819028587989187LL, 615532648966324976LL,
    614251623682315975LL, 612975919375602962LL, 611705502962389277LL, 610440341632580819LL,
    609180402846961457LL, 607925654334403349LL, 606676064089111667LL, 605431600367903232LL,
    604192231687518579LL, 602957926821966958LL, 601728654799903825LL, 600504384902040338LL,
    599285086658584418LL, 598070729846712920LL, 596861284488074471LL, 595656720846322555LL,
    594457009424678401LL, 593262120963523268LL, 592072026438019711LL, 590886697055761413LL,
    589706104254451200LL, 588530219699606831LL, 587359015282294181LL, 586192463116887440LL,
    585030535538855948LL, 583873205102577301LL, 582720444579176358LL, 581572226954389805LL,
    580428525426455902LL, 579289313404029099LL, 578154564504119150LL, 577024252550054401LL,
};
#define LUM_RSQRT1_2_Q60 ((int64_t)815238614083298888LL) /* 1/sqrt 2 */

/* 1/sqrt(a) for a > 0: table seed (relative error <= 0.1%) and three Newton
 * steps (each e -> 1.5 e^2): relative error < 2^-58, the Q60 rounding.  (Two
 * steps would leave 4e-12, which D - sin D below amplifies 1000-fold.) */
FL_INLINE struct lum_fl fl_rsqrt(struct lum_fl a)
{
    int64_t M = a.m >> 1; /* Q60 value in [1, 2) */
    int32_t E = a.e + 61;
    int odd = E & 1;
    int j = (int)((M - FX_Q60_ONE) >> 52);
    int64_t y = lum_rsqrt_tab[j];
    /* the three steps, the first with its square from lum_rsqrt_sq */
    int64_t t = 3 * FX_Q60_ONE - fx_mul60(M, lum_rsqrt_sq[j]);
    y = fx_mulq(y, t, 61);
    for (int i = 1; i < 3; i++) {
        t = 3 * FX_Q60_ONE - fx_mul60(M, fx_mul60(y, y));
        y = fx_mulq(y, t, 61);
    }
    if (odd) {
        y = fx_mul60(y, LUM_RSQRT1_2_Q60);
        E -= 1;
    }
    return fl_make(y, -60 - E / 2);
}

/* fl_rsqrt out of line, for lum_point_init (once per point) */
static __attribute__((noinline)) struct lum_fl fl_rsqrt_call(struct lum_fl a)
{
    return fl_rsqrt(a);
}

static inline struct lum_fl fl_sqrt(struct lum_fl a)
{
    return a.m == 0 ? a : fl_mul(a, fl_rsqrt(a));
}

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
        v = (a.m + ((int64_t)1 << (-s - 1))) >> -s;
    return v > lim ? lim : v;
}

/* a <= b for a, b >= 0 */
FL_INLINE int fl_le_pos(struct lum_fl a, struct lum_fl b)
{
    if (a.m == 0)
        return 1;
    if (b.m == 0)
        return 0;
    return a.e != b.e ? a.e < b.e : a.m <= b.m;
}

static inline struct lum_fl fl_q60(int64_t v) { return fl_make(v, -60); }

/* --- set-up --------------------------------------------------------------------- */

void lum_lamp_init(struct lum_lamp *l, const struct fx_vec *q1, const struct fx_vec *q2,
                   int32_t intensity)
{
    int64_t dx = (int64_t)q2->x - q1->x, dy = (int64_t)q2->y - q1->y,
            dz = (int64_t)q2->z - q1->z;
    l->q1 = *q1;
    l->intensity = intensity;
    if (fx_normalize64(dx, dy, dz, &l->dir) != 0) {
        l->dir.x = l->dir.y = l->dir.z = 0;
        l->len = 0;
        return;
    }
    /* |q2 - q1| < 2^24 in Q16.16, so the square fits in 2^49 */
    l->len = (int32_t)fx_sqrt_q((uint64_t)(dx * dx + dy * dy + dz * dz), 0);
}

/* An exact non-negative 128-bit value v * 2^e as a lum_fl, rounded to
 * nearest (ties up) on its 62-bit mantissa: relative error <= 2^-62. */
FL_INLINE struct lum_fl fl_make_u128(unsigned __int128 v, int32_t e)
{
    uint64_t hi = (uint64_t)(v >> 64), lo = (uint64_t)v;
    int bits = hi ? 128 - __builtin_clzll(hi) : 64 - __builtin_clzll(lo); /* v != 0 */
    if (bits <= 62)
        return fl_make((int64_t)lo, e); /* an exact left shift */
    int s = bits - 62;
    uint64_t m = (uint64_t)((v + ((unsigned __int128)1 << (s - 1))) >> s);
    uint64_t c = m >> 62; /* rounded up to 2^62 */
    struct lum_fl r;
    r.m = (int64_t)(m >> c);
    r.e = e + s + (int32_t)c;
    return r;
}

void lum_point_init(struct lum_point *pt, const struct lum_lamp *l, const struct fx_vec *p,
                    const struct fx_vec *n)
{
    int64_t d[3] = {(int64_t)p->x - l->q1.x, (int64_t)p->y - l->q1.y, (int64_t)p->z - l->q1.z};
    const struct fx_vec *L = &l->dir;
    /* L is unit to 4e-9; its exact length is divided out below so that the
     * geometry is the stored direction's, whatever its rounding */
    int64_t L2 = (int64_t)L->x * L->x + (int64_t)L->y * L->y + (int64_t)L->z * L->z;
    if (L2 == 0) { /* no lamp: lum_part returns 0 for any part (v[1] = 0) */
        for (int i = 0; i < 8; i++)
            pt->v[i] = 0;
        pt->w[0] = pt->w[1] = pt->w[2] = pt->w[3] = 0;
        return;
    }
    /* 1/|L| in Q60 (iq): L2 = 2^60 (1 + eps) with |eps| < 2^-27 for a Q2.30
     * unit vector, so 1 - eps/2 + 3 eps^2/8 is exact to |eps|^3 < 2^-81, i.e.
     * within 1.5 units of Q60 (fl_rsqrt otherwise: relative 2^-58) */
    int64_t iq;
    int64_t eps = L2 - FX_Q60_ONE; /* Q60 */
    if (eps > -((int64_t)1 << 34) && eps < ((int64_t)1 << 34)) {
        int64_t e2 = fx_mul60(eps, eps);
        iq = FX_Q60_ONE - eps / 2 + (3 * e2) / 8;
    } else {
        iq = fl_to_fixed(fl_rsqrt_call(fl_make(L2, -60)), 60, INT64_MAX);
    }
    struct lum_fl iL = fl_make(iq, -60);
    struct lum_fl iL2 = fl_mul_pp(iL, iL);
    /* |d_i| < 2^24, |L_i| <= 2^30 + 2: every product below is exact */
    int64_t t0 = d[0] * L->x + d[1] * L->y + d[2] * L->z; /* Q46, |t0| < 2^55 */
    /* t0 / |L| in Q50: one rounding (0.5 unit = 2^-51 m) after the 2^-59.4
     * of iq; < 2^59 (|d| < 2^8.8 m) */
    pt->v[0] = fx_mulq(t0, iq, 56);
    int64_t c[3] = {d[1] * L->z - d[2] * L->y, d[2] * L->x - d[0] * L->z,
                    d[0] * L->y - d[1] * L->x}; /* Q46, |c_i| < 2^55 */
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
    pt->v[5] = gq;
    if (c[0] == 0 && c[1] == 0 && c[2] == 0) { /* on the lamp's line: v[1] = 0 */
        pt->v[1] = pt->v[2] = pt->v[3] = pt->v[4] = pt->v[6] = pt->v[7] = 0;
        pt->w[0] = pt->w[1] = pt->w[2] = pt->w[3] = 0;
        return;
    }
    /* rho^2 = |c|^2 / |L|^2: |c|^2 exact in 128 bits (Q92, < 2^112), one
     * rounding (2^-62), times iL2 (2^-58.4 from iq, 2^-61 each product) */
    unsigned __int128 cc = (unsigned __int128)((__int128)c[0] * c[0]) +
                           (unsigned __int128)((__int128)c[1] * c[1]) +
                           (unsigned __int128)((__int128)c[2] * c[2]);
    struct lum_fl rho2 = fl_mul_pp(fl_make_u128(cc, -92), iL2); /* > 0: c != 0 */
    struct lum_fl irho = fl_rsqrt_call(rho2);
    struct lum_fl rho = fl_mul_pp(rho2, irho);
    /* h = -c.m / |L|^2: 128-bit sum of exact products (Q106, < 2^117) */
    __int128 hm = (__int128)c[0] * m[0] + (__int128)c[1] * m[1] + (__int128)c[2] * m[2];
    unsigned __int128 ah = (unsigned __int128)(hm < 0 ? -hm : hm);
    uint64_t hi = (uint64_t)(ah >> 64), lo = (uint64_t)ah;
    int bits = hi ? 128 - __builtin_clzll(hi) : lo ? 64 - __builtin_clzll(lo) : 0;
    int sh = bits > 62 ? bits - 62 : 0;
    struct lum_fl h = fl_mul(fl_make((int64_t)(-(hm >> sh)), sh - 106), iL2);
    /* |eta| <= |N| <= 1 + 4e-9: the clamp at 2 never acts */
    int64_t eta = fl_to_fixed(fl_mul(h, irho), 60, 2 * FX_Q60_ONE);
    pt->v[1] = rho.m;
    pt->w[0] = rho.e;
    pt->v[2] = irho.m;
    pt->w[1] = irho.e;
    pt->v[3] = rho2.m;
    pt->w[2] = rho2.e;
    pt->v[4] = eta;
    /* g rho: fl_mul's 2^-61 (gq = 0 gives m = 0, e = 0) */
    struct lum_fl grho = fl_mul(fl_make(gq, -60), rho);
    pt->v[6] = grho.m;
    pt->w[3] = grho.e;
    pt->v[7] = 0;
}

/* --- the closed form -------------------------------------------------------- */

/* Series coefficients of (atan z - z/sqrt(1+z^2)) / z^3 in z^2, Q60 */
static const int64_t lum_dms_c[6] = {
    (int64_t)(1152921504606846976LL / 6), -(int64_t)(1152921504606846976LL / 40 * 7),
    (int64_t)(1152921504606846976LL / 112 * 19), -(int64_t)(1152921504606846976LL / 1152 * 187),
    (int64_t)(1152921504606846976LL / 2816 * 437), -(int64_t)(1152921504606846976LL / 13312 * 1979)};

/* --- D from its sine and cosine, without a divide ------------------------------ */

/* asin(j/64) in Q60, j = 0..46, rounded */
static const int64_t lum_asin_tab[47] = {
    0LL, 18015131597776176LL, 36034663659458113LL, 54063006332323146LL,
    72104589189669268LL, 90163871092731860LL, 108245350233297634LL, 126353574420640471LL,
    144493151679398849LL, 162668761228870641LL, 180885164918998108LL, 199147219204154867LL,
    217459887742852982LL, 235828254719816117LL, 254257538996701524LL, 272753109209327232LL,
    291320499942847304LL, 309965429132251556LL, 328693816854252227LL, 347511805698550825LL,
    366425782932253339LL, 385442404701552740LL, 404568622550621085LL, 423811712580052137LL,
    443179307617531073LL, 462679432833369883LL, 482320545305240733LL, 502111578122502430LL,
    522061989724268468LL, 542181819291015867LL, 562481749162441976LL, 582973175441313949LL,
    603668288173093570LL, 624580162775689486LL, 645722864747891496LL, 667111570128812624LL,
    688762704740542081LL, 710694105957840489LL, 732925211660421972LL, 755477282201377221LL,
    778373662761289593LL, 801640095480052535LL, 825305093449581970LL, 849400392272657355LL,
    873961499828541911LL, 899028371701979694LL, 924646249284218564LL,
};
/* sqrt(1 - (j/64)^2) = cos asin(j/64) in Q62, j = 0..46, rounded */
static const int64_t lum_cosa_tab[47] = {
    4611686018427387904LL, 4611123034110033280LL, 4609433668589289360LL, 4606616682645935163LL,
    4602670005857697455LL, 4597590728968302076LL, 4591375093112236694LL, 4584018475801602549LL,
    4575515373552188711LL, 4565859380994703053LL, 4555043166283407594LL, 4543058442577636467LL,
    4529895935331146080LL, 4515545345079181917LL, 4499995305362643126LL, 4483233335371728982LL,
    4465245786826716003LL, 4446017784539563533LL, 4425533160015115039LL, 4403774377352634218LL,
    4380722450594733001LL, 4356356851538312051LL, 4330655406867163495LL, 4303594183283750344LL,
    4275147359102676972LL, 4245287080513447055LL, 4213983300416496725LL, 4181203597373221029LL,
    4146912971773985650LL, 4111073615800483806LL, 4073644653118053828LL, 4034581843451274520LL,
    3993837246235628775LL, 3951358836351645079LL, 3907090063473376503LL, 3860969344718174543LL,
    3812929477960157259LL, 3762896960218878348LL, 3710791191758755222LL, 3656523541661831164LL,
    3599996244290114501LL, 3541101087707269721LL, 3479717844036096273LL, 3415712376815085067LL,
    3348934340120037002LL, 3279214356217907878LL, 3206360519327007729LL,
};
#define LUM_PI_Q60 ((int64_t)3622009729038561421LL)   /* pi, rounded */
#define LUM_PI_2_Q60 ((int64_t)1811004864519280711LL) /* pi/2, rounded */

/* The angle D in [0, pi] with sin D = s > 0 and cos D = c (both Q60, s^2 +
 * c^2 = 1 to a relative 2^-55 or better, |c| <= 1).  D = base +- phi with
 * |phi| <= pi/4 given by S = sin phi, C = cos phi >= |S| (a rotation of (s, c)
 * by 0, pi/2 or pi, exact).  Nearest table angle a_j = asin(j/64), j =
 * round(64 |S|) <= 46; then r = |S| cos a_j - C j/64 = sin(|phi| - a_j) times
 * |(S, C)|, |r| <= (1/128) / cos(pi/4) = 0.01105, and |phi| = a_j + asin r
 * with asin r = r + r^3/6 + 3 r^5/40 + 5 r^7/112 (next terms < 0.031 r^9
 * < 2^-63.4).
 * Error of D, beyond that of (s, c) (the exact atan2 of the rounded inputs):
 * a_j 0.5 unit, cos a_j 0.5 unit of Q62 (0.1 unit in r), r's rounding 0.5
 * unit, the series' products 2 units, truncation 0.1 unit, and the radius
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
    int j = (int)((aS + ((int64_t)1 << 53)) >> 54); /* round(64 |S|) */
    if (j > 46) /* only for inputs off the unit circle */
        j = 46;
    /* Q122 products: |S| cos a_j < 2^122, C j/64 < 2^60 46 2^56 < 2^122 */
    __int128 pr = (__int128)aS * lum_cosa_tab[j] - (__int128)C * ((int64_t)j << 56);
    int64_t r = (int64_t)((pr + ((__int128)1 << 61)) >> 62); /* Q60 */
    int64_t t = fx_mul60(r, r); /* <= 2^-12.9 */
    int64_t p = (int64_t)(5 * (FX_Q60_ONE / 112));
    p = (int64_t)(3 * (FX_Q60_ONE / 40)) + fx_mul60(t, p);
    p = (int64_t)(FX_Q60_ONE / 6) + fx_mul60(t, p);
    int64_t phi = lum_asin_tab[j] + r + fx_mul60(r, fx_mul60(t, p));
    if (S < 0)
        phi = -phi;
    return neg ? base - phi : base + phi;
}

struct lum_geo { /* one part, as lum_fl, from lum_point and s0, s1 */
    struct lum_fl rho, irho, rho2, x1, x2, dx, I2; /* I2 = I / 2 in lux m */
    struct lum_fl xs; /* fl_add(x1, x2), made directly from x1 + x2 */
    int64_t eta, g; /* Q60 */
    struct lum_fl grho; /* g rho */
};

static struct lum_fl lum_exact(const struct lum_geo *q)
{
    struct lum_fl x1s = fl_sq(q->x1), x2s = fl_sq(q->x2);
    struct lum_fl r1s = fl_add_0p(x1s, q->rho2), r2s = fl_add_0p(x2s, q->rho2);
    struct lum_fl RR = fl_mul_pp(r1s, r2s);
    struct lum_fl iR = fl_rsqrt(RR), R = fl_mul_pp(RR, iR);
    struct lum_fl x12 = fl_mul_z(q->x1, q->x2);
    /* W = T2 / R = dx / R^2 (> 0) */
    struct lum_fl W = fl_mul_pp(q->dx, fl_mul_pp(iR, iR));
    struct lum_fl Anum; /* R - x1 x2 + rho^2 */
    if (fl_sign(x12) > 0) {
        /* x1, x2 != 0 here, so x1s, x2s > 0 */
        struct lum_fl s = fl_add_pp(fl_add_pp(x1s, x2s), q->rho2);
        struct lum_fl ir = fl_recip_pp(fl_add_pp(R, x12));
        Anum = fl_add_pp(fl_mul_pp(fl_mul_pp(q->rho2, s), ir), q->rho2);
    } else {
        Anum = fl_add_pp(fl_add_0p(fl_neg(x12), R), q->rho2);
    }
    /* tan D = num / den */
    struct lum_fl num = fl_mul_pp(q->rho, q->dx), den = fl_add(q->rho2, x12);
    struct lum_fl T1;
    struct lum_fl den16 = den;
    den16.e -= 4;
    if (fl_sign(den) > 0 && fl_le_pos(num, den16)) {
        struct lum_fl z = fl_div(num, den);
        int64_t t = fl_to_fixed(fl_mul_z(z, z), 60, FX_Q60_ONE); /* <= 2^-8 */
        int64_t p = lum_dms_c[5];
        for (int k = 4; k >= 0; k--)
            p = lum_dms_c[k] + fx_mul60(t, p);
        T1 = fl_mul_z(fl_mul_z(fl_mul_z(z, fl_mul_z(z, z)), fl_q60(p)), q->irho);
    } else {
        /* D >= atan(1/16): D - sin D >= 4.06e-5, computed in Q60 from
         * sin D = num / R and cos D = den / R (no divide: lum_angle).
         * Error of sD: num, iR and the product are relative 2^-61, 2^-58,
         * 2^-61, plus 0.5 unit of rounding: <= 2^-57.4 absolute.  cD: den =
         * rho^2 + x1 x2 is within 2^-61 (rho^2 + |x1 x2|) <= 2^-61 R (Cauchy-
         * Schwarz), so cD is within 2^-57.4 absolute too.  D then within
         * 2^-55.5 (lum_angle), so D - sD within 2^-55.2 absolute: relative
         * <= 2^-55.2 / 4.06e-5 = 2^-40.6 (the old atan2 path: 2^-41.3). */
        int64_t sD = fl_to_fixed_pos(fl_mul_pp(num, iR), 60, FX_Q60_ONE);
        int64_t cD = fl_to_fixed(fl_mul_z(den, iR), 60, FX_Q60_ONE);
        int64_t D = lum_angle(sD, cD);
        T1 = fl_mul_z(fl_q60(D - sD), q->irho);
    }
    /* eta T1 + (eta A + g sin S) T2 = eta (T1 + Anum W) + (g rho) (x1 + x2) W:
     * T1 + Anum W is a sum of two positive terms; only the last sum may
     * cancel (the 1e-12 Es of the bound) */
    struct lum_fl ef = fl_q60(q->eta);
    struct lum_fl u = fl_add(T1, fl_mul_pp(Anum, W));
    struct lum_fl v = fl_mul_z(fl_mul_z(q->grho, q->xs), W);
    /* a zero result may carry any exponent (fl_mul_z): fl_to_fixed gives 0 */
    return fl_mul_z(q->I2, fl_add(fl_mul_z(ef, u), v));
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
    int64_t uq = fl_to_fixed(u, 60, INT64_MAX / 2);
    int64_t a = uq < 0 ? -uq : uq;
    if (fl_le_pos(au, fl_q60(LUM_U1))) {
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
    struct lum_fl one = fl_q60(FX_Q60_ONE);
    if (fl_le_pos(au, one)) {
        int64_t at = fx_atan_q60(a);
        int64_t q = fl_to_fixed(fl_div(au, fl_add(one, fl_mul(au, au))), 60, FX_Q60_ONE);
        int64_t e = (at + q) / 2;
        return uq < 0 ? -e : e;
    }
    struct lum_fl w = fl_recip(au);
    int64_t wq = fl_to_fixed(w, 60, FX_Q60_ONE);
    int64_t at = 1811004864519280711LL - fx_atan_q60(wq);
    int64_t q = fl_to_fixed(fl_div(w, fl_add(one, fl_mul(w, w))), 60, FX_Q60_ONE);
    int64_t e = (at + q) / 2;
    return fl_sign(u) < 0 ? -e : e;
}

/* (h + g x) / (x^2 + rho^2)^2, in units of 1/m^3 */
static struct lum_fl lum_f14(const struct lum_geo *q, struct lum_fl h, struct lum_fl g,
                             struct lum_fl x)
{
    struct lum_fl r2 = fl_add(fl_mul(x, x), q->rho2);
    return fl_div(fl_add(h, fl_mul(g, x)), fl_mul(r2, r2));
}

static struct lum_fl lum_simpson(const struct lum_geo *q)
{
    struct lum_fl h = fl_mul(fl_q60(q->eta), q->rho), g = fl_q60(q->g);
    struct lum_fl x = q->x1, fa = lum_f14(q, h, g, x), sum = {0, 0};
    struct lum_fl arho = q->rho;
    int n = 0;
    for (;;) {
        struct lum_fl ax = x;
        if (ax.m < 0)
            ax.m = -ax.m;
        struct lum_fl H = fl_le_pos(ax, arho) ? arho : ax;
        H.e -= LUM_STEP_SH;
        struct lum_fl rest = fl_add(q->x2, fl_neg(x));
        int last = fl_le_pos(rest, H) || ++n >= LUM_PANELS;
        if (last)
            H = rest;
        struct lum_fl hh = H;
        hh.e -= 1;
        struct lum_fl xm = fl_add(x, hh), xb = last ? q->x2 : fl_add(x, H);
        struct lum_fl fm = lum_f14(q, h, g, xm), fb = lum_f14(q, h, g, xb);
        /* H/6 (fa + 4 fm + fb) */
        struct lum_fl fm4 = fm;
        fm4.e += 2;
        struct lum_fl pan = fl_mul(H, fl_add(fl_add(fa, fm4), fb));
        sum = fl_add(sum, pan);
        if (last)
            break;
        x = xb;
        fa = fb;
    }
    /* E = I rho sum / 6 = I2 rho sum / 3 */
    return fl_mul(fl_mul(q->I2, q->rho), fl_mul(sum, fl_q60(FX_Q60_ONE / 3)));
}

static struct lum_fl lum_paper(const struct lum_geo *q)
{
    int64_t ag = q->g < 0 ? -q->g : q->g, ae = q->eta < 0 ? -q->eta : q->eta;
    if (ag <= LUM_FLAT) { /* eq. 12 */
        int64_t er1, er2;
        int64_t e1 = lum_e11(fl_mul(q->x1, q->irho), &er1);
        int64_t e2 = lum_e11(fl_mul(q->x2, q->irho), &er2);
        int64_t de = e2 - e1;
        if (de > 0 && (de >> 9) >= er1 + er2)
            return fl_mul(fl_mul(fl_mul(q->I2, q->irho), fl_q60(q->eta)), fl_make(de, -59));
    } else if (ae <= LUM_FLAT) { /* eq. 13 */
        struct lum_fl r1s = fl_add(fl_mul(q->x1, q->x1), q->rho2);
        struct lum_fl r2s = fl_add(fl_mul(q->x2, q->x2), q->rho2);
        struct lum_fl v = fl_div(fl_mul(q->dx, fl_add(q->x1, q->x2)), fl_mul(r1s, r2s));
        if (v.m < 0)
            v.m = -v.m;
        return fl_mul(fl_mul(fl_mul(q->I2, q->rho), fl_q60(ag)), v);
    }
    return lum_simpson(q); /* eq. 14 */
}

/* Error bound (illum.h states it for callers): LUM_EXACT is within
 * 1e-9 E + 1e-12 Es + 2^-23 lux of eq. 8 for the stored geometry.  Budget,
 * relative to the term it enters:
 *   per point: 1/|L| 2^-59.4; rho^2, rho, 1/rho, g rho <= 2^-57 (products
 *     2^-61, fl_rsqrt 2^-58); eta, g 2^-61 absolute (feed the cancelling
 *     sum below, so count against Es);
 *   t0 to 2^-51 m (Q50): shifting both ends by d moves E by at most
 *     d Int |f'| <= 5 d Es / rho (f the integrand, |f'| <= 5 I rho / r^4):
 *     <= 1e-12 Es for rho >= 2.2 mm, and below 1e-9 of E (facing) for rho
 *     >= 2.2 um; measured <= 2.1e-10 E down to rho ~ 1e-6 m;
 *   per part: x1, x2, x1 + x2, dx exact; each product 2^-61, sums of one
 *     sign 2^-62, iR 2^-58, 1/(R + x1 x2) 2^-59.4, so T1's series path,
 *     W and Anum W within 2^-55; D - sin D 2^-40.6 (lum_angle's note), the
 *     only step above 2^-55: eta (T1 + Anum W) within 2^-40.5;
 *   the last sum eta (..) + g rho (x1 + x2) W may cancel: its terms are each
 *     <= Es / I2 in size, so 2^-40.5 of them is < 1e-12 Es;
 *   the output's rounding to Q40.24: 2^-25 lux.
 * Total: <= 2^-40.4 E + 1e-12 Es + 2^-25 lux (+ the t0 term), inside the
 * stated bound.  LUM_PAPER within 0.5% E + 1e-6 Es + 2^-23 lux (eq. 11's
 * 1e-4, the 0.2% difference test, Simpson at LUM_STEP = 1/4, and the 2^-20
 * flatness thresholds).  tests/test_illum.c asserts both. */
fx_lux lum_part(const struct lum_point *pt, const struct lum_lamp *l, int32_t s0, int32_t s1,
                enum lum_mode mode)
{
    if (s1 <= s0 || l->intensity <= 0)
        return 0;
    /* Q50: s <= len < 2^24 units (|q2 - q1| < 2^24, lum_lamp_init), so
     * s 2^34 < 2^58, and |t0| < 2^59: |x1|, |x2| < 2^59.1, |x1 + x2| < 2^60.1 */
    int64_t x1 = (int64_t)s0 * ((int64_t)1 << 34) - pt->v[0];
    int64_t x2 = (int64_t)s1 * ((int64_t)1 << 34) - pt->v[0];
    if (pt->v[1] == 0) /* on the lamp's line: see the top of the file */
        return (x1 < 0 && x2 > 0) ? LUM_SAT : 0;
    struct lum_geo q;
    q.rho.m = pt->v[1];
    q.rho.e = pt->w[0];
    q.irho.m = pt->v[2];
    q.irho.e = pt->w[1];
    q.rho2.m = pt->v[3];
    q.rho2.e = pt->w[2];
    q.eta = pt->v[4];
    q.g = pt->v[5];
    q.grho.m = pt->v[6];
    q.grho.e = pt->w[3];
    q.x1 = fl_make(x1, -50);
    q.x2 = fl_make(x2, -50);
    /* fl_add(q.x1, q.x2) == fl_make(x1 + x2, -50): each fl_make above is an
     * exact left shift by k1, k2 bits; fl_add shifts the one of larger k back
     * by |k1 - k2|, which loses nothing, so its sum is exactly (x1 + x2) <<
     * min(k1, k2), and fl_make of a value with zero low bits rounds as that
     * of the value. */
    q.xs = fl_make(x1 + x2, -50);
    q.dx = fl_make((int64_t)(s1 - s0), -16);
    q.I2 = fl_make(l->intensity, -17);
    struct lum_fl e = mode == LUM_PAPER ? lum_paper(&q) : lum_exact(&q);
    int64_t v = fl_to_fixed(e, FX_LUX_FRAC, LUM_SAT);
    return v < 0 ? 0 : v;
}
