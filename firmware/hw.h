/*
 * hw.h -- the machine, as the firmware sees it.  This is the firmware's whole
 * view of the world: nothing else in firmware/ may name a symbol that is not
 * defined in firmware/ itself or declared here (tests/check_firmware.sh
 * proves it on the built objects).
 *
 * The machine is a reconstruction of an OKITAC System 50/40 with a Graphica
 * M508R display (see docs/machine.md, docs/display.md): the real machines'
 * registers are not public, so the port map below follows the programming
 * model of frame buffers and minicomputers of the era (IKONAS, Grinnell,
 * PDP-11 peripherals), not the originals.
 *
 * Core memory is an array of 16-bit words, word 0 first.  The words below
 * hw_data_base() are the machine's: on the host build the firmware's stack
 * (growing down from hw_data_base() towards word 0, below which there is no
 * memory), on the 68020 the firmware image (vectors, code, tables, and the
 * code overlay region) and then the stack.  Words [hw_data_base(),
 * hw_core_words()) are free for the firmware's data.  Running the stack
 * past its end is a machine fault.
 *
 * Implemented by emu/ (the real machine) and, in unit tests, by test doubles.
 */
#ifndef SENKO_HW_H
#define SENKO_HW_H

#include <stdint.h>

/* --- the one entry point ------------------------------------------------ */

/* Called once by the machine after reset, on the stack carved from core.
 * Returns only by hw_halt(). */
void fw_main(void);

/* --- core memory ---------------------------------------------------------- */

/* Base of core.  Called once by fw_main at start-up; the pointer stays valid
 * for the whole run.  Data kept in core refers to other data in core by word
 * index (uint16_t), never by native pointer. */
uint16_t *hw_core(void);

/* Size of core in words (the --core-words setting, at most 65536: a 16-bit
 * address space).  Called once at start-up. */
uint32_t hw_core_words(void);

/* The first core word free for the firmware's data: the words below hold
 * the stack (--stack-words) and, on the 68020, the image below it.  The
 * firmware's allocator starts here.  Called once at start-up. */
uint32_t hw_data_base(void);

/* --- I/O ports ------------------------------------------------------------- */

/* Programmed I/O: read or write one 16-bit device register.  Any time. */
uint16_t hw_in(uint16_t port);
void hw_out(uint16_t port, uint16_t value);

/* Block transfer (DMA) of `count` words between core words
 * [core_index, core_index + count) and one device data port, exactly as if
 * hw_out (HW_DMA_OUT) or hw_in (HW_DMA_IN) were called once per word, in
 * order.  Used for whole scan lines. */
#define HW_DMA_OUT 0
#define HW_DMA_IN 1
void hw_dma(uint16_t port, int direction, uint16_t core_index, uint16_t count);

/* Overlays.  On the 68020 the firmware's code does not fit in core beside
 * its data all at once; each phase's code is an overlay kept on the drum,
 * and fw_main asks for the one the next phase needs (HW_OV_*) before it
 * enters it.  The call returns when the overlay is in core (loading is a
 * no-op when it is there already).  Where all code is resident (the host
 * build) it does nothing. */
#define HW_OV_READ 0   /* reading the scene and preparing (READ, PREPARE) */
#define HW_OV_PASS1 1  /* hidden surfaces (PASS1) */
#define HW_OV_PASS2 2  /* shading and the lux meter (PASS2, PROBE) */
#define HW_OV_BAND 3   /* the shadow loops of a band of scan lines: called from
                          PASS2/PROBE code through a resident stub (shadow.c,
                          shd_band_load), which brings PASS2 back after */
#define HW_OV_COUNT 4
void hw_overlay(int n);

/* Stop the machine.  `code` is the run's result: HW_HALT_*.  Never returns. */
#define HW_HALT_OK 0
#define HW_HALT_USAGE 1   /* the run's settings make no sense to the firmware */
#define HW_HALT_SCENE 2   /* bad scene (message already on the console) */
#define HW_HALT_CORE 3    /* core exhausted (message already on the console) */
#define HW_HALT_BUG 5     /* firmware consistency check failed */
void hw_halt(int code) __attribute__((noreturn));

/* --- the port map ----------------------------------------------------------
 * Every device occupies 8 consecutive ports at a multiple of 8.           */

/* Console teleprinter: progress and error messages (the operator's log;
 * the emulator sends it to standard error). */
#define HW_CON_DATA 0x00   /* write: one character (low byte) */

/* Scene input device: a paper-tape reader with two units (tapes).
 * Unit 0 holds the scene file, unit 1 the probe list (lux-meter mode; it
 * may be empty or not mounted: then it reads HW_RDR_EOF at once). */
#define HW_RDR_UNIT 0x08   /* write: select unit (0 or 1) and rewind its name */
#define HW_RDR_DATA 0x09   /* read: next byte of the tape, or HW_RDR_EOF */
#define HW_RDR_NAME 0x0A   /* read: next character of the tape's label (the file
                              name as given on the command line), 0 at its end */
#define HW_RDR_EOF 0xFFFF

