/*
 * hw_double.h -- a test implementation of firmware/hw.h for unit tests
 * (host code, libc allowed).  It models just enough of the machine:
 *
 *   core      hwd_reset() allocates it, filled with a 0xA5A5 pattern (so code
 *             that forgets to zero what it takes is caught);
 *   reader    two tapes (units 0 and 1) set with hwd_set_tape();
 *   console   and printer captured into NUL-terminated buffers;
 *   panel     switches (hwd_set_switches), dials (hwd_set_dial), phases
 *             and measurements recorded;
 *   clock     one event per port access or DMA word, as in the machine;
 *   display   the machine's own display device (emu/dev_display.c: link
 *             the test with emu/dev_display), on a bench of the double's: a
 *             register it lacks or a reserved format aborts the test, as it
 *             would stop the machine;
 *   hw_halt   longjmps back into hwd_run(), which returns the halt code.
 *
 * Any function that may call hw_halt (the scene reader, core_alloc, lex_*)
 * must be run inside hwd_run(); a halt outside it aborts the test.  Set
 * HWD_ECHO=1 in the environment to copy console output to stderr.
 */
#ifndef SENKO_HW_DOUBLE_H
#define SENKO_HW_DOUBLE_H

#include <stddef.h>
#include <stdint.h>

/* Fresh machine: core of core_words words (stack_words reserved at the
 * bottom), empty tapes, cleared output, measurements, phases, frame memory
 * and registers.  May be called again at any time (frees the old state). */
void hwd_reset(uint32_t core_words, uint32_t stack_words);

/* Mount a tape on reader unit 0 or 1: label `name` and `len` bytes of data
 * (both copied). */
void hwd_set_tape(int unit, const char *name, const void *data, size_t len);
/* The same with a NUL-terminated text. */
void hwd_set_tape_text(int unit, const char *name, const char *text);

void hwd_set_switches(uint16_t sw);
/* Set front-panel dial HW_DIAL_* (all 0 after hwd_reset). */
void hwd_set_dial(unsigned dial, uint16_t value);

/* What the firmware wrote to the console / printer since the last clear. */
const char *hwd_console(void);
const char *hwd_printer(void);
void hwd_clear_output(void);

/* Last value recorded under measurement key HW_MK_* (0 if never), and
 * whether one was recorded. */
uint32_t hwd_measure(uint16_t key);
int hwd_measured(uint16_t key);

/* Phases: the last one entered (HW_PH_BOOT after reset), how many times a
 * phase was entered, and the clock at its most recent entry. */
uint16_t hwd_phase(void);
unsigned hwd_phase_count(uint16_t phase);
uint64_t hwd_phase_clock(uint16_t phase);

/* Machine events so far (port accesses and DMA words). */
uint64_t hwd_clock(void);

/* The frame memory: 512*512*3 bytes, RGB, row-major, row 0 at the top. */
const uint8_t *hwd_frame(void);

/* Run fn(arg).  Returns the code given to hw_halt, or -1 when fn returned. */
int hwd_run(void (*fn)(void *), void *arg);

#endif
