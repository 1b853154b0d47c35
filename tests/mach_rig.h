/*
 * mach_rig.h -- the machine tests' harness (test_machine, test_cpu68k): one
 * machine M whose console and printer are captured in memory (con_buf,
 * lpt_buf, after a flush of con_f, lpt_f), made by rig_make and destroyed
 * by teardown (a cmocka teardown, or called at the end of a case); reg()
 * reads a device register through the register tables, as the framework
 * sees the devices.
 */
#ifndef SENKO_TESTS_MACH_RIG_H
#define SENKO_TESTS_MACH_RIG_H
#include <stdio.h>
#include <stdlib.h>

#include "machine.h"

static char *con_buf, *lpt_buf;
static size_t con_len, lpt_len;
static FILE *con_f, *lpt_f;
static struct machine *M;

static int rig_make(struct mach_cfg *c, char *why, size_t n)
{
    con_f = open_memstream(&con_buf, &con_len);
    lpt_f = open_memstream(&lpt_buf, &lpt_len);
    c->console = con_f;
    c->printer = lpt_f;
    return mach_create(&M, c, why, n);
}

static int teardown(void **state)
{
    (void)state;
    mach_destroy(M);
    M = NULL;
    if (con_f)
        fclose(con_f);
    if (lpt_f)
        fclose(lpt_f);
    con_f = lpt_f = NULL;
    free(con_buf);
    free(lpt_buf);
    con_buf = lpt_buf = NULL;
    return 0;
}

/* Register reg[ix] of device dev. */
static uint64_t reg(const char *dev, const char *r, unsigned ix)
{
    uint64_t v = 0;
    if (mach_examine(M, dev, r, ix, &v) != 0)
        fail_msg("no register %s.%s[%u]", dev, r, ix);
    return v;
}
#endif
