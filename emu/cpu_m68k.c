/*
 * cpu_m68k.c -- the emulated Motorola 68020 (senko-emu --cpu m68020, the
 * default): Unicorn (QEMU's CPU core) runs the firmware image out of core,
 * instruction by instruction; the machine's devices answer as memory.
 *
 * The address map (docs/machine.md; constants in firmware/hw.h):
 *   0 .. 2N-1                 core, N = --core-words: the image from 0,
 *                             then the stack, then the data; all of it
 *                             writable, as a 68020 without an MMU has it
 *   HW68_IO_BASE, 128 KiB     the I/O window: port p's 16-bit register
 *   HW68_SCU, 4 KiB           the system control unit: halt, settings,
 *                             the DMA channel, the overlay drum
 *   anything else             bus error (a machine fault, exit 3)
 *
 * Invariants:
 *  - Unicorn maps core straight onto the machine's own core words
 *    (uc_mem_map_ptr), big-endian as the 68020 sees them (m->core_be), as
 *    one region, the first of the map: Unicorn's store path looks that one
 *    up first (a protected image below the stack cost 8% of the run).  A
 *    core whose size is not a whole number of 4 KiB pages has its last
 *    partial page behind an MMIO window that checks every access.
 *  - Every instruction executed is counted: a block hook adds the
 *    translated block's instruction count, asked of Unicorn once per block
 *    address and kept in a table by word (blk); overlay loads forget
 *    what they overwrite, in that table and in Unicorn's translation cache.
 *  - The same hook checks the stack pointer against the stack's bottom: a
 *    stack overflow stops the run before its next block.
 *  - Exceptions (illegal instruction, address error, divide by zero, ...)
 *    never reach the image's vectors: the CPU stops and the machine reports
 *    the exception and the PC.
 *  - The CPU never touches the machine's state but through the port and
 *    SCU callbacks below, which run on the machine's own stack.
 */
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unicorn/unicorn.h>

/* unicorn.h shifts a signed 3 by 30 to make a read-write control code
 * (undefined behaviour, and UBSan says so): the same code, unsigned */
#undef UC_CTL
#define UC_CTL(type, nr, rw) \
    (uc_control_type)((unsigned)(type) | ((unsigned)(nr) << 26) | ((unsigned)(rw) << 30))

#include "fwimage.h"
#include "machine.h"

/* --- Unicorn, loaded when a 68020 is built -------------------------------------
 * libunicorn is large (all of QEMU's CPUs): linked in, its relocations
 * tripled the start-up of every senko-emu run, --cpu host included.  So it
 * is opened on first use and these are its entry points; the code below
 * names them as usual (the macros). */
static struct {
    void *lib;
    unsigned (*version)(unsigned *, unsigned *);
    uc_err (*open)(uc_arch, uc_mode, uc_engine **);
    uc_err (*close)(uc_engine *);
    uc_err (*ctl)(uc_engine *, uc_control_type, ...);
    uc_err (*mem_map_ptr)(uc_engine *, uint64_t, size_t, uint32_t, void *);
    uc_err (*mmio_map)(uc_engine *, uint64_t, size_t, uc_cb_mmio_read_t, void *,
                       uc_cb_mmio_write_t, void *);
    uc_err (*hook_add)(uc_engine *, uc_hook *, int, void *, void *, uint64_t, uint64_t, ...);
    uc_err (*reg_read)(uc_engine *, int, void *);
    uc_err (*reg_write)(uc_engine *, int, const void *);
    uc_err (*emu_start)(uc_engine *, uint64_t, uint64_t, uint64_t, size_t);
    uc_err (*emu_stop)(uc_engine *);
    const char *(*strerror)(uc_err);
} m68_api;
#define uc_version m68_api.version
#define uc_open m68_api.open
#define uc_close m68_api.close
#define uc_ctl m68_api.ctl
#define uc_mem_map_ptr m68_api.mem_map_ptr
#define uc_mmio_map m68_api.mmio_map
#define uc_hook_add m68_api.hook_add
#define uc_reg_read m68_api.reg_read
#define uc_reg_write m68_api.reg_write
#define uc_emu_start m68_api.emu_start
#define uc_emu_stop m68_api.emu_stop
#define uc_strerror m68_api.strerror

/* 0, or -1 with the reason in why */
static int m68_load_unicorn(char *why, size_t whylen)
{
    if (m68_api.lib)
        return 0;
    void *lib = dlopen("libunicorn.so.2", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        snprintf(why, whylen, "cannot load the 68020 emulator: %s (Debian: apt-get install "
                 "libunicorn2; or use --cpu host)", dlerror());
        return -1;
    }
#define M68_SYM(field, name)                                                            \
    if (!(*(void **)&m68_api.field = dlsym(lib, name))) {                                \
        snprintf(why, whylen, "cannot load the 68020 emulator: libunicorn.so.2 has no %s", \
                 name);                                                                  \
        dlclose(lib);                                                                    \
        return -1;                                                                       \
    }
    M68_SYM(version, "uc_version")
    M68_SYM(open, "uc_open")
    M68_SYM(close, "uc_close")
    M68_SYM(ctl, "uc_ctl")
    M68_SYM(mem_map_ptr, "uc_mem_map_ptr")
    M68_SYM(mmio_map, "uc_mmio_map")
    M68_SYM(hook_add, "uc_hook_add")
    M68_SYM(reg_read, "uc_reg_read")
    M68_SYM(reg_write, "uc_reg_write")
    M68_SYM(emu_start, "uc_emu_start")
    M68_SYM(emu_stop, "uc_emu_stop")
    M68_SYM(strerror, "uc_strerror")
#undef M68_SYM
    m68_api.lib = lib;
    return 0;
}

