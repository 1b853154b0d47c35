/*
 * core.h -- the core allocator.  One allocator on the block of core the
 * machine hands over (words [hw_data_base(), hw_core_words())), in the
 * manner of a zone with lifetime tags.
 *
 * Lifetimes nest: SCENE (the whole run) outlives LAMP (eye-independent
 * per-lamp data: classes, shadow polyhedra) outlives FRAME (per-frame data:
 * loops, tables) outlives LINE (per-scan-line state).  Blocks are taken from
 * one stack in lifetime order: a block of lifetime L may be taken only while
 * no block of a shorter lifetime is held; core_release(L) frees every block
 * of lifetime L and shorter.  So "free by lifetime" costs nothing and core
 * never fragments.
 *
 * Every block starts on an even word (so 32-bit fields are aligned) and is
 * preceded by a CORE_HDR_WORDS-word header (its size as asked; its lifetime
 * and a check pattern), so core_check() can walk every block; see core.c for
 * the layout and the invariants it verifies.  A block holds at most
 * CORE_BLOCK_MAX words.
 *
 * Word index 0 is never a block (it lies below hw_data_base()), so 0 is
 * the null index (CORE_NIL).
 *
 * Exhaustion is a machine-level fault: the allocator records its
 * measurements (core_report, and the failed request) and prints
 * "core exhausted: <what> needs N words, M available (core K words)"
 * on the console and halts with HW_HALT_CORE.  It never returns failure.
 */
#ifndef SENKO_CORE_H
#define SENKO_CORE_H

#include <stdint.h>

typedef uint16_t core_ix; /* a word index into core */
#define CORE_NIL ((core_ix)0)

enum core_life {
    CORE_SCENE = 0,
    CORE_LAMP = 1,
    CORE_FRAME = 2,
    CORE_LINE = 3,
    CORE_NLIFE = 4
};

/* The allocator's state.  Lives inside the firmware's state struct. */
struct core {
    uint16_t *mem;       /* base of core (hw_core()) */
    uint32_t words;      /* total core words */
    uint32_t base;       /* first word of data: hw_data_base(), made even */
    uint32_t top;        /* first free word */
    uint32_t life_start[CORE_NLIFE]; /* where each lifetime's blocks begin */
    uint32_t peak;       /* high-water mark of top - base */
    uint32_t life_peak[CORE_NLIFE];  /* most words each lifetime held at once */
    uint32_t last;       /* index of the most recent block's header, 0 if none */
    uint32_t life_last[CORE_NLIFE]; /* newest block header of each lifetime, 0 if none */
};

#define CORE_HDR_WORDS 2       /* header words before every block */
#define CORE_BLOCK_MAX 65532u  /* largest block (16-bit size, 16-bit space) */
#define CORE_STACK_MIN 2       /* least data base: word 0 is never a block */

/* core_check() results: 0, or the first broken invariant. */
enum core_err {
    CORE_OK = 0,
    CORE_ERR_BOUNDS = -1,   /* base/top/words out of order or odd */
    CORE_ERR_LIFE_START = -2, /* life_start not monotone within [base, top] */
    CORE_ERR_HEADER = -3,   /* a block header's check pattern is broken */
    CORE_ERR_SIZE = -4,     /* a block runs past top */
    CORE_ERR_LIFE = -5,     /* block lifetimes not monotone, or a block outside
                               its lifetime's region */
    CORE_ERR_LAST = -6,     /* last / life_last do not name the newest blocks */
    CORE_ERR_PEAK = -7      /* peak or a lifetime peak below what is held */
};

/* Who: fw_main, once.  Takes over core words [data_base, words): above the
 * stack (and, on the 68020, the image) -- hw_data_base(). */
void core_init(struct core *c, uint16_t *mem, uint32_t words, uint32_t data_base);

/* Take `words` words of lifetime `life`; `what` names the use for the
 * exhaustion message.  Returns the block's first word index (even), its
 * contents zeroed.  Halts with HW_HALT_CORE when core is exhausted, and with
 * HW_HALT_BUG when a longer lifetime is asked for while a shorter one is
 * held. */
core_ix core_alloc(struct core *c, enum core_life life, uint32_t words, const char *what);

/* Extend the most recent block by `more` words (zeroed); halts like
 * core_alloc.  For readers that learn a size as they go. */
void core_grow(struct core *c, core_ix block, uint32_t more, const char *what);

/* Give back the unused tail of the most recent block, keeping `words`
 * (at most its size; halts with HW_HALT_BUG otherwise). */
void core_shrink(struct core *c, core_ix block, uint32_t words);

/* Free every block of lifetime `life` and of all shorter lifetimes. */
void core_release(struct core *c, enum core_life life);

/* Words a block holds (as asked for). */
uint32_t core_size(const struct core *c, core_ix block);

/* Words still free (a new block also costs CORE_HDR_WORDS and rounding). */
uint32_t core_free_words(const struct core *c);

/* Who: fw_main at the end of a run, and the allocator itself when core is
 * exhausted.  Records the high-water mark (HW_MK_HEAP_PEAK) and each
 * lifetime's peak (HW_MK_CORE_SCENE .. HW_MK_CORE_LINE) on the front panel.
 * Exhaustion also records the failed request (HW_MK_CORE_NEED: words,
 * header included) and what was free (HW_MK_CORE_FREE), before it halts. */
void core_report(const struct core *c);

/* Walk every block and check the invariants; returns 0 when consistent,
 * else a negative code naming the first broken invariant (see core.c). */
int core_check(const struct core *c);

/* Native pointer to a block's words, for the code that works on it.  Such
 * pointers live only in registers and on the stack, never in core data. */
static inline void *core_ptr(const struct core *c, core_ix ix)
{
    return (void *)(c->mem + ix);
}

#endif
