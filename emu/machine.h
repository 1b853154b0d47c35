/*
 * machine.h -- the emulated machine: core memory, the device list, the run
 * loop and its measurements.  A reconstruction of an OKITAC System 50/40
 * with a Graphica M508R display (docs/machine.md): the originals' ISA and
 * registers are not public, so the machine offers the port map of
 * firmware/hw.h, in the manner of SIMH.
 *
 * Two CPUs run the firmware (cfg.cpu): the emulated Motorola 68020
 * (cpu_m68k.c, Unicorn) runs the image build/senko-fw.elf out of core, its
 * devices memory-mapped; the host CPU (cpu_host.c) runs the same sources
 * compiled for the host, calling the hw_* functions directly.  The devices,
 * core, faults and measurements are this file's and the same for both.
 *
 * Life of a machine (who calls what, and when):
 *   mach_cfg_default(&cfg); ... set fields ...     senko-emu or a test
 *   mach_create(&m, &cfg, why, sizeof why)        once; allocates core, loads
 *                                                 the image, reads tapes
 *   serial_open(m, ...) / dpy_listen(m, ...)       optional: add a device (the
 *                                                 serial line), attach observers
 *   mach_run(m)                                   once; runs the firmware until
 *                                                 it halts or faults
 *   mach_finish(m)                                after the run: devices that serve
 *                                                 (the serial line) do so
 *   mach_destroy(m)
 *
 * Every device has the same shape (struct mach_dev: name, ports, register
 * table, the size of its state, routines) and sits in one list: the
 * standard devices (machine.c) and any the front end adds (mach_add_device:
 * senko-emu's serial line).  A device's state is its own file's type; the
 * machine allocates it and its register table describes it by offset, so
 * mach_examine / mach_deposit work on any device without its help.  The
 * devices hear of each other only through the machine: DMA goes to the
 * device's own fast path, a phase the panel records goes to every device
 * that listens (mach_phase).  Time inside the machine is counted in events
 * (every port access and every DMA word is one), so a run is deterministic;
 * wall-clock time is only measured, for --stats.
 *
 * Faults: an access to a port no device decodes, a direction a register
 * does not support, a DMA beyond core, the firmware running its stack past
 * its end, the firmware returning from its entry, halting with HW_HALT_BUG,
 * and on the 68020 a bus error, an illegal instruction, an address error,
 * a divide by zero or the instruction limit: the run stops, mach_run returns
 * MACH_EXIT_FAULT (3) and mach_fault_msg() says what happened (on the 68020
 * naming the PC).
 */
#ifndef SENKO_MACHINE_H
#define SENKO_MACHINE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "hw.h"

/* --- settings ------------------------------------------------------------- */

#define MACH_CORE_DEFAULT 49152u  /* 48 kW: the OKITAC's user area */
#define MACH_CORE_MIN 1u        /* smaller than the stack: core exhausted */
#define MACH_CORE_MAX 65536u      /* 16-bit word addresses */
#define MACH_STACK_DEFAULT 4096u  /* see docs/machine.md for the measured need */
#define MACH_STACK_MIN 256u
#define MACH_STACK_MAX 65535u
#define MACH_STACK_PAINT 0x5AA5u  /* core words are painted with this before the run */
#define MACH_TAPES 2              /* reader units */

enum mach_cpu_kind {
    MACH_CPU_HOST = 0,            /* cfg.entry, compiled for the host */
    MACH_CPU_M68020 = 1           /* cfg.image, run by the emulated 68020 */
};

struct mach_cfg {
    uint32_t core_words;          /* MACH_CORE_MIN..MACH_CORE_MAX */
    uint32_t stack_words;         /* MACH_STACK_MIN..MACH_STACK_MAX; with the image
                                     (68020) it must fit in core_words */
    enum mach_cpu_kind cpu;       /* default MACH_CPU_HOST (senko-emu: 68020) */
    void (*entry)(void);          /* host CPU: run on the core stack: fw_main, or a test's */
    const char *image;            /* 68020: the ELF image file ... */
    const void *image_mem;        /* ... or its bytes (then image is only its name) */
    size_t image_len;
    uint64_t max_insns;           /* 68020: > 0: a fault after this many instructions */
    uint16_t switches;            /* front panel, HW_SW_* */
    uint16_t dials[HW_DIALS];     /* front panel thumbwheels, HW_DIAL_* */
    const char *tape[MACH_TAPES]; /* reader units: file names (NULL: no tape) */
    const void *tape_mem[MACH_TAPES]; /* ...or the tape's bytes (then tape[]
                                         is only its label) */
    size_t tape_len[MACH_TAPES];
    FILE *console;                /* console teleprinter (NULL: stderr) */
    FILE *printer;                /* line printer (NULL: stdout) */
    uint64_t max_events;          /* > 0: a fault after this many events */
};

