/*
 * lex.h -- the tokenizer over the paper-tape reader (hw.h HW_RDR_*), for the
 * scene reader (unit 0) and the lux meter's probe list (unit 1).
 *
 * The input is lines of tokens separated by blanks (space, tab, CR, FF, VT);
 * '#' starts a comment to the end of the line.  Tokens:
 *   LEX_WORD    a letter, then letters, digits, '_' or '-' (at most
 *               LEX_NAME_MAX characters): keywords and names alike;
 *   LEX_NUMBER  [+-] digits [. digits] [(e|E) [+-] digits], at least one
 *               mantissa digit ("-1.25", "3", "2e-1", ".5", "1e+3");
 *   LEX_EOL     the end of a line;   LEX_EOF  the end of the tape.
 * Anything else (a stray character, "1.2.3", a name too long) is an error.
 *
 * Numbers are kept as decimal digits and converted only when asked for, to
 * any fixed-point format round(value * 2^bin * 10^dec), EXACTLY rounded to
 * nearest, ties away from zero (no floating point: the decimal fraction is
 * doubled digit by digit).
 *
 * Errors print "FILE:LINE:COL: message" on the console (FILE is the tape's
 * label, HW_RDR_NAME) and halt with HW_HALT_SCENE.  Lines and columns count
 * from 1; a column counts bytes (a tab is one column).
 *
 * Usage (the lux meter):
 *     struct lex lx;
 *     lex_open(&lx, 1);
 *     for (lex_skip_eols(&lx); !lex_at_eof(&lx); lex_skip_eols(&lx)) {
 *         int64_t x = lex_next_number(&lx, 16, 0, "x");  // Q16.16
 *         ...
 *         if (!lex_at_eol(&lx)) lex_error(&lx, "expected end of line");
 *     }
 * The struct lives on the caller's stack (about 60 words); there is no other
 * state.
 */
#ifndef SENKO_LEX_H
#define SENKO_LEX_H

#include <stdint.h>

#define LEX_NAME_MAX 31     /* characters in a word */
#define LEX_DIGITS_MAX 50   /* significant digits kept (enough for exact
                               rounding of any value that fits, bin <= 32) */
#define LEX_FRAC_MAX 64     /* fractional digit window of the conversion */
#define LEX_VALUE_MAX ((int64_t)1 << 62) /* |converted value| saturates here */

enum lex_kind { LEX_EOF = 0, LEX_EOL = 1, LEX_WORD = 2, LEX_NUMBER = 3 };

/* lx->inexact: which way the last conversion rounded (so a caller can tell
 * a number just outside a representable bound from one just inside). */
#define LEX_ROUNDED_DOWN 1
#define LEX_ROUNDED_UP 2

struct lex {
    uint32_t line, col;   /* position of the lookahead character */
    uint32_t tline, tcol; /* position of the current token */
    uint32_t pline, pcol; /* position of the token consumed last */
    int32_t point;        /* number: |value| = 0.DIGITS x 10^point */
    uint16_t ch;          /* lookahead byte, or HW_RDR_EOF */
    uint8_t unit;         /* reader unit */
    uint8_t kind;         /* enum lex_kind of the current token */
    uint8_t len;          /* word: its length */
    uint8_t neg;          /* number: minus sign */
    uint8_t ndig;         /* number: significant digits kept */
    uint8_t inexact;      /* last conversion changed the value by rounding:
                             LEX_ROUNDED_DOWN (the result is below the
                             number) or LEX_ROUNDED_UP (above it); 0 exact */
    uint8_t overflow;     /* last conversion saturated */
    uint8_t dropped;      /* number: non-zero digits beyond LEX_DIGITS_MAX */
    char text[LEX_NAME_MAX + 1];  /* word: NUL-terminated */
    uint8_t dig[LEX_DIGITS_MAX];  /* number: significant digits, 0..9 */
};

/* Select reader unit `unit` and read its first token. */
void lex_open(struct lex *lx, unsigned unit);

/* Advance to the next token. */
void lex_next(struct lex *lx);

/* The current token. */
static inline int lex_at_eol(const struct lex *lx)
{
    return lx->kind == LEX_EOL || lx->kind == LEX_EOF;
}
static inline int lex_at_eof(const struct lex *lx)
{
    return lx->kind == LEX_EOF;
}
/* Whether the current token is the word `w`. */
int lex_is(const struct lex *lx, const char *w);

/* Skip LEX_EOL tokens (blank and comment lines). */
void lex_skip_eols(struct lex *lx);

/* Convert the current LEX_NUMBER token to round(value * 2^bin * 10^dec)
 * (0 <= bin <= 32, 0 <= dec <= 9), exact, ties away from zero; sets
 * lx->inexact and lx->overflow (then the result is +-LEX_VALUE_MAX). */
int64_t lex_value(struct lex *lx, int bin, int dec);

/* Take the current token as a number in that format and advance.  When it
 * is not a number: error "expected WHAT, found ...". */
int64_t lex_next_number(struct lex *lx, int bin, int dec, const char *what);

/* Take the current token as the word `w` and advance; else error
 * "expected 'W', found ...". */
void lex_expect(struct lex *lx, const char *w);

/* Errors.  lex_error reports at the current token, lex_error_prev at the
 * token consumed last, lex_error_at anywhere.  For longer messages:
 * lex_error_begin prints "FILE:LINE:COL: ", the caller prints the rest with
 * io_puts/io_putu, and lex_error_end ends the line and halts. */
void lex_error(const struct lex *lx, const char *msg) __attribute__((noreturn));
void lex_error_prev(const struct lex *lx, const char *msg) __attribute__((noreturn));
void lex_error_at(const struct lex *lx, uint32_t line, uint32_t col, const char *msg)
    __attribute__((noreturn));
void lex_error_begin(const struct lex *lx, uint32_t line, uint32_t col);
void lex_error_end(void) __attribute__((noreturn));
/* Print "FILE:LINE:COL: " without halting (notes). */
#define lex_note_begin lex_error_begin

/* Describe the current token on the console: 'word', "a number",
 * "end of line", "end of file". */
void lex_put_token(const struct lex *lx);

#endif
