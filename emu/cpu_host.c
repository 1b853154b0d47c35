/*
 * cpu_host.c -- the host CPU (senko-emu --cpu host): the firmware's sources
 * compiled for the host, linked into senko-emu, calling firmware/hw.h's
 * functions, which are defined here.  Fast; the sanitizer tests use it.
 *
 * Invariants:
 *  - The firmware runs on the stack carved from core, words [0, S), through
 *    a ucontext; it grows down from word S towards word 0, and the PROT_NONE
 *    guard below word 0 makes an overflow fault at once.
 *  - A SIGSEGV inside the low guard while the firmware runs is a stack
 *    overflow; inside the high guard, an access beyond core.  Either way the
 *    handler (on its own sigaltstack) jumps back to the run.  Any other
 *    SIGSEGV is not ours: the previous handler is put back and the access
 *    faults again (so ASan still reports real bugs).
 *  - Device routines never run on the firmware's stack: each hw_in/hw_out/
 *    hw_dma switches to the CPU's device stack first (host_on_stack), so
 *    the stack measurement is the firmware's own and observers of the
 *    display may use as much stack as they like.
 *  - Under ASan every stack switch is announced (__sanitizer_*_switch_fiber)
 *    and the stack is unpoisoned after the run, since the firmware's frames
 *    are abandoned at halt.
 */
#include <errno.h>
#include <signal.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <ucontext.h>
#include <unistd.h>

#include "machine.h"

#if defined(__SANITIZE_ADDRESS__)
#define HOST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HOST_ASAN 1
#endif
#endif
#ifdef HOST_ASAN
#include <sanitizer/asan_interface.h>
#include <sanitizer/common_interface_defs.h>
/* Called through a pointer (bound at load time): a first call through the
 * PLT would run the dynamic linker's lazy binding, which saves the vector
 * registers, on the firmware's small stack. */
static void (*const volatile host_asan_finish)(void *, const void **, size_t *) =
    __sanitizer_finish_switch_fiber;
#endif

/* Valgrind, when present, is told of the two stacks (a no-op otherwise). */
#if defined(__has_include)
#if __has_include(<valgrind/valgrind.h>)
#include <valgrind/memcheck.h>
#include <valgrind/valgrind.h>
#define HOST_VALGRIND 1
#endif
#endif

#define HOST_DEVSTACK_BYTES (1024u * 1024u)
#define HOST_ALTSTACK_BYTES (256u * 1024u)

struct host_cpu {
    ucontext_t main_uc, fw_uc;
    sigjmp_buf fault_jb;
    uint8_t *devstack;
    size_t devstack_len;
    int fw_entered;
    void *asan_fake;          /* sanitizer fiber bookkeeping */
    const void *main_bottom;
    size_t main_size;
    unsigned vg_dev, vg_core; /* valgrind's stack ids */
    int vg_registered;
};

extern struct machine *mach_cur; /* machine.c: the machine that runs */
static struct sigaction host_old_segv;
static stack_t host_old_alt;
static void *host_altstack;

static struct host_cpu *host_of(const struct machine *m)
{
    return m->cpu_state;
}

/* --- hw.h: what the firmware calls ------------------------------------------ */

enum host_op { HOST_IN, HOST_OUT, HOST_DMA };
struct host_io {
    struct machine *m;
    enum host_op op;
    uint16_t port, val, ix, count;
    int dir, st;
};

static void host_io_run(void *p)
{
    struct host_io *io = p;
    switch (io->op) {
    case HOST_IN: io->st = mach_port_in(io->m, io->port, &io->val); break;
    case HOST_OUT: io->st = mach_port_out(io->m, io->port, io->val); break;
    case HOST_DMA: io->st = mach_dma(io->m, io->port, io->dir, io->ix, io->count); break;
    }
}

