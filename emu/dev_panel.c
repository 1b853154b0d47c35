/*
 * dev_panel.c -- the front panel: the operator's switch register
 * (HW_PNL_SWITCHES, read-only, set from the command line), the phase lamps
 * (HW_PNL_PHASE: the machine timestamps each phase with CLOCK_MONOTONIC and
 * counts its events and instructions; every device that listens hears of
 * it through the machine, mach_phase: the display, for frame begin/end),
 * the measurement lamps (VAL_LO, VAL_HI, then KEY records HI<<16|LO under a
 * HW_MK_* key, for --stats) and the thumbwheel dials (set from the command
 * line: DIAL_SEL selects one, DIAL reads it; a dial out of range is a
 * machine fault).
 *
 * Invariants: phase < HW_PH_COUNT; phase_ns/phase_events/phase_insns hold
 * the closed stretches of each phase, the open one runs from phase_t0_ns
 * (wall time since the run began), phase_e0 and phase_i0, and is closed at
 * halt.  A phase or key out of range is a machine fault.
 */
#include <string.h>

#include "machine.h"

struct pnl {
    uint16_t switches;
    uint16_t dial_sel;        /* the dial HW_PNL_DIAL reads */
    uint16_t dial[HW_DIALS];
    uint16_t phase;
    uint16_t val_lo, val_hi;
    uint32_t measure[HW_MK_COUNT];
    uint32_t measured;        /* bit k: key k was recorded */
    uint64_t phase_t0_ns;     /* when the current phase began, since the run began */
    uint64_t phase_e0;        /* event count then */
    uint64_t phase_i0;        /* instruction count then */
    uint64_t phase_ns[HW_PH_COUNT];     /* wall time spent in each phase */
    uint64_t phase_events[HW_PH_COUNT]; /* events in each phase */
    uint64_t phase_insns[HW_PH_COUNT];  /* instructions in each phase (68020) */
    uint32_t phase_entries[HW_PH_COUNT];
};

#define R(n, f, fl) MREG(struct pnl, n, f, fl)
#define RA(n, f, fl) MREGA(struct pnl, n, f, fl)
static const struct mach_reg pnl_regs[] = {
    R("SWITCHES", switches, 0),
    R("PHASE", phase, MREG_RO),
    R("VAL_LO", val_lo, 0),
    R("VAL_HI", val_hi, 0),
    R("DIAL_SEL", dial_sel, 0),
    RA("DIAL", dial, 0),
    R("MEASURED", measured, MREG_RO),
    RA("MEASURE", measure, MREG_RO),
    RA("PHASE_NS", phase_ns, MREG_RO),
    RA("PHASE_EVENTS", phase_events, MREG_RO),
    RA("PHASE_INSNS", phase_insns, MREG_RO),
    RA("PHASE_ENTRIES", phase_entries, MREG_RO),
    MREG_END};

/* Close the current phase's stretch at t_ns (since the run began). */
static void pnl_close_phase(struct machine *m, struct pnl *p, uint64_t t_ns)
{
    uint64_t insns = mach_insns(m);
    p->phase_ns[p->phase] += t_ns - p->phase_t0_ns;
    p->phase_events[p->phase] += mach_events(m) - p->phase_e0;
    p->phase_insns[p->phase] += insns - p->phase_i0;
    p->phase_t0_ns = t_ns;
    p->phase_e0 = mach_events(m);
    p->phase_i0 = insns;
}

static int pnl_reset(struct machine *m, void *st)
{
    struct pnl *p = st;
    p->switches = m->cfg.switches;
    memcpy(p->dial, m->cfg.dials, sizeof p->dial);
    p->phase = HW_PH_BOOT;
    p->phase_entries[HW_PH_BOOT] = 1;
    return MST_OK;
}

static int pnl_in(struct machine *m, void *st, uint16_t port, uint16_t *val)
{
    struct pnl *p = st;
    (void)m;
    switch (port) {
    case HW_PNL_SWITCHES: *val = p->switches; return MST_OK;
    case HW_PNL_PHASE: *val = p->phase; return MST_OK;
    case HW_PNL_VAL_LO: *val = p->val_lo; return MST_OK;
    case HW_PNL_VAL_HI: *val = p->val_hi; return MST_OK;
    case HW_PNL_DIAL_SEL: *val = p->dial_sel; return MST_OK;
    case HW_PNL_DIAL: *val = p->dial[p->dial_sel]; return MST_OK;
    default: return MST_NXP;
    }
}

static int pnl_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct pnl *p = st;
    switch (port) {
    case HW_PNL_PHASE:
        if (val >= HW_PH_COUNT) {
            mach_fault(m, MACH_FAULT_DEVICE, "machine fault: panel: no phase %u", val);
            return MST_FAULT;
        }
        pnl_close_phase(m, p, mach_now_ns() - m->t0_ns);
        p->phase = val;
        p->phase_entries[val]++;
        mach_phase(m, val);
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

static int pnl_halt(struct machine *m, void *st)
{
    pnl_close_phase(m, st, m->run_ns);
    return MST_OK;
}

const struct mach_dev dev_panel = {
    .name = "PNL", .base = HW_PNL_SWITCHES, .nports = 8, .regs = pnl_regs,
    .size = sizeof(struct pnl), .reset = pnl_reset, .in = pnl_in, .out = pnl_out,
    .halt = pnl_halt,
};
