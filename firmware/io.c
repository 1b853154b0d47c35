/*
 * io.c -- console, printer and front-panel output (see io.h).
 */
#include "io.h"
#include "hw.h"

void io_putc(enum io_dev d, char ch)
{
    hw_out(d == IO_PRINTER ? HW_LPT_DATA : HW_CON_DATA, (uint8_t)ch);
}

void io_puts(enum io_dev d, const char *s)
{
    while (*s)
        io_putc(d, *s++);
}

void io_putu(enum io_dev d, uint32_t v)
{
    char buf[11];
    int n = 0;
    do {
        buf[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    while (n)
        io_putc(d, buf[--n]);
}

void io_puti(enum io_dev d, int32_t v)
{
    if (v < 0) {
        io_putc(d, '-');
        io_putu(d, (uint32_t)0 - (uint32_t)v);
    } else {
        io_putu(d, (uint32_t)v);
    }
}

void io_measure(uint16_t key, uint32_t value)
{
    hw_out(HW_PNL_VAL_LO, (uint16_t)value);
    hw_out(HW_PNL_VAL_HI, (uint16_t)(value >> 16));
    hw_out(HW_PNL_KEY, key);
}

void io_phase(uint16_t phase)
{
    hw_out(HW_PNL_PHASE, phase);
}

uint16_t io_dial(uint16_t dial)
{
    hw_out(HW_PNL_DIAL_SEL, dial);
    return hw_in(HW_PNL_DIAL);
}

void io_measure64(uint16_t key_lo, uint16_t key_hi, int64_t value)
{
    io_measure(key_lo, (uint32_t)(uint64_t)value);
    io_measure(key_hi, (uint32_t)((uint64_t)value >> 32));
}
