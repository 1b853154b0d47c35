/*
 * dev_serial.h -- the serial line device (dev_serial.c), as senko-emu sees
 * it.  The machine *serves* the link: it listens (tcp:, unix:), creates the
 * pty (pty) or uses its own stdin/stdout (stdio); a host attaches at any
 * time and receives the whole frame memory, then live scan-line updates
 * (docs/protocol.md).  The device is not among the machine's standard ones:
 * serial_open adds it (mach_add_device); from then on it is a device like
 * the others: the machine's finish routine serves the final frame
 * (mach_finish), its close routine closes the link (mach_destroy).
 */
#ifndef SENKO_DEV_SERIAL_H
#define SENKO_DEV_SERIAL_H

struct machine;

struct serial_cfg {
    const char *spec;      /* --link SPEC, NULL for no link */
    long baud;             /* --baud N, 0 = unthrottled */
    int noise;             /* --line-noise given */
    double ber, drop;      /* bit-error rate, byte-drop rate */
    unsigned long seed;    /* noise seed */
    long timeout_s;        /* --link-timeout: seconds to wait for a host
                              after the run; -1 = not given (default 60 or
                              SENKO_LINK_TIMEOUT), 0 = wait for ever */
};

/* Parse the argument of --line-noise ("ber=R[,drop=R][,seed=N]") into cfg.
 * Returns 0, or -1 after printing a message (usage error, exit 1). */
int serial_parse_noise(const char *arg, struct serial_cfg *cfg);

/* Before the run: add the serial line to the machine and open the link
 * (nothing when cfg->spec is NULL).  Returns 0, or -1 after printing a
 * message (exit 4; mach_destroy frees what was opened). */
int serial_open(struct machine *m, const struct serial_cfg *cfg);

/* The device (its finish routine serves after the run, mach_finish: 0, or
 * 4 when the link failed). */
struct mach_dev;
extern const struct mach_dev dev_serial;

#endif
