/*
 * scene.c -- reads SPEC.md's scene format from reader unit 0 into core (the
 * layout is in scene.h) and checks everything SPEC names; the accessors.
 *
 * The reader appends to one CORE_SCENE block as the tape goes by (the tape
 * cannot be rewound).  While reading, the block is
 *     [data: header, lamps, objects ... used) [gap) [names: names .. cap)
 * Names (only needed to reject duplicates) grow down from the block's end,
 * data grows up; when they meet the block grows and the names move up.
 * Checks of a polyhedron use the gap as scratch.  At 'end' the tables are
 * appended and the block shrinks to the data: names cost nothing afterwards.
 *
 * Invariants: every record starts on an even word of the block (the block
 * starts on an even word), so its 32-bit fields are aligned; used <= names
 * <= cap; rd->poly != 0 exactly while a polyhedron's v/f lines are read.
 * Every error goes through lex (FILE:LINE:COL: message, HW_HALT_SCENE);
 * nothing is printed before the scene is good except that one error.
 */
#include "scene.h"
#include "fw.h"
#include "hw.h"
#include "io.h"
#include "lex.h"

#define SCN_GROW_CHUNK 256u         /* words the block grows by, at least */
#define SCN_COORD_MAX_MM 32767      /* vertices: int16 millimetres */
#define SCN_COORD_MAX_Q16 2147418   /* floor(32.767 * 65536): camera */
#define SCN_COORD_MAX_FINE 2147418112 /* 32767 * 65536: lamps, in Q16.16 mm */
#define SCN_RGB_LAMP_MAX 65495      /* round(15.99 * 4096) */
#define SCN_INTENSITY_MAX ((int64_t)30000 << 16)
#define SCN_FOV_MAX ((int64_t)180 << 16)
#define SCN_GAMMA_MIN 6554          /* round(0.1 * 65536) */
#define SCN_GAMMA_MAX ((int64_t)10 << 16)
#define SCN_LUX_MAX ((int64_t)INT32_MAX) /* Q16.16: below 32768 lux */
#define SCN_TOL_Q30 (((int64_t)SCN_TOL_UM << 30) / 1000) /* mm in Q30 */
#define SCN_LABEL_MAX 32            /* the polyhedron name kept for messages */

#define SCN_HDR_W (sizeof(struct scn_scene) / 2)
#define SCN_LAMP_W (sizeof(struct scn_lamp) / 2)
#define SCN_OBJ_W (sizeof(struct scn_object) / 2)
#define SCN_FACE_W (sizeof(struct scn_face) / 2)
#define SCN_PLANE_W (sizeof(struct scn_plane) / 2)
#define SCN_PFACE_W (SCN_PLANE_W + 1) /* a polyhedron face: plane, count, numbers */

_Static_assert(sizeof(struct scn_scene) % 4 == 0, "scene header keeps alignment");
_Static_assert(sizeof(struct scn_lamp) % 4 == 0, "lamps keep alignment");
_Static_assert(sizeof(struct scn_object) % 4 == 0, "objects keep alignment");
_Static_assert(sizeof(struct scn_plane) == 16, "plane is 8 words");
_Static_assert(sizeof(struct scn_face) == 6, "face record is 3 words");

/* Statements in the order SPEC fixes. */
enum scn_stage {
    ST_HEADER, ST_CAMERA, ST_EXPOSURE, ST_GAMMA, ST_AMBIENT, ST_BACKGROUND, ST_LAMP,
    ST_OBJECT, ST_END
};

/* Box faces, clockwise seen from outside: z max, z min, x max, x min, y max,
 * y min (vertex b: x from bit 0, y bit 1, z bit 2). */
static const uint16_t scn_box_faces[6][4] = {
    {6, 7, 5, 4}, {0, 1, 3, 2}, {5, 7, 3, 1}, {0, 2, 6, 4}, {7, 6, 2, 3}, {1, 0, 4, 5},
};

struct scn_rd {
    struct fw *fw;
    struct lex lx;
    core_ix blk;             /* the scene block */
    uint32_t used, names, cap; /* word offsets in the block, see above */
    unsigned stage;
    char last_kw[12];        /* the statement that set the stage */
    uint32_t round_line, round_col; /* first coordinate rounded to mm */
    uint8_t rounded;
    uint32_t poly;           /* offset of the polyhedron being read, 0 if none */
    uint32_t poly_faces;     /* offset of its first face, 0 before its first f */
    uint32_t poly_line, poly_col;
    char poly_name[SCN_LABEL_MAX];
    uint16_t nlamps, nobjects, nfaces, nboxes;
};

static uint16_t *rd_w(struct scn_rd *rd, uint32_t off)
{
    return rd->fw->core.mem + rd->blk + off;
}

static uint32_t scn_even(uint32_t w)
{
    return (w + 1u) & ~1u;
}

/* Make `words` words free between data and names. */
static void rd_room(struct scn_rd *rd, uint32_t words)
{
    uint32_t gap = rd->names - rd->used;
    if (gap >= words)
        return;
    uint32_t more = words - gap;
    if (more < SCN_GROW_CHUNK)
        more = SCN_GROW_CHUNK;
    if (more > core_free_words(&rd->fw->core))
        more = words - gap; /* near the end of core: ask for just what is needed */
    core_grow(&rd->fw->core, rd->blk, more, "scene");
    uint16_t *m = rd_w(rd, 0);
    for (uint32_t i = rd->cap; i-- > rd->names;)
        m[i + more] = m[i];
    rd->names += more;
    rd->cap += more;
}

/* Append `words` zeroed words of data; returns their offset. */
static uint32_t rd_append(struct scn_rd *rd, uint32_t words)
{
    rd_room(rd, words);
    uint16_t *m = rd_w(rd, 0);
    for (uint32_t i = rd->used; i < rd->used + words; i++)
        m[i] = 0;
    uint32_t off = rd->used;
    rd->used += words;
    return off;
}

static void rd_pad(struct scn_rd *rd)
{
    if (rd->used & 1u)
        rd_append(rd, 1);
}

/* --- messages ------------------------------------------------------------ */

static void con(const char *s)
{
    io_puts(IO_CONSOLE, s);
}

static void conu(uint32_t v)
{
    io_putu(IO_CONSOLE, v);
}

/* "X.Y" millimetres of a Q30 mm magnitude. */
static void con_mm(int64_t q30)
{
    if (q30 < 0)
        q30 = -q30;
    int64_t tenths = fx_shr_round(q30 * 10, 30);
    conu((uint32_t)(tenths / 10));
    io_putc(IO_CONSOLE, '.');
    conu((uint32_t)(tenths % 10));
}

static void rd_begin_tok(struct scn_rd *rd)
{
    lex_error_begin(&rd->lx, rd->lx.tline, rd->lx.tcol);
}

static void rd_begin_prev(struct scn_rd *rd)
{
    lex_error_begin(&rd->lx, rd->lx.pline, rd->lx.pcol);
}

/* "polyhedron 'NAME': " at the polyhedron's line or at a face's. */
static void rd_begin_poly(struct scn_rd *rd, uint32_t line, uint32_t col)
{
    lex_error_begin(&rd->lx, line, col);
    con("polyhedron '");
    con(rd->poly_name);
    con("': ");
}

