/*
 * hw68k.c -- firmware/hw.h on the 68020 board: every call is a few
 * accesses to the memory-mapped devices of hw.h's address map (ports in
 * the I/O window, the system control unit for halt, the settings, DMA and
 * the overlay drum).  Built only into the 68020 image; on the host the
 * machine implements hw.h directly.
 *
 * The overlay table comes from the linker script (build/m68k/senko-fw.ld,
 * made by tools/fw_overlays.py): for overlay n, its words on the drum
 * (__ovl_drum[n], __ovl_words[n]).  All overlays run at one core address,
 * __ovl_base.  Which one is in core is the SCU's to know (it reads back the
 * last overlay loaded), so the firmware keeps no state of its own here.
 */
#include "hw.h"

#define SCU16(off) (*(volatile uint16_t *)(HW68_SCU + (off)))
#define SCU32(off) (*(volatile uint32_t *)(HW68_SCU + (off)))
#define PORT(p) (*(volatile uint16_t *)HW68_PORT(p))

/* from the linker script: per overlay, its drum word address and length */
extern const uint32_t __ovl_table[HW_OV_COUNT][2];
extern char __ovl_base[];

uint16_t *hw_core(void)
{
    return (uint16_t *)0; /* core word w is at byte address 2w */
}

uint32_t hw_core_words(void)
{
    return (uint32_t)SCU16(HW68_SCU_CORE) + 1u;
}

uint32_t hw_data_base(void)
{
    return SCU16(HW68_SCU_HEAP);
}

uint16_t hw_in(uint16_t port)
{
    return PORT(port);
}

void hw_out(uint16_t port, uint16_t value)
{
    PORT(port) = value;
}

void hw_dma(uint16_t port, int direction, uint16_t core_index, uint16_t count)
{
    SCU16(HW68_SCU_DMA_PORT) = port;
    SCU16(HW68_SCU_DMA_ADDR) = core_index;
    SCU16(HW68_SCU_DMA_COUNT) = count;
    SCU16(HW68_SCU_DMA_GO) = (uint16_t)direction;
}

void hw_overlay(int n)
{
    if (SCU16(HW68_SCU_DRUM_GO) == (uint16_t)n) /* in core already */
        return;
    uint32_t drum = __ovl_table[n][0];
    SCU16(HW68_SCU_DRUM_HI) = (uint16_t)(drum >> 16);
    SCU16(HW68_SCU_DRUM_LO) = (uint16_t)drum;
    SCU16(HW68_SCU_DRUM_CORE) = (uint16_t)((uint32_t)__ovl_base >> 1);
    SCU16(HW68_SCU_DRUM_COUNT) = (uint16_t)__ovl_table[n][1];
    SCU16(HW68_SCU_DRUM_GO) = (uint16_t)n;
}

void hw_halt(int code)
{
    SCU16(HW68_SCU_HALT) = (uint16_t)code;
    for (;;) /* the machine stops at the write */
        ;
}
