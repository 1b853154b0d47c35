/*
 * core.c -- the lifetime-stack allocator (see core.h).
 *
 * Core words [base, words) hold one stack of blocks, base = the stack
 * reservation rounded up to even.  Every block is
 *     header word 0: size in words, as asked (<= CORE_BLOCK_MAX)
 *     header word 1: lifetime (bits 0-1) | check pattern of (index, size)
 *     the block's words, then one pad word when the size is odd
 * so headers and blocks start on even words.  Invariants (core_check):
 *   - base >= CORE_STACK_MIN, base <= top <= words, base and top even;
 *   - walking headers from base by HDR + even(size) lands exactly on top,
 *     every header's check pattern matches;
 *   - lifetimes never decrease along the walk, and the blocks of lifetime l
 *     are exactly those in [life_start[l], life_start[l+1]) (top for the
 *     last), each life_start on a header boundary, life_start[0] = base;
 *   - last is the newest block (the one ending at top), life_last[l] the
 *     newest of lifetime l (0 when none);
 *   - peak >= top - base, life_peak[l] >= the words lifetime l holds
 *     (headers and padding included: what it costs in core).
 * Only the newest block can grow or shrink; releasing a lifetime is
 * resetting top.
 */
#include "core.h"
#include "hw.h"
#include "io.h"

#define CORE_TAG_SEED 0x5E4Bu
#define CORE_ADDR_LIMIT 65536u /* 16-bit word indices */

/* a char table, not a pointer table: pointers would need relocated data */
static const char core_life_name[CORE_NLIFE][6] = {"SCENE", "LAMP", "FRAME", "LINE"};

static uint32_t core_even(uint32_t w)
{
    return (w + 1u) & ~1u;
}

static uint16_t core_tag(uint32_t h, uint32_t size, unsigned life)
{
    uint32_t t = (CORE_TAG_SEED ^ size ^ (h >> 1) ^ (size << 7)) & 0x3FFFu;
    return (uint16_t)(t << 2 | (life & 3u));
}

static uint32_t core_life_end(const struct core *c, unsigned life)
{
    return life + 1 < CORE_NLIFE ? c->life_start[life + 1] : c->top;
}

/* "core: <what>: <msg>" and halt: the firmware broke the allocator's rules. */
static void core_bug(const char *what, const char *msg)
{
    io_puts(IO_CONSOLE, "core: ");
    io_puts(IO_CONSOLE, what);
    io_puts(IO_CONSOLE, ": ");
    io_puts(IO_CONSOLE, msg);
    io_putc(IO_CONSOLE, '\n');
    hw_halt(HW_HALT_BUG);
}

_Static_assert(HW_MK_CORE_LINE == HW_MK_CORE_SCENE + CORE_LINE, "lifetime keys in order");

void core_report(const struct core *c)
{
    io_measure(HW_MK_HEAP_PEAK, c->peak);
    for (unsigned l = 0; l < CORE_NLIFE; l++)
        io_measure((uint16_t)(HW_MK_CORE_SCENE + l), c->life_peak[l]);
}

/* The run dies here: the measurements first (the high-water mark reached,
 * the request that did not fit), then the message. */
static void core_exhausted(const struct core *c, const char *what, uint32_t need)
{
    core_report(c);
    io_measure(HW_MK_CORE_NEED, need);
    io_measure(HW_MK_CORE_FREE, core_free_words(c));
    io_puts(IO_CONSOLE, "core exhausted: ");
    io_puts(IO_CONSOLE, what);
    io_puts(IO_CONSOLE, " needs ");
    io_putu(IO_CONSOLE, need);
    io_puts(IO_CONSOLE, " words, ");
    io_putu(IO_CONSOLE, core_free_words(c));
    io_puts(IO_CONSOLE, " available (core ");
    io_putu(IO_CONSOLE, c->words);
    io_puts(IO_CONSOLE, " words)\n");
    hw_halt(HW_HALT_CORE);
}

