/*
 * dev_console.c -- the console teleprinter (port HW_CON_DATA): the
 * operator's log.  Characters are collected into lines and each whole line
 * goes to the console stream (standard error) at once, unprefixed; a
 * partial line is written at halt.  Write-only.
 */
#include <string.h>

#include "machine.h"

static const struct mach_reg con_regs[] = {
    MREG("LEN", con.len, MREG_RO),
    MREG("CHARS", con.chars, MREG_RO),
    MREG_END};

static void con_flush(struct machine *m)
{
    struct con_state *c = &m->con;
    if (c->len) {
        fwrite(c->line, 1, c->len, c->out);
        c->len = 0;
    }
    fflush(c->out);
}

static int con_reset(struct machine *m)
{
    memset(&m->con, 0, sizeof m->con);
    m->con.out = m->cfg.console;
    return MST_OK;
}

static int con_out(struct machine *m, uint16_t port, uint16_t val)
{
    struct con_state *c = &m->con;
    if (port != HW_CON_DATA)
        return MST_NXP;
    c->line[c->len++] = (char)(val & 0xFF);
    c->chars++;
    if ((val & 0xFF) == '\n' || c->len == sizeof c->line)
        con_flush(m);
    return MST_OK;
}

static int con_halt(struct machine *m)
{
    con_flush(m);
    return MST_OK;
}

const struct mach_dev dev_console = {
    "CON", HW_CON_DATA, 8, con_regs, con_reset, NULL, con_out, con_halt, NULL, NULL};
