/*
 * machine.c -- core memory, the device list, the run loop, faults, and the
 * hw_* calls of firmware/hw.h.
 *
 * Invariants:
 *  - Core is one mapping: [low guard][core words, rounded up to a page]
 *    [high guard].  Both guards are PROT_NONE; word 0 sits right above the
 *    low guard, so a stack that runs past word 0 faults at once.  The
 *    stack is words [0, S); the firmware runs on it through a ucontext.
 *  - A SIGSEGV inside the low guard while the firmware runs is a stack
 *    overflow; inside the high guard, an access beyond core.  Either way the
 *    handler (on its own sigaltstack) jumps back to mach_run.  Any other
 *    SIGSEGV is not ours: the previous handler is put back and the access
 *    faults again (so ASan still reports real bugs).
 *  - Device routines never run on the firmware's stack: each hw_in/hw_out/
 *    hw_dma switches to the machine's device stack first (mach_on_stack), so
 *    the stack measurement is the firmware's own and observers of the
 *    display may use as much stack as they like.
 *  - Exactly one machine runs at a time (mach_cur); the firmware has no
 *    pointer to it.
 *  - Under ASan every stack switch is announced (__sanitizer_*_switch_fiber)
 *    and core is unpoisoned after the run, since the firmware's frames are
 *    abandoned at halt.
 */
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "machine.h"
#include "link.h"

#define MACH_FB_BYTES ((size_t)HW_DSP_WIDTH * HW_DSP_HEIGHT * 3)

#if defined(__SANITIZE_ADDRESS__)
#define MACH_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MACH_ASAN 1
#endif
#endif
#ifdef MACH_ASAN
#include <sanitizer/asan_interface.h>
#include <sanitizer/common_interface_defs.h>
/* Called through a pointer (bound at load time): a first call through the
 * PLT would run the dynamic linker's lazy binding, which saves the vector
 * registers, on the firmware's small stack. */
static void (*const volatile mach_asan_finish)(void *, const void **, size_t *) =
    __sanitizer_finish_switch_fiber;
#endif

/* Valgrind, when present, is told of the two stacks (a no-op otherwise). */
#if defined(__has_include)
#if __has_include(<valgrind/valgrind.h>)
#include <valgrind/memcheck.h>
#include <valgrind/valgrind.h>
#define MACH_VALGRIND 1
#endif
#endif

#define MACH_GUARD_BYTES (256u * 1024u) /* below word 0: deeper than any frame */
#define MACH_DEVSTACK_BYTES (1024u * 1024u)
#define MACH_ALTSTACK_BYTES (256u * 1024u)

/* --- the device list --------------------------------------------------------
 * The serial line (dev_serial.c, the link engineer's) has no ports the
 * firmware sees; it observes the display and serves after the run.  It is
 * linked in by senko-emu, which calls serial_open; unit tests of the machine
 * may leave it out, hence the weak references. */
#pragma weak serial_finish
#pragma weak serial_close
static int ser_finish(struct machine *m)
{
    return serial_finish ? serial_finish(m) : 0;
}
static void ser_close(struct machine *m)
{
    if (serial_close)
        serial_close(m);
}
static const struct mach_reg ser_regs[] = {{NULL, 0, 0, 0, 0}};
static const struct mach_dev dev_serial_line = {
    "SER", 0, 0, ser_regs, NULL, NULL, NULL, NULL, ser_finish, ser_close};

const struct mach_dev *const mach_devices[] = {
    &dev_console, &dev_reader, &dev_printer, &dev_panel,
    &dev_clock, &dev_display, &dev_serial_line, NULL};

static struct machine *mach_cur;
static struct sigaction mach_old_segv;
static stack_t mach_old_alt;
static void *mach_altstack;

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
    m->svc.next = fn ? m->clk.events + m->svc.every : UINT64_MAX;
    mach_tick_arm(m);
}

static int mach_tick_slow(struct machine *m)
{
    if (m->cfg.max_events && m->clk.events > m->cfg.max_events) {
        mach_fault(m, MACH_FAULT_EVENTS,
                   "machine fault: event limit reached: the firmware made more than %llu "
                   "port accesses (--max-events)", (unsigned long long)m->cfg.max_events);
        return MST_FAULT;
    }
    if (m->svc.fn && m->clk.events >= m->svc.next) {
        m->svc.next = m->clk.events + m->svc.every;
        m->svc.fn(m->svc.ctx);
    }
    mach_tick_arm(m);
    return MST_OK;
}