#define M68_PAGE 4096u
#define M68_NO_OVL 0xFFFFu

struct m68k {
    uc_engine *uc;
    uc_hook h_block, h_unmapped, h_intr;
    struct fwi img;
    uint8_t *drum;                /* the overlays, as the drum holds them */
    uint32_t drum_bytes;
    uint64_t insns, insn_limit;
    uint32_t stack_bottom;        /* byte address: below it the stack has overflowed */
    uint32_t core_bytes, mapped;  /* core's bytes; of which in whole pages */
    uint32_t *blk;                /* per word address: the block starting there,
                                     size << 16 | instructions (0: not known) */
    uint32_t nblk;                /* its entries: core words */
    /* SCU registers */
    uint16_t dma_port, dma_addr, dma_count;
    uint16_t drum_hi, drum_lo, drum_core, drum_count;
    uint16_t ovl_cur;             /* overlay in core, M68_NO_OVL before the first */
    uint64_t ovl_loads[FWI_MAX_OVERLAYS];
    uint64_t ovl_words;           /* words moved from the drum */
    int stop;                     /* a fault or the halt stopped the CPU */
    /* --profile: instructions by block start (per word address), folded
     * into per-function totals whenever an overlay replaces the code */
    uint64_t *prof_blk;
    uint64_t *prof_st;            /* stores by the block that made them */
    uint64_t *prof_sym_st;        /* per img.sym[] */
    uint32_t prof_last;           /* word address of the block running */
    uc_hook h_store;
    uint64_t *prof_sym;           /* per img.sym[] */
    uint64_t prof_other;          /* in no function */
    /* ... and calls of the resident helpers (memcpy, libgcc's, fixed128.c's)
     * by calling function: entry word of each helper -> its index */
    uint8_t *prof_helper;         /* per word address: 1 + helper index, 0: none */
    unsigned prof_nhelp;
    uint32_t prof_help_sym[48];   /* img.sym index of each helper */
    uint64_t *prof_calls;         /* [helper][img.sym index of the caller] */
};

/* --- Unicorn 2.0.1's slow stores ------------------------------------------------
 * Unicorn 2.0.x stubs out QEMU's dirty-memory tracking, so every store to
 * RAM takes the "not dirty" slow path, which asks page_collection_lock() for
 * a set of page locks -- a GTree allocated and freed per store -- although
 * Unicorn's page locks do nothing (upstream unicorn-engine/unicorn PR #1838,
 * merged for 2.1, stops allocating it).  With Debian 12's 2.0.1 that is
 * ~85% of the run.  Unicorn calls the function through its PLT, so the
 * definitions below take its place: with the library version this was
 * checked against they hand out one shared, empty collection (the callers
 * only pass it back to page_collection_unlock); with any other version, or
 * with SENKO_UNICORN_STOCK=1 in the environment, they call the library's
 * own (and so does tb_invalidate_phys_page_fast_m68k below). */
struct page_collection;
struct page_collection *page_collection_lock_m68k(void *uc, uint64_t start, uint64_t end);
void page_collection_unlock_m68k(struct page_collection *set);

static int m68_stock = -1; /* -1: not decided; 1: call the library's own */
static char m68_empty_set;
static struct page_collection *(*m68_real_lock)(void *, uint64_t, uint64_t);
static void (*m68_real_unlock)(struct page_collection *);

static int m68_use_stock(void)
{
    if (m68_stock < 0) {
        if (!m68_api.lib)
            return 1; /* not loaded: nothing to decide */
        unsigned maj, min;
        const char *env = getenv("SENKO_UNICORN_STOCK");
        unsigned v = uc_version(&maj, &min); /* major.minor.patch.extra, a byte each */
        *(void **)&m68_real_lock = dlsym(m68_api.lib, "page_collection_lock_m68k");
        *(void **)&m68_real_unlock = dlsym(m68_api.lib, "page_collection_unlock_m68k");
        m68_stock = (env && env[0] == '1') || (v >> 8) != 0x020001u || !m68_real_lock ||
                    !m68_real_unlock;
    }
    return m68_stock;
}

struct page_collection *page_collection_lock_m68k(void *uc, uint64_t start, uint64_t end)
{
    if (m68_stock == 0) /* decided by m68_create, before any store */
        return (struct page_collection *)(void *)&m68_empty_set;
    if (m68_use_stock())
        return m68_real_lock ? m68_real_lock(uc, start, end) : NULL;
    return (struct page_collection *)(void *)&m68_empty_set;
}

void page_collection_unlock_m68k(struct page_collection *set)
{
    if ((void *)set != (void *)&m68_empty_set && m68_real_unlock)
        m68_real_unlock(set);
}

