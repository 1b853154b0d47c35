/*
 * machine.c -- core memory, the device list, port accesses and DMA, faults,
 * the run and its measurements: everything of the machine that is the
 * same whichever CPU runs the firmware (cpu_host.c, cpu_m68k.c).
 *
 * Invariants:
 *  - Core is one mapping: [low guard][core words, rounded up to a page]
 *    [high guard], both guards PROT_NONE, word 0 right above the low one.
 *    Words [0, image_words) hold the 68020's image (none on the host),
 *    [stack_lo, data_base) the stack (stack_lo = image_words), [data_base,
 *    core_words) the firmware's data.  On the 68020 core words are
 *    big-endian (core_be); the devices see host-order words (mach_core_get,
 *    mach_dma converts).
 *  - Every port access and every DMA word is one event, counted before the
 *    access (mach_tick), whichever CPU makes it.
 *  - Before the run every core word is painted (MACH_STACK_PAINT); after
 *    it, the lowest word of the stack that lost its paint gives the stack
 *    peak and the highest word of data that lost it heap_words_touched.
 *  - Exactly one machine runs at a time (mach_cur, for the host CPU's hw_*
 *    calls and signal handler); the firmware has no pointer to it.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "machine.h"

#if defined(__SANITIZE_ADDRESS__)
#define MACH_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MACH_ASAN 1
#endif
#endif
#ifdef MACH_ASAN
#include <sanitizer/asan_interface.h>
#endif

#define MACH_GUARD_BYTES (256u * 1024u) /* below word 0: deeper than any frame */

/* --- the standard devices ----------------------------------------------------
 * Every machine has these, in this order (which is also the order of their
 * halt, finish and close routines).  A front end may add more after
 * mach_create (mach_add_device: senko-emu's serial line, dev_serial.c). */
extern const struct mach_dev dev_console, dev_reader, dev_printer, dev_panel, dev_clock,
    dev_display;
static const struct mach_dev *const mach_std_devices[] = {
    &dev_console, &dev_reader, &dev_printer, &dev_panel, &dev_clock, &dev_display, NULL};

struct machine *mach_cur;

/* --- small helpers ------------------------------------------------------------ */

uint64_t mach_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

void mach_cfg_default(struct mach_cfg *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->core_words = MACH_CORE_DEFAULT;
    cfg->stack_words = MACH_STACK_DEFAULT;
}

void mach_fault(struct machine *m, enum mach_fault f, const char *fmt, ...)
{
    va_list ap;
    if (m->fault != MACH_FAULT_NONE)
        return;
    m->fault = f;
    va_start(ap, fmt);
    vsnprintf(m->fault_msg, sizeof m->fault_msg, fmt, ap);
    va_end(ap);
}

const char *mach_fault_msg(const struct machine *m)
{
    return m->fault_msg;
}

/* --- port accesses (always on the device stack) ------------------------------ */

/* The next event count at which mach_tick has work: the service, or the
 * event limit (the access after the last one allowed). */
static void mach_tick_arm(struct machine *m)
{
    uint64_t lim = m->cfg.max_events ? m->cfg.max_events + 1 : UINT64_MAX;
    m->tick_next = m->svc.next < lim ? m->svc.next : lim;
}

void mach_set_service(struct machine *m, void (*fn)(void *ctx), void *ctx, uint64_t every)
{
    m->svc.fn = fn;
    m->svc.ctx = ctx;
    m->svc.every = every ? every : 1;
    m->svc.next = fn ? m->events + m->svc.every : UINT64_MAX;
    mach_tick_arm(m);
}

static int mach_tick_slow(struct machine *m)
{
    if (m->cfg.max_events && m->events > m->cfg.max_events) {
        mach_fault(m, MACH_FAULT_EVENTS,
                   "machine fault: event limit reached: the firmware made more than %llu "
                   "port accesses (--max-events)", (unsigned long long)m->cfg.max_events);
        return MST_FAULT;
    }
    if (m->svc.fn && m->events >= m->svc.next) {
        m->svc.next = m->events + m->svc.every;
        m->svc.fn(m->svc.ctx);
    }
    mach_tick_arm(m);
    return MST_OK;
}

/* One machine event: counted before the access it is. */
static inline int mach_tick(struct machine *m)
{
    if (++m->events >= m->tick_next)
        return mach_tick_slow(m);
    return MST_OK;
}

