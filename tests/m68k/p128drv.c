/*
 * p128drv.c -- a 68020 test image for tests/test_p128_m68k.c: reads
 * records from the reader (unit 0: op, s, a, b: 1 + 1 + 8 + 8 bytes, the
 * 64-bit values big-endian) until the tape ends, calls op's function of
 * fixed.h's wide products (the 68020 image's: firmware/m68k/p128.S), and
 * prints each result's 8 bytes, big-endian, on the line printer.  Then it
 * halts 0.  The test compares them with __int128 on the host.
 */
#include <stdint.h>

#include "fixed.h"
#include "hw.h"

#define PORT(p) (*(volatile uint16_t *)HW68_PORT(p))
#define SCU16(off) (*(volatile uint16_t *)(HW68_SCU + (off)))

void fw_main(void);

static int rd(void)
{
    uint16_t v = PORT(HW_RDR_DATA);
    return v == HW_RDR_EOF ? -1 : (int)v;
}

static int rd64(uint64_t *v)
{
    uint64_t x = 0;
    for (int i = 0; i < 8; i++) {
        int c = rd();
        if (c < 0)
            return -1;
        x = x << 8 | (uint64_t)c;
    }
    *v = x;
    return 0;
}

void fw_main(void)
{
    PORT(HW_RDR_UNIT) = 0;
    for (;;) {
        int op = rd(), s = rd();
        uint64_t a, b, r;
        if (op < 0 || s < 0 || rd64(&a) || rd64(&b))
            break;
        switch (op) {
        case 0: r = fx_p128_umul_shr(a, b, s); break;
        case 1: r = fx_p128_umul_shr_rnd(a, b, s); break;
        case 2: r = (uint64_t)fx_p128_smul_sar((int64_t)a, (int64_t)b, s); break;
        default: r = (uint64_t)fx_p128_mulq((int64_t)a, (int64_t)b, s); break;
        }
        for (int i = 7; i >= 0; i--)
            PORT(HW_LPT_DATA) = (uint16_t)(r >> (8 * i) & 0xFF);
    }
    SCU16(HW68_SCU_HALT) = HW_HALT_OK;
    for (;;)
        ;
}
