/*
 * dev_clock.c -- the clock: a free-running count of machine events.  Every
 * port access and every DMA word is one event, counted by the machine
 * before the access is performed (so a read of HW_CLK_LO sees itself).
 * Reading HW_CLK_LO returns the low 16 bits and latches the high 16 for
 * HW_CLK_HI, so LO then HI is one consistent 32-bit reading.  Read-only.
 */
#include "machine.h"

static const struct mach_reg clk_regs[] = {
    MREG("EVENTS", clk.events, 0),
    MREG("LATCH", clk.latch, 0),
    MREG_END};

static int clk_reset(struct machine *m)
{
    m->clk.events = 0;
    m->clk.latch = 0;
    return MST_OK;
}

static int clk_in(struct machine *m, uint16_t port, uint16_t *val)
{
    switch (port) {
    case HW_CLK_LO:
        *val = (uint16_t)m->clk.events;
        m->clk.latch = (uint16_t)(m->clk.events >> 16);
        return MST_OK;
    case HW_CLK_HI:
        *val = m->clk.latch;
        return MST_OK;
    default:
        return MST_NXP;
    }
}

const struct mach_dev dev_clock = {
    "CLK", HW_CLK_LO, 8, clk_regs, clk_reset, clk_in, NULL, NULL, NULL, NULL};
