/*
 * main.c -- fw_main: the run, phase by phase (SPEC.md two-pass flow).
 *
 *   READ     scn_read: the scene into core (CORE_SCENE), the view;
 *   PREPARE  face classes (CORE_LAMP), shadow polyhedra and loops;
 *   PROBE    the work-plane grid, when HW_SW_GRID; then
 *            the lux meter instead of a picture, when HW_SW_PROBE; else
 *   PASS1    hidden surfaces into frame memory (hsr.c),
 *   PASS2    shading over it (shade.c);
 *   DONE     after the measurements and the core check.
 * Before each phase it asks the machine for that phase's code overlay
 * (hw_overlay: the 68020 image keeps READ/PREPARE, PASS1 and PASS2/PROBE
 * code on the drum; on the host it is a no-op).  The one machine-state
 * struct lives in this function's frame, in core.
 */
#include "classify.h"
#include "core.h"
#include "fw.h"
#include "hsr.h"
#include "hw.h"
#include "io.h"
#include "probe.h"
#include "scene.h"
#include "shade.h"
#include "shadow.h"
#include "view.h"

void fw_main(void)
{
    struct fw fw;
    uint16_t *p = (uint16_t *)(void *)&fw;
    for (unsigned i = 0; i < sizeof fw / 2; i++)
        p[i] = 0;
    core_init(&fw.core, hw_core(), hw_core_words(), hw_data_base());
    fw.switches = hw_in(HW_PNL_SWITCHES);

    hw_overlay(HW_OV_READ);
    io_phase(HW_PH_READ);
    fw.scene = scn_read(&fw);
    vw_setup(&fw);
    struct scn_scene *sc = scn_get(&fw);
    io_measure(HW_MK_OBJECTS, sc->nobjects);
    io_measure(HW_MK_FACES, sc->nfaces);
    io_measure(HW_MK_LAMPS, sc->nlamps);

    io_phase(HW_PH_PREPARE);
    cls_prepare(&fw);
    shd_prepare(&fw);

    if (fw.switches & (HW_SW_PROBE | HW_SW_GRID)) {
        hw_overlay(HW_OV_PASS2);
        io_phase(HW_PH_PROBE);
    }
    if (fw.switches & HW_SW_GRID)
        prb_grid(&fw);
    if (fw.switches & HW_SW_PROBE) {
        prb_run(&fw);
    } else {
        hw_overlay(HW_OV_PASS1);
        io_phase(HW_PH_PASS1);
        hsr_pass1(&fw);
        hw_overlay(HW_OV_PASS2);
        io_phase(HW_PH_PASS2);
        shade_pass2(&fw);
        io_measure(HW_MK_PIXELS_LIT, fw.pixels_lit);
        io_measure(HW_MK_PIXELS_PENUMBRA, fw.pixels_penumbra);
        io_measure(HW_MK_PIXELS_UMBRA, fw.pixels_umbra);
        io_measure(HW_MK_LAMP_EVALS, fw.lamp_evals);
    }
    core_report(&fw.core);
    if (core_check(&fw.core) != 0) {
        io_puts(IO_CONSOLE, "senko: core check failed\n");
        hw_halt(HW_HALT_BUG);
    }
    io_phase(HW_PH_DONE);
    hw_halt(HW_HALT_OK);
}