/* The second half of the same slow path: after the page-lock set, every
 * store asks tb_invalidate_phys_page_fast() whether it overwrote translated
 * code (15% of a run).  Code runs only from the image, below m68_code_top
 * (the stack and the data above it hold none; the drum's loads into the
 * overlay region forget their code themselves, m68_forget), so with 2.0.1
 * a store at or above the image's end cannot have (it writes no code byte,
 * even in the page the image's last code shares); a store below it asks
 * the library.  (Unicorn's RAM addresses are the 68020's: core is its
 * first and only RAM block, mapped at 0.) */
void tb_invalidate_phys_page_fast_m68k(void *uc, struct page_collection *pages, uint64_t start,
                                       int len, uintptr_t retaddr);
static uint64_t m68_code_top = UINT64_MAX; /* the image's end */
static void (*m68_real_tbinv)(void *, struct page_collection *, uint64_t, int, uintptr_t);

void tb_invalidate_phys_page_fast_m68k(void *uc, struct page_collection *pages, uint64_t start,
                                       int len, uintptr_t retaddr)
{
    if (start >= m68_code_top) /* UINT64_MAX unless m68_create found 2.0.1 */
        return;
    if (!m68_real_tbinv)
        *(void **)&m68_real_tbinv = dlsym(m68_api.lib, "tb_invalidate_phys_page_fast_m68k");
    if (m68_real_tbinv)
        m68_real_tbinv(uc, pages, start, len, retaddr);
}

/* The store path in use: for --stats and the bench. */
int m68_unicorn_stock(void)
{
    return m68_use_stock();
}

static struct m68k *m68_of(const struct machine *m)
{
    return m->cpu_state;
}

static uint32_t m68_pc(struct m68k *c)
{
    uint32_t pc = 0;
    uc_reg_read(c->uc, UC_M68K_REG_PC, &pc);
    return pc;
}

/* Stop the CPU after the current instruction. */
static void m68_stop(struct machine *m)
{
    struct m68k *c = m68_of(m);
    c->stop = 1;
    uc_emu_stop(c->uc);
}

/* A fault of the CPU's own, with the PC and the function holding it. */
static void m68_fault(struct machine *m, enum mach_fault f, uint32_t pc, const char *what)
{
    struct m68k *c = m68_of(m);
    char where[96];
    fwi_where(&c->img, pc, c->ovl_cur == M68_NO_OVL ? -1 : c->ovl_cur, where, sizeof where);
    mach_fault(m, f, "machine fault: %s at PC %s", what, where);
    m68_stop(m);
}

/* A device's fault (already recorded): stop, and say where the CPU was. */
static void m68_device_fault(struct machine *m)
{
    struct m68k *c = m68_of(m);
    char where[96];
    size_t n = strlen(m->fault_msg);
    fwi_where(&c->img, m68_pc(c), c->ovl_cur == M68_NO_OVL ? -1 : c->ovl_cur, where,
              sizeof where);
    snprintf(m->fault_msg + n, sizeof m->fault_msg - n, " (PC %s)", where);
    m68_stop(m);
}

/* --- counting instructions, watching the stack ------------------------------- */

/* The parts of the block hook off its fast path. */
static __attribute__((noinline)) unsigned m68_block_new(struct machine *m, uc_engine *uc,
                                                        uint64_t addr, uint32_t size)
{
    struct m68k *c = m68_of(m);
    uint32_t w = (uint32_t)addr >> 1;
    uc_tb tb;
    unsigned n = uc_ctl_request_cache(uc, addr, &tb) == UC_ERR_OK && tb.icount ? tb.icount : 1;
    if (w < m->cfg.core_words && size < 0x10000u && n < 0x10000u)
        c->blk[w] = size << 16 | n;
    return n;
}

static __attribute__((noinline)) void m68_block_prof(struct machine *m, uc_engine *uc,
                                                     uint32_t w, unsigned n)
{
    struct m68k *c = m68_of(m);
    if (w >= m->cfg.core_words)
        return;
    c->prof_blk[w] += n;
    c->prof_last = w;
    if (c->prof_helper[w]) { /* a helper's entry: whose call is it? */
        uint32_t sp0, ret;
        uc_reg_read(uc, UC_M68K_REG_A7, &sp0);
        if ((uint64_t)sp0 + 4 <= c->core_bytes) {
            const uint8_t *q = (const uint8_t *)m->core + sp0;
            ret = (uint32_t)q[0] << 24 | (uint32_t)q[1] << 16 | (uint32_t)q[2] << 8 | q[3];
            const struct fwi_sym *y = fwi_sym_at(&c->img, ret,
                                                 c->ovl_cur == M68_NO_OVL ? -1 : c->ovl_cur);
            if (y)
                c->prof_calls[(size_t)(c->prof_helper[w] - 1) * c->img.nsym +
                              (size_t)(y - c->img.sym)]++;
        }
    }
}

static __attribute__((noinline)) void m68_block_stop(struct machine *m, uint64_t addr, uint32_t sp)
{
    struct m68k *c = m68_of(m);
    if (addr & 1) { /* the 68020 fetches instructions from even addresses only */
        m68_fault(m, MACH_FAULT_CPU, (uint32_t)addr,
                  "address error: an instruction at an odd address (exception vector 3)");
    } else if (sp < c->stack_bottom) {
        m->fault = MACH_FAULT_STACK; /* the machine writes the message */
        m68_stop(m);
    } else {
        char what[96];
        snprintf(what, sizeof what, "instruction limit reached: more than %llu "
                 "instructions (--max-insns)", (unsigned long long)m->cfg.max_insns);
        m68_fault(m, MACH_FAULT_INSNS, (uint32_t)addr, what);
    }
}

