/*
 * hw_double.c -- test implementation of firmware/hw.h (see hw_double.h).
 * All state is in one static struct; hwd_reset() rebuilds it.  Buffers grow
 * as needed.  Unknown ports read 0 and ignore writes, as on a bus.  The
 * display is the machine's own device (emu/dev_display.c), not a copy.
 */
#include "hw_double.h"
#include "dev_display.h"
#include "hw.h"
#include "machine.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct machine hwd_bench; /* the display's machine (below) */

struct hwd_buf {
    char *s;
    size_t len, cap;
};

struct hwd_tape {
    uint8_t *data;
    size_t len, pos;
    char *name;
    size_t name_pos;
};

static struct {
    uint16_t *core;
    uint32_t core_words, stack_words;
    struct hwd_tape tape[2];
    int unit;
    uint16_t switches;
    uint16_t dial[HW_DIALS], dial_sel;
    struct hwd_buf con, lpt;
    uint16_t val_lo, val_hi;
    uint32_t measure[HW_MK_COUNT];
    uint8_t measured[HW_MK_COUNT];
    uint16_t phase;
    unsigned phase_count[HW_PH_COUNT];
    uint64_t phase_clock[HW_PH_COUNT];
    uint64_t clock;
    uint16_t clk_hi;
    uint32_t core_cap;    /* words allocated (>= core_words) */
    jmp_buf *halt_jmp;
} hwd;

static void buf_putc(struct hwd_buf *b, char ch)
{
    if (b->len + 2 > b->cap) {
        b->cap = b->cap ? 2 * b->cap : 256;
        b->s = realloc(b->s, b->cap);
        if (!b->s)
            abort();
    }
    b->s[b->len++] = ch;
    b->s[b->len] = 0;
}

void hwd_reset(uint32_t core_words, uint32_t stack_words)
{
    /* the core and the display are kept and refilled, not reallocated (a
     * fuzzer resets the machine thousands of times a second) */
    uint16_t *core = hwd.core;
    uint32_t cap = hwd.core_cap;
    for (int u = 0; u < 2; u++) {
        free(hwd.tape[u].data);
        free(hwd.tape[u].name);
    }
    free(hwd.con.s);
    free(hwd.lpt.s);
    memset(&hwd, 0, sizeof hwd);
    if (hwd_bench.ndevs && dev_display.reset(&hwd_bench, hwd_bench.st[0]) != MST_OK)
        abort();
    if (!core || cap < core_words) {
        free(core);
        cap = core_words ? core_words : 1;
        core = malloc(cap * sizeof(uint16_t));
        if (!core)
            abort();
    }
    hwd.core = core;
    hwd.core_cap = cap;
    memset(hwd.core, 0xA5, (size_t)core_words * sizeof(uint16_t)); /* every word 0xA5A5 */
    hwd.core_words = core_words;
    hwd.stack_words = stack_words;
    hwd.phase = HW_PH_BOOT;
}

void hwd_set_tape(int unit, const char *name, const void *data, size_t len)
{
    struct hwd_tape *t = &hwd.tape[unit & 1];
    free(t->data);
    free(t->name);
    t->data = malloc(len ? len : 1);
    if (!t->data)
        abort();
    if (len)
        memcpy(t->data, data, len);
    t->len = len;
    t->pos = 0;
    t->name = strdup(name ? name : "");
    t->name_pos = 0;
}

void hwd_set_tape_text(int unit, const char *name, const char *text)
{
    hwd_set_tape(unit, name, text, strlen(text));
}

void hwd_set_switches(uint16_t sw) { hwd.switches = sw; }
void hwd_set_dial(unsigned dial, uint16_t value)
{
    if (dial < HW_DIALS)
        hwd.dial[dial] = value;
}
const char *hwd_console(void) { return hwd.con.s ? hwd.con.s : ""; }
const char *hwd_printer(void) { return hwd.lpt.s ? hwd.lpt.s : ""; }

void hwd_clear_output(void)
{
    hwd.con.len = hwd.lpt.len = 0;
    if (hwd.con.s)
        hwd.con.s[0] = 0;
    if (hwd.lpt.s)
        hwd.lpt.s[0] = 0;
}

uint32_t hwd_measure(uint16_t key) { return key < HW_MK_COUNT ? hwd.measure[key] : 0; }
int hwd_measured(uint16_t key) { return key < HW_MK_COUNT && hwd.measured[key]; }
uint16_t hwd_phase(void) { return hwd.phase; }
unsigned hwd_phase_count(uint16_t p) { return p < HW_PH_COUNT ? hwd.phase_count[p] : 0; }
uint64_t hwd_phase_clock(uint16_t p) { return p < HW_PH_COUNT ? hwd.phase_clock[p] : 0; }
uint64_t hwd_clock(void) { return hwd.clock; }
static void *hwd_display(void);

const uint8_t *hwd_frame(void)
{
    hwd_display();
    return dpy_frame(&hwd_bench);
}

int hwd_run(void (*fn)(void *), void *arg)
{
    jmp_buf jb, *saved = hwd.halt_jmp;
    int code = setjmp(jb);
    if (code == 0) {
        hwd.halt_jmp = &jb;
        fn(arg);
        hwd.halt_jmp = saved;
        return -1;
    }
    hwd.halt_jmp = saved;
    return code - 1;
}

/* --- hw.h ------------------------------------------------------------------ */