/* Results of mach_create / mach_run, usable directly as exit codes. */
#define MACH_EXIT_OK 0
#define MACH_EXIT_USAGE 1   /* settings out of range, or halt HW_HALT_USAGE */
#define MACH_EXIT_SCENE 2   /* a tape cannot be read, or halt HW_HALT_SCENE */
#define MACH_EXIT_FAULT 3   /* halt HW_HALT_CORE, or any machine fault */

enum mach_fault {
    MACH_FAULT_NONE = 0,
    MACH_FAULT_STACK,       /* stack ran into the guard below word 0 */
    MACH_FAULT_BOUNDS,      /* an access beyond the last page of core */
    MACH_FAULT_PORT,        /* no device decodes the port, or wrong direction */
    MACH_FAULT_DEVICE,      /* a device refused an access (message says why) */
    MACH_FAULT_DMA,         /* DMA beyond the end of core */
    MACH_FAULT_RETURN,      /* the entry function returned */
    MACH_FAULT_BUG,         /* halt HW_HALT_BUG */
    MACH_FAULT_HALT,        /* halt with a code hw.h does not define */
    MACH_FAULT_EVENTS,      /* more events than cfg.max_events */
    MACH_FAULT_BUS,         /* 68020: an access outside core and the device windows */
    MACH_FAULT_CPU,         /* 68020: an exception (illegal instruction, address
                               error, divide by zero, ...) */
    MACH_FAULT_INSNS,       /* 68020: more instructions than cfg.max_insns */
    MACH_FAULT_NOMEM        /* no host memory for the machine (at create) */
};

/* --- devices -------------------------------------------------------------- */

struct machine;

/* Status of every device routine (SIMH's t_stat). */
#define MST_OK 0
#define MST_NXP 1   /* this register does not exist / not in that direction */
#define MST_FAULT 2 /* the device set a fault message (mach_fault) */

/* One entry of a device's register table: a field of the device's state
 * (the block the machine keeps for it), or with MREG_MACH a field of
 * struct machine that the device shows (the clock's event count). */
struct mach_reg {
    const char *name;
    size_t offset;      /* offsetof(the device's state type, field) */
    unsigned width;     /* bits: 8, 16, 32 or 64 */
    unsigned depth;     /* elements: 1 for a scalar */
    unsigned flags;     /* MREG_* */
};
#define MREG_RO 1       /* examine only */
#define MREG_MACH 2     /* offset into struct machine, not the device's state */
#define MREG_FIELD(T, f) (((T *)0)->f)
#define MREG(T, n, f, fl) {n, offsetof(T, f), 8 * sizeof MREG_FIELD(T, f), 1, fl}
#define MREGA(T, n, f, fl) {n, offsetof(T, f), 8 * sizeof MREG_FIELD(T, f)[0], \
        sizeof MREG_FIELD(T, f) / sizeof MREG_FIELD(T, f)[0], fl}
#define MREG_END {NULL, 0, 0, 0, 0}

/* A device: every one has this shape, and the machine knows no other.  Its
 * state is a block of `size` bytes that the machine allocates (zeroed) and
 * hands to every routine as `st`; the type of that block is the device
 * file's own.  Every routine may be NULL. */
struct mach_dev {
    const char *name;             /* "CON", "RDR", ... */
    uint16_t base, nports;        /* ports [base, base + nports); 0 ports: none */
    const struct mach_reg *regs;  /* ends with a NULL name */
    size_t size;                  /* bytes of state */
    int (*reset)(struct machine *m, void *st);              /* when attached */
    int (*in)(struct machine *m, void *st, uint16_t port, uint16_t *val);
    int (*out)(struct machine *m, void *st, uint16_t port, uint16_t val);
    /* A block transfer's fast path (mach_dma): move up to n words between w
     * and the port, exactly as n accesses of in/out would, each counted as
     * a machine event (m->events) just before it, stopping before the event
     * at m->tick_next (the machine's work); returns the words done, 0 when
     * it does not take this port or this state (the machine then makes
     * one access through in/out and asks again). */
    uint32_t (*dma)(struct machine *m, void *st, uint16_t port, int out, uint16_t *w,
                    uint32_t n);
    /* The firmware entered a phase (HW_PH_*): the panel tells the machine
     * (mach_phase), the machine tells every device that has this. */
    void (*phase)(struct machine *m, void *st, uint16_t phase);
    int (*halt)(struct machine *m, void *st);   /* the firmware stopped: flush */
    int (*finish)(struct machine *m, void *st); /* after the run; returns an exit code */
    void (*close)(struct machine *m, void *st); /* at destroy: free what it holds */
};