/* Run fn(arg) with the stack pointer at top (16-byte aligned). */
#if defined(__x86_64__)
void host_call_on(void *top, void (*fn)(void *), void *arg);
__asm__(".text\n"
        ".p2align 4\n"
        ".globl host_call_on\n"
        ".hidden host_call_on\n"
        ".type host_call_on,@function\n"
        "host_call_on:\n"
        "\tpush %rbp\n"
        "\tmov %rsp, %rbp\n"
        "\tmov %rdi, %rsp\n"
        "\tmov %rdx, %rdi\n"
        "\tcall *%rsi\n"
        "\tmov %rbp, %rsp\n"
        "\tpop %rbp\n"
        "\tret\n"
        ".size host_call_on, .-host_call_on\n");
#define HOST_SWITCH_STACK 1
#endif

static void host_on_stack(struct machine *m, struct host_io *io)
{
#ifdef HOST_SWITCH_STACK
    struct host_cpu *h = host_of(m);
    host_call_on(h->devstack + h->devstack_len, host_io_run, io);
#else
    (void)m;
    host_io_run(io);
#endif
}

/* Leave the firmware's context for good (halt or fault). */
__attribute__((noreturn)) static void host_leave(struct machine *m)
{
    struct host_cpu *h = host_of(m);
#ifdef HOST_ASAN
    __sanitizer_start_switch_fiber(NULL, h->main_bottom, h->main_size);
#endif
    swapcontext(&h->fw_uc, &h->main_uc);
    abort(); /* never resumed */
}

uint16_t *hw_core(void)
{
    return mach_cur->core;
}

uint32_t hw_core_words(void)
{
    return mach_cur->cfg.core_words;
}

uint32_t hw_data_base(void)
{
    return mach_cur->data_base;
}

uint16_t hw_in(uint16_t port)
{
    struct host_io io = {mach_cur, HOST_IN, port, 0, 0, 0, 0, 0};
    host_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        host_leave(mach_cur);
    return io.val;
}

void hw_out(uint16_t port, uint16_t value)
{
    struct host_io io = {mach_cur, HOST_OUT, port, value, 0, 0, 0, 0};
    host_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        host_leave(mach_cur);
}

void hw_dma(uint16_t port, int direction, uint16_t core_index, uint16_t count)
{
    struct host_io io = {mach_cur, HOST_DMA, port, 0, core_index, count, direction, 0};
    host_on_stack(mach_cur, &io);
    if (io.st != MST_OK)
        host_leave(mach_cur);
}

/* All of the host firmware's code is resident: nothing to load. */
void hw_overlay(int n)
{
    (void)n;
}

void hw_halt(int code)
{
    mach_cur->halt_code = code;
    host_leave(mach_cur);
}

/* --- the run ------------------------------------------------------------------ */

static void host_fiber(void)
{
    struct machine *m = mach_cur;
    struct host_cpu *h = host_of(m);
#ifdef HOST_ASAN
    host_asan_finish(NULL, &h->main_bottom, &h->main_size);
#endif
    h->fw_entered = 1;
    m->cfg.entry();
    m->fault = MACH_FAULT_RETURN; /* the message is written by the machine */
    host_leave(m);
}

static void host_segv(int sig, siginfo_t *si, void *uc)
{
    struct machine *m = mach_cur;
    uint8_t *a = si->si_addr;
    (void)sig;
    (void)uc;
    if (m && m->running && a >= m->map && a < m->map + m->map_len &&
        (a < (uint8_t *)m->core || a >= (uint8_t *)m->core + m->core_len)) {
        struct host_cpu *h = host_of(m);
        m->fault = a < (uint8_t *)m->core ? MACH_FAULT_STACK : MACH_FAULT_BOUNDS;
#ifdef HOST_ASAN
        if (!h->fw_entered) /* overflowed before host_fiber finished the switch */
            host_asan_finish(NULL, &h->main_bottom, &h->main_size);
        __sanitizer_start_switch_fiber(NULL, h->main_bottom, h->main_size);
#endif
        siglongjmp(h->fault_jb, 1);
    }
    /* Not ours: the previous handler takes it when the access faults again. */
    sigaction(SIGSEGV, &host_old_segv, NULL);
}

