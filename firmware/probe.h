/*
 * probe.h -- the lux meter (SPEC.md --probe): reads probe points from reader
 * unit 1, one "x y z nx ny nz" a line (metres; the normal need not be unit,
 * '#' starts a comment, blank lines are skipped), and prints on the printer
 * the direct illuminance E at each point, lux, one value a line, 7
 * significant digits: all lamps, shadows included (shd_visible_point),
 * ambient and lamp colours excluded.
 */
#ifndef SENKO_PROBE_H
#define SENKO_PROBE_H

struct fw;

/* Who: fw_main, after shd_prepare, when HW_SW_PROBE is set (instead of the
 * two passes).  Errors in the probe file print "FILE:LINE:COL: message" on
 * the console and halt with HW_HALT_SCENE. */
void prb_run(struct fw *fw);

#endif