/* "too many WHAT (at most MAX)" at the current token. */
static void rd_limit(struct scn_rd *rd, const char *what, uint32_t max)
{
    rd_begin_tok(rd);
    con("too many ");
    con(what);
    con(" (at most ");
    conu(max);
    con(")");
    lex_error_end();
}

static void rd_range(struct scn_rd *rd, const char *what, const char *range)
{
    rd_begin_prev(rd);
    con(what);
    con(" must be ");
    con(range);
    lex_error_end();
}

/* --- tokens --------------------------------------------------------------- */

static void rd_eol(struct scn_rd *rd, const char *kw)
{
    if (!lex_at_eol(&rd->lx)) {
        rd_begin_tok(rd);
        con("expected the end of the '");
        con(kw);
        con("' statement, found ");
        lex_put_token(&rd->lx);
        lex_error_end();
    }
}

static int64_t rd_num(struct scn_rd *rd, int bin, int dec, const char *what)
{
    return lex_next_number(&rd->lx, bin, dec, what);
}

static int32_t rd_coord_q16(struct scn_rd *rd, const char *what)
{
    int64_t v = rd_num(rd, 16, 0, what);
    if (v > SCN_COORD_MAX_Q16 || v < -SCN_COORD_MAX_Q16)
        rd_range(rd, what, "within +-32.767 m");
    return (int32_t)v;
}

static void rd_point_q16(struct scn_rd *rd, const char *what, struct fx_vec *p)
{
    p->x = rd_coord_q16(rd, what);
    p->y = rd_coord_q16(rd, what);
    p->z = rd_coord_q16(rd, what);
}

/* A lamp end: at 2^-16 mm (Q16.16 mm) as read, and that rounded to Q16.16
 * metres (nearest, ties away from zero).  Sets bit 3 e + k of *rounded
 * when coordinate k had more digits than 2^-16 mm holds. */
static void rd_point_fine(struct scn_rd *rd, struct fx_vec *f, struct fx_vec *q, uint16_t *rounded,
                          int e)
{
    int32_t *fv = &f->x, *qv = &q->x;
    for (int k = 0; k < 3; k++) {
        int64_t v = rd_num(rd, 16, 3, "a lamp coordinate");
        if (v > SCN_COORD_MAX_FINE || v < -SCN_COORD_MAX_FINE)
            rd_range(rd, "a lamp coordinate", "within +-32.767 m");
        if (rd->lx.inexact)
            *rounded = (uint16_t)(*rounded | 1u << (3 * e + k));
        fv[k] = (int32_t)v;
        int64_t a = v < 0 ? -v : v;
        a = (a + 500) / 1000;
        qv[k] = (int32_t)(v < 0 ? -a : a);
    }
}

/* The lamp's length from its ends as held (scene.h len, lenr): floor(|f2 -
 * f1|) in units of 2^-16 mm (error < 1 unit, 15 nm; the differences are
 * halved first when one reaches 2^31 units, 32.8 m: then < 4 units), then
 * to Q8.24 metres (lu 256 / 1000, lu < 2^43) and the rest in 2^-47 m. */
static void rd_lamp_length(struct scn_lamp *la)
{
    int64_t d[3] = {(int64_t)la->f2.x - la->f1.x, (int64_t)la->f2.y - la->f1.y,
                    (int64_t)la->f2.z - la->f1.z};
    int big = 0;
    for (int k = 0; k < 3; k++)
        if (d[k] >= ((int64_t)1 << 31) || d[k] <= -((int64_t)1 << 31))
            big = 1;
    uint64_t s = 0;
    for (int k = 0; k < 3; k++) {
        int64_t v = big ? d[k] / 2 : d[k];
        s += (uint64_t)(v * v); /* |v| <= 2^31: the sum < 3 2^62 */
    }
    int64_t lu = (int64_t)fx_isqrt64(s) << big;
    int64_t l24 = lu * 256; /* in units of 2^-24 m / 1000 */
    la->len = (int32_t)((l24 + 500) / 1000);
    /* the rest, r units of 2^-24 m / 1000 = r 2^23 / 1000 units of 2^-47 m */
    int64_t r = l24 - (int64_t)la->len * 1000; /* [-500, 500) */
    int64_t t = r * ((int64_t)1 << 23);
    la->lenr = (int32_t)(t >= 0 ? (t + 500) / 1000 : -((-t + 500) / 1000)); /* |.| <= 2^22 */
}

static int16_t rd_coord_mm(struct scn_rd *rd, const char *what)
{
    int64_t v = rd_num(rd, 0, 3, what);
    if (v > SCN_COORD_MAX_MM || v < -SCN_COORD_MAX_MM)
        rd_range(rd, what, "within +-32.767 m (vertices are whole millimetres in 16 bits)");
    if (rd->lx.inexact && !rd->rounded) {
        rd->rounded = 1;
        rd->round_line = rd->lx.pline;
        rd->round_col = rd->lx.pcol;
    }
    return (int16_t)v;
}

/* Colours, kept to 1/4096.  The range is checked on the number as written,
 * not as rounded: -0.0001 and 1.0001 are refused, though they round to 0
 * and 4096 (a reflectance's bounds 0 and 1 are exact in Q12; a lamp's
 * 15.99 is not, so only its lower bound is tested before rounding). */
static void rd_rgb(struct scn_rd *rd, uint16_t rgb[3], int64_t max, const char *what,
                   const char *range)
{
    for (int c = 0; c < 3; c++) {
        int64_t v = rd_num(rd, 12, 0, what);
        if (v < 0 || v > max || (v == 0 && rd->lx.inexact == LEX_ROUNDED_UP) ||
            (v == SCN_RGB_ONE && max == SCN_RGB_ONE && rd->lx.inexact == LEX_ROUNDED_DOWN))
            rd_range(rd, what, range);
        rgb[c] = (uint16_t)v;
    }
}

static int32_t rd_q16(struct scn_rd *rd, const char *what, int64_t lo, int64_t hi,
                      const char *range)
{
    int64_t v = rd_num(rd, 16, 0, what);
    if (v < lo || v > hi)
        rd_range(rd, what, range);
    return (int32_t)v;
}

/* --- names ---------------------------------------------------------------- */

/* A name entry: [len | hash << 5] [line lo] [line hi] [col] [chars, 2 a word]. */
#define SCN_NAME_HDR_W 4u

static uint16_t rd_name_hash(const char *s, unsigned len)
{
    uint32_t h = 2166136261u;
    for (unsigned i = 0; i < len; i++)
        h = (h ^ (uint8_t)s[i]) * 16777619u;
    return (uint16_t)(((h ^ (h >> 11)) & 0x7FFu) << 5 | len);
}

/* Take the current token as the name of a new lamp or object; copies it to
 * out (SCN_LABEL_MAX bytes) when out is not 0. */