uint16_t *hw_core(void) { return hwd.core; }
uint32_t hw_core_words(void) { return hwd.core_words; }
uint32_t hw_data_base(void) { return hwd.stack_words; }
void hw_overlay(int n) { (void)n; } /* all code resident, as on the host */

void hw_halt(int code)
{
    if (getenv("HWD_ECHO"))
        fprintf(stderr, "[hw_double: halt %d]\n", code);
    if (!hwd.halt_jmp) {
        fprintf(stderr, "hw_double: hw_halt(%d) outside hwd_run; console:\n%s\n", code,
                hwd_console());
        abort();
    }
    longjmp(*hwd.halt_jmp, code + 1); /* +1: code 0 must not look like setjmp's 0 */
}

/* --- the display: emu/dev_display.c itself, on a bench -------------------------
 * A struct machine with no core, no CPU and the one device, and the two
 * machine services the device calls (mach_fault, mach_state; machine.c is
 * not linked).  Created when the firmware first touches the display, so a
 * test (or the fuzzer) that never does pays nothing for it. */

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

void *mach_state(const struct machine *m, const struct mach_dev *d)
{
    for (unsigned k = 0; k < m->ndevs; k++)
        if (m->dev[k] == d)
            return m->st[k];
    return NULL;
}

static void *hwd_display(void)
{
    if (!hwd_bench.ndevs) {
        void *st = calloc(1, dev_display.size);
        hwd_bench.tick_next = UINT64_MAX;
        hwd_bench.dev[0] = &dev_display;
        hwd_bench.st[0] = st;
        hwd_bench.ndevs = 1;
        if (!st || dev_display.reset(&hwd_bench, st) != MST_OK)
            abort();
    }
    return hwd_bench.st[0];
}

/* A display register access: the device's own routine; a fault (a reserved
 * format, a register it does not have) ends the test, as it stops the
 * machine. */
static void hwd_display_st(int st, uint16_t port, const char *dir)
{
    if (st == MST_OK)
        return;
    fprintf(stderr, "hw_double: display port 0x%04X (%s): %s\n", port, dir,
            st == MST_NXP ? "no such register in that direction" : hwd_bench.fault_msg);
    abort();
}

static int hwd_is_display(uint16_t port)
{
    return port >= dev_display.base && port < dev_display.base + dev_display.nports;
}

uint16_t hw_in(uint16_t port)
{
    hwd.clock++;
    if (hwd_is_display(port)) {
        uint16_t v = 0;
        hwd_display_st(dev_display.in(&hwd_bench, hwd_display(), port, &v), port, "read");
        return v;
    }
    struct hwd_tape *t = &hwd.tape[hwd.unit];
    switch (port) {
    case HW_RDR_DATA:
        return t->data && t->pos < t->len ? t->data[t->pos++] : HW_RDR_EOF;
    case HW_RDR_NAME:
        return t->name && t->name[t->name_pos] ? (uint8_t)t->name[t->name_pos++] : 0;
    case HW_PNL_SWITCHES:
        return hwd.switches;
    case HW_PNL_DIAL:
        return hwd.dial[hwd.dial_sel];
    case HW_CLK_LO:
        hwd.clk_hi = (uint16_t)(hwd.clock >> 16);
        return (uint16_t)hwd.clock;
    case HW_CLK_HI:
        return hwd.clk_hi;
    default:
        return 0;
    }
}

void hw_out(uint16_t port, uint16_t value)
{
    hwd.clock++;
    if (hwd_is_display(port)) {
        hwd_display_st(dev_display.out(&hwd_bench, hwd_display(), port, value), port, "write");
        return;
    }
    switch (port) {
    case HW_CON_DATA:
        buf_putc(&hwd.con, (char)value);
        if (getenv("HWD_ECHO"))
            fputc((char)value, stderr);
        break;
    case HW_LPT_DATA:
        buf_putc(&hwd.lpt, (char)value);
        break;
    case HW_RDR_UNIT:
        hwd.unit = value & 1;
        hwd.tape[hwd.unit].name_pos = 0;
        break;
    case HW_PNL_PHASE:
        hwd.phase = value;
        if (value < HW_PH_COUNT) {
            hwd.phase_count[value]++;
            hwd.phase_clock[value] = hwd.clock;
        }
        break;
    case HW_PNL_DIAL_SEL:
        hwd.dial_sel = value < HW_DIALS ? value : 0;
        break;
    case HW_PNL_VAL_LO:
        hwd.val_lo = value;
        break;
    case HW_PNL_VAL_HI:
        hwd.val_hi = value;
        break;
    case HW_PNL_KEY:
        if (value < HW_MK_COUNT) {
            hwd.measure[value] = (uint32_t)hwd.val_hi << 16 | hwd.val_lo;
            hwd.measured[value] = 1;
        }
        break;
    default:
        break;
    }
}

void hw_dma(uint16_t port, int direction, uint16_t core_index, uint16_t count)
{
    if ((uint32_t)core_index + count > hwd.core_words) {
        fprintf(stderr, "hw_double: DMA beyond core (%u + %u > %u)\n", core_index, count,
                hwd.core_words);
        abort();
    }
    for (uint32_t i = 0; i < count; i++) {
        if (direction == HW_DMA_OUT)
            hw_out(port, hwd.core[core_index + i]);
        else
            hwd.core[core_index + i] = hw_in(port);
    }
}
