/*
 * dev_printer.c -- the line printer (port HW_LPT_DATA): results only
 * (--probe values).  Characters go to the printer stream (standard output,
 * which carries nothing else) as they come; flushed at halt.  Write-only.
 */
#include <string.h>

#include "machine.h"

static const struct mach_reg lpt_regs[] = {
    MREG("CHARS", lpt.chars, MREG_RO),
    MREG_END};

static int lpt_reset(struct machine *m)
{
    memset(&m->lpt, 0, sizeof m->lpt);
    m->lpt.out = m->cfg.printer;
    return MST_OK;
}

static int lpt_out(struct machine *m, uint16_t port, uint16_t val)
{
    if (port != HW_LPT_DATA)
        return MST_NXP;
    fputc(val & 0xFF, m->lpt.out);
    m->lpt.chars++;
    return MST_OK;
}

static int lpt_halt(struct machine *m)
{
    fflush(m->lpt.out);
    return MST_OK;
}

const struct mach_dev dev_printer = {
    "LPT", HW_LPT_DATA, 8, lpt_regs, lpt_reset, NULL, lpt_out, lpt_halt, NULL, NULL};
