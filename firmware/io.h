/*
 * io.h -- console and printer output, and measurement reports, over the
 * ports of hw.h.  The console is the operator's log (messages, progress,
 * errors); the printer carries results only.
 */
#ifndef SENKO_IO_H
#define SENKO_IO_H

#include <stdint.h>

enum io_dev { IO_CONSOLE, IO_PRINTER };

void io_puts(enum io_dev d, const char *s);
void io_putc(enum io_dev d, char ch);
void io_putu(enum io_dev d, uint32_t v);   /* unsigned decimal */
void io_puti(enum io_dev d, int32_t v);    /* signed decimal */

/* Record a measurement on the front panel (HW_MK_* key). */
void io_measure(uint16_t key, uint32_t value);
/* Enter a phase (HW_PH_*); the machine timestamps it. */
void io_phase(uint16_t phase);
/* The setting of front-panel dial HW_DIAL_*. */
uint16_t io_dial(uint16_t dial);
/* A 64-bit measurement under two keys: low half, then high half. */
void io_measure64(uint16_t key_lo, uint16_t key_hi, int64_t value);

#endif