/* Every translated block, as it starts: count its instructions (from the
 * table, or asked of Unicorn the first time), check the stack pointer and
 * the instruction limit. */
static void m68_block(uc_engine *uc, uint64_t addr, uint32_t size, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    uint32_t w = (uint32_t)addr >> 1, e = w < c->nblk ? c->blk[w] : 0;
    unsigned n = (e >> 16) == size && (addr & 1) == 0 ? (e & 0xFFFFu) : 0;
    if (!n) {
        if (addr & 1) {
            m68_block_stop(m, addr, 0);
            return;
        }
        n = m68_block_new(m, uc, addr, size);
    }
    c->insns += n;
    if (c->prof_blk)
        m68_block_prof(m, uc, w, n);
    uint32_t sp;
    uc_reg_read(uc, UC_M68K_REG_A7, &sp);
    if (sp < c->stack_bottom || c->insns > c->insn_limit)
        m68_block_stop(m, addr, sp);
}

/* --profile: the blocks' counts into their functions (the overlay in core
 * decides which functions the addresses are), then from zero again. */
static void m68_prof_fold(struct machine *m)
{
    struct m68k *c = m68_of(m);
    if (!c->prof_blk)
        return;
    int ovl = c->ovl_cur == M68_NO_OVL ? -1 : c->ovl_cur;
    for (uint32_t w = 0; w < m->cfg.core_words; w++) {
        if (!c->prof_blk[w])
            continue;
        const struct fwi_sym *y = fwi_sym_at(&c->img, w * 2u, ovl);
        if (y) {
            c->prof_sym[y - c->img.sym] += c->prof_blk[w];
            c->prof_sym_st[y - c->img.sym] += c->prof_st[w];
        } else {
            c->prof_other += c->prof_blk[w];
        }
        c->prof_blk[w] = 0;
        c->prof_st[w] = 0;
    }
}

/* --profile: every store, to the block that made it (a write hook makes
 * every access take Unicorn's slow path: the profile run is slower) */
static void m68_prof_store(uc_engine *uc, uc_mem_type type, uint64_t addr, int size,
                           int64_t value, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    (void)uc;
    (void)type;
    (void)addr;
    (void)size;
    (void)value;
    c->prof_st[c->prof_last]++;
}

/* Forget the translated code of [a, a + n): an overlay now lies there. */
static void m68_forget(struct m68k *c, uint32_t a, uint32_t n)
{
    uc_ctl_remove_cache(c->uc, a, (uint64_t)a + n);
    memset(c->blk + (a >> 1), 0, (n + 1) / 2 * sizeof *c->blk);
}

/* --- faults the CPU raises ----------------------------------------------------- */

static bool m68_unmapped(uc_engine *uc, uc_mem_type type, uint64_t addr, int size,
                         int64_t value, void *ud)
{
    struct machine *m = ud;
    char what[128];
    (void)uc;
    (void)value;
    snprintf(what, sizeof what, "bus error: %s of %d bytes at 0x%08X, outside core "
             "and the device windows",
             type == UC_MEM_FETCH_UNMAPPED ? "instruction fetch"
             : type == UC_MEM_WRITE_UNMAPPED ? "write" : "read",
             size, (uint32_t)addr);
    m68_fault(m, MACH_FAULT_BUS, m68_pc(m68_of(m)), what);
    return false;
}

static const char *m68_exception(uint32_t v)
{
    switch (v) {
    case 2: return "bus error";
    case 3: return "address error (a word or long at an odd address, or an odd PC)";
    case 4: return "illegal instruction";
    case 5: return "divide by zero";
    case 6: return "CHK out of bounds";
    case 7: return "TRAPcc/TRAPV";
    case 8: return "privilege violation";
    case 9: return "trace";
    case 10: return "unimplemented instruction (line 1010)";
    case 11: return "unimplemented instruction (line 1111: no coprocessor)";
    case 14: return "format error";
    default: return NULL;
    }
}

static void m68_intr(uc_engine *uc, uint32_t intno, void *ud)
{
    struct machine *m = ud;
    const char *name = m68_exception(intno);
    char what[128];
    (void)uc;
    if (name)
        snprintf(what, sizeof what, "%s (exception vector %u)", name, intno);
    else if (intno >= 32 && intno < 48)
        snprintf(what, sizeof what, "TRAP #%u (exception vector %u)", intno - 32, intno);
    else
        snprintf(what, sizeof what, "exception %u", intno);
    m68_fault(m, MACH_FAULT_CPU, m68_pc(m68_of(m)), what);
}

/* --- the I/O window: ports ------------------------------------------------------ */

static int m68_io_check(struct machine *m, uint64_t off, unsigned size, const char *dir)
{
    if (size == 2 && (off & 1) == 0)
        return 0;
    char what[128];
    snprintf(what, sizeof what, "bus error: %s of %u bytes at 0x%08X: the port window "
             "takes 16-bit words", dir, size, (uint32_t)(HW68_IO_BASE + off));
    m68_fault(m, MACH_FAULT_BUS, m68_pc(m68_of(m)), what);
    return -1;
}

