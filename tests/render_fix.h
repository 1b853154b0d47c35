/*
 * render_fix.h -- test fixture for the renderer's tests (test_view,
 * test_hsr, test_classify, test_shade, test_falsecolor): writes a scene
 * described in C as scene text (docs/scene.md) and reads it with the real
 * reader (firmware/scene.c: the one set of scene accessors), and gives the
 * SPEC.md camera in double precision for reference computations.
 */
#ifndef SENKO_RENDER_FIX_H
#define SENKO_RENDER_FIX_H

#include <stdint.h>
#include "fw.h"

#define RF_MAX_V 64
#define RF_MAX_F 32

struct rf_obj {
    int nv, nf;
    int16_t v[RF_MAX_V][3];      /* millimetres */
    int fv[RF_MAX_F][RF_MAX_V + 1]; /* fv[f][0] = count, then 0-based vertex numbers */
    double rgb[3];
};

struct rf_lamp {
    double q1[3], q2[3], intensity, rgb[3];
};

struct rf_scene {
    double eye[3], look[3], fov;
    double exposure, gamma, ambient;
    int bg[3];
    int nlamps, nobj;
    struct rf_lamp lamp[8];
    struct rf_obj *obj;          /* nobj of them (caller's memory) */
};

/* Defaults: fov 40, exposure 1000, gamma 1, ambient 0, black background. */
void rf_defaults(struct rf_scene *s);
/* Fill o with an axis-aligned box (metres; rounded to mm), faces clockwise
 * seen from outside. */
void rf_box(struct rf_obj *o, double x0, double y0, double z0, double x1, double y1, double z1);

/* core_init fw on the hw_double machine (hwd_reset it first), write s as
 * scene text on tape unit 0, read it (scn_read: fw->scene), then vw_setup.
 * Run it inside hwd_run; a scene the reader refuses halts (code 2) with
 * the reader's message in hwd_console().  Objects are polyhedra with s's
 * vertices and faces in order (faces clockwise seen from outside); lamps
 * have diameter 0 (the tube is not drawn). */
void rf_build(struct fw *fw, const struct rf_scene *s);

/* The SPEC camera in double: unit f, r, u and s = tan(fov/2) from the
 * scene values as stored (Q16.16). */
struct rf_cam {
    double eye[3], f[3], r[3], u[3], s;
};
void rf_camera(struct fw *fw, struct rf_cam *c);
/* Unnormalised SPEC ray direction f + s (sx r + sy u) of pixel (i, j). */
void rf_ray(const struct rf_cam *c, double i, double j, double d[3]);

/* Doubles of fixed-point values. */
double rf_q16(int32_t v);
/* a lamp parameter (fixed.h: metres Q8.24) in metres */
double rf_lamp_m(int32_t v);
double rf_q30(int32_t v);

#endif