/* After top moved: regions of lifetimes shorter than `life` are empty at
 * top; peaks follow. */
static void core_moved(struct core *c, unsigned life)
{
    for (unsigned l = life + 1; l < CORE_NLIFE; l++)
        c->life_start[l] = c->top;
    if (c->top - c->base > c->peak)
        c->peak = c->top - c->base;
    uint32_t held = c->top - c->life_start[life];
    if (held > c->life_peak[life])
        c->life_peak[life] = held;
}

void core_init(struct core *c, uint16_t *mem, uint32_t words, uint32_t data_base)
{
    if (data_base < CORE_STACK_MIN || words > CORE_ADDR_LIMIT || data_base > words) {
        io_puts(IO_CONSOLE, "core: bad machine settings: core ");
        io_putu(IO_CONSOLE, words);
        io_puts(IO_CONSOLE, " words, data from word ");
        io_putu(IO_CONSOLE, data_base);
        io_putc(IO_CONSOLE, '\n');
        hw_halt(HW_HALT_USAGE);
    }
    c->mem = mem;
    c->words = words;
    c->base = core_even(data_base);
    if (c->base > words)
        c->base = words & ~1u;
    c->top = c->base;
    c->peak = 0;
    c->last = 0;
    for (unsigned l = 0; l < CORE_NLIFE; l++) {
        c->life_start[l] = c->base;
        c->life_peak[l] = 0;
        c->life_last[l] = 0;
    }
}

core_ix core_alloc(struct core *c, enum core_life life, uint32_t words, const char *what)
{
    if ((unsigned)life >= CORE_NLIFE)
        core_bug(what, "no such lifetime");
    for (unsigned l = CORE_NLIFE - 1; l > (unsigned)life; l--)
        if (c->life_last[l]) {
            io_puts(IO_CONSOLE, "core: lifetime order violated: ");
            io_puts(IO_CONSOLE, what);
            io_puts(IO_CONSOLE, " asks for ");
            io_puts(IO_CONSOLE, core_life_name[life]);
            io_puts(IO_CONSOLE, " while ");
            io_puts(IO_CONSOLE, core_life_name[l]);
            io_puts(IO_CONSOLE, " blocks are held\n");
            hw_halt(HW_HALT_BUG);
        }
    if (words > CORE_BLOCK_MAX)
        core_exhausted(c, what, words);
    uint32_t need = CORE_HDR_WORDS + core_even(words);
    uint32_t h = c->top;
    if (need > core_free_words(c) || h + CORE_HDR_WORDS >= CORE_ADDR_LIMIT)
        core_exhausted(c, what, need);
    uint16_t *m = c->mem;
    m[h] = (uint16_t)words;
    m[h + 1] = core_tag(h, words, life);
    /* zeroed, four words at a time where aligned (the pass 2 line: 1 k
     * words a row) */
    uint16_t *z = m + h + CORE_HDR_WORDS, *ze = m + h + need;
    while (z < ze && ((uintptr_t)z & 7))
        *z++ = 0;
    for (; ze - z >= 4; z += 4)
        *(uint64_t *)(void *)z = 0;
    while (z < ze)
        *z++ = 0;
    c->top = h + need;
    c->last = h;
    c->life_last[life] = h;
    core_moved(c, life);
    return (core_ix)(h + CORE_HDR_WORDS);
}

/* The header of `block`, which must be the newest block. */
static uint32_t core_newest(const struct core *c, core_ix block, const char *what)
{
    uint32_t h = (uint32_t)block - CORE_HDR_WORDS;
    if (block < CORE_HDR_WORDS || c->last == 0 || h != c->last)
        core_bug(what, "resizing a block that is not the newest");
    return h;
}