/* One machine event: counted before the access it is. */
static inline int mach_tick(struct machine *m)
{
    if (++m->clk.events >= m->tick_next)
        return mach_tick_slow(m);
    return MST_OK;
}

static int mach_port_in(struct machine *m, uint16_t port, uint16_t *val)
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
    dev = mach_devices[d - 1];
    st = dev->in ? dev->in(m, port, val) : MST_NXP;
    if (st == MST_NXP)
        mach_fault(m, MACH_FAULT_PORT, "machine fault: port 0x%04X (%s +%u) cannot be read",
                   port, dev->name, (unsigned)(port - dev->base));
    return st;
}

static int mach_port_out(struct machine *m, uint16_t port, uint16_t val)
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
    dev = mach_devices[d - 1];
    st = dev->out ? dev->out(m, port, val) : MST_NXP;
    if (st == MST_NXP)
        mach_fault(m, MACH_FAULT_PORT, "machine fault: port 0x%04X (%s +%u) cannot be written",
                   port, dev->name, (unsigned)(port - dev->base));
    return st;
}

enum mach_op { MACH_IN, MACH_OUT, MACH_DMA };
struct mach_io {
    struct machine *m;
    enum mach_op op;
    uint16_t port, val, ix, count;
    int dir, st;
};

/* dev_display.c's DMA fast path (its only caller is here) */
uint32_t dsp_dma_run(struct machine *m, int out, uint16_t *w, uint32_t n);

static void mach_io_run(void *p)
{
    struct mach_io *io = p;
    struct machine *m = io->m;
    uint32_t i;
    int fast;
    switch (io->op) {
    case MACH_IN:
        io->st = mach_port_in(m, io->port, &io->val);
        break;
    case MACH_OUT:
        io->st = mach_port_out(m, io->port, io->val);
        break;
    case MACH_DMA:
        if (io->dir != HW_DMA_OUT && io->dir != HW_DMA_IN) {
            mach_fault(m, MACH_FAULT_DMA, "machine fault: DMA direction %d (0 out, 1 in)",
                       io->dir);
            io->st = MST_FAULT;
            break;
        }
        if ((uint32_t)io->ix + io->count > m->cfg.core_words) {
            mach_fault(m, MACH_FAULT_DMA,
                       "machine fault: DMA of %u words at core word %u runs past the end "
                       "of core (%u words)", io->count, io->ix, m->cfg.core_words);
            io->st = MST_FAULT;
            break;
        }
        io->st = MST_OK;
        /* the display's data port moves whole runs itself (dsp_dma_run:
         * the same accesses, counters, events and notifications as word by
         * word); whatever it leaves goes word by word */
        fast = io->port == HW_DSP_DATA && m->devport[io->port >> 3] &&
               mach_devices[m->devport[io->port >> 3] - 1] == &dev_display;
        for (i = 0; i < io->count && io->st == MST_OK;) {
            uint16_t *w = &m->core[io->ix + i];
            if (fast) {
                uint32_t k = dsp_dma_run(m, io->dir == HW_DMA_OUT, w, io->count - i);
                i += k;
                if (i >= io->count)
                    break;
                w = &m->core[io->ix + i];
            }
            if (io->dir == HW_DMA_OUT)
                io->st = mach_port_out(m, io->port, *w);
            else
                io->st = mach_port_in(m, io->port, w);
            i++;
        }
        break;
    }
}

/* Run fn(arg) with the stack pointer at top (16-byte aligned). */
#if defined(__x86_64__)
void mach_call_on(void *top, void (*fn)(void *), void *arg);
__asm__(".text\n"
        ".p2align 4\n"
        ".globl mach_call_on\n"
        ".hidden mach_call_on\n"
        ".type mach_call_on,@function\n"
        "mach_call_on:\n"
        "\tpush %rbp\n"
        "\tmov %rsp, %rbp\n"
        "\tmov %rdi, %rsp\n"
        "\tmov %rdx, %rdi\n"
        "\tcall *%rsi\n"
        "\tmov %rbp, %rsp\n"
        "\tpop %rbp\n"
        "\tret\n"
        ".size mach_call_on, .-mach_call_on\n");
