/*
 * dev_serial.c -- the serial line device (placeholder until the link
 * lands: every link request is refused with a clear message).
 */
#include <stdio.h>
#include "link.h"

int serial_parse_noise(const char *arg, struct serial_cfg *cfg)
{
    (void)cfg;
    fprintf(stderr, "senko-emu: --line-noise %s: the serial line is not built yet\n", arg);
    return -1;
}

int serial_open(struct machine *m, const struct serial_cfg *cfg)
{
    (void)m;
    fprintf(stderr, "senko-emu: --link %s: the serial line is not built yet\n", cfg->spec);
    return -1;
}

int serial_finish(struct machine *m)
{
    (void)m;
    return 0;
}

void serial_close(struct machine *m)
{
    (void)m;
}
