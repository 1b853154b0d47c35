/*
 * lex.c -- tokenizer over the tape reader (see lex.h).
 *
 * Invariants: lx->ch is the byte after the current token (one byte of
 * lookahead; the tape cannot be rewound), at (line, col).  A LEX_NUMBER
 * token holds its digits without leading zeros: |value| = 0.d0 d1 ... x
 * 10^point, ndig <= LEX_DIGITS_MAX (digits beyond are dropped: they cannot
 * change the rounding of any value that fits, see lex_value), and
 * |point| <= LEX_POINT_MAX (saturated).
 */
#include "lex.h"
#include "hw.h"
#include "io.h"

#define LEX_POINT_MAX 100000 /* |decimal exponent| saturates here: 1e100000 overflows
                                anything, 1e-100000 rounds to 0 in any format */
#define LEX_NAME_LABEL_MAX 255 /* label characters printed at most */

static void lex_getc(struct lex *lx)
{
    if (lx->ch == '\n') {
        lx->line++;
        lx->col = 1;
    } else if (lx->ch != HW_RDR_EOF) {
        lx->col++;
    }
    if (lx->ch != HW_RDR_EOF)
        lx->ch = hw_in(HW_RDR_DATA);
}

static int lex_letter(uint16_t c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

static int lex_digit(uint16_t c)
{
    return c >= '0' && c <= '9';
}

/* Blanks between tokens: space, tab, CR, form feed, vertical tab. */
static int lex_blank(uint16_t c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

static int lex_delim(uint16_t c)
{
    return lex_blank(c) || c == '\n' || c == '#' || c == HW_RDR_EOF;
}

void lex_open(struct lex *lx, unsigned unit)
{
    lx->unit = (uint8_t)unit;
    hw_out(HW_RDR_UNIT, (uint16_t)unit);
    lx->line = 1;
    lx->col = 1;
    lx->pline = lx->pcol = 1;
    lx->ch = hw_in(HW_RDR_DATA);
    lx->kind = LEX_EOL;
    lex_next(lx);
    lx->pline = lx->tline;
    lx->pcol = lx->tcol;
}

/* --- errors ------------------------------------------------------------ */

void lex_error_begin(const struct lex *lx, uint32_t line, uint32_t col)
{
    hw_out(HW_RDR_UNIT, lx->unit); /* rewinds the label */
    for (int i = 0; i < LEX_NAME_LABEL_MAX; i++) {
        uint16_t c = hw_in(HW_RDR_NAME);
        if (c == 0)
            break;
        io_putc(IO_CONSOLE, (char)c);
    }
    io_putc(IO_CONSOLE, ':');
    io_putu(IO_CONSOLE, line);
    io_putc(IO_CONSOLE, ':');
    io_putu(IO_CONSOLE, col);
    io_puts(IO_CONSOLE, ": ");
}

void lex_error_end(void)
{
    io_putc(IO_CONSOLE, '\n');
    hw_halt(HW_HALT_SCENE);
}

void lex_error_at(const struct lex *lx, uint32_t line, uint32_t col, const char *msg)
{
    lex_error_begin(lx, line, col);
    io_puts(IO_CONSOLE, msg);
    lex_error_end();
}

void lex_error(const struct lex *lx, const char *msg)
{
    lex_error_at(lx, lx->tline, lx->tcol, msg);
}

void lex_error_prev(const struct lex *lx, const char *msg)
{
    lex_error_at(lx, lx->pline, lx->pcol, msg);
}

static void lex_put_char(uint16_t c)
{
    if (c >= 0x21 && c < 0x7F) {
        io_putc(IO_CONSOLE, '\'');
        io_putc(IO_CONSOLE, (char)c);
        io_putc(IO_CONSOLE, '\'');
    } else {
        static const char hex[] = "0123456789abcdef";
        io_puts(IO_CONSOLE, "byte 0x");
        io_putc(IO_CONSOLE, hex[(c >> 4) & 15]);
        io_putc(IO_CONSOLE, hex[c & 15]);
    }
}

/* "<msg> <char>" at (line, col) and halt. */
static void lex_bad_char(const struct lex *lx, uint32_t line, uint32_t col, const char *msg)
{
    lex_error_begin(lx, line, col);
    io_puts(IO_CONSOLE, msg);
    lex_put_char(lx->ch);
    lex_error_end();
}

void lex_put_token(const struct lex *lx)
{
    switch (lx->kind) {
    case LEX_WORD:
        io_putc(IO_CONSOLE, '\'');
        io_puts(IO_CONSOLE, lx->text);
        io_putc(IO_CONSOLE, '\'');
        break;
    case LEX_NUMBER:
        io_puts(IO_CONSOLE, "a number");
        break;
    case LEX_EOL:
        io_puts(IO_CONSOLE, "end of line");
        break;
    default:
        io_puts(IO_CONSOLE, "end of file");
        break;
    }
}

/* --- tokens -------------------------------------------------------------- */

static int32_t lex_sat_add(int32_t a, int32_t b)
{
    int32_t s = a + b; /* both within +-2*LEX_POINT_MAX: no overflow */
    return s > LEX_POINT_MAX ? LEX_POINT_MAX : s < -LEX_POINT_MAX ? -LEX_POINT_MAX : s;
}

static void lex_number(struct lex *lx)
{
    lx->kind = LEX_NUMBER;
    lx->neg = 0;
    lx->ndig = 0;
    lx->dropped = 0;
    lx->point = 0;
    if (lx->ch == '-' || lx->ch == '+') {
        lx->neg = lx->ch == '-';
        lex_getc(lx);
    }
    int mantissa = 0;
    while (lex_digit(lx->ch)) {
        mantissa = 1;
        uint8_t d = (uint8_t)(lx->ch - '0');
        if (lx->ndig || d) {
            if (lx->ndig < LEX_DIGITS_MAX)
                lx->dig[lx->ndig++] = d;
            else if (d)
                lx->dropped = 1;
            lx->point = lex_sat_add(lx->point, 1);
        }
        lex_getc(lx);
    }
    if (lx->ch == '.') {
        lex_getc(lx);
        while (lex_digit(lx->ch)) {
            mantissa = 1;
            uint8_t d = (uint8_t)(lx->ch - '0');
            if (lx->ndig) {
                if (lx->ndig < LEX_DIGITS_MAX)
                    lx->dig[lx->ndig++] = d;
                else if (d)
                    lx->dropped = 1;
            } else if (d) {
                lx->dig[lx->ndig++] = d;
            } else {
                lx->point = lex_sat_add(lx->point, -1);
            }
            lex_getc(lx);
        }
    }
    if (!mantissa) {
        if (lex_delim(lx->ch))
            lex_error(lx, "malformed number: no digits");
        lex_bad_char(lx, lx->tline, lx->tcol, "malformed number: unexpected ");
    }
    if (lx->ch == 'e' || lx->ch == 'E') {
        lex_getc(lx);
        int eneg = 0;
        if (lx->ch == '-' || lx->ch == '+') {
            eneg = lx->ch == '-';
            lex_getc(lx);
        }
        if (!lex_digit(lx->ch))
            lex_error(lx, "malformed number: no digits in the exponent");
        int32_t e = 0;
        while (lex_digit(lx->ch)) {
            e = lex_sat_add(e * 10 > LEX_POINT_MAX ? LEX_POINT_MAX : e * 10,
                            (int32_t)(lx->ch - '0'));
            lex_getc(lx);
        }
        lx->point = lex_sat_add(lx->point, eneg ? -e : e);
    }
    if (!lex_delim(lx->ch)) {
        if (!lex_letter(lx->ch) && lx->ch != '_')
            lex_bad_char(lx, lx->tline, lx->tcol, "malformed number: unexpected ");
        lex_error_begin(lx, lx->tline, lx->tcol);
        io_puts(IO_CONSOLE, "malformed number: unexpected ");
        lex_put_char(lx->ch);
        io_puts(IO_CONSOLE, " (a name starts with a letter)");
        lex_error_end();
    }
}

static void lex_word(struct lex *lx)
{
    lx->kind = LEX_WORD;
    lx->len = 0;
    while (lex_letter(lx->ch) || lex_digit(lx->ch) || lx->ch == '_' || lx->ch == '-') {
        if (lx->len == LEX_NAME_MAX)
            lex_error(lx, "name too long (at most 31 characters)");
        lx->text[lx->len++] = (char)lx->ch;
        lex_getc(lx);
    }
    lx->text[lx->len] = 0;
    if (!lex_delim(lx->ch))
        lex_bad_char(lx, lx->line, lx->col,
                     "a name has only letters, digits, '_' and '-': unexpected ");
}

void lex_next(struct lex *lx)
{
    lx->pline = lx->tline;
    lx->pcol = lx->tcol;
    for (;;) {
        while (lex_blank(lx->ch))
            lex_getc(lx);
        if (lx->ch != '#')
            break;
        while (lx->ch != '\n' && lx->ch != HW_RDR_EOF)
            lex_getc(lx);
    }
    lx->tline = lx->line;
    lx->tcol = lx->col;
    uint16_t c = lx->ch;
    if (c == HW_RDR_EOF) {
        lx->kind = LEX_EOF;
    } else if (c == '\n') {
        lx->kind = LEX_EOL;
        lex_getc(lx);
    } else if (lex_letter(c)) {
        lex_word(lx);
    } else if (lex_digit(c) || c == '-' || c == '+' || c == '.') {
        lex_number(lx);
    } else {
        lex_bad_char(lx, lx->line, lx->col, "unexpected character ");
    }
}

int lex_is(const struct lex *lx, const char *w)
{
    if (lx->kind != LEX_WORD)
        return 0;
    const char *t = lx->text;
    while (*t && *t == *w)
        t++, w++;
    return *t == *w;
}

void lex_skip_eols(struct lex *lx)
{
    while (lx->kind == LEX_EOL)
        lex_next(lx);
}

/* --- numbers ------------------------------------------------------------- */

/* Double the decimal fraction 0.f[0] f[1] ... f[n-1]; returns the carry
 * out of the units place (0 or 1). */
static unsigned lex_double(uint8_t *f, int n)
{
    unsigned carry = 0;
    for (int i = n - 1; i >= 0; i--) {
        unsigned d = 2u * f[i] + carry;
        carry = d >= 10;
        f[i] = (uint8_t)(carry ? d - 10 : d);
    }
    return carry;
}

/*
 * Exactness: the result is floor(x) + (frac(x) >= 1/2) for x = |value| *
 * 2^bin * 10^dec.  x's integer part is exact (at most 19 decimal digits,
 * else overflow).  The midpoints (k + 1/2) 2^-bin that decide the rounding
 * have at most bin + 1 fractional digits, and the window keeps all digits
 * down to 10^-LEX_FRAC_MAX > bin + 1 places (digits dropped beyond the
 * window or beyond LEX_DIGITS_MAX lie below that place for every value that
 * does not overflow), so truncating them never moves x across a midpoint.
 */
int64_t lex_value(struct lex *lx, int bin, int dec)
{
    lx->inexact = 0;
    lx->overflow = 0;
    if (lx->ndig == 0)
        return 0;
    int32_t p = lx->point + dec; /* |value * 10^dec| = 0.DIGITS x 10^p */
    if (p > 19) {
        lx->overflow = 1;
        return lx->neg ? -LEX_VALUE_MAX : LEX_VALUE_MAX;
    }
    uint64_t ip = 0;
    int i = 0;
    for (; i < p; i++)
        ip = ip * 10u + (i < lx->ndig ? lx->dig[i] : 0u);
    uint8_t f[LEX_FRAC_MAX];
    int nf = 0;
    int sticky = lx->dropped;
    for (int32_t z = p; z < 0 && nf < LEX_FRAC_MAX; z++)
        f[nf++] = 0;
    if (p < -LEX_FRAC_MAX)
        sticky = 1; /* all digits are below the window */
    for (; i < lx->ndig; i++) {
        if (nf < LEX_FRAC_MAX)
            f[nf++] = lx->dig[i];
        else if (lx->dig[i])
            sticky = 1;
    }
    while (nf > 0 && f[nf - 1] == 0)
        nf--;
    for (int b = 0; b < bin; b++) {
        if (ip > (uint64_t)LEX_VALUE_MAX) {
            lx->overflow = 1;
            return lx->neg ? -LEX_VALUE_MAX : LEX_VALUE_MAX;
        }
        ip = 2u * ip + lex_double(f, nf);
        while (nf > 0 && f[nf - 1] == 0)
            nf--;
    }
    unsigned half = lex_double(f, nf);
    while (nf > 0 && f[nf - 1] == 0)
        nf--;
    if (half || nf || sticky) /* half: |x| rounded up, so x itself if positive */
        lx->inexact = (uint8_t)(half ^ lx->neg ? LEX_ROUNDED_UP : LEX_ROUNDED_DOWN);
    ip += half;
    if (ip > (uint64_t)LEX_VALUE_MAX) {
        lx->overflow = 1;
        ip = (uint64_t)LEX_VALUE_MAX;
    }
    return lx->neg ? -(int64_t)ip : (int64_t)ip;
}

int64_t lex_next_number(struct lex *lx, int bin, int dec, const char *what)
{
    if (lx->kind != LEX_NUMBER) {
        lex_error_begin(lx, lx->tline, lx->tcol);
        io_puts(IO_CONSOLE, "expected ");
        io_puts(IO_CONSOLE, what);
        io_puts(IO_CONSOLE, " (a number), found ");
        lex_put_token(lx);
        lex_error_end();
    }
    int64_t v = lex_value(lx, bin, dec);
    uint8_t inexact = lx->inexact, overflow = lx->overflow;
    lex_next(lx);
    lx->inexact = inexact;
    lx->overflow = overflow;
    return v;
}

void lex_expect(struct lex *lx, const char *w)
{
    if (!lex_is(lx, w)) {
        lex_error_begin(lx, lx->tline, lx->tcol);
        io_puts(IO_CONSOLE, "expected '");
        io_puts(IO_CONSOLE, w);
        io_puts(IO_CONSOLE, "', found ");
        lex_put_token(lx);
        lex_error_end();
    }
    lex_next(lx);
}