/* window offset -> port: HW68_PORT(p) = base + 2 ((p + 0xC000) mod 2^16) */
static uint16_t m68_port(uint64_t off)
{
    return (uint16_t)((off >> 1) + 0x4000u);
}

static uint64_t m68_io_read(uc_engine *uc, uint64_t off, unsigned size, void *ud)
{
    struct machine *m = ud;
    uint16_t v = 0;
    (void)uc;
    if (m68_of(m)->stop || m68_io_check(m, off, size, "read") != 0)
        return 0;
    if (mach_port_in(m, m68_port(off), &v) != MST_OK)
        m68_device_fault(m);
    return v;
}

static void m68_io_write(uc_engine *uc, uint64_t off, unsigned size, uint64_t val, void *ud)
{
    struct machine *m = ud;
    (void)uc;
    if (m68_of(m)->stop || m68_io_check(m, off, size, "write") != 0)
        return;
    if (mach_port_out(m, m68_port(off), (uint16_t)val) != MST_OK)
        m68_device_fault(m);
}

/* --- the system control unit ------------------------------------------------------ */

static void m68_scu_bad(struct machine *m, uint64_t off, unsigned size, const char *dir)
{
    char what[128];
    snprintf(what, sizeof what, "bus error: %s of %u bytes at 0x%08X: no such SCU register",
             dir, size, (uint32_t)(HW68_SCU + off));
    m68_fault(m, MACH_FAULT_BUS, m68_pc(m68_of(m)), what);
}

static uint64_t m68_scu_read(uc_engine *uc, uint64_t off, unsigned size, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    (void)uc;
    if (c->stop)
        return 0;
    if (size == 4 && off == HW68_SCU_SPTOP) /* a long boundary: pushes stay aligned */
        return (uint64_t)m->data_base * 2 & ~(uint64_t)3;
    if (size == 2) {
        switch (off) {
        case HW68_SCU_CORE: return m->cfg.core_words - 1;
        case HW68_SCU_HEAP: return m->data_base;
        case HW68_SCU_STACK: return m->cfg.stack_words;
        case HW68_SCU_DRUM_GO: return c->ovl_cur;
        default: break;
        }
    }
    m68_scu_bad(m, off, size, "read");
    return 0;
}

/* The drum: copy an overlay into core (words are big-endian on both). */
static void m68_drum_go(struct machine *m, uint16_t n)
{
    struct m68k *c = m68_of(m);
    uint32_t from = ((uint32_t)c->drum_hi << 16 | c->drum_lo) * 2u;
    uint32_t to = (uint32_t)c->drum_core * 2u, len = (uint32_t)c->drum_count * 2u;
    if (n >= c->img.novl || (uint64_t)from + len > c->drum_bytes ||
        to < c->img.ovl_base || (uint64_t)to + len > c->img.ovl_end) {
        char what[160];
        snprintf(what, sizeof what, "drum: overlay %u: %u words from drum word %u to core "
                 "word %u lie outside the drum or the overlay region", n, c->drum_count,
                 from / 2, c->drum_core);
        m68_fault(m, MACH_FAULT_DEVICE, m68_pc(c), what);
        return;
    }
    m68_prof_fold(m);
    memcpy((uint8_t *)m->core + to, c->drum + from, len);
    m68_forget(c, to, len);
    c->ovl_cur = n;
    c->ovl_loads[n]++;
    c->ovl_words += c->drum_count;
}

static void m68_scu_write(uc_engine *uc, uint64_t off, unsigned size, uint64_t val, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    uint16_t v = (uint16_t)val;
    (void)uc;
    if (c->stop)
        return;
    if (size != 2) {
        m68_scu_bad(m, off, size, "write");
        return;
    }
    switch (off) {
    case HW68_SCU_HALT:
        if (v == HW68_HALT_RETURNED)
            m->fault = MACH_FAULT_RETURN;
        else
            m->halt_code = v;
        m68_stop(m);
        return;
    case HW68_SCU_DMA_PORT: c->dma_port = v; return;
    case HW68_SCU_DMA_ADDR: c->dma_addr = v; return;
    case HW68_SCU_DMA_COUNT: c->dma_count = v; return;
    case HW68_SCU_DMA_GO:
        if (mach_dma(m, c->dma_port, v, c->dma_addr, c->dma_count) != MST_OK)
            m68_device_fault(m);
        return;
    case HW68_SCU_DRUM_HI: c->drum_hi = v; return;
    case HW68_SCU_DRUM_LO: c->drum_lo = v; return;
    case HW68_SCU_DRUM_CORE: c->drum_core = v; return;
    case HW68_SCU_DRUM_COUNT: c->drum_count = v; return;
    case HW68_SCU_DRUM_GO: m68_drum_go(m, v); return;
    default: m68_scu_bad(m, off, size, "write"); return;
    }
}

/* --- core's last partial page: through MMIO, each access checked ----------- */