#define MACH_SWITCH_STACK 1
#endif

static void mach_on_stack(struct machine *m, struct mach_io *io)
{
#ifdef MACH_SWITCH_STACK
    void *top = m->devstack + m->devstack_len;
    mach_call_on(top, mach_io_run, io);
#else
    (void)m;
    mach_io_run(io);
#endif
}

/* Leave the firmware's context for good (halt or fault). */
__attribute__((noreturn)) static void mach_leave(struct machine *m)
{
#ifdef MACH_ASAN
    __sanitizer_start_switch_fiber(NULL, m->main_bottom, m->main_size);
#endif
    swapcontext(&m->fw_uc, &m->main_uc);
    abort(); /* never resumed */
}

/* --- hw.h: what the firmware calls ------------------------------------------ */

uint16_t *hw_core(void)
{
    return mach_cur->core;
}

uint32_t hw_core_words(void)
{
    return mach_cur->cfg.core_words;
}

uint32_t hw_stack_words(void)
{
    return mach_cur->cfg.stack_words;
}

uint16_t hw_in(uint16_t port)
{
    struct mach_io io = {mach_cur, MACH_IN, port, 0, 0, 0, 0, 0};
    mach_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        mach_leave(mach_cur);
    return io.val;
}

void hw_out(uint16_t port, uint16_t value)
{
    struct mach_io io = {mach_cur, MACH_OUT, port, value, 0, 0, 0, 0};
    mach_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        mach_leave(mach_cur);
}

void hw_dma(uint16_t port, int direction, uint16_t core_index, uint16_t count)
{
    struct mach_io io = {mach_cur, MACH_DMA, port, 0, core_index, count, direction, 0};
    mach_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        mach_leave(mach_cur);
}

void hw_halt(int code)
{
    mach_cur->halt_code = code;
    mach_leave(mach_cur);
}

/* --- the run ------------------------------------------------------------------ */

static void mach_fiber(void)
{
    struct machine *m = mach_cur;
#ifdef MACH_ASAN
    mach_asan_finish(NULL, &m->main_bottom, &m->main_size);
#endif
    m->fw_entered = 1;
    m->cfg.entry();
    m->fault = MACH_FAULT_RETURN; /* the message is written in mach_run */
    mach_leave(m);
}

static void mach_segv(int sig, siginfo_t *si, void *uc)
{
    struct machine *m = mach_cur;
    uint8_t *a = si->si_addr;
    (void)sig;
    (void)uc;
    if (m && m->running && a >= m->map && a < m->map + m->map_len &&
        (a < (uint8_t *)m->core || a >= (uint8_t *)m->core + m->core_len)) {
        m->fault = a < (uint8_t *)m->core ? MACH_FAULT_STACK : MACH_FAULT_BOUNDS;
#ifdef MACH_ASAN
        if (!m->fw_entered) /* overflowed before mach_fiber finished the switch */
            mach_asan_finish(NULL, &m->main_bottom, &m->main_size);
        __sanitizer_start_switch_fiber(NULL, m->main_bottom, m->main_size);
#endif
        siglongjmp(m->fault_jb, 1);
    }
    /* Not ours: the previous handler takes it when the access faults again. */
    sigaction(SIGSEGV, &mach_old_segv, NULL);
}