static void rd_name(struct scn_rd *rd, const char *what, char *out)
{
    struct lex *lx = &rd->lx;
    if (lx->kind != LEX_WORD) {
        rd_begin_tok(rd);
        con("expected ");
        con(what);
        con(" (1 to 31 letters, digits, '_' or '-', starting with a letter), found ");
        lex_put_token(lx);
        lex_error_end();
    }
    unsigned len = lx->len;
    uint16_t key = rd_name_hash(lx->text, len);
    uint32_t ew = SCN_NAME_HDR_W + (len + 1) / 2;
    const uint16_t *m = rd_w(rd, 0);
    for (uint32_t e = rd->names; e < rd->cap; e += SCN_NAME_HDR_W + ((m[e] & 31u) + 1) / 2) {
        if (m[e] != key)
            continue;
        unsigned i = 0;
        for (; i < len; i++)
            if ((char)(m[e + SCN_NAME_HDR_W + i / 2] >> (8 * (i & 1))) != lx->text[i])
                break;
        if (i == len) {
            rd_begin_tok(rd);
            con("name '");
            con(lx->text);
            con("' is already used (line ");
            conu((uint32_t)m[e + 1] | (uint32_t)m[e + 2] << 16);
            con(")");
            lex_error_end();
        }
    }
    rd_room(rd, ew);
    rd->names -= ew;
    uint16_t *w = rd_w(rd, rd->names);
    w[0] = key;
    w[1] = (uint16_t)lx->tline;
    w[2] = (uint16_t)(lx->tline >> 16);
    w[3] = (uint16_t)(lx->tcol > 0xFFFF ? 0xFFFF : lx->tcol);
    for (unsigned i = 0; i < (len + 1) / 2; i++)
        w[SCN_NAME_HDR_W + i] = (uint16_t)((uint8_t)lx->text[2 * i] |
                                           (2 * i + 1 < len ? (uint8_t)lx->text[2 * i + 1] << 8 : 0));
    if (out) {
        for (unsigned i = 0; i <= len && i < SCN_LABEL_MAX; i++)
            out[i] = lx->text[i];
    }
    lex_next(lx);
}

/* --- statement order ---------------------------------------------------------- */

static void rd_order(struct scn_rd *rd, unsigned st)
{
    const char *kw = rd->lx.text;
    if (st < rd->stage || (st == rd->stage && st < ST_LAMP)) {
        rd_begin_tok(rd);
        if (st == rd->stage) {
            con("second '");
            con(kw);
            con("' statement (it may be given once)");
        } else {
            con("'");
            con(kw);
            con("' cannot come after '");
            con(rd->last_kw);
            con("': statements go in the order senko, camera, exposure, gamma, ambient, "
                "background, lamp, box/polyhedron, end");
        }
        lex_error_end();
    }
    rd->stage = st;
    unsigned i = 0;
    for (; kw[i] && i + 1 < sizeof rd->last_kw; i++)
        rd->last_kw[i] = kw[i];
    rd->last_kw[i] = 0;
}

/* --- polyhedra ---------------------------------------------------------------- */

static void rd_face_pos(struct scn_rd *rd, uint32_t face_off, uint32_t *line, uint32_t *col)
{
    const uint16_t *w = rd_w(rd, face_off);
    *line = (uint32_t)w[0] | (uint32_t)w[1] << 16;
    *col = w[2];
}

/* Offset of face k's record (plane, count, numbers) of the polyhedron read. */
static uint32_t rd_face_off(struct scn_rd *rd, unsigned k)
{
    uint32_t off = rd->poly_faces;
    for (unsigned i = 0; i < k; i++)
        off += scn_even(SCN_PFACE_W + rd_w(rd, off)[SCN_PLANE_W]);
    return off;
}

/* Offset (Q30 mm) of vertex v from plane (n, mean); the scratch planes
 * hold the mean offset in Q15 mm (|n . v| <= 56.8 m fits in 31 bits). */
static int64_t rd_off(const struct scn_plane *p, const struct scn_vtx *v)
{
    return (int64_t)p->n.x * v->x + (int64_t)p->n.y * v->y + (int64_t)p->n.z * v->z -
           (int64_t)p->d * 32768;
}

/* Heap sort of n 32-bit keys. */
static void rd_sort(uint32_t *a, uint32_t n)
{
    for (uint32_t start = n / 2; n > 1;) {
        uint32_t end = n, root;
        if (start > 0) {
            root = --start;
        } else {
            end = --n;
            uint32_t t = a[0];
            a[0] = a[n];
            a[n] = t;
            root = 0;
        }
        for (uint32_t child; (child = 2 * root + 1) < end; root = child) {
            if (child + 1 < end && a[child + 1] > a[child])
                child++;
            if (a[root] >= a[child])
                break;
            uint32_t t = a[root];
            a[root] = a[child];
            a[child] = t;
        }
    }
}

