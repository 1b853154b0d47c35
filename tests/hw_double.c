/*
 * hw_double.c -- test implementation of firmware/hw.h (see hw_double.h).
 * All state is in one static struct; hwd_reset() rebuilds it.  Buffers grow
 * as needed.  Unknown ports read 0 and ignore writes, as on a bus.
 */
#include "hw_double.h"
#include "hw.h"

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

#define HWD_FRAME_BYTES ((size_t)HW_DSP_WIDTH * HW_DSP_HEIGHT * 3)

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
    /* display */
    uint8_t *frame;       /* HWD_FRAME_BYTES, kept across resets */
    int frame_used;       /* written or read since the last reset */
    uint16_t csr, x, y, mask;
    int half; /* RGB2: 1 after the R<<8|G word of a pixel */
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
    /* the core and the frame memory are kept and refilled, not reallocated
     * (a fuzzer resets the machine thousands of times a second) */
    uint16_t *core = hwd.core;
    uint32_t cap = hwd.core_cap;
    int frame_used = hwd.frame_used;
    for (int u = 0; u < 2; u++) {
        free(hwd.tape[u].data);
        free(hwd.tape[u].name);
    }
    free(hwd.con.s);
    free(hwd.lpt.s);
    uint8_t *frame = hwd.frame;
    memset(&hwd, 0, sizeof hwd);
    hwd.frame = frame;
    if (!hwd.frame && !(hwd.frame = calloc(1, HWD_FRAME_BYTES)))
        abort();
    if (frame_used)
        memset(hwd.frame, 0, HWD_FRAME_BYTES);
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
    hwd.mask = HW_DSP_R | HW_DSP_G | HW_DSP_B;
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
uint8_t *hwd_frame(void)
{
    if (!hwd.frame && !(hwd.frame = calloc(1, HWD_FRAME_BYTES)))
        abort();
    hwd.frame_used = 1;
    return hwd.frame;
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

/* The display: pixel (x, y), plane p (0 R, 1 G, 2 B). */
static uint8_t *dsp_px(void)
{
    hwd.frame_used = 1;
    return &hwd.frame[((size_t)(hwd.y % HW_DSP_HEIGHT) * HW_DSP_WIDTH + hwd.x % HW_DSP_WIDTH) * 3];
}

static void dsp_step(void)
{
    hwd.half = 0;
    if (!(hwd.csr & HW_DSP_CSR_AUTOINC))
        return;
    if (++hwd.x >= HW_DSP_WIDTH) {
        hwd.x = 0;
        hwd.y = (uint16_t)((hwd.y + 1) % HW_DSP_HEIGHT);
    }
}

static void dsp_put(int plane, uint8_t v)
{
    if (hwd.mask & (1 << plane))
        dsp_px()[plane] = v;
}

static void dsp_write(uint16_t v)
{
    switch (hwd.csr & HW_DSP_CSR_FMT_MASK) {
    case HW_DSP_FMT_RG16:
        dsp_put(0, (uint8_t)(v >> 8));
        dsp_put(1, (uint8_t)v);
        dsp_step();
        break;
    case HW_DSP_FMT_RGB2:
        if (!hwd.half) {
            dsp_put(0, (uint8_t)(v >> 8));
            dsp_put(1, (uint8_t)v);
            hwd.half = 1;
        } else {
            dsp_put(2, (uint8_t)v);
            dsp_step();
        }
        break;
    default: /* PLANE */
        for (int p = 0; p < 3; p++)
            dsp_put(p, (uint8_t)v);
        dsp_step();
        break;
    }
}

static uint16_t dsp_read(void)
{
    uint8_t *px = dsp_px();
    uint16_t v;
    switch (hwd.csr & HW_DSP_CSR_FMT_MASK) {
    case HW_DSP_FMT_RG16:
        v = (uint16_t)(px[0] << 8 | px[1]);
        dsp_step();
        return v;
    case HW_DSP_FMT_RGB2:
        if (!hwd.half) {
            hwd.half = 1;
            return (uint16_t)(px[0] << 8 | px[1]);
        }
        v = px[2];
        dsp_step();
        return v;
    default:
        v = 0;
        for (int p = 2; p >= 0; p--)
            if (hwd.mask & (1 << p))
                v = px[p];
        dsp_step();
        return v;
    }
}

uint16_t hw_in(uint16_t port)
{
    hwd.clock++;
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
    case HW_DSP_CSR:
        return (uint16_t)((hwd.csr & ~HW_DSP_CSR_ERASE) | HW_DSP_CSR_READY);
    case HW_DSP_X:
        return hwd.x;
    case HW_DSP_Y:
        return hwd.y;
    case HW_DSP_MASK:
        return hwd.mask;
    case HW_DSP_DATA:
        return dsp_read();
    default:
        return 0;
    }
}

void hw_out(uint16_t port, uint16_t value)
{
    hwd.clock++;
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
    case HW_DSP_CSR:
        hwd.csr = value & (HW_DSP_CSR_AUTOINC | HW_DSP_CSR_FMT_MASK);
        hwd.half = 0;
        if (value & HW_DSP_CSR_ERASE)
            for (size_t i = 0; i < HWD_FRAME_BYTES; i++)
                if (hwd.mask & (1 << (i % 3)))
                    hwd.frame[i] = 0;
        break;
    case HW_DSP_X:
        hwd.x = value % HW_DSP_WIDTH;
        hwd.half = 0;
        break;
    case HW_DSP_Y:
        hwd.y = value % HW_DSP_HEIGHT;
        hwd.half = 0;
        break;
    case HW_DSP_MASK:
        hwd.mask = value & 7;
        break;
    case HW_DSP_DATA:
        dsp_write(value);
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