static int m68_tail_ok(struct machine *m, uint64_t off, unsigned size, const char *dir)
{
    struct m68k *c = m68_of(m);
    if ((uint64_t)c->mapped + off + size <= c->core_bytes)
        return 1;
    char what[128];
    snprintf(what, sizeof what, "bus error: %s of %u bytes at 0x%08X, beyond the end of "
             "core (%u words)", dir, size, (uint32_t)(c->mapped + off), m->cfg.core_words);
    m68_fault(m, MACH_FAULT_BUS, m68_pc(c), what);
    return 0;
}

static uint64_t m68_tail_read(uc_engine *uc, uint64_t off, unsigned size, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    const uint8_t *p = (const uint8_t *)m->core + c->mapped + off;
    uint64_t v = 0;
    (void)uc;
    if (c->stop || !m68_tail_ok(m, off, size, "read"))
        return 0;
    for (unsigned i = 0; i < size; i++)
        v = v << 8 | p[i];
    return v;
}

static void m68_tail_write(uc_engine *uc, uint64_t off, unsigned size, uint64_t val, void *ud)
{
    struct machine *m = ud;
    struct m68k *c = m68_of(m);
    uint8_t *p = (uint8_t *)m->core + c->mapped + off;
    (void)uc;
    if (c->stop || !m68_tail_ok(m, off, size, "write"))
        return;
    for (unsigned i = size; i-- > 0; val >>= 8)
        p[i] = (uint8_t)val;
}

/* --- create, run, destroy ------------------------------------------------------ */

static int m68_uc(struct machine *m, uc_err e, const char *what, char *why, size_t whylen)
{
    (void)m;
    if (e == UC_ERR_OK)
        return 0;
    snprintf(why, whylen, "cannot set up the 68020 (%s): %s", what, uc_strerror(e));
    return -1;
}

static int m68_create(struct machine *m, char *why, size_t whylen)
{
    struct m68k *c = calloc(1, sizeof *c);
    char err[160];
    const char *name = m->cfg.image ? m->cfg.image : "(image)";
    if (!c) {
        snprintf(why, whylen, "cannot allocate the machine: %s", strerror(errno));
        return MACH_EXIT_FAULT;
    }
    m->cpu_state = c;
    c->ovl_cur = M68_NO_OVL;
    if (m68_load_unicorn(why, whylen) != 0)
        return MACH_EXIT_USAGE;
    m->core_be = 1;
    int rc = m->cfg.image_mem
                 ? fwi_load_mem(&c->img, m->cfg.image_mem, m->cfg.image_len, err, sizeof err)
                 : m->cfg.image ? fwi_load_file(&c->img, m->cfg.image, err, sizeof err)
                                : (snprintf(err, sizeof err, "no image given"), -1);
    if (rc != 0) {
        snprintf(why, whylen, "cannot load the firmware image %s: %s", name, err);
        return MACH_EXIT_USAGE;
    }
    uint32_t iw = (c->img.image_end + 1) / 2;
    if ((uint64_t)iw + m->cfg.stack_words >= m->cfg.core_words) {
        snprintf(why, whylen, "core exhausted: the firmware image needs %u words and its "
                 "stack %u, %u available (core %u words; see --core-words, --stack-words)",
                 iw, m->cfg.stack_words, m->cfg.core_words ? m->cfg.core_words - 1 : 0,
                 m->cfg.core_words);
        return MACH_EXIT_FAULT;
    }
    m->image_words = iw;
    c->stack_bottom = iw * 2;
    m68_code_top = m68_use_stock() ? UINT64_MAX : c->img.image_end;
    c->core_bytes = m->cfg.core_words * 2;
    c->mapped = c->core_bytes / M68_PAGE * M68_PAGE;
    c->insn_limit = m->cfg.max_insns ? m->cfg.max_insns : UINT64_MAX;
    c->blk = calloc(m->cfg.core_words, sizeof *c->blk);
    c->nblk = m->cfg.core_words;
    c->drum_bytes = c->img.drum_bytes;
    c->drum = calloc(c->drum_bytes ? c->drum_bytes : 1, 1);
    if (!c->blk || !c->drum) {
        snprintf(why, whylen, "cannot allocate the machine: %s", strerror(errno));
        return MACH_EXIT_FAULT;
    }
    for (unsigned i = 0; i < c->img.nseg; i++) {
        const struct fwi_seg *s = &c->img.seg[i];
        if (s->paddr >= FWI_DRUM_LMA)
            memcpy(c->drum + (s->paddr - FWI_DRUM_LMA), s->data, s->filesz);
    }

    uc_engine *uc;
    if (m68_uc(m, uc_open(UC_ARCH_M68K, UC_MODE_BIG_ENDIAN, &uc), "open", why, whylen))
        return MACH_EXIT_FAULT;
    c->uc = uc;
    if (m68_uc(m, uc_ctl_set_cpu_model(uc, UC_CPU_M68K_M68020), "CPU model", why, whylen) ||
        m68_uc(m, uc_mem_map_ptr(uc, 0, c->mapped, UC_PROT_ALL, m->core), "core", why,
               whylen) ||
        (c->core_bytes > c->mapped &&
         m68_uc(m, uc_mmio_map(uc, c->mapped, M68_PAGE, m68_tail_read, m, m68_tail_write, m),
                "core", why, whylen)) ||
        m68_uc(m, uc_mmio_map(uc, HW68_IO_BASE, HW68_IO_SIZE, m68_io_read, m, m68_io_write, m),
               "I/O window", why, whylen) ||
        m68_uc(m, uc_mmio_map(uc, HW68_SCU, HW68_SCU_SIZE, m68_scu_read, m, m68_scu_write, m),
               "SCU", why, whylen) ||
        m68_uc(m, uc_hook_add(uc, &c->h_block, UC_HOOK_BLOCK, (void *)m68_block, m, 1, 0),
               "hooks", why, whylen) ||
        m68_uc(m, uc_hook_add(uc, &c->h_unmapped, UC_HOOK_MEM_UNMAPPED, (void *)m68_unmapped, m,
                              1, 0), "hooks", why, whylen) ||
        m68_uc(m, uc_hook_add(uc, &c->h_intr, UC_HOOK_INTR, (void *)m68_intr, m, 1, 0),
               "hooks", why, whylen))
        return MACH_EXIT_FAULT;
    return MACH_EXIT_OK;
}