int mach_port_in(struct machine *m, uint16_t port, uint16_t *val)
{
    unsigned d = m->devport[port >> 3];
    const struct mach_dev *dev;
    int st;
    *val = 0;
    if (mach_tick(m) != MST_OK)
        return MST_FAULT;
    if (!d) {
        mach_fault(m, MACH_FAULT_PORT, "machine fault: no device at port 0x%04X (read)", port);
        return MST_FAULT;
    }
    dev = m->dev[d - 1];
    st = dev->in ? dev->in(m, m->st[d - 1], port, val) : MST_NXP;
    if (st == MST_NXP)
        mach_fault(m, MACH_FAULT_PORT, "machine fault: port 0x%04X (%s +%u) cannot be read",
                   port, dev->name, (unsigned)(port - dev->base));
    return st;
}

int mach_port_out(struct machine *m, uint16_t port, uint16_t val)
{
    unsigned d = m->devport[port >> 3];
    const struct mach_dev *dev;
    int st;
    if (mach_tick(m) != MST_OK)
        return MST_FAULT;
    if (!d) {
        mach_fault(m, MACH_FAULT_PORT,
                   "machine fault: no device at port 0x%04X (write 0x%04X)", port, val);
        return MST_FAULT;
    }
    dev = m->dev[d - 1];
    st = dev->out ? dev->out(m, m->st[d - 1], port, val) : MST_NXP;
    if (st == MST_NXP)
        mach_fault(m, MACH_FAULT_PORT, "machine fault: port 0x%04X (%s +%u) cannot be written",
                   port, dev->name, (unsigned)(port - dev->base));
    return st;
}

/* A run of DMA words in host order: through the device's fast path as far
 * as it takes them, the rest word by word. */
static int mach_dma_words(struct machine *m, uint16_t port, int out, uint16_t *w, uint32_t n)
{
    unsigned d = m->devport[port >> 3];
    const struct mach_dev *dev = d ? m->dev[d - 1] : NULL;
    uint32_t (*fast)(struct machine *, void *, uint16_t, int, uint16_t *, uint32_t) =
        dev ? dev->dma : NULL;
    void *dst = d ? m->st[d - 1] : NULL;
    uint32_t i = 0;
    int st = MST_OK;
    while (i < n && st == MST_OK) {
        if (fast) {
            i += fast(m, dst, port, out, w + i, n - i);
            if (i >= n)
                break;
        }
        st = out ? mach_port_out(m, port, w[i]) : mach_port_in(m, port, &w[i]);
        i++;
    }
    return st;
}

int mach_dma(struct machine *m, uint16_t port, int dir, uint16_t core_index, uint16_t count)
{
    if (dir != HW_DMA_OUT && dir != HW_DMA_IN) {
        mach_fault(m, MACH_FAULT_DMA, "machine fault: DMA direction %d (0 out, 1 in)", dir);
        return MST_FAULT;
    }
    if ((uint32_t)core_index + count > m->cfg.core_words) {
        mach_fault(m, MACH_FAULT_DMA,
                   "machine fault: DMA of %u words at core word %u runs past the end "
                   "of core (%u words)", count, core_index, m->cfg.core_words);
        return MST_FAULT;
    }
    if (!m->core_be)
        return mach_dma_words(m, port, dir == HW_DMA_OUT, &m->core[core_index], count);
    /* the 68020's big-endian words: through a host-order copy, in pieces */
    uint16_t tmp[1024];
    int st = MST_OK;
    for (uint32_t done = 0; done < count && st == MST_OK;) {
        uint32_t k = count - done < 1024 ? count - done : 1024, i;
        if (dir == HW_DMA_OUT)
            for (i = 0; i < k; i++)
                tmp[i] = mach_core_get(m, core_index + done + i);
        st = mach_dma_words(m, port, dir == HW_DMA_OUT, tmp, k);
        if (dir == HW_DMA_IN) /* the words that were read, also when it faulted */
            for (i = 0; i < k; i++)
                mach_core_set(m, core_index + done + i, tmp[i]);
        done += k;
    }
    return st;
}

uint64_t mach_insns(const struct machine *m)
{
    return m->cpu && m->cpu->insns ? m->cpu->insns(m) : 0;
}

void mach_cpu_info(const struct machine *m, struct mach_cpu_info *out)
{
    memset(out, 0, sizeof *out);
    if (m->cpu && m->cpu->info)
        m->cpu->info(m, out);
}

/* --- the run ------------------------------------------------------------------ */