void core_grow(struct core *c, core_ix block, uint32_t more, const char *what)
{
    uint32_t h = core_newest(c, block, what);
    uint16_t *m = c->mem;
    uint32_t size = m[h];
    unsigned life = m[h + 1] & 3u;
    if (more > CORE_BLOCK_MAX - size)
        core_exhausted(c, what, more);
    uint32_t nsize = size + more;
    uint32_t ntop = h + CORE_HDR_WORDS + core_even(nsize);
    if (ntop > c->top && ntop - c->top > core_free_words(c))
        core_exhausted(c, what, ntop - c->top);
    for (uint32_t i = block + size; i < ntop; i++)
        m[i] = 0;
    m[h] = (uint16_t)nsize;
    m[h + 1] = core_tag(h, nsize, life);
    c->top = ntop;
    core_moved(c, life);
}

void core_shrink(struct core *c, core_ix block, uint32_t words)
{
    uint32_t h = core_newest(c, block, "core_shrink");
    uint16_t *m = c->mem;
    unsigned life = m[h + 1] & 3u;
    if (words > m[h])
        core_bug("core_shrink", "keeping more words than the block holds");
    m[h] = (uint16_t)words;
    m[h + 1] = core_tag(h, words, life);
    c->top = h + CORE_HDR_WORDS + core_even(words);
    core_moved(c, life);
}

void core_release(struct core *c, enum core_life life)
{
    if ((unsigned)life >= CORE_NLIFE)
        core_bug("core_release", "no such lifetime");
    c->top = c->life_start[life];
    for (unsigned l = life; l < CORE_NLIFE; l++) {
        c->life_start[l] = c->top;
        c->life_last[l] = 0;
    }
    c->last = 0;
    for (unsigned l = life; l-- > 0;)
        if (c->life_last[l]) {
            c->last = c->life_last[l];
            break;
        }
}

uint32_t core_size(const struct core *c, core_ix block)
{
    return c->mem[block - CORE_HDR_WORDS];
}

uint32_t core_free_words(const struct core *c)
{
    return c->words - c->top;
}

int core_check(const struct core *c)
{
    if (c->base < CORE_STACK_MIN || (c->base & 1u) || c->top < c->base || c->top > c->words ||
        (c->top & 1u) || c->words > CORE_ADDR_LIMIT)
        return CORE_ERR_BOUNDS;
    if (c->life_start[0] != c->base)
        return CORE_ERR_LIFE_START;
    for (unsigned l = 0; l < CORE_NLIFE; l++)
        if (c->life_start[l] > core_life_end(c, l) || (c->life_start[l] & 1u))
            return CORE_ERR_LIFE_START;
    const uint16_t *m = c->mem;
    uint32_t newest[CORE_NLIFE] = {0};
    uint32_t seen = 0;
    unsigned prev = 0;
    for (uint32_t h = c->base; h < c->top;) {
        if (h + CORE_HDR_WORDS > c->top)
            return CORE_ERR_SIZE;
        uint32_t size = m[h];
        unsigned life = m[h + 1] & 3u;
        if (m[h + 1] != core_tag(h, size, life))
            return CORE_ERR_HEADER;
        uint32_t next = h + CORE_HDR_WORDS + core_even(size);
        if (size > CORE_BLOCK_MAX || next > c->top)
            return CORE_ERR_SIZE;
        if (life < prev || h < c->life_start[life] || h >= core_life_end(c, life))
            return CORE_ERR_LIFE;
        for (unsigned l = 0; l < CORE_NLIFE; l++)
            if (c->life_start[l] > h && c->life_start[l] < next)
                return CORE_ERR_LIFE_START;
        newest[life] = h;
        seen = h;
        prev = life;
        h = next;
    }
    if (seen != c->last)
        return CORE_ERR_LAST;
    for (unsigned l = 0; l < CORE_NLIFE; l++)
        if (newest[l] != c->life_last[l])
            return CORE_ERR_LAST;
    if (c->peak < c->top - c->base || c->peak > c->words - c->base)
        return CORE_ERR_PEAK;
    for (unsigned l = 0; l < CORE_NLIFE; l++)
        if (c->life_peak[l] < core_life_end(c, l) - c->life_start[l])
            return CORE_ERR_PEAK;
    return CORE_OK;
}
