/*
 * display.c -- scan lines to and from the display's frame memory (see
 * display.h; registers in hw.h and docs/display.md).
 *
 * Every transfer sets the whole device state it relies on (format,
 * auto-increment, address, mask) before its DMA, so no call depends on
 * what an earlier one left in the registers.
 */
#include "display.h"
#include "hw.h"

static void dsp_start(uint16_t fmt, uint16_t mask, int j)
{
    hw_out(HW_DSP_CSR, (uint16_t)(HW_DSP_CSR_AUTOINC | fmt));
    hw_out(HW_DSP_MASK, mask);
    hw_out(HW_DSP_X, 0);
    hw_out(HW_DSP_Y, (uint16_t)j);
}

void dsp_erase(void)
{
    hw_out(HW_DSP_MASK, HW_DSP_R | HW_DSP_G | HW_DSP_B);
    hw_out(HW_DSP_CSR, HW_DSP_CSR_ERASE | HW_DSP_FMT_RG16);
}

void dsp_write_faces(int j, core_ix line)
{
    dsp_start(HW_DSP_FMT_RG16, HW_DSP_R | HW_DSP_G, j);
    hw_dma(HW_DSP_DATA, HW_DMA_OUT, line, HW_DSP_WIDTH);
}

void dsp_read_faces(int j, core_ix line)
{
    dsp_start(HW_DSP_FMT_RG16, HW_DSP_R | HW_DSP_G, j);
    hw_dma(HW_DSP_DATA, HW_DMA_IN, line, HW_DSP_WIDTH);
}

void dsp_write_rgb(int j, core_ix line)
{
    dsp_start(HW_DSP_FMT_RGB2, HW_DSP_R | HW_DSP_G | HW_DSP_B, j);
    hw_dma(HW_DSP_DATA, HW_DMA_OUT, line, 2 * HW_DSP_WIDTH);
}