/* Line printer: results (probe values).  The emulator sends it to standard
 * output, which carries nothing else. */
#define HW_LPT_DATA 0x10   /* write: one character */

/* Front panel: the switch register and the measurement lamps. */
#define HW_PNL_SWITCHES 0x18 /* read: HW_SW_* bits set by the operator */
#define HW_PNL_PHASE 0x19    /* write: the firmware enters phase HW_PH_* (the
                                machine timestamps it) */
#define HW_PNL_VAL_LO 0x1A   /* write: low 16 bits of a measurement */
#define HW_PNL_VAL_HI 0x1B   /* write: high 16 bits of a measurement */
#define HW_PNL_KEY 0x1C      /* write: HW_MK_* -- records (HI<<16 | LO) under
                                that key; the machine's --stats reports it */
#define HW_PNL_DIAL_SEL 0x1D /* write: select thumbwheel dial HW_DIAL_* */
#define HW_PNL_DIAL 0x1E     /* read: the selected dial's 16-bit setting */

#define HW_SW_SHADING_PAPER 0x0001 /* --shading paper (else exact) */
#define HW_SW_PROBE 0x0002         /* lux-meter run: the probe list on unit 1
                                      (after the grid, when HW_SW_GRID), E
                                      printed; no picture */
#define HW_SW_NO_SHADOWS 0x0004    /* diagnostic: unshadowed illuminance */
#define HW_SW_PER_PIXEL 0x0008     /* diagnostic: pass 2 evaluates every lit
                                      pixel exactly (no span interpolation) */
#define HW_SW_GRID 0x0010          /* work-plane grid (dials HW_DIAL_GRID_*):
                                      "x,y,z,lux" lines on the printer, the
                                      summary on the console and the panel,
                                      before anything else */
#define HW_SW_FALSECOLOR 0x0020    /* pass 2 shows illuminance in false colour
                                      (dials HW_DIAL_FC_*), isolux lines, a
                                      legend */

/* The operator's thumbwheel dials: numbers a run needs beyond the switches.
 * A dial reads 0 unless the operator set it. */
enum hw_dial {
    HW_DIAL_GRID_X0 = 0,  /* millimetres, int16 (two's complement) */
    HW_DIAL_GRID_Y0 = 1,
    HW_DIAL_GRID_X1 = 2,
    HW_DIAL_GRID_Y1 = 3,
    HW_DIAL_GRID_Z = 4,
    HW_DIAL_GRID_STEP = 5, /* millimetres, 1 .. 32767 */
    HW_DIAL_FC_SCALE_LO = 6, /* the ramp's top, lux Q16.16 (0: the scene's */
    HW_DIAL_FC_SCALE_HI = 7, /*   exposure) */
    HW_DIAL_FC_CONTOURS = 8, /* isolux lines, 0 .. 20 */
    HW_DIALS = 16
};

enum hw_phase {
    HW_PH_BOOT = 0,     /* set by the machine at reset */
    HW_PH_READ = 1,     /* reading and checking the scene */
    HW_PH_PREPARE = 2,  /* per-lamp and per-frame set-up (classes, shadow
                           polyhedra, loops) */
    HW_PH_PASS1 = 3,    /* hidden-surface pass into frame memory */
    HW_PH_PASS2 = 4,    /* shading pass */
    HW_PH_PROBE = 5,    /* lux-meter readings */
    HW_PH_DONE = 6,
    HW_PH_COUNT
};

enum hw_measure {
    HW_MK_OBJECTS = 1,
    HW_MK_FACES = 2,
    HW_MK_LAMPS = 3,
    HW_MK_PIXELS_LIT = 4,      /* pixels lit by every lamp, unshadowed */
    HW_MK_PIXELS_PENUMBRA = 5, /* pixels in the penumbra of some lamp */
    HW_MK_PIXELS_UMBRA = 6,    /* pixels in umbra of every lamp that could
                                  light them */
    HW_MK_HEAP_PEAK = 7,       /* allocator high-water mark, words above the
                                  stack reservation */
    HW_MK_CORE_SCENE = 8,      /* words held by each lifetime at its peak */
    HW_MK_CORE_LAMP = 9,
    HW_MK_CORE_FRAME = 10,
    HW_MK_CORE_LINE = 11,
    HW_MK_CORE_POLY = 12,      /* shadow polyhedra (part of LAMP) */
    HW_MK_CORE_LOOPS = 13,     /* shadow loops (part of FRAME) */
    HW_MK_GRID_POINTS = 14,    /* work-plane grid: points, and Em, Emin, */
    HW_MK_GRID_EM_LO = 15,     /*   Emax as lux Q40.24 in two halves (low */
    HW_MK_GRID_EM_HI = 16,     /*   32 bits, then high 32 bits) */
    HW_MK_GRID_EMIN_LO = 17,
    HW_MK_GRID_EMIN_HI = 18,
    HW_MK_GRID_EMAX_LO = 19,
    HW_MK_GRID_EMAX_HI = 20,
    HW_MK_CORE_NEED = 21,      /* core exhausted: words the failed request
                                  needed (its header included) ... */
    HW_MK_CORE_FREE = 22,      /* ... and the words that were free */
    HW_MK_LAMP_EVALS = 23,     /* pass 2: points at which a lamp's
                                  illuminance was evaluated (one per point
                                  and lamp) */
    HW_MK_COUNT = 32
};