static int rd_has_edge(const uint32_t *a, uint32_t n, uint32_t key)
{
    uint32_t lo = 0, hi = n;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (a[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && a[lo] == key;
}

/* The k-th face (from `from`) that runs from vertex a to b, or -1. */
static int rd_find_edge(struct scn_rd *rd, unsigned nfaces, unsigned from, uint16_t a, uint16_t b)
{
    for (unsigned k = from; k < nfaces; k++) {
        const uint16_t *w = rd_w(rd, rd_face_off(rd, k));
        unsigned nv = w[SCN_PLANE_W];
        const uint16_t *vn = w + SCN_PFACE_W;
        for (unsigned i = 0; i < nv; i++)
            if (vn[i] == a && vn[(i + 1) % nv] == b)
                return (int)k;
    }
    return -1;
}

/* A polyhedron under rd_finish_poly's checks: its vertices, and scratch
 * above the scene (per face a plane, d = mean offset in Q15 mm; then the
 * directed edge keys, a << 16 | b). */
struct rd_poly {
    const struct scn_vtx *V;
    struct scn_plane *pl;
    uint32_t *edge;
    uint32_t ne;
    unsigned nv, nf;
};

/* An error at face k's line: "face K" begun. */
static void rd_begin_face(struct scn_rd *rd, unsigned k)
{
    uint32_t line, col;
    rd_face_pos(rd, rd_face_off(rd, k), &line, &col);
    rd_begin_poly(rd, line, col);
    con("face ");
    conu(k + 1);
}

/* Sum over face vertices vn[0..m) of n . v (Q2.30 x mm). */
static int64_t rd_face_sum(const struct rd_poly *P, const struct fx_vec *n, const uint16_t *vn,
                           unsigned m)
{
    int64_t sum = 0;
    for (unsigned i = 0; i < m; i++) {
        const struct scn_vtx *a = &P->V[vn[i]];
        sum += (int64_t)n->x * a->x + (int64_t)n->y * a->y + (int64_t)n->z * a->z;
    }
    return sum;
}

/* Step 1, face k: Newell normal, degenerate, planar; its edges to the keys. */
static void rd_poly_face(struct scn_rd *rd, struct rd_poly *P, unsigned k)
{
    const uint16_t *w = rd_w(rd, rd_face_off(rd, k));
    unsigned m = w[SCN_PLANE_W];
    const uint16_t *vn = w + SCN_PFACE_W;
    const struct scn_vtx *V = P->V, *p0 = &V[vn[0]];
    struct scn_plane *pl = &P->pl[k];
    int64_t nx = 0, ny = 0, nz = 0;
    for (unsigned i = 0; i < m; i++) {
        const struct scn_vtx *a = &V[vn[i]], *b = &V[vn[(i + 1) % m]];
        int64_t ay = a->y - p0->y, az = a->z - p0->z, ax = a->x - p0->x;
        int64_t by = b->y - p0->y, bz = b->z - p0->z, bx = b->x - p0->x;
        nx += (ay - by) * (az + bz);
        ny += (az - bz) * (ax + bx);
        nz += (ax - bx) * (ay + by);
        P->edge[P->ne++] = (uint32_t)vn[i] << 16 | vn[(i + 1) % m];
    }
    /* Newell's vector follows the right-hand rule; the face is listed
     * clockwise from outside, so the outward normal is its opposite
     * (PAPER 3.1: n = (P1 - P2) x (P3 - P2)) */
    if (fx_normalize64(-nx, -ny, -nz, &pl->n) != 0) {
        rd_begin_face(rd, k);
        con(" is degenerate (no area: its vertices are collinear)");
        lex_error_end();
    }
    pl->d = (int32_t)fx_div_shl(rd_face_sum(P, &pl->n, vn, m), (int64_t)m << 15, 0);
    for (unsigned i = 0; i < m; i++) {
        int64_t off = rd_off(pl, &V[vn[i]]);
        if (off > SCN_TOL_Q30 || off < -SCN_TOL_Q30) {
            rd_begin_face(rd, k);
            con(" is not planar (vertex ");
            conu(vn[i] + 1u);
            con(" is ");
            con_mm(off);
            con(" mm off its plane; the tolerance is ");
            con_mm(SCN_TOL_Q30);
            con(" mm)");
            lex_error_end();
        }
    }
}

/* Step 2, orientation: a face with the whole solid in front of it is
 * listed counter-clockwise (for a convex solid, exactly those). */
static void rd_poly_orient(struct scn_rd *rd, const struct rd_poly *P)
{
    unsigned nrev = 0, first_rev = 0;
    for (unsigned k = 0; k < P->nf; k++) {
        int64_t hi = INT64_MIN, lo = INT64_MAX;
        for (unsigned i = 0; i < P->nv; i++) {
            int64_t off = rd_off(&P->pl[k], &P->V[i]);
            hi = off > hi ? off : hi;
            lo = off < lo ? off : lo;
        }
        if (k == 0 && hi <= SCN_TOL_Q30 && lo >= -SCN_TOL_Q30) {
            rd_begin_poly(rd, rd->poly_line, rd->poly_col);
            con("flat: all its vertices lie in one plane (a solid needs volume)");
            lex_error_end();
        }
        if (hi > SCN_TOL_Q30 && lo >= -SCN_TOL_Q30 && nrev++ == 0)
            first_rev = k;
    }
    if (nrev == P->nf) {
        rd_begin_poly(rd, rd->poly_line, rd->poly_col);
        con("the faces seem listed counter-clockwise seen from outside; list them clockwise "
            "(reverse each face's vertex order)");
        lex_error_end();
    }
    if (nrev) {
        rd_begin_face(rd, first_rev);
        con(" seems listed counter-clockwise seen from outside (the solid is in front of it); "
            "faces go clockwise seen from outside");
        lex_error_end();
    }
}

/* Step 3, closed: every directed edge once, its reverse once. */
static void rd_poly_closed(struct scn_rd *rd, const struct rd_poly *P)
{
    uint32_t *edge = P->edge, ne = P->ne;
    rd_sort(edge, ne);
    for (uint32_t i = 0; i < ne; i++) {
        uint16_t a = (uint16_t)(edge[i] >> 16), b = (uint16_t)edge[i];
        int twice = i + 1 < ne && edge[i + 1] == edge[i];
        if (!twice && rd_has_edge(edge, ne, (uint32_t)b << 16 | a))
            continue;
        int f1 = rd_find_edge(rd, P->nf, 0, a, b);
        int f2 = twice ? rd_find_edge(rd, P->nf, (unsigned)f1 + 1, a, b) : f1;
        uint32_t line, col;
        rd_face_pos(rd, rd_face_off(rd, (unsigned)f2), &line, &col);
        rd_begin_poly(rd, line, col);
        if (twice) {
            con("faces ");
            conu((uint32_t)f1 + 1);
            con(" and ");
            conu((uint32_t)f2 + 1);
            con(" both run along edge ");
        } else {
            con("not closed: edge ");
        }
        conu(a + 1u);
        io_putc(IO_CONSOLE, '-');
        conu(b + 1u);
        if (twice) {
            con(" in the same direction (one of them listed counter-clockwise? faces go "
                "clockwise seen from outside; an edge joins exactly two faces)");
        } else {
            con(" of face ");
            conu((uint32_t)f1 + 1);
            con(" belongs to no other face");
        }
        lex_error_end();
    }
}

/* Step 4, convex: every vertex on or behind every face's plane. */
static void rd_poly_convex(struct scn_rd *rd, const struct rd_poly *P)
{
    for (unsigned k = 0; k < P->nf; k++)
        for (unsigned i = 0; i < P->nv; i++) {
            int64_t off = rd_off(&P->pl[k], &P->V[i]);
            if (off > SCN_TOL_Q30) {
                uint32_t line, col;
                rd_face_pos(rd, rd_face_off(rd, k), &line, &col);
                rd_begin_poly(rd, line, col);
                con("not convex: vertex ");
                conu(i + 1);
                con(" is ");
                con_mm(off);
                con(" mm in front of face ");
                conu(k + 1);
                con(" (the tolerance is ");
                con_mm(SCN_TOL_Q30);
                con(" mm)");
                lex_error_end();
            }
        }
}

/* Step 5: the planes, d in metres Q16.16 from the vertex sum, over each
 * face's record; the bounding box. */
static void rd_poly_planes(struct scn_rd *rd, const struct rd_poly *P, struct scn_object *o)
{
    for (unsigned k = 0; k < P->nf; k++) {
        uint16_t *w = rd_w(rd, rd_face_off(rd, k));
        unsigned m = w[SCN_PLANE_W];
        struct scn_plane *out = (struct scn_plane *)w;
        int64_t sum = rd_face_sum(P, &P->pl[k].n, w + SCN_PFACE_W, m);
        out->n.x = P->pl[k].n.x;
        out->n.y = P->pl[k].n.y;
        out->n.z = P->pl[k].n.z;
        out->d = (int32_t)fx_div_shl(sum, (int64_t)m * 1000 << 14, 0);
    }
    const struct scn_vtx *V = P->V;
    o->bmin = V[0];
    o->bmax = V[0];
    for (unsigned i = 1; i < P->nv; i++) {
        const struct scn_vtx *a = &V[i];
        o->bmin.x = a->x < o->bmin.x ? a->x : o->bmin.x;
        o->bmin.y = a->y < o->bmin.y ? a->y : o->bmin.y;
        o->bmin.z = a->z < o->bmin.z ? a->z : o->bmin.z;
        o->bmax.x = a->x > o->bmax.x ? a->x : o->bmax.x;
        o->bmax.y = a->y > o->bmax.y ? a->y : o->bmax.y;
        o->bmax.z = a->z > o->bmax.z ? a->z : o->bmax.z;
    }
}

/* Everything SPEC asks of a polyhedron (steps 1-4, each an error that
 * names the face and vertex), then its planes and bounding box (step 5). */
static void rd_finish_poly(struct scn_rd *rd)
{
    if (!rd->poly)
        return;
    struct scn_object *o = (struct scn_object *)rd_w(rd, rd->poly);
    rd_pad(rd);
    if (!rd->poly_faces)
        rd->poly_faces = rd->used;
    struct rd_poly P;
    P.nv = o->nverts;
    P.nf = o->nfaces;
    if (P.nv < 4 || P.nf < 4) {
        rd_begin_poly(rd, rd->poly_line, rd->poly_col);
        conu(P.nv < 4 ? P.nv : P.nf);
        con(P.nv < 4 ? " vertices: a solid needs at least 4" : " faces: a closed solid needs at least 4");
        lex_error_end();
    }
    P.V = (const struct scn_vtx *)rd_w(rd, rd->poly + SCN_OBJ_W);
    uint32_t nedges = 0;
    for (unsigned k = 0; k < P.nf; k++)
        nedges += rd_w(rd, rd_face_off(rd, k))[SCN_PLANE_W];
    rd_room(rd, P.nf * (uint32_t)SCN_PLANE_W + 2 * nedges);
    P.pl = (struct scn_plane *)rd_w(rd, rd->used);
    P.edge = (uint32_t *)(P.pl + P.nf);
    P.ne = 0;
    for (unsigned k = 0; k < P.nf; k++)
        rd_poly_face(rd, &P, k);
    rd_poly_orient(rd, &P);
    rd_poly_closed(rd, &P);
    rd_poly_convex(rd, &P);
    rd_poly_planes(rd, &P, o);
    rd->poly = 0;
    rd->poly_faces = 0;
}

/* --- statements ------------------------------------------------------------- */

static struct scn_object *rd_new_object(struct scn_rd *rd, const char *what, char *name)
{
    if (rd->nobjects == SCN_MAX_OBJECTS)
        rd_limit(rd, "objects", SCN_MAX_OBJECTS);
    rd_order(rd, ST_OBJECT);
    lex_next(&rd->lx);
    rd_name(rd, what, name);
    rd->nobjects++;
    uint32_t off = rd_append(rd, SCN_OBJ_W);
    struct scn_object *o = (struct scn_object *)rd_w(rd, off);
    o->verts = (core_ix)(rd->blk + off + SCN_OBJ_W);
    o->first_face = rd->nfaces;
    return o;
}

static void rd_too_many_faces(struct scn_rd *rd, uint32_t more)
{
    if ((uint32_t)rd->nfaces + more > SCN_MAX_FACES)
        rd_limit(rd, "faces in the scene", SCN_MAX_FACES);
}

static void rd_box(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    rd_too_many_faces(rd, 6);
    char name[SCN_LABEL_MAX];
    struct scn_object *o = rd_new_object(rd, "a box name", name);
    lex_expect(lx, "min");
    int16_t lo[3], hi[3];
    uint32_t lcol[3], lline[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = rd_coord_mm(rd, "a box coordinate");
        lline[a] = lx->pline;
        lcol[a] = lx->pcol;
    }
    lex_expect(lx, "max");
    for (int a = 0; a < 3; a++)
        hi[a] = rd_coord_mm(rd, "a box coordinate");
    lex_expect(lx, "color");
    rd_rgb(rd, o->rgb, SCN_RGB_ONE, "a reflectance", "between 0 and 1");
    rd_eol(rd, "box");
    for (int a = 0; a < 3; a++)
        if (lo[a] >= hi[a]) {
            lex_error_begin(lx, lline[a], lcol[a]);
            con("box '");
            con(name);
            con("': min must be below max on every axis (after rounding to mm); ");
            io_putc(IO_CONSOLE, (char)('x' + a));
            con(" is not");
            lex_error_end();
        }
    o->flags = SCN_OBJ_BOX;
    o->nverts = 8;
    o->nfaces = 6;
    o->bmin.x = lo[0], o->bmin.y = lo[1], o->bmin.z = lo[2];
    o->bmax.x = hi[0], o->bmax.y = hi[1], o->bmax.z = hi[2];
    uint32_t vo = rd_append(rd, 8 * 3);
    o = (struct scn_object *)rd_w(rd, (uint32_t)(o->verts - rd->blk) - SCN_OBJ_W);
    struct scn_vtx *v = (struct scn_vtx *)rd_w(rd, vo);
    for (int b = 0; b < 8; b++) {
        v[b].x = b & 1 ? hi[0] : lo[0];
        v[b].y = b & 2 ? hi[1] : lo[1];
        v[b].z = b & 4 ? hi[2] : lo[2];
    }
    rd->nfaces += 6;
    rd->nboxes++;
}

static void rd_polyhedron(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    uint32_t line = lx->tline, col = lx->tcol;
    struct scn_object *o = rd_new_object(rd, "a polyhedron name", rd->poly_name);
    lex_expect(lx, "color");
    rd_rgb(rd, o->rgb, SCN_RGB_ONE, "a reflectance", "between 0 and 1");
    rd_eol(rd, "polyhedron");
    rd->poly = (uint32_t)(o->verts - rd->blk) - SCN_OBJ_W;
    rd->poly_faces = 0;
    rd->poly_line = line;
    rd->poly_col = col;
}

static void rd_vertex(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    struct scn_object *o = (struct scn_object *)rd_w(rd, rd->poly);
    if (rd->poly_faces)
        lex_error(lx, "'v' after the faces: a polyhedron lists all its vertices before its faces");
    if (o->nverts == SCN_MAX_OBJ_VERTS)
        rd_limit(rd, "vertices in one polyhedron", SCN_MAX_OBJ_VERTS);
    lex_next(lx);
    int16_t c[3];
    for (int a = 0; a < 3; a++)
        c[a] = rd_coord_mm(rd, "a vertex coordinate");
    rd_eol(rd, "v");
    uint32_t off = rd_append(rd, 3);
    uint16_t *w = rd_w(rd, off);
    for (int a = 0; a < 3; a++)
        w[a] = (uint16_t)c[a];
    o = (struct scn_object *)rd_w(rd, rd->poly);
    o->nverts++;
}

static void rd_face(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    struct scn_object *o = (struct scn_object *)rd_w(rd, rd->poly);
    uint32_t line = lx->tline, col = lx->tcol;
    if (o->nfaces == SCN_MAX_OBJ_FACES)
        rd_limit(rd, "faces in one polyhedron", SCN_MAX_OBJ_FACES);
    rd_too_many_faces(rd, 1);
    if (!rd->poly_faces) {
        rd_pad(rd);
        rd->poly_faces = rd->used;
    }
    lex_next(lx);
    uint32_t fo = rd_append(rd, SCN_PFACE_W);
    uint16_t *w = rd_w(rd, fo);
    w[0] = (uint16_t)line;
    w[1] = (uint16_t)(line >> 16);
    w[2] = (uint16_t)(col > 0xFFFF ? 0xFFFF : col);
    unsigned n = 0, nv = o->nverts;
    while (!lex_at_eol(lx)) {
        if (n == SCN_MAX_FACE_VERTS)
            rd_limit(rd, "vertices on one face", SCN_MAX_FACE_VERTS);
        int64_t v = rd_num(rd, 0, 0, "a vertex number");
        if (lx->inexact)
            lex_error_prev(lx, "a vertex number is a whole number");
        if (v < 1 || v > (int64_t)nv) {
            rd_begin_prev(rd);
            con("vertex number out of range (the polyhedron has ");
            conu(nv);
            con(nv == 1 ? " vertex so far)" : " vertices so far)");
            lex_error_end();
        }
        const uint16_t *vn = rd_w(rd, fo + SCN_PFACE_W);
        for (unsigned i = 0; i < n; i++)
            if (vn[i] == (uint16_t)(v - 1)) {
                rd_begin_prev(rd);
                con("the face repeats vertex ");
                conu((uint32_t)v);
                lex_error_end();
            }
        uint32_t off = rd_append(rd, 1);
        rd_w(rd, off)[0] = (uint16_t)(v - 1);
        n++;
    }
    if (n < 3) {
        lex_error_begin(lx, line, col);
        con("a face needs at least 3 vertex numbers (has ");
        conu(n);
        con(")");
        lex_error_end();
    }
    rd_w(rd, fo)[SCN_PLANE_W] = (uint16_t)n;
    rd_pad(rd);
    o = (struct scn_object *)rd_w(rd, rd->poly);
    o->nfaces++;
    rd->nfaces++;
}

static void rd_lamp(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    uint32_t line = lx->tline, col = lx->tcol;
    if (rd->nlamps == SCN_MAX_LAMPS)
        rd_limit(rd, "lamps", SCN_MAX_LAMPS);
    rd_order(rd, ST_LAMP);
    lex_next(lx);
    char name[SCN_LABEL_MAX];
    rd_name(rd, "a lamp name", name);
    uint32_t off = rd_append(rd, SCN_LAMP_W);
    struct scn_lamp *la = (struct scn_lamp *)rd_w(rd, off);
    lex_expect(lx, "from");
    rd_point_fine(rd, &la->f1, &la->q1, &la->rounded, 0);
    lex_expect(lx, "to");
    rd_point_fine(rd, &la->f2, &la->q2, &la->rounded, 1);
    lex_expect(lx, "intensity");
    la->intensity = rd_q16(rd, "intensity", 1, SCN_INTENSITY_MAX,
                           "> 0 and at most 30000 (candela per metre)");
    la->rgb[0] = la->rgb[1] = la->rgb[2] = SCN_RGB_ONE;
    la->diam_mm = SCN_LAMP_DIAM_MM;
    /* [color R G B] [diameter D], each at most once, in either order */
    for (unsigned had = 0;;) {
        if (!(had & 1) && lex_is(lx, "color")) {
            lex_next(lx);
            rd_rgb(rd, la->rgb, SCN_RGB_LAMP_MAX, "a lamp colour", "between 0 and 15.99");
            had |= 1;
        } else if (!(had & 2) && lex_is(lx, "diameter")) {
            lex_next(lx);
            int64_t d = rd_num(rd, 0, 3, "a diameter");
            if (d < 0 || d > SCN_LAMP_DIAM_MAX)
                rd_range(rd, "diameter", "0 to 1 m (0: the tube is not drawn)");
            la->diam_mm = (uint16_t)d;
            had |= 2;
        } else {
            break;
        }
    }
    rd_eol(rd, "lamp");
    rd_lamp_length(la);
    if (la->q1.x == la->q2.x && la->q1.y == la->q2.y && la->q1.z == la->q2.z) {
        lex_error_begin(lx, line, col);
        con("lamp '");
        con(name);
        con("' has zero length ('from' and 'to' are the same point)");
        lex_error_end();
    }
    rd->nlamps++;
}

static void rd_statement(struct scn_rd *rd, struct scn_scene *sc)
{
    struct lex *lx = &rd->lx;
    uint32_t line = lx->tline, col = lx->tcol;
    if (lex_is(lx, "camera")) {
        rd_order(rd, ST_CAMERA);
        lex_next(lx);
        lex_expect(lx, "eye");
        rd_point_q16(rd, "an eye coordinate", &sc->eye);
        lex_expect(lx, "look");
        rd_point_q16(rd, "a look coordinate", &sc->look);
        if (lex_is(lx, "fov")) {
            lex_next(lx);
            sc->fov = rd_q16(rd, "fov", 1, SCN_FOV_MAX - 1, "between 0 and 180 degrees (exclusive)");
        }
        rd_eol(rd, "camera");
        if (sc->eye.x == sc->look.x && sc->eye.y == sc->look.y && sc->eye.z == sc->look.z)
            lex_error_at(lx, line, col, "camera: eye and look are the same point");
        sc->flags |= SCN_F_CAMERA;
    } else if (lex_is(lx, "exposure")) {
        rd_order(rd, ST_EXPOSURE);
        lex_next(lx);
        sc->exposure = rd_q16(rd, "exposure", 1, SCN_LUX_MAX, "> 0 and below 32768 lux");
        rd_eol(rd, "exposure");
    } else if (lex_is(lx, "gamma")) {
        rd_order(rd, ST_GAMMA);
        lex_next(lx);
        sc->gamma = rd_q16(rd, "gamma", SCN_GAMMA_MIN, SCN_GAMMA_MAX, "between 0.1 and 10");
        rd_eol(rd, "gamma");
    } else if (lex_is(lx, "ambient")) {
        rd_order(rd, ST_AMBIENT);
        lex_next(lx);
        sc->ambient = rd_q16(rd, "ambient", 0, SCN_LUX_MAX, ">= 0 and below 32768 lux");
        rd_eol(rd, "ambient");
    } else if (lex_is(lx, "background")) {
        rd_order(rd, ST_BACKGROUND);
        lex_next(lx);
        for (int c = 0; c < 3; c++) {
            int64_t v = rd_num(rd, 0, 0, "a background level");
            if (lx->inexact || v < 0 || v > 255)
                rd_range(rd, "a background level", "a whole number 0 to 255");
            sc->background[c] = (uint16_t)v;
        }
        rd_eol(rd, "background");
    } else if (lex_is(lx, "lamp")) {
        rd_lamp(rd);
    } else if (lex_is(lx, "box")) {
        rd_box(rd);
    } else if (lex_is(lx, "polyhedron")) {
        rd_polyhedron(rd);
    } else if (lex_is(lx, "senko")) {
        lex_error(lx, "second 'senko' header");
    } else if (lex_is(lx, "v") || lex_is(lx, "f")) {
        rd_begin_tok(rd);
        con("'");
        con(lx->text);
        con("' outside a polyhedron");
        lex_error_end();
    } else if (lx->kind == LEX_WORD) {
        rd_begin_tok(rd);
        con("unknown statement '");
        con(lx->text);
        con("'");
        lex_error_end();
    } else {
        rd_begin_tok(rd);
        con("expected a statement, found ");
        lex_put_token(lx);
        lex_error_end();
    }
}

/* --- the tables ------------------------------------------------------------- */

/* Offset of the data of the object after the one at `off`. */
static uint32_t rd_next_object(struct scn_rd *rd, uint32_t off)
{
    const struct scn_object *o = (const struct scn_object *)rd_w(rd, off);
    uint32_t next = off + SCN_OBJ_W + scn_even(3u * o->nverts);
    if (!(o->flags & SCN_OBJ_BOX))
        for (unsigned k = 0; k < o->nfaces; k++)
            next += scn_even(SCN_PFACE_W + rd_w(rd, next)[SCN_PLANE_W]);
    return next;
}

static void rd_tables(struct scn_rd *rd)
{
    uint32_t tmpl = 0;
    if (rd->nboxes) {
        tmpl = rd_append(rd, 24);
        uint16_t *w = rd_w(rd, tmpl);
        for (int k = 0; k < 6; k++)
            for (int i = 0; i < 4; i++)
                w[4 * k + i] = scn_box_faces[k][i];
    }
    uint32_t tab = rd_append(rd, rd->nobjects);
    uint32_t off = (uint32_t)SCN_HDR_W + (uint32_t)rd->nlamps * SCN_LAMP_W;
    for (unsigned i = 0; i < rd->nobjects; i++) {
        rd_w(rd, tab)[i] = (core_ix)(rd->blk + off);
        off = rd_next_object(rd, off);
    }
    rd_pad(rd);
    uint32_t faces = rd_append(rd, (uint32_t)rd->nfaces * SCN_FACE_W);
    struct scn_face *fr = (struct scn_face *)rd_w(rd, faces);
    for (unsigned i = 0; i < rd->nobjects; i++) {
        uint32_t oo = rd_w(rd, tab)[i] - rd->blk;
        const struct scn_object *o = (const struct scn_object *)rd_w(rd, oo);
        uint32_t fo = oo + SCN_OBJ_W + scn_even(3u * o->nverts);
        for (unsigned k = 0; k < o->nfaces; k++) {
            struct scn_face *f = &fr[o->first_face + k];
            uint32_t here = faces + (uint32_t)(o->first_face + k) * SCN_FACE_W;
            f->object = (uint16_t)i;
            if (o->flags & SCN_OBJ_BOX) {
                f->nverts = 4;
                f->vback = (uint16_t)(here - (tmpl + 4 * k));
            } else {
                f->nverts = rd_w(rd, fo)[SCN_PLANE_W];
                f->vback = (uint16_t)(here - (fo + SCN_PFACE_W));
                fo += scn_even(SCN_PFACE_W + f->nverts);
            }
        }
    }
    struct scn_scene *sc = (struct scn_scene *)rd_w(rd, 0);
    sc->nlamps = rd->nlamps;
    sc->nobjects = rd->nobjects;
    sc->nfaces = rd->nfaces;
    sc->lamps = rd->nlamps ? (core_ix)(rd->blk + SCN_HDR_W) : CORE_NIL;
    sc->objects = rd->nobjects ? (core_ix)(rd->blk + tab) : CORE_NIL;
    sc->faces = rd->nfaces ? (core_ix)(rd->blk + faces) : CORE_NIL;
}

/* --- lamps within the resolution of a plane ------------------------------------ */

/* The name entry k (0 = the first name of the file: lamps, then objects). */
static const uint16_t *rd_name_entry(struct scn_rd *rd, unsigned k)
{
    const uint16_t *m = rd_w(rd, 0);
    uint32_t e = rd->names;
    for (unsigned i = rd->nlamps + rd->nobjects - 1u; i > k; i--)
        e += SCN_NAME_HDR_W + ((m[e] & 31u) + 1) / 2;
    return m + e;
}

static void rd_con_name(const uint16_t *e)
{
    char s[SCN_NAME_MAX + 1];
    unsigned len = e[0] & 31u;
    for (unsigned i = 0; i < len; i++)
        s[i] = (char)(e[SCN_NAME_HDR_W + i / 2] >> (8 * (i & 1)));
    s[len] = 0;
    con(s);
}

/* An end is uncertain when its true height over the plane may be below one
 * unit of 2^-16 mm: the held height h, less the slack its rounding leaves
 * (half a unit along each rounded coordinate, times the normal's component
 * there; rounded: its 3 bits of scn_lamp.rounded), is below one unit,
 * except for an exact zero that no rounding can have moved. */
static int rd_uncertain(int64_t h, unsigned rounded, const struct fx_vec *n)
{
    const int32_t *nv = &n->x;
    int64_t slack = 0;
    for (int k = 0; k < 3; k++)
        if (rounded & (1u << k))
            slack += (nv[k] < 0 ? -(int64_t)nv[k] : nv[k]) / 2;
    if (h == 0 && slack == 0)
        return 0;
    return h > -(((int64_t)1 << 30) + slack) && h < ((int64_t)1 << 30) + slack;
}

/* Warn (once per lamp, with the count of further faces) where a lamp end
 * lies within 2^-16 mm of a face's plane: which side it is on, and the
 * light that face gets near it, are then below the resolution lamps are
 * held to. */
static void rd_near_planes(struct scn_rd *rd)
{
    struct fw *fw = rd->fw;
    for (unsigned l = 0; l < rd->nlamps; l++) {
        const struct scn_lamp *la = scn_lamp(fw, l);
        unsigned hits = 0, first = 0;
        for (unsigned f = 0; f < rd->nfaces; f++) {
            struct scn_plane pl;
            struct fx_vec v0;
            scn_plane(fw, f, &pl);
            scn_plane_point(fw, f, &v0);
            if (rd_uncertain(fx_height(&pl.n, &la->f1, &v0), la->rounded & 7u, &pl.n) ||
                rd_uncertain(fx_height(&pl.n, &la->f2, &v0), la->rounded >> 3, &pl.n)) {
                if (!hits)
                    first = f;
                hits++;
            }
        }
        if (!hits)
            continue;
        const uint16_t *le = rd_name_entry(rd, l);
        unsigned ob = scn_face(fw, first)->object;
        const uint16_t *oe = rd_name_entry(rd, rd->nlamps + ob);
        lex_note_begin(&rd->lx, (uint32_t)le[1] | (uint32_t)le[2] << 16, le[3]);
        con("warning: lamp '");
        rd_con_name(le);
        con("' lies within 2^-16 mm (15 nm) of the plane of face ");
        conu(first - scn_object(fw, ob)->first_face + 1);
        con(" of '");
        rd_con_name(oe);
        con("' (line ");
        conu((uint32_t)oe[1] | (uint32_t)oe[2] << 16);
        con(")");
        if (hits > 1) {
            con(" and of ");
            conu(hits - 1);
            con(" more face");
            con(hits > 2 ? "s" : "");
        }
        con(": below the resolution lamps are held to, the light it gives there is uncertain\n");
    }
}

/* --- the reader ----------------------------------------------------------------- */

/* The reader's state, and the scene block with its header's defaults. */
static void rd_start(struct fw *fw, struct scn_rd *rd)
{
    rd->fw = fw;
    rd->stage = ST_HEADER;
    rd->last_kw[0] = 0;
    rd->rounded = 0;
    rd->poly = rd->poly_faces = 0;
    rd->poly_name[0] = 0;
    rd->nlamps = rd->nobjects = rd->nfaces = rd->nboxes = 0;
    rd->blk = core_alloc(&fw->core, CORE_SCENE, SCN_GROW_CHUNK, "scene");
    rd->used = 0;
    rd->names = rd->cap = SCN_GROW_CHUNK;
    rd_append(rd, SCN_HDR_W);
    fw->scene = rd->blk;
    struct scn_scene *sc = (struct scn_scene *)rd_w(rd, 0);
    sc->eye.y = -10 * FX_LEN_ONE;
    sc->fov = 40 * FX_LEN_ONE;
    sc->exposure = 1000 * FX_LEN_ONE;
    sc->gamma = FX_LEN_ONE;
}

/* The first statement, 'senko 1'. */
static void rd_version(struct scn_rd *rd)
{
    struct lex *lx = &rd->lx;
    lex_skip_eols(lx);
    if (!lex_is(lx, "senko")) {
        rd_begin_tok(rd);
        if (lex_at_eof(lx)) {
            con("empty scene: the first statement must be 'senko 1'");
        } else {
            con("the first statement must be 'senko 1', found ");
            lex_put_token(lx);
        }
        lex_error_end();
    }
    lex_next(lx);
    int64_t version = rd_num(rd, 0, 0, "the format version 1");
    if (version != 1 || lx->inexact)
        lex_error_prev(lx, "unsupported format version (this reader knows 'senko 1')");
    rd_eol(rd, "senko");
    rd->last_kw[0] = 's', rd->last_kw[1] = 'e', rd->last_kw[2] = 'n', rd->last_kw[3] = 'k',
    rd->last_kw[4] = 'o', rd->last_kw[5] = 0;
}

core_ix scn_read(struct fw *fw)
{
    struct scn_rd rd_s, *rd = &rd_s;
    struct lex *lx = &rd->lx;
    rd_start(fw, rd);
    lex_open(lx, 0);
    rd_version(rd);
    for (;;) {
        lex_skip_eols(lx);
        if (lex_at_eof(lx))
            lex_error(lx, "missing 'end': the scene ends with an 'end' statement");
        if (rd->poly && lex_is(lx, "v")) {
            rd_vertex(rd);
            continue;
        }
        if (rd->poly && lex_is(lx, "f")) {
            rd_face(rd);
            continue;
        }
        int in_poly = rd->poly != 0;
        rd_finish_poly(rd);
        if (lex_is(lx, "end")) {
            /* SPEC's listing can be read two ways: 'end' closes the scene,
             * or it closes the polyhedron above it.  Take both: an 'end'
             * right after a polyhedron's faces that is followed by more
             * statements closed that polyhedron; otherwise it is the
             * scene's end. */
            if (!in_poly)
                break;
            lex_next(lx);
            rd_eol(rd, "end");
            lex_skip_eols(lx);
            if (lex_at_eof(lx))
                goto done;
            continue;
        }
        rd_statement(rd, (struct scn_scene *)rd_w(rd, 0));
    }
    rd_order(rd, ST_END);
    lex_next(lx);
    rd_eol(rd, "end");
    lex_skip_eols(lx);
    if (!lex_at_eof(lx)) {
        rd_begin_tok(rd);
        lex_put_token(lx);
        con(" after 'end': nothing may follow the scene's 'end'");
        lex_error_end();
    }
    goto tables;
done:
    rd_order(rd, ST_END);
tables:
    rd_tables(rd);
    rd_near_planes(rd);
    core_shrink(&fw->core, rd->blk, rd->used);
    if (rd->rounded) {
        lex_note_begin(lx, rd->round_line, rd->round_col);
        con("note: object coordinates rounded to whole millimetres (vertices are stored in mm)\n");
    }
    io_measure(HW_MK_OBJECTS, rd->nobjects);
    io_measure(HW_MK_FACES, rd->nfaces);
    io_measure(HW_MK_LAMPS, rd->nlamps);
    return rd->blk;
}

/* --- accessors ----------------------------------------------------------------- */

struct scn_scene *scn_get(struct fw *fw)
{
    return (struct scn_scene *)core_ptr(&fw->core, fw->scene);
}

struct scn_lamp *scn_lamp(struct fw *fw, unsigned i)
{
    return (struct scn_lamp *)core_ptr(&fw->core, scn_get(fw)->lamps) + i;
}

struct scn_object *scn_object(struct fw *fw, unsigned i)
{
    const core_ix *tab = (const core_ix *)core_ptr(&fw->core, scn_get(fw)->objects);
    return (struct scn_object *)core_ptr(&fw->core, tab[i]);
}

struct scn_face *scn_face(struct fw *fw, unsigned i)
{
    return (struct scn_face *)core_ptr(&fw->core, scn_get(fw)->faces) + i;
}

struct scn_vtx *scn_vertex(struct fw *fw, const struct scn_object *o, unsigned v)
{
    return (struct scn_vtx *)core_ptr(&fw->core, o->verts) + v;
}

/* mm * 65536 / 1000 = mm * 8192 / 125, rounded (never a tie: 125 is odd). */
static int32_t scn_mm_q16(int32_t mm)
{
    int64_t v = (int64_t)mm * 8192;
    return (int32_t)(v >= 0 ? (v + 62) / 125 : -((-v + 62) / 125));
}

void scn_vertex_m(struct fw *fw, const struct scn_object *o, unsigned v, struct fx_vec *out)
{
    const struct scn_vtx *p = scn_vertex(fw, o, v);
    out->x = scn_mm_q16(p->x);
    out->y = scn_mm_q16(p->y);
    out->z = scn_mm_q16(p->z);
}

void scn_plane_point(struct fw *fw, unsigned f, struct fx_vec *out)
{
    struct scn_face *fc = scn_face(fw, f);
    const struct scn_vtx *v = scn_vertex(fw, scn_object(fw, fc->object), scn_face_verts(fc)[0]);
    out->x = (int32_t)v->x * 65536;
    out->y = (int32_t)v->y * 65536;
    out->z = (int32_t)v->z * 65536;
}

void scn_plane(struct fw *fw, unsigned f, struct scn_plane *out)
{
    struct scn_face *fc = scn_face(fw, f);
    const struct scn_object *o = scn_object(fw, fc->object);
    if (o->flags & SCN_OBJ_BOX) {
        /* z max, z min, x max, x min, y max, y min: n = +-axis, d = n . corner */
        unsigned k = f - o->first_face;
        int32_t s = (k & 1u) ? -FX_UNIT_ONE : FX_UNIT_ONE;
        const struct scn_vtx *c = (k & 1u) ? &o->bmin : &o->bmax;
        out->n.x = out->n.y = out->n.z = 0;
        int32_t mm = k < 2 ? c->z : k < 4 ? c->x : c->y;
        if (k < 2)
            out->n.z = s;
        else if (k < 4)
            out->n.x = s;
        else
            out->n.y = s;
        out->d = scn_mm_q16((k & 1u) ? -mm : mm);
        return;
    }
    const struct scn_plane *p = (const struct scn_plane *)(scn_face_verts(fc) - SCN_PFACE_W);
    out->n.x = p->n.x;
    out->n.y = p->n.y;
    out->n.z = p->n.z;
    out->d = p->d;
}