static int mach_trap_on(void)
{
    struct sigaction sa;
    stack_t ss;
    if (!mach_altstack) {
        mach_altstack = mmap(NULL, MACH_ALTSTACK_BYTES, PROT_READ | PROT_WRITE,
                             MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (mach_altstack == MAP_FAILED) {
            mach_altstack = NULL;
            return -1;
        }
    }
    ss.ss_sp = mach_altstack;
    ss.ss_size = MACH_ALTSTACK_BYTES;
    ss.ss_flags = 0;
    if (sigaltstack(&ss, &mach_old_alt) != 0)
        return -1;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = mach_segv;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    return sigaction(SIGSEGV, &sa, &mach_old_segv);
}

static void mach_trap_off(void)
{
    sigaction(SIGSEGV, &mach_old_segv, NULL);
    sigaltstack(&mach_old_alt, NULL);
}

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
    uint32_t s = m->cfg.stack_words, i;
    const struct mach_dev *const *d;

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

    if (getcontext(&m->fw_uc) != 0)
        goto nosys;
    m->fw_uc.uc_stack.ss_sp = m->core;
    m->fw_uc.uc_stack.ss_size = (size_t)s * 2;
    m->fw_uc.uc_link = NULL;
    makecontext(&m->fw_uc, mach_fiber, 0);
    if (mach_trap_on() != 0)
        goto nosys;

    mach_cur = m;
    m->t0_ns = mach_now_ns();
    m->pnl.phase_t0_ns = m->t0_ns;
    m->running = 1;
#ifdef MACH_ASAN
    /* bind it now, on this stack: instrumented code calls it before hw_halt */
    __asan_handle_no_return();
#endif
    if (sigsetjmp(m->fault_jb, 1) == 0) {
#ifdef MACH_ASAN
        __sanitizer_start_switch_fiber(&m->asan_fake, m->core, (size_t)s * 2);
#endif
        swapcontext(&m->main_uc, &m->fw_uc);
    }
#ifdef MACH_ASAN
    __sanitizer_finish_switch_fiber(m->asan_fake, NULL, NULL);
#endif
    m->running = 0;
    m->run_ns = mach_now_ns() - m->t0_ns;
    mach_trap_off();
#ifdef MACH_ASAN
    __asan_unpoison_memory_region(m->core, (size_t)s * 2);
#endif
#ifdef MACH_VALGRIND
    VALGRIND_MAKE_MEM_DEFINED(m->core, (size_t)s * 2); /* the abandoned frames */
#endif
    for (i = 0; i < s && m->core[i] == MACH_STACK_PAINT; i++)
        ;
    m->stack_peak = m->fault == MACH_FAULT_STACK ? s : s - i;
    for (i = m->cfg.core_words; i > s && m->core[i - 1] == MACH_STACK_PAINT; i--)
        ;
    m->heap_touched = i - s;

    m->exit_code = mach_exit_code(m);
    for (d = mach_devices; *d; d++)
        if ((*d)->halt)
            (*d)->halt(m);
    return m->exit_code;

nosys:
    mach_fault(m, MACH_FAULT_HALT, "machine fault: cannot start the firmware: %s",
               strerror(errno));
    m->exit_code = MACH_EXIT_FAULT;
    return m->exit_code;
}

int mach_finish(struct machine *m)
{
    const struct mach_dev *const *d;
    int worst = 0;
    for (d = mach_devices; *d; d++) {
        if ((*d)->finish) {
            int rc = (*d)->finish(m);
            if (rc > worst)
                worst = rc;
        }
    }
    return worst;
}

/* --- create / destroy ----------------------------------------------------------- */

