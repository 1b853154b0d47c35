/*
 * link.h -- the serial line device, as senko-emu and the machine see it.
 * Implemented in emu/dev_serial.c.  The machine *serves* the link: it
 * listens (tcp:, unix:), creates the pty (pty) or uses its own stdin/stdout
 * (stdio); a host attaches at any time and receives the whole frame memory,
 * then live scan-line updates (docs/protocol.md).
 */
#ifndef SENKO_LINK_H
#define SENKO_LINK_H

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

/* Before the run: open the link and attach the serial device to the
 * machine.  Returns 0, or -1 after printing a message (exit 4). */
int serial_open(struct machine *m, const struct serial_cfg *cfg);

/* After the firmware halted: serve until a host holds the final frame and
 * has gone away (or the link failed).  Returns the exit code: 0, or 4. */
int serial_finish(struct machine *m);

/* Close the link and free it (safe when none was opened). */
void serial_close(struct machine *m);

#endif