#define MACH_MAX_DEVS 16

/* --- the machine ---------------------------------------------------------- */

struct mach_cpu;

struct machine {
    struct mach_cfg cfg;
    const struct mach_cpu *cpu;  /* cpu_host.c or cpu_m68k.c */
    void *cpu_state;             /* the CPU's own (owned by it) */
    uint16_t *core;           /* word 0; a PROT_NONE guard lies below it */
    uint8_t *map;             /* the whole mapping (guard + core + slack) */
    size_t map_len, guard_len, core_len;
    int core_be;              /* core words are big-endian (the 68020's) */
    uint32_t image_words;     /* words [0, image_words): the firmware image (68020) */
    uint32_t stack_lo;        /* the stack: words [stack_lo, data_base) */
    uint32_t data_base;       /* first word of the firmware's data (hw_data_base) */

    /* the devices: the standard list, then any the front end added */
    unsigned ndevs;
    const struct mach_dev *dev[MACH_MAX_DEVS];
    void *st[MACH_MAX_DEVS];  /* each one's state */
    uint8_t devport[8192];    /* port >> 3 -> 1 + index in dev[], 0: none */
    uint64_t events;          /* every port access and DMA word (the clock shows it) */
    uint64_t tick_next;       /* events count at which the service or limit is due */
    struct {                  /* mach_set_service */
        void (*fn)(void *ctx);
        void *ctx;
        uint64_t every, next;
    } svc;

    /* the run */
    int ran, running, halt_code, exit_code;
    enum mach_fault fault;
    char fault_msg[256];
    uint32_t stack_peak;      /* words of the stack ever touched */
    uint32_t heap_touched;    /* words from data_base to the highest word of data
                                 written (painted core, see mach_run) */
    uint64_t run_ns;          /* reset to halt, wall clock */
    uint64_t t0_ns;
};

/* The image, for --stats: words of core it takes, of which code (resident
 * code and the overlay region's code), the overlays and their loads. */
#define MACH_MAX_OVERLAYS 8
struct mach_cpu_info {
    uint32_t image_words, code_words, resident_code_words;
    uint32_t overlay_words;       /* the overlay region (the largest overlay) */
    uint32_t drum_words;          /* every overlay, as stored on the drum */
    unsigned noverlays;
    struct {
        char name[16];
        uint32_t words, code_words;
        uint64_t loads;
    } ovl[MACH_MAX_OVERLAYS];
    uint64_t overlay_loads, overlay_words_loaded;
};

/* A CPU (cpu_host.c, cpu_m68k.c): what the machine asks of it. */
struct mach_cpu {
    const char *name;         /* "host", "m68020" (--stats "cpu") */
    /* after core is mapped and before the devices reset: load what runs,
     * set image_words; MACH_EXIT_* with a one-line reason */
    int (*create)(struct machine *m, char *why, size_t whylen);
    /* core is painted: run until halt or fault (sets halt_code / fault) */
    void (*run)(struct machine *m);
    /* instructions executed so far (0 where not counted) */
    uint64_t (*insns)(const struct machine *m);
    /* what the image holds and did (NULL on the host: nothing in core) */
    void (*info)(const struct machine *m, struct mach_cpu_info *out);
    void (*destroy)(struct machine *m);
};
extern const struct mach_cpu mach_cpu_host, mach_cpu_m68020;

/* --- API -------------------------------------------------------------------- */

void mach_cfg_default(struct mach_cfg *cfg);

/* Check cfg, allocate core and the frame memory, mount the tapes, reset
 * every device.  Returns MACH_EXIT_OK with *out set, or MACH_EXIT_USAGE
 * (settings), MACH_EXIT_SCENE (a tape cannot be read) or MACH_EXIT_FAULT
 * (the stack does not fit in core: "core exhausted: ...", or no host
 * memory) with a one-line reason in why. */