static int mach_exit_code(struct machine *m)
{
    if (m->fault == MACH_FAULT_NONE) {
        switch (m->halt_code) {
        case HW_HALT_OK: return MACH_EXIT_OK;
        case HW_HALT_USAGE: return MACH_EXIT_USAGE;
        case HW_HALT_SCENE: return MACH_EXIT_SCENE;
        case HW_HALT_CORE: return MACH_EXIT_FAULT;
        case HW_HALT_BUG:
            mach_fault(m, MACH_FAULT_BUG, "machine fault: firmware bug: a consistency "
                       "check failed (halt code %d; see the console)", HW_HALT_BUG);
            return MACH_EXIT_FAULT;
        default:
            mach_fault(m, MACH_FAULT_HALT, "machine fault: halt with unknown code %d",
                       m->halt_code);
            return MACH_EXIT_FAULT;
        }
    }
    /* faults detected outside the device routines get their message here */
    if (!m->fault_msg[0]) {
        switch (m->fault) {
        case MACH_FAULT_STACK:
            snprintf(m->fault_msg, sizeof m->fault_msg,
                     "machine fault: stack overflow: firmware stack needs more than %u "
                     "words (--stack-words)", m->cfg.stack_words);
            break;
        case MACH_FAULT_HALT:
            snprintf(m->fault_msg, sizeof m->fault_msg,
                     "machine fault: the CPU stopped without halting the machine");
            break;
        case MACH_FAULT_BOUNDS:
            snprintf(m->fault_msg, sizeof m->fault_msg,
                     "machine fault: core access beyond word %u (the end of core)",
                     m->cfg.core_words - 1);
            break;
        case MACH_FAULT_RETURN:
            snprintf(m->fault_msg, sizeof m->fault_msg,
                     "machine fault: the firmware returned from its entry point "
                     "instead of halting");
            break;
        default:
            snprintf(m->fault_msg, sizeof m->fault_msg, "machine fault");
            break;
        }
    }
    return MACH_EXIT_FAULT;
}

int mach_run(struct machine *m)
{
    uint32_t i;
    unsigned k;

    if (m->ran) {
        mach_fault(m, MACH_FAULT_HALT, "machine fault: a machine runs only once");
        return MACH_EXIT_FAULT;
    }
    m->ran = 1;
    m->halt_code = -1;
    /* paint all of core: the stack to measure its depth, the rest to see how
     * high the firmware's data reached (and because core is not zero on a
     * real machine: the allocator must clear what it hands out) */
    for (i = 0; i < m->cfg.core_words; i++)
        m->core[i] = MACH_STACK_PAINT;

    mach_cur = m;
    m->t0_ns = mach_now_ns();
    m->running = 1;
    m->cpu->run(m);
    m->running = 0;
    m->run_ns = mach_now_ns() - m->t0_ns;
    if (m->halt_code < 0 && m->fault == MACH_FAULT_NONE)
        m->fault = MACH_FAULT_HALT; /* stopped, neither halted nor faulted */

    for (i = m->stack_lo; i < m->data_base && m->core[i] == MACH_STACK_PAINT; i++)
        ;
    m->stack_peak = m->fault == MACH_FAULT_STACK ? m->cfg.stack_words : m->data_base - i;
    for (i = m->cfg.core_words; i > m->data_base && m->core[i - 1] == MACH_STACK_PAINT; i--)
        ;
    m->heap_touched = i - m->data_base;

    m->exit_code = mach_exit_code(m);
    for (k = 0; k < m->ndevs; k++)
        if (m->dev[k]->halt)
            m->dev[k]->halt(m, m->st[k]);
    return m->exit_code;
}

int mach_finish(struct machine *m)
{
    int worst = 0;
    for (unsigned k = 0; k < m->ndevs; k++) {
        if (m->dev[k]->finish) {
            int rc = m->dev[k]->finish(m, m->st[k]);
            if (rc > worst)
                worst = rc;
        }
    }
    return worst;
}

void mach_phase(struct machine *m, uint16_t p)
{
    for (unsigned k = 0; k < m->ndevs; k++)
        if (m->dev[k]->phase)
            m->dev[k]->phase(m, m->st[k], p);
}

/* --- create / destroy ----------------------------------------------------------- */

