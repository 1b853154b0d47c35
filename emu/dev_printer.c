/*
 * dev_printer.c -- the line printer (port HW_LPT_DATA): results only
 * (--probe values).  Characters go to the printer stream (standard output,
 * which carries nothing else) as they come; flushed at halt.  Write-only.
 */
#include "machine.h"

struct lpt {
    FILE *out;
    uint64_t chars;
};

static const struct mach_reg lpt_regs[] = {
    MREG(struct lpt, "CHARS", chars, MREG_RO),
    MREG_END};

static int lpt_reset(struct machine *m, void *st)
{
    struct lpt *l = st;
    l->out = m->cfg.printer;
    return MST_OK;
}

static int lpt_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct lpt *l = st;
    (void)m;
    if (port != HW_LPT_DATA)
        return MST_NXP;
    fputc(val & 0xFF, l->out);
    l->chars++;
    return MST_OK;
}

static int lpt_halt(struct machine *m, void *st)
{
    struct lpt *l = st;
    (void)m;
    fflush(l->out);
    return MST_OK;
}

const struct mach_dev dev_printer = {
    .name = "LPT", .base = HW_LPT_DATA, .nports = 8, .regs = lpt_regs,
    .size = sizeof(struct lpt), .reset = lpt_reset, .out = lpt_out, .halt = lpt_halt,
};
