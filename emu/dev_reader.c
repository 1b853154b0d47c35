/*
 * dev_reader.c -- the paper-tape reader, two units: unit 0 holds the scene
 * file, unit 1 the probe list.  Each tape is read whole into memory when the
 * machine is created (so a missing file is reported before the run, and the
 * run does no file I/O); a tape longer than RDR_TAPE_MAX is refused.  Each
 * unit keeps its own position: selecting a unit (HW_RDR_UNIT) rewinds only
 * its label.  HW_RDR_DATA gives the next byte or HW_RDR_EOF, for ever, at
 * the end or when no tape is mounted; HW_RDR_NAME gives the label (the file
 * name as given) then 0.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "machine.h"

struct rdr_unit {
    const uint8_t *data;      /* the tape's bytes (owned when `owned`) */
    size_t len;
    uint64_t pos;             /* next byte */
    const char *label;        /* the file name as given */
    uint32_t label_pos;
    int owned, mounted;
};

struct rdr {
    uint16_t unit;
    struct rdr_unit u[MACH_TAPES];
    uint64_t bytes;
};

static const struct mach_reg rdr_regs[] = {
    MREG(struct rdr, "UNIT", unit, 0),
    MREG(struct rdr, "POS0", u[0].pos, 0),
    MREG(struct rdr, "POS1", u[1].pos, 0),
    MREG(struct rdr, "BYTES", bytes, MREG_RO),
    MREG_END};

static const char *const rdr_what[MACH_TAPES] = {"scene file", "probe file"};

/* A tape longer than this is refused (/dev/zero is not a scene): 16 MiB is
 * a hundred and seventy times the whole of core. */
#define RDR_TAPE_MAX (16u << 20)

static int rdr_load(struct machine *m, struct rdr *r, unsigned k)
{
    struct rdr_unit *u = &r->u[k];
    const char *path = m->cfg.tape[k];
    FILE *f;
    uint8_t *buf = NULL;
    size_t len = 0, cap = 0;

    u->label = path ? path : "";
    if (m->cfg.tape_mem[k]) {
        u->data = m->cfg.tape_mem[k];
        u->len = m->cfg.tape_len[k];
        u->mounted = 1;
        return MST_OK;
    }
    if (!path)
        return MST_OK;
    f = fopen(path, "rb");
    if (!f) {
        mach_fault(m, MACH_FAULT_DEVICE, "cannot read %s %s: %s", rdr_what[k], path,
                   strerror(errno));
        return MST_FAULT;
    }
    for (;;) {
        size_t n;
        if (len == cap) {
            uint8_t *nb = realloc(buf, cap ? cap * 2 : 65536);
            if (!nb) {
                free(buf);
                fclose(f);
                mach_fault(m, MACH_FAULT_DEVICE, "cannot read %s %s: out of memory",
                           rdr_what[k], path);
                return MST_FAULT;
            }
            buf = nb;
            cap = cap ? cap * 2 : 65536;
        }
        n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0)
            break;
        if (len > RDR_TAPE_MAX) {
            free(buf);
            fclose(f);
            mach_fault(m, MACH_FAULT_DEVICE, "cannot read %s %s: longer than %u MiB",
                       rdr_what[k], path, RDR_TAPE_MAX >> 20);
            return MST_FAULT;
        }
    }
    if (ferror(f)) {
        int e = errno;
        free(buf);
        fclose(f);
        mach_fault(m, MACH_FAULT_DEVICE, "cannot read %s %s: %s", rdr_what[k], path,
                   strerror(e));
        return MST_FAULT;
    }
    fclose(f);
    u->data = buf;
    u->len = len;
    u->owned = 1;
    u->mounted = 1;
    return MST_OK;
}

static void rdr_close(struct machine *m, void *st)
{
    struct rdr *r = st;
    unsigned k;
    (void)m;
    for (k = 0; k < MACH_TAPES; k++) {
        if (r->u[k].owned)
            free((void *)r->u[k].data);
        r->u[k].owned = 0;
        r->u[k].data = NULL;
    }
}

static int rdr_reset(struct machine *m, void *st)
{
    struct rdr *r = st;
    unsigned k;
    for (k = 0; k < MACH_TAPES; k++)
        if (rdr_load(m, r, k) != MST_OK)
            return MST_FAULT; /* rdr_close frees what was read */
    return MST_OK;
}

static int rdr_in(struct machine *m, void *st, uint16_t port, uint16_t *val)
{
    struct rdr *r = st;
    struct rdr_unit *u = &r->u[r->unit];
    (void)m;
    switch (port) {
    case HW_RDR_DATA:
        if (u->mounted && u->pos < u->len) {
            *val = u->data[u->pos++];
            r->bytes++;
        } else {
            *val = HW_RDR_EOF;
        }
        return MST_OK;
    case HW_RDR_NAME:
        *val = (uint8_t)u->label[u->label_pos];
        if (*val)
            u->label_pos++;
        return MST_OK;
    case HW_RDR_UNIT:
        *val = r->unit;
        return MST_OK;
    default:
        return MST_NXP;
    }
}

static int rdr_out(struct machine *m, void *st, uint16_t port, uint16_t val)
{
    struct rdr *r = st;
    if (port != HW_RDR_UNIT)
        return MST_NXP;
    if (val >= MACH_TAPES) {
        mach_fault(m, MACH_FAULT_DEVICE, "machine fault: reader: no unit %u (units are 0 and 1)",
                   val);
        return MST_FAULT;
    }
    r->unit = val;
    r->u[val].label_pos = 0;
    return MST_OK;
}

const struct mach_dev dev_reader = {
    .name = "RDR", .base = HW_RDR_UNIT, .nports = 8, .regs = rdr_regs,
    .size = sizeof(struct rdr), .reset = rdr_reset, .in = rdr_in, .out = rdr_out,
    .close = rdr_close,
};