int mach_create(struct machine **out, const struct mach_cfg *cfg, char *why, size_t whylen)
{
    struct machine *m;
    size_t page = (size_t)sysconf(_SC_PAGESIZE);
    const struct mach_dev *const *d;

    *out = NULL;
    if (cfg->core_words < MACH_CORE_MIN || cfg->core_words > MACH_CORE_MAX) {
        snprintf(why, whylen, "--core-words %u: must be %u to %u", cfg->core_words,
                 MACH_CORE_MIN, MACH_CORE_MAX);
        return MACH_EXIT_USAGE;
    }
    if (cfg->stack_words < MACH_STACK_MIN || cfg->stack_words > MACH_STACK_MAX) {
        snprintf(why, whylen, "--stack-words %u: must be %u to %u", cfg->stack_words,
                 MACH_STACK_MIN, MACH_STACK_MAX);
        return MACH_EXIT_USAGE;
    }
    if (cfg->cpu != MACH_CPU_HOST && cfg->cpu != MACH_CPU_M68020) {
        snprintf(why, whylen, "no such CPU (%d)", (int)cfg->cpu);
        return MACH_EXIT_USAGE;
    }
    if (cfg->cpu == MACH_CPU_HOST && cfg->stack_words >= cfg->core_words) {
        /* the SPEC's exhaustion message: the stack is the first thing in core */
        snprintf(why, whylen, "core exhausted: stack needs %u words, %u available "
                 "(core %u words; see --stack-words)", cfg->stack_words,
                 cfg->core_words ? cfg->core_words - 1 : 0, cfg->core_words);
        return MACH_EXIT_FAULT;
    }
    m = calloc(1, sizeof *m);
    if (!m)
        goto nomem;
    m->cfg = *cfg;
    m->svc.next = UINT64_MAX;
    mach_tick_arm(m);
    m->guard_len = (MACH_GUARD_BYTES + page - 1) / page * page;
    m->core_len = ((size_t)cfg->core_words * 2 + page - 1) / page * page;
    m->map_len = m->guard_len + m->core_len + page;
    m->map = mmap(NULL, m->map_len, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE,
                  -1, 0);
    if (m->map == MAP_FAILED) {
        m->map = NULL;
        goto nomem;
    }
    m->core = (uint16_t *)(m->map + m->guard_len);
    if (mprotect(m->core, m->core_len, PROT_READ | PROT_WRITE) != 0)
        goto nomem;
#ifdef MACH_ASAN
    /* words past the end of core but inside its last page: no such memory */
    __asan_poison_memory_region((uint8_t *)m->core + (size_t)cfg->core_words * 2,
                                m->core_len - (size_t)cfg->core_words * 2);
#endif
    m->cpu = cfg->cpu == MACH_CPU_M68020 ? &mach_cpu_m68020 : &mach_cpu_host;
    {
        int rc = m->cpu->create(m, why, whylen);
        if (rc != MACH_EXIT_OK) {
            mach_destroy(m);
            return rc;
        }
    }
    m->stack_lo = m->image_words;
    m->data_base = m->stack_lo + cfg->stack_words;
    if (!m->cfg.console)
        m->cfg.console = stderr;
    if (!m->cfg.printer)
        m->cfg.printer = stdout;

    for (d = mach_std_devices; *d; d++) {
        if (!mach_add_device(m, *d, why, whylen)) {
            int rc = m->fault == MACH_FAULT_DEVICE ? MACH_EXIT_SCENE /* only the reader
                                                                        can fail: a tape */
                                                  : MACH_EXIT_FAULT;
            mach_destroy(m);
            return rc;
        }
    }
    m->fault = MACH_FAULT_NONE;
    m->fault_msg[0] = 0;
    *out = m;
    return MACH_EXIT_OK;

nomem:
    snprintf(why, whylen, "cannot allocate the machine: %s", strerror(errno));
    mach_destroy(m);
    return MACH_EXIT_FAULT;
}

void *mach_add_device(struct machine *m, const struct mach_dev *d, char *why, size_t whylen)
{
    unsigned k = m->ndevs, p;
    void *st;
    if (k >= MACH_MAX_DEVS) {
        snprintf(why, whylen, "cannot add device %s: the machine has room for %u", d->name,
                 MACH_MAX_DEVS);
        return NULL;
    }
    for (p = d->base; p < (unsigned)d->base + d->nports; p += 8) {
        if (m->devport[p >> 3]) {
            snprintf(why, whylen, "cannot add device %s: port 0x%04X is %s's", d->name, p,
                     m->dev[m->devport[p >> 3] - 1]->name);
            return NULL;
        }
    }
    st = calloc(1, d->size ? d->size : 1);
    if (!st) {
        snprintf(why, whylen, "cannot allocate device %s: %s", d->name, strerror(errno));
        return NULL;
    }
    m->dev[k] = d;
    m->st[k] = st;
    m->ndevs = k + 1;
    for (p = d->base; p < (unsigned)d->base + d->nports; p += 8)
        m->devport[p >> 3] = (uint8_t)(k + 1);
    if (d->reset && d->reset(m, st) != MST_OK) {
        snprintf(why, whylen, "%s", m->fault_msg[0] ? m->fault_msg : "device reset failed");
        return NULL; /* still listed: mach_destroy closes and frees it */
    }
    return st;
}

