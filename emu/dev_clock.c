/*
 * dev_clock.c -- the clock: a free-running count of machine events.  Every
 * port access and every DMA word is one event, counted by the machine
 * before the access is performed (so a read of HW_CLK_LO sees itself); the
 * count is the machine's (mach_events), the clock shows it.  Reading
 * HW_CLK_LO returns the low 16 bits and latches the high 16 for HW_CLK_HI,
 * so LO then HI is one consistent 32-bit reading.  Read-only.
 */
#include "machine.h"

struct clk {
    uint16_t latch;           /* high half latched by a read of CLK_LO */
};

static const struct mach_reg clk_regs[] = {
    {"EVENTS", offsetof(struct machine, events), 64, 1, MREG_MACH},
    MREG(struct clk, "LATCH", latch, 0),
    MREG_END};

static int clk_in(struct machine *m, void *st, uint16_t port, uint16_t *val)
{
    struct clk *c = st;
    switch (port) {
    case HW_CLK_LO:
        *val = (uint16_t)m->events;
        c->latch = (uint16_t)(m->events >> 16);
        return MST_OK;
    case HW_CLK_HI:
        *val = c->latch;
        return MST_OK;
    default:
        return MST_NXP;
    }
}

const struct mach_dev dev_clock = {
    .name = "CLK", .base = HW_CLK_LO, .nports = 8, .regs = clk_regs,
    .size = sizeof(struct clk), .in = clk_in,
};