int mach_create(struct machine **out, const struct mach_cfg *cfg, char *why, size_t whylen)
{
    struct machine *m;
    size_t page = (size_t)sysconf(_SC_PAGESIZE);
    const struct mach_dev *const *d;
    unsigned k;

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
    if (cfg->stack_words >= cfg->core_words) {
        /* the SPEC's exhaustion message: the stack is the first thing in core */
        snprintf(why, whylen, "core exhausted: stack needs %u words, %u available "
                 "(core %u words; see --stack-words)", cfg->stack_words,
                 cfg->core_words ? cfg->core_words - 1 : 0, cfg->core_words);
        return MACH_EXIT_FAULT;
    }
    if (!cfg->entry) {
        snprintf(why, whylen, "no firmware entry point");
        return MACH_EXIT_USAGE;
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
    m->devstack_len = MACH_DEVSTACK_BYTES;
    m->devstack = mmap(NULL, m->devstack_len, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (m->devstack == MAP_FAILED) {
        m->devstack = NULL;
        goto nomem;
    }
#ifdef MACH_VALGRIND
    m->vg_dev = VALGRIND_STACK_REGISTER(m->devstack, m->devstack + m->devstack_len);
    m->vg_core = VALGRIND_STACK_REGISTER(m->core, (uint8_t *)m->core +
                                                      (size_t)cfg->stack_words * 2);
    m->vg_registered = 1;
#endif
    /* the display's frame memory, its pages taken at once (MAP_POPULATE):
     * every one is written in a frame, and faulting them in one by one cost
     * about 0.5 ms a run (docs/benchmarks.md) */
    m->dsp.fb = mmap(NULL, MACH_FB_BYTES, PROT_READ | PROT_WRITE,
                     MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (m->dsp.fb == MAP_FAILED) {
        m->dsp.fb = NULL;
        goto nomem;
    }
    if (!m->cfg.console)
        m->cfg.console = stderr;
    if (!m->cfg.printer)
        m->cfg.printer = stdout;

    for (k = 0, d = mach_devices; *d; d++, k++) {
        unsigned p;
        for (p = (*d)->base; p < (unsigned)(*d)->base + (*d)->nports; p += 8)
            m->devport[p >> 3] = (uint8_t)(k + 1);
    }
    for (d = mach_devices; *d; d++) {
        if ((*d)->reset && (*d)->reset(m) != MST_OK) {
            snprintf(why, whylen, "%s", m->fault_msg);
            mach_destroy(m);
            return MACH_EXIT_SCENE; /* only the reader can fail: a tape */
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

void mach_destroy(struct machine *m)
{
    const struct mach_dev *const *d;
    if (!m)
        return;
    for (d = mach_devices; *d; d++)
        if ((*d)->close)
            (*d)->close(m);
#ifdef MACH_VALGRIND
    if (m->vg_registered) {
        VALGRIND_STACK_DEREGISTER(m->vg_dev);
        VALGRIND_STACK_DEREGISTER(m->vg_core);
    }
#endif
    if (m->map) {
#ifdef MACH_ASAN
        __asan_unpoison_memory_region(m->core, m->core_len);
#endif
        munmap(m->map, m->map_len);
    }
    if (m->devstack)
        munmap(m->devstack, m->devstack_len);
    if (m->dsp.fb)
        munmap(m->dsp.fb, MACH_FB_BYTES);
    if (mach_cur == m)
        mach_cur = NULL;
    free(m);
}

/* --- register tables ------------------------------------------------------------ */

static const struct mach_reg *mach_find_reg(const char *dev, const char *reg)
{
    const struct mach_dev *const *d;
    const struct mach_reg *r;
    for (d = mach_devices; *d; d++) {
        if (strcasecmp((*d)->name, dev) != 0 || !(*d)->regs)
            continue;
        for (r = (*d)->regs; r->name; r++)
            if (strcasecmp(r->name, reg) == 0)
                return r;
    }
    return NULL;
}

static uint8_t *mach_reg_loc(const struct machine *m, const struct mach_reg *r, unsigned ix)
{
    return (uint8_t *)m + r->offset + (size_t)ix * (r->width / 8);
}

int mach_examine(const struct machine *m, const char *dev, const char *reg, unsigned ix,
                 uint64_t *val)
{
    const struct mach_reg *r = mach_find_reg(dev, reg);
    const uint8_t *p;
    if (!r || ix >= r->depth)
        return -1;
    p = mach_reg_loc(m, r, ix);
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
    const struct mach_reg *r = mach_find_reg(dev, reg);
    uint8_t *p;
    if (!r || ix >= r->depth || (r->flags & MREG_RO))
        return -1;
    p = mach_reg_loc(m, r, ix);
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
    const struct mach_dev *const *d;
    const struct mach_reg *r;
    for (d = mach_devices; *d; d++) {
        if (!(*d)->regs)
            continue;
        for (r = (*d)->regs; r->name; r++) {
            uint64_t v;
            if (r->depth != 1 || mach_examine(m, (*d)->name, r->name, 0, &v) != 0)
                continue;
            fprintf(f, "%s.%s=%llu\n", (*d)->name, r->name, (unsigned long long)v);
        }
    }
}

uint32_t mach_heap_peak(const struct machine *m)
{
    return (m->pnl.measured & (1u << HW_MK_HEAP_PEAK)) ? m->pnl.measure[HW_MK_HEAP_PEAK] : 0;
}

uint32_t mach_core_peak(const struct machine *m)
{
    return m->stack_peak + mach_heap_peak(m);
}
