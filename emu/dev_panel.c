/*
 * dev_panel.c -- the front panel: the operator's switch register
 * (HW_PNL_SWITCHES, read-only, set from the command line), the phase lamps
 * (HW_PNL_PHASE: the machine timestamps each phase with CLOCK_MONOTONIC and
 * counts its events; the display hears of it, for frame begin/end) and the
 * measurement lamps (VAL_LO, VAL_HI, then KEY records HI<<16|LO under a
 * HW_MK_* key, for --stats) and the thumbwheel dials (set from the command
 * line: DIAL_SEL selects one, DIAL reads it; a dial out of range is a
 * machine fault).
 *
 * Invariants: phase < HW_PH_COUNT; phase_ns/phase_events hold the closed
 * stretches of each phase, the open one runs from phase_t0_ns/phase_e0 and
 * is closed at halt.  A phase or key out of range is a machine fault.
 */
#include <string.h>

#include "machine.h"

static const struct mach_reg pnl_regs[] = {
    MREG("SWITCHES", pnl.switches, 0),
    MREG("PHASE", pnl.phase, MREG_RO),
    MREG("VAL_LO", pnl.val_lo, 0),
    MREG("VAL_HI", pnl.val_hi, 0),
    MREG("DIAL_SEL", pnl.dial_sel, 0),
    MREGA("DIAL", pnl.dial, 0),
    MREG("MEASURED", pnl.measured, MREG_RO),
    MREGA("MEASURE", pnl.measure, MREG_RO),
    MREGA("PHASE_NS", pnl.phase_ns, MREG_RO),
    MREGA("PHASE_EVENTS", pnl.phase_events, MREG_RO),
    MREGA("PHASE_INSNS", pnl.phase_insns, MREG_RO),
    MREGA("PHASE_ENTRIES", pnl.phase_entries, MREG_RO),
    MREG_END};

static void pnl_close_phase(struct machine *m, uint64_t now)
{
    struct pnl_state *p = &m->pnl;
    p->phase_ns[p->phase] += now - p->phase_t0_ns;
    p->phase_events[p->phase] += m->clk.events - p->phase_e0;
    uint64_t insns = mach_insns(m);
    p->phase_insns[p->phase] += insns - p->phase_i0;
    p->phase_t0_ns = now;
    p->phase_e0 = m->clk.events;
    p->phase_i0 = insns;
}

static int pnl_reset(struct machine *m)
{
    memset(&m->pnl, 0, sizeof m->pnl);
    m->pnl.switches = m->cfg.switches;
    memcpy(m->pnl.dial, m->cfg.dials, sizeof m->pnl.dial);
    m->pnl.phase = HW_PH_BOOT;
    m->pnl.phase_entries[HW_PH_BOOT] = 1;
    return MST_OK;
}

static int pnl_in(struct machine *m, uint16_t port, uint16_t *val)
{
    switch (port) {
    case HW_PNL_SWITCHES: *val = m->pnl.switches; return MST_OK;
    case HW_PNL_PHASE: *val = m->pnl.phase; return MST_OK;
    case HW_PNL_VAL_LO: *val = m->pnl.val_lo; return MST_OK;
    case HW_PNL_VAL_HI: *val = m->pnl.val_hi; return MST_OK;
    case HW_PNL_DIAL_SEL: *val = m->pnl.dial_sel; return MST_OK;
    case HW_PNL_DIAL: *val = m->pnl.dial[m->pnl.dial_sel]; return MST_OK;
    default: return MST_NXP;
    }
}

static int pnl_out(struct machine *m, uint16_t port, uint16_t val)
{
    struct pnl_state *p = &m->pnl;
    switch (port) {
    case HW_PNL_PHASE:
        if (val >= HW_PH_COUNT) {
            mach_fault(m, MACH_FAULT_DEVICE, "machine fault: panel: no phase %u", val);
            return MST_FAULT;
        }
        pnl_close_phase(m, mach_now_ns());
        p->phase = val;
        p->phase_entries[val]++;
        dsp_phase(m, val);
        return MST_OK;
    case HW_PNL_DIAL_SEL:
        if (val >= HW_DIALS) {
            mach_fault(m, MACH_FAULT_DEVICE, "machine fault: panel: no dial %u (0..%u)", val,
                       HW_DIALS - 1);
            return MST_FAULT;
        }
        p->dial_sel = val;
        return MST_OK;
    case HW_PNL_VAL_LO: p->val_lo = val; return MST_OK;
    case HW_PNL_VAL_HI: p->val_hi = val; return MST_OK;
    case HW_PNL_KEY:
        if (val == 0 || val >= HW_MK_COUNT) {
            mach_fault(m, MACH_FAULT_DEVICE,
                       "machine fault: panel: no measurement key %u (1..%u)", val,
                       HW_MK_COUNT - 1);
            return MST_FAULT;
        }
        p->measure[val] = (uint32_t)p->val_hi << 16 | p->val_lo;
        p->measured |= 1u << val;
        return MST_OK;
    default:
        return MST_NXP;
    }
}

static int pnl_halt(struct machine *m)
{
    pnl_close_phase(m, m->t0_ns + m->run_ns);
    return MST_OK;
}

const struct mach_dev dev_panel = {
    "PNL", HW_PNL_SWITCHES, 8, pnl_regs, pnl_reset, pnl_in, pnl_out, pnl_halt, NULL, NULL};
