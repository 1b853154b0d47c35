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

/* The work-plane grid (SPEC.md --grid), the lux meter's readings at points
 * (x0 + i step, y0 + j step, z), upward normal, for j = 0 .. (y1 - y0) /
 * step outer and i = 0 .. (x1 - x0) / step inner, from the front panel's
 * dials (whole millimetres, HW_DIAL_GRID_*).  The printer gets "x,y,z,lux"
 * and one "X,Y,Z,E" line a point (coordinates in metres with 3 decimals,
 * exact; E as prb_run prints it); the console the summary line
 *   grid: N points (NX x NY), Em E lx, Emin E lx, Emax E lx, U0 U
 * (Em the mean, U0 = Emin/Em, 0 when Em is 0) and the panel
 * HW_MK_GRID_* (Em rounded to the nearest Q40.24 unit).  Nothing is kept
 * in core, so the grid is bounded only by PRB_GRID_MAX.
 * Who: fw_main, after shd_prepare, when HW_SW_GRID is set.  Dials that make
 * no grid (step < 1, x1 < x0, y1 < y0, more than PRB_GRID_MAX points) print
 * one console line and halt with HW_HALT_USAGE. */
#define PRB_GRID_MAX 100000u
void prb_grid(struct fw *fw);

#endif