static void m68_run(struct machine *m)
{
    struct m68k *c = m68_of(m);
    /* load: the core segments over the painted core, big-endian as they are */
    for (unsigned i = 0; i < c->img.nseg; i++) {
        const struct fwi_seg *s = &c->img.seg[i];
        if (s->paddr < FWI_DRUM_LMA) {
            memcpy((uint8_t *)m->core + s->vaddr, s->data, s->filesz);
            memset((uint8_t *)m->core + s->vaddr + s->filesz, 0, s->memsz - s->filesz);
        }
    }
    /* reset, as a 68k does: SSP from address 0, PC from address 4 */
    const uint8_t *v = (const uint8_t *)m->core;
    uint32_t ssp = (uint32_t)v[0] << 24 | (uint32_t)v[1] << 16 | (uint32_t)v[2] << 8 | v[3];
    uint32_t pc = (uint32_t)v[4] << 24 | (uint32_t)v[5] << 16 | (uint32_t)v[6] << 8 | v[7];
    uint32_t sr = 0x2700; /* supervisor, interrupts masked */
    uc_reg_write(c->uc, UC_M68K_REG_SR, &sr);
    uc_reg_write(c->uc, UC_M68K_REG_A7, &ssp);
    uc_err e = uc_emu_start(c->uc, pc, (uint64_t)-1, 0, 0);
    if (e != UC_ERR_OK && m->fault == MACH_FAULT_NONE && m->halt_code < 0) {
        char what[128];
        snprintf(what, sizeof what, "the CPU stopped: %s", uc_strerror(e));
        m68_fault(m, MACH_FAULT_CPU, m68_pc(c), what);
    }
}

static int m68_prof_cmp(const void *a, const void *b)
{
    const uint64_t *x = a, *y = b;
    return x[0] < y[0] ? 1 : x[0] > y[0] ? -1 : 0;
}

/* The per-function table: instructions, share, function, overlay. */
int m68_profile_write(const struct machine *m, FILE *f)
{
    struct m68k *c = m68_of(m);
    if (!c || !c->prof_blk)
        return -1;
    /* the hottest blocks of the code now in core (before they are folded) */
    {
        uint32_t top[24] = {0};
        for (uint32_t w = 0; w < m->cfg.core_words; w++) {
            uint64_t v = c->prof_blk[w];
            if (!v || v < c->prof_blk[top[23]])
                continue;
            int k = 23;
            while (k > 0 && c->prof_blk[top[k - 1]] < v) {
                top[k] = top[k - 1];
                k--;
            }
            top[k] = w;
        }
        fprintf(f, "# hottest blocks of the overlay in core: instructions  address\n");
        for (int k = 0; k < 24 && c->prof_blk[top[k]]; k++) {
            char where[96];
            fwi_where(&c->img, top[k] * 2u, c->ovl_cur == M68_NO_OVL ? -1 : c->ovl_cur, where,
                      sizeof where);
            fprintf(f, "# %14llu  %s\n", (unsigned long long)c->prof_blk[top[k]], where);
        }
    }
    m68_prof_fold((struct machine *)m);
    uint64_t (*row)[2] = calloc(c->img.nsym + 1, sizeof *row);
    if (!row)
        return -1;
    for (unsigned i = 0; i < c->img.nsym; i++) {
        row[i][0] = c->prof_sym[i];
        row[i][1] = i;
    }
    qsort(row, c->img.nsym, sizeof *row, m68_prof_cmp);
    double all = c->insns ? (double)c->insns : 1.0;
    uint64_t stores = 0;
    for (unsigned i = 0; i < c->img.nsym; i++)
        stores += c->prof_sym_st[i];
    fprintf(f, "# senko-emu --profile: 68020 instructions by function (%llu in all; "
            "%llu stores)\n"
            "# instructions  share  stores  function  overlay\n", (unsigned long long)c->insns,
            (unsigned long long)stores);
    for (unsigned i = 0; i < c->img.nsym && row[i][0]; i++) {
        const struct fwi_sym *y = &c->img.sym[row[i][1]];
        fprintf(f, "%14llu %6.2f%% %12llu  %s  %s\n", (unsigned long long)row[i][0],
                100.0 * (double)row[i][0] / all, (unsigned long long)c->prof_sym_st[row[i][1]],
                y->name, y->ovl >= 0 ? c->img.ovl[y->ovl].name : "resident");
    }
    if (c->prof_other)
        fprintf(f, "%14llu %6.2f%%  (no function)  -\n", (unsigned long long)c->prof_other,
                100.0 * (double)c->prof_other / all);
    /* the helpers' calls by caller */
    fprintf(f, "# calls of resident helpers, by caller: calls  helper  caller\n");
    for (unsigned h = 0; h < c->prof_nhelp; h++) {
        for (unsigned i = 0; i < c->img.nsym; i++) {
            row[i][0] = c->prof_calls[(size_t)h * c->img.nsym + i];
            row[i][1] = i;
        }
        qsort(row, c->img.nsym, sizeof *row, m68_prof_cmp);
        for (unsigned i = 0; i < c->img.nsym && i < 8 && row[i][0]; i++)
            fprintf(f, "%14llu  %s  %s\n", (unsigned long long)row[i][0],
                    c->img.sym[c->prof_help_sym[h]].name, c->img.sym[row[i][1]].name);
    }
    free(row);
    return 0;
}