/* Clock: a free-running count of machine events (every port access and DMA
 * word is one event), so that time inside the machine is deterministic. */
#define HW_CLK_LO 0x20 /* read: low 16 bits; latches the high half */
#define HW_CLK_HI 0x21 /* read: the latched high 16 bits */

/* Display device, modelled on the Graphica M508R (a reconstruction).
 * 512 x 512 pixels, planes R, G, B of 8 bits, frame memory in the device.
 * See docs/display.md for the full register description. */
#define HW_DSP_CSR 0x40   /* write: HW_DSP_CSR_* bits; read: status */
#define HW_DSP_X 0x41     /* pixel address, column 0..511 */
#define HW_DSP_Y 0x42     /* pixel address, row 0..511 (0 = top) */
#define HW_DSP_MASK 0x43  /* plane write mask: HW_DSP_R | HW_DSP_G | HW_DSP_B */
#define HW_DSP_DATA 0x44  /* pixel data, in the format chosen in the CSR */

#define HW_DSP_R 1
#define HW_DSP_G 2
#define HW_DSP_B 4

#define HW_DSP_CSR_AUTOINC 0x0001 /* X steps after each pixel (511 -> 0, Y+1) */
#define HW_DSP_CSR_FMT_MASK 0x0006
#define HW_DSP_FMT_RG16 0x0000    /* one word a pixel: R = high byte, G = low */
#define HW_DSP_FMT_RGB2 0x0002    /* two words a pixel: R<<8|G, then B */
#define HW_DSP_FMT_PLANE 0x0004   /* one word a pixel: low byte to every plane
                                     in the mask (reads: the lowest one) */
#define HW_DSP_CSR_ERASE 0x0008   /* write 1: clear all planes in the mask to 0 */
#define HW_DSP_CSR_READY 0x8000   /* read: always set (the device never stalls) */

#define HW_DSP_WIDTH 512
#define HW_DSP_HEIGHT 512

/* --- the 68020 board ------------------------------------------------------
 * On the emulated Motorola 68020 (senko-emu --cpu m68020, the default) the
 * firmware is an image in core (build/senko-fw.elf): byte address 2w is
 * core word w, big-endian, from address 0 (the reset vectors) up.  The
 * devices answer as memory (docs/machine.md has the whole address map):
 *   - port p (16-bit accesses only) at HW68_PORT(p): ports 0..0x3FFF lie
 *     at 0xFFFF8000 + 2p, in reach of the 68k's short absolute mode;
 *   - the system control unit (SCU) at HW68_SCU: halt, the machine's
 *     settings, the DMA channel and the drum that holds the overlays.
 * Everything else outside core is a bus error.  firmware/m68k/ implements
 * this header's calls on these registers; on the host build the machine
 * implements them directly (emu/), and none of this is used. */
#define HW68_PORT(p) (0xFFFE0000u + 2u * (uint16_t)((uint16_t)(p) + 0xC000u))
#define HW68_IO_BASE 0xFFFE0000u      /* the port window: 128 KiB */
#define HW68_IO_SIZE 0x20000u
#define HW68_SCU 0xFFFD0000u          /* the SCU: one 4 KiB page */
#define HW68_SCU_SIZE 0x1000u
#define HW68_SCU_HALT 0x00       /* W: halt with this code (HW_HALT_*) */
#define HW68_SCU_CORE 0x02       /* R: core words - 1 */
#define HW68_SCU_HEAP 0x04       /* R: first core word above image and stack */
#define HW68_SCU_STACK 0x06      /* R: stack words (--stack-words) */
#define HW68_SCU_SPTOP 0x08      /* R, 32 bits: the stack's top (byte address, a
                                    multiple of 4: hw_data_base() * 2 rounded down) */
#define HW68_SCU_DMA_PORT 0x0C   /* W: the device port of the next DMA */
#define HW68_SCU_DMA_ADDR 0x0E   /* W: its first core word */
#define HW68_SCU_DMA_COUNT 0x10  /* W: its length in words */
#define HW68_SCU_DMA_GO 0x12     /* W: HW_DMA_OUT or HW_DMA_IN: run it (hw_dma) */
#define HW68_SCU_DRUM_HI 0x14    /* W: drum word address, high 16 bits */
#define HW68_SCU_DRUM_LO 0x16    /* W: ... low 16 bits */
#define HW68_SCU_DRUM_CORE 0x18  /* W: the core word the block goes to */
#define HW68_SCU_DRUM_COUNT 0x1A /* W: words */
#define HW68_SCU_DRUM_GO 0x1C    /* W: overlay number: copy drum -> core */
#define HW68_HALT_RETURNED 0xFFFF /* start-up's halt when fw_main returns */

#endif
