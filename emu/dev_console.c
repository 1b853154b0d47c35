/*
 * dev_console.c -- the console teleprinter (port HW_CON_DATA): the
 * operator's log.  Characters are collected into lines and each whole line
 * goes to the console stream (standard error) at once, unprefixed; a
 * partial line is written at halt.  Write-only.
 */
#include "machine.h"

struct con {
    FILE *out;
    char line[256];
    uint32_t len;             /* characters waiting for the end of the line */
    uint64_t chars;
};

static const struct mach_reg con_regs[] = {
    MREG(struct con, "LEN", len, MREG_RO),
    MREG(struct con, "CHARS", chars, MREG_RO),
    MREG_END};

static void con_flush(struct con *c)
{
    if (c->len) {
        fwrite(c->line, 1, c->len, c->out);
        c->len = 0;
    }
    fflush(c->out);
}

static int con_reset(struct machine *m, void *st)
{
    struct con *c = st;
    c->out = m->cfg.console;
    return MST_OK;
}

static int con_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct con *c = st;
    (void)m;
    if (port != HW_CON_DATA)
        return MST_NXP;
    c->line[c->len++] = (char)(val & 0xFF);
    c->chars++;
    if ((val & 0xFF) == '\n' || c->len == sizeof c->line)
        con_flush(c);
    return MST_OK;
}

static int con_halt(struct machine *m, void *st)
{
    (void)m;
    con_flush(st);
    return MST_OK;
}

const struct mach_dev dev_console = {
    .name = "CON", .base = HW_CON_DATA, .nports = 8, .regs = con_regs,
    .size = sizeof(struct con), .reset = con_reset, .out = con_out, .halt = con_halt,
};