/* Turn the profile on (before the run). */
int m68_profile_enable(struct machine *m)
{
    struct m68k *c = m68_of(m);
    if (!c)
        return -1;
    c->prof_blk = calloc(m->cfg.core_words, sizeof *c->prof_blk);
    c->prof_st = calloc(m->cfg.core_words, sizeof *c->prof_st);
    c->prof_sym_st = calloc(c->img.nsym + 1, sizeof *c->prof_sym_st);
    if (!c->prof_st || !c->prof_sym_st ||
        uc_hook_add(c->uc, &c->h_store, UC_HOOK_MEM_WRITE, (void *)m68_prof_store, m, 1, 0) !=
            UC_ERR_OK)
        return -1;
    c->prof_sym = calloc(c->img.nsym + 1, sizeof *c->prof_sym);
    c->prof_helper = calloc(m->cfg.core_words, 1);
    if (!c->prof_blk || !c->prof_sym || !c->prof_helper)
        return -1;
    for (unsigned i = 0; i < c->img.nsym && c->prof_nhelp < 48; i++) {
        const struct fwi_sym *y = &c->img.sym[i];
        size_t nl = strlen(y->name);
        if (y->ovl < 0 && (!strcmp(y->name, "memcpy") || !strcmp(y->name, "memset") ||
                           !strncmp(y->name, "__", 2) || !strncmp(y->name, "fx_p128_", 8) ||
                           /* fixed.h's called operations (FX_OP, fx_*_call) */
                           (nl > 5 && !strcmp(y->name + nl - 5, "_call")) ||
                           !strcmp(y->name, "fx_umul128") || !strcmp(y->name, "fx_smul128") ||
                           !strcmp(y->name, "fx_sat32")) &&
            y->addr / 2 < m->cfg.core_words) {
            c->prof_helper[y->addr / 2] = (uint8_t)(c->prof_nhelp + 1);
            c->prof_help_sym[c->prof_nhelp++] = i;
        }
    }
    c->prof_calls = calloc((size_t)c->prof_nhelp * c->img.nsym + 1, sizeof *c->prof_calls);
    return c->prof_calls ? 0 : -1;
}

static uint64_t m68_insns(const struct machine *m)
{
    const struct m68k *c = m68_of(m);
    return c ? c->insns : 0;
}

static void m68_info(const struct machine *m, struct mach_cpu_info *out)
{
    const struct m68k *c = m68_of(m);
    const struct fwi *f = &c->img;
    uint32_t ovl_code = 0;
    out->image_words = m->image_words;
    out->resident_code_words = f->text_bytes / 2;
    out->overlay_words = (f->ovl_end - f->ovl_base) / 2;
    out->drum_words = c->drum_bytes / 2;
    out->noverlays = f->novl < MACH_MAX_OVERLAYS ? f->novl : MACH_MAX_OVERLAYS;
    for (unsigned i = 0; i < out->noverlays; i++) {
        snprintf(out->ovl[i].name, sizeof out->ovl[i].name, "%s", f->ovl[i].name);
        out->ovl[i].words = f->ovl[i].bytes / 2;
        out->ovl[i].code_words = f->ovl[i].text_bytes / 2;
        out->ovl[i].loads = c->ovl_loads[i];
        out->overlay_loads += c->ovl_loads[i];
        if (out->ovl[i].code_words > ovl_code)
            ovl_code = out->ovl[i].code_words;
    }
    out->code_words = out->resident_code_words + ovl_code;
    out->overlay_words_loaded = c->ovl_words;
}

static void m68_destroy(struct machine *m)
{
    struct m68k *c = m68_of(m);
    if (!c)
        return;
    if (c->uc)
        uc_close(c->uc);
    fwi_free(&c->img);
    free(c->drum);
    free(c->blk);
    free(c->prof_blk);
    free(c->prof_st);
    free(c->prof_sym_st);
    free(c->prof_sym);
    free(c->prof_helper);
    free(c->prof_calls);
    free(c);
    m->cpu_state = NULL;
}

const struct mach_cpu mach_cpu_m68020 = {"m68020", m68_create, m68_run, m68_insns,
                                         m68_info, m68_destroy};
