/*
 * shade.h -- pass 2: shading over the frame memory left by pass 1.
 *
 * Row by row, top to bottom: read back the face numbers, and for each
 * pixel on a face find the point P of the face on the pixel-centre ray,
 * then per lamp the lit range (classify.h), its visible parts (shadow.h;
 * the whole lit range under HW_SW_NO_SHADOWS) and their illuminance
 * (illum.h, LUM_PAPER under HW_SW_SHADING_PAPER), and per SPEC.md
 *
 *   E_c = ambient + sum_lamps E_lamp lampcolor_c
 *   v_c = round(255 clamp(rho_c E_c / exposure, 0, 1)^(1/gamma))
 *
 * exactly (gamma 1: integer arithmetic; otherwise 255 thresholds per frame
 * from a Q0.60 pow, so v_c is the SPEC value except within ~1e-15 of a
 * rounding tie).  The background colour where no face is.
 *
 * Counts for --stats (fw->pixels_*): a face pixel is "penumbra" when some
 * lamp leaves it in penumbra, else "umbra" when every lamp that could light
 * it (class a or b, at least one) is hidden, else "lit".
 *
 * Core: a CORE_FRAME block (the lamps in illum.h form, the thresholds) and
 * CORE_LINE blocks per row (one 1024-word line, faces read into its upper
 * half and colours written over them in place; per-lamp ranges of the
 * current face).
 */
#ifndef SENKO_SHADE_H
#define SENKO_SHADE_H

#include <stdint.h>
#include "fixed.h"

struct fw;

/* Who: fw_main, in phase HW_PH_PASS2, after hsr_pass1. */
void shade_pass2(struct fw *fw);

/* The colour level (0..255) of reflectance rho (Q4.12, 0..4096) under
 * illuminance e (lux Q40.24, >= 0), per the SPEC formula, with the
 * thresholds tab (SHADE_TAB_LEN entries from shade_thresholds, or NULL for
 * gamma 1) and exposure (lux Q16.16).  For tests and pass 2. */
#define SHADE_TAB_LEN (255 + 32 + 1)
int shade_level(uint32_t rho, fx_lux e, int32_t exposure, const int64_t *tab);

/* Fill tab for gamma (Q16.16) and exposure (lux Q16.16): tab[n-1] is the
 * least value of rho * e (Q12 x Q24 = Q36 lux) that shows as level n or
 * more, n = 1..255; then a 256-byte bucket index and its shift (so a level
 * costs a few comparisons, not a search of all 255). */
void shade_thresholds(int32_t gamma, int32_t exposure, int64_t *tab);

#endif