void *mach_state(const struct machine *m, const struct mach_dev *d)
{
    for (unsigned k = 0; k < m->ndevs; k++)
        if (m->dev[k] == d)
            return m->st[k];
    return NULL;
}

void mach_destroy(struct machine *m)
{
    if (!m)
        return;
    for (unsigned k = 0; k < m->ndevs; k++) {
        if (m->dev[k]->close)
            m->dev[k]->close(m, m->st[k]);
        free(m->st[k]);
    }
    if (m->cpu && m->cpu->destroy)
        m->cpu->destroy(m);
    if (m->map) {
#ifdef MACH_ASAN
        __asan_unpoison_memory_region(m->core, m->core_len);
#endif
        munmap(m->map, m->map_len);
    }
    if (mach_cur == m)
        mach_cur = NULL;
    free(m);
}

/* --- register tables ------------------------------------------------------------ */

/* Register reg of device dev (names without case): its entry, and where the
 * table's offsets begin (the device's state, or the machine for MREG_MACH). */
static const struct mach_reg *mach_find_reg(const struct machine *m, const char *dev,
                                            const char *reg, const uint8_t **base)
{
    const struct mach_reg *r;
    for (unsigned k = 0; k < m->ndevs; k++) {
        if (strcasecmp(m->dev[k]->name, dev) != 0 || !m->dev[k]->regs)
            continue;
        for (r = m->dev[k]->regs; r->name; r++) {
            if (strcasecmp(r->name, reg) == 0) {
                *base = (r->flags & MREG_MACH) ? (const uint8_t *)m : (const uint8_t *)m->st[k];
                return r;
            }
        }
    }
    return NULL;
}

int mach_examine(const struct machine *m, const char *dev, const char *reg, unsigned ix,
                 uint64_t *val)
{
    const uint8_t *base, *p;
    const struct mach_reg *r = mach_find_reg(m, dev, reg, &base);
    if (!r || ix >= r->depth)
        return -1;
    p = base + r->offset + (size_t)ix * (r->width / 8);
    switch (r->width) {
    case 8: *val = *p; break;
    case 16: { uint16_t v; memcpy(&v, p, 2); *val = v; break; }
    case 32: { uint32_t v; memcpy(&v, p, 4); *val = v; break; }
    default: { uint64_t v; memcpy(&v, p, 8); *val = v; break; }
    }
    return 0;
}

int mach_deposit(struct machine *m, const char *dev, const char *reg, unsigned ix, uint64_t val)
{
    const uint8_t *base;
    const struct mach_reg *r = mach_find_reg(m, dev, reg, &base);
    uint8_t *p;
    if (!r || ix >= r->depth || (r->flags & MREG_RO))
        return -1;
    p = (uint8_t *)(uintptr_t)base + r->offset + (size_t)ix * (r->width / 8);
    switch (r->width) {
    case 8: *p = (uint8_t)val; break;
    case 16: { uint16_t v = (uint16_t)val; memcpy(p, &v, 2); break; }
    case 32: { uint32_t v = (uint32_t)val; memcpy(p, &v, 4); break; }
    default: memcpy(p, &val, 8); break;
    }
    return 0;
}

void mach_dump_regs(const struct machine *m, FILE *f)
{
    const struct mach_reg *r;
    for (unsigned k = 0; k < m->ndevs; k++) {
        const struct mach_dev *d = m->dev[k];
        if (!d->regs)
            continue;
        for (r = d->regs; r->name; r++) {
            uint64_t v;
            if (r->depth != 1 || mach_examine(m, d->name, r->name, 0, &v) != 0)
                continue;
            fprintf(f, "%s.%s=%llu\n", d->name, r->name, (unsigned long long)v);
        }
    }
}

uint32_t mach_heap_peak(const struct machine *m)
{
    uint64_t measured = 0, v = 0;
    if (mach_examine(m, "PNL", "MEASURED", 0, &measured) != 0 ||
        !(measured & (1u << HW_MK_HEAP_PEAK)) ||
        mach_examine(m, "PNL", "MEASURE", HW_MK_HEAP_PEAK, &v) != 0)
        return 0;
    return (uint32_t)v;
}

uint32_t mach_core_peak(const struct machine *m)
{
    return m->image_words + m->stack_peak + mach_heap_peak(m);
}