int mach_create(struct machine **out, const struct mach_cfg *cfg, char *why, size_t whylen);

/* Run cfg.entry on the core stack until it halts or faults.  Once per
 * machine.  Returns the exit code (MACH_EXIT_*). */
int mach_run(struct machine *m);

/* After the run: each device's finish routine (the serial line serves the
 * final frame).  Returns the worst exit code they gave (0, or 4). */
int mach_finish(struct machine *m);

void mach_destroy(struct machine *m);

/* The fault's message ("machine fault: ..."), "" when none. */
const char *mach_fault_msg(const struct machine *m);

/* Record a fault (devices call this and return MST_FAULT).  The first
 * fault of a run wins. */
void mach_fault(struct machine *m, enum mach_fault f, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The register tables: look a register up by device and name; examine or
 * deposit element `ix`.  Return 0, or -1 when there is no such register
 * (deposit: or it is read-only). */
int mach_examine(const struct machine *m, const char *dev, const char *reg,
                 unsigned ix, uint64_t *val);
int mach_deposit(struct machine *m, const char *dev, const char *reg,
                 unsigned ix, uint64_t val);
/* Print every device's registers (scalars only), one "DEV.REG=value" line each. */
void mach_dump_regs(const struct machine *m, FILE *f);

/* A routine to call while the firmware runs, every `every` machine events
 * (at the port access that reaches the count), on the device stack: for
 * the serial line to accept a host or answer it mid-run.  Deterministic in
 * events; during long stretches without port accesses it is not called.
 * fn NULL removes it. */
void mach_set_service(struct machine *m, void (*fn)(void *ctx), void *ctx, uint64_t every);

/* Wall clock for measurements (CLOCK_MONOTONIC, ns). */
uint64_t mach_now_ns(void);

/* Instructions the CPU executed so far (0 on the host CPU). */
uint64_t mach_insns(const struct machine *m);
/* 68020 only (cpu_m68k.c): count instructions per function for a profile
 * written after the run; -1 on the host CPU. */
int m68_profile_enable(struct machine *m);
int m68_profile_write(const struct machine *m, FILE *f);
int m68_unicorn_stock(void);
/* The image's figures (all 0 on the host CPU). */
void mach_cpu_info(const struct machine *m, struct mach_cpu_info *out);

/* --- for the CPUs: the firmware's accesses ------------------------------------
 * One port access (one machine event); a block transfer (one event per
 * word, exactly as word by word); each returns MST_OK, or MST_FAULT with the
 * fault recorded.  Core words are given and taken in host order. */
int mach_port_in(struct machine *m, uint16_t port, uint16_t *val);
int mach_port_out(struct machine *m, uint16_t port, uint16_t val);
int mach_dma(struct machine *m, uint16_t port, int dir, uint16_t core_index, uint16_t count);
/* core word i in host order, whatever the CPU's byte order */
static inline uint16_t mach_core_get(const struct machine *m, uint32_t i)
{
    uint16_t v = m->core[i];
    return m->core_be ? (uint16_t)(v << 8 | v >> 8) : v;
}
static inline void mach_core_set(struct machine *m, uint32_t i, uint16_t v)
{
    m->core[i] = m->core_be ? (uint16_t)(v << 8 | v >> 8) : v;
}

/* --- for devices -------------------------------------------------------------- */

/* Machine events so far (every port access and DMA word). */
static inline uint64_t mach_events(const struct machine *m)
{
    return m->events;
}

/* The panel: the firmware entered phase p; every device with a phase
 * routine hears of it, in list order. */
void mach_phase(struct machine *m, uint16_t p);

/* Add device d to a machine after mach_create and before mach_run (the
 * standard ones are there already): its state is allocated and zeroed,
 * its ports mapped, its reset run.  Returns its state, or NULL with a
 * one-line reason in why (no room, ports taken, no memory, reset failed). */
void *mach_add_device(struct machine *m, const struct mach_dev *d, char *why, size_t whylen);

/* The state of device d in m, NULL when m has no such device (for a
 * device's own functions that observers call, e.g. dpy_frame). */
void *mach_state(const struct machine *m, const struct mach_dev *d);

/* Derived numbers for --stats. */
uint32_t mach_heap_peak(const struct machine *m);   /* HW_MK_HEAP_PEAK, 0 if unset */
uint32_t mach_core_peak(const struct machine *m);   /* stack peak + heap peak */

#endif