static int host_trap_on(void)
{
    struct sigaction sa;
    stack_t ss;
    if (!host_altstack) {
        host_altstack = mmap(NULL, HOST_ALTSTACK_BYTES, PROT_READ | PROT_WRITE,
                             MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (host_altstack == MAP_FAILED) {
            host_altstack = NULL;
            return -1;
        }
    }
    ss.ss_sp = host_altstack;
    ss.ss_size = HOST_ALTSTACK_BYTES;
    ss.ss_flags = 0;
    if (sigaltstack(&ss, &host_old_alt) != 0)
        return -1;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = host_segv;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    return sigaction(SIGSEGV, &sa, &host_old_segv);
}

static void host_trap_off(void)
{
    sigaction(SIGSEGV, &host_old_segv, NULL);
    sigaltstack(&host_old_alt, NULL);
}

static void host_run(struct machine *m)
{
    struct host_cpu *h = host_of(m);
    size_t sbytes = (size_t)m->cfg.stack_words * 2;

    if (getcontext(&h->fw_uc) != 0)
        goto nosys;
    h->fw_uc.uc_stack.ss_sp = m->core;
    h->fw_uc.uc_stack.ss_size = sbytes;
    h->fw_uc.uc_link = NULL;
    makecontext(&h->fw_uc, host_fiber, 0);
    if (host_trap_on() != 0)
        goto nosys;
#ifdef HOST_ASAN
    /* bind it now, on this stack: instrumented code calls it before hw_halt */
    __asan_handle_no_return();
#endif
    if (sigsetjmp(h->fault_jb, 1) == 0) {
#ifdef HOST_ASAN
        __sanitizer_start_switch_fiber(&h->asan_fake, m->core, sbytes);
#endif
        swapcontext(&h->main_uc, &h->fw_uc);
    }
#ifdef HOST_ASAN
    __sanitizer_finish_switch_fiber(h->asan_fake, NULL, NULL);
#endif
    host_trap_off();
#ifdef HOST_ASAN
    __asan_unpoison_memory_region(m->core, sbytes);
#endif
#ifdef HOST_VALGRIND
    VALGRIND_MAKE_MEM_DEFINED(m->core, sbytes); /* the abandoned frames */
#endif
    return;
nosys:
    mach_fault(m, MACH_FAULT_HALT, "machine fault: cannot start the firmware: %s",
               strerror(errno));
}

static int host_create(struct machine *m, char *why, size_t whylen)
{
    struct host_cpu *h;
    if (!m->cfg.entry) {
        snprintf(why, whylen, "no firmware entry point");
        return MACH_EXIT_USAGE;
    }
    h = calloc(1, sizeof *h);
    if (!h)
        goto nomem;
    m->cpu_state = h;
    m->image_words = 0;
    h->devstack_len = HOST_DEVSTACK_BYTES;
    h->devstack = mmap(NULL, h->devstack_len, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (h->devstack == MAP_FAILED) {
        h->devstack = NULL;
        goto nomem;
    }
#ifdef HOST_VALGRIND
    h->vg_dev = VALGRIND_STACK_REGISTER(h->devstack, h->devstack + h->devstack_len);
    h->vg_core = VALGRIND_STACK_REGISTER(m->core, (uint8_t *)m->core +
                                                      (size_t)m->cfg.stack_words * 2);
    h->vg_registered = 1;
#endif
    return MACH_EXIT_OK;
nomem:
    snprintf(why, whylen, "cannot allocate the machine: %s", strerror(errno));
    return MACH_EXIT_FAULT;
}

static void host_destroy(struct machine *m)
{
    struct host_cpu *h = host_of(m);
    if (!h)
        return;
#ifdef HOST_VALGRIND
    if (h->vg_registered) {
        VALGRIND_STACK_DEREGISTER(h->vg_dev);
        VALGRIND_STACK_DEREGISTER(h->vg_core);
    }
#endif
    if (h->devstack)
        munmap(h->devstack, h->devstack_len);
    free(h);
    m->cpu_state = NULL;
}

const struct mach_cpu mach_cpu_host = {"host", host_create, host_run, NULL, NULL, host_destroy};
