/*
 * ref.h -- senko's double-precision reference renderer (the oracle the
 * accuracy tests compare the firmware against).  Host C, libm, one thread.
 *
 * It shares no code with the firmware: its own scene reader (ref_scene.c),
 * visibility by per-pixel ray casting against each convex polyhedron's face
 * half-spaces (ref_geom.c), direct illuminance by the closed form of
 * PAPER.md 3.5.1 over the parts of the lamp left after exact occlusion
 * intervals (triangle clipping, ref_geom.c), pictures, statistics and the
 * edge mask (ref_render.c), image files (ref_img.c).
 *
 * Conventions: metres, z up, faces' outward unit normals n with n.X = d on
 * the face and n.X > d in front.  Object vertices are rounded to the whole
 * millimetre exactly as the firmware does (round half away from zero of the
 * decimal value x*1000); lamps, eye and probe points keep full precision.
 */
#ifndef SENKO_REF_H
#define SENKO_REF_H

#include <stddef.h>

typedef struct {
    double x, y, z;
} ref_vec;

static inline ref_vec ref_v(double x, double y, double z)
{
    ref_vec r = {x, y, z};
    return r;
}
static inline ref_vec ref_add(ref_vec a, ref_vec b) { return ref_v(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline ref_vec ref_sub(ref_vec a, ref_vec b) { return ref_v(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline ref_vec ref_scale(ref_vec a, double k) { return ref_v(a.x * k, a.y * k, a.z * k); }
static inline double ref_dot(ref_vec a, ref_vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline ref_vec ref_cross(ref_vec a, ref_vec b)
{
    return ref_v(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* a + k b */
static inline ref_vec ref_madd(ref_vec a, double k, ref_vec b)
{
    return ref_v(a.x + k * b.x, a.y + k * b.y, a.z + k * b.z);
}
double ref_len(ref_vec a);
ref_vec ref_norm(ref_vec a); /* a / |a|; (0,0,0) stays (0,0,0) */

#define REF_NAME_MAX 31

struct ref_face {
    int nverts;
    int *v;           /* vertex numbers, 0-based, clockwise seen from outside */
    ref_vec n;        /* outward unit normal */
    double d;         /* n.X = d on the face */
};

struct ref_object {
    char name[REF_NAME_MAX + 1];
    double rgb[3];    /* diffuse reflectance 0..1 */
    int nverts, nfaces;
    ref_vec *verts;   /* metres, whole millimetres */
    struct ref_face *faces;
    int first_face;   /* global number of its first face (file order) */
    ref_vec bmin, bmax; /* bounding box */
    ref_vec centre;   /* bounding sphere */
    double radius;
};

#define REF_LAMP_DIAMETER 0.026 /* metres: a T8 tube, when the scene gives none */

struct ref_lamp {
    char name[REF_NAME_MAX + 1];
    ref_vec q1, q2;   /* "from", "to" */
    double intensity; /* cd per metre */
    double rgb[3];
    double diameter;  /* metres, whole millimetres (0: not drawn); the
                         picture shows the tube, the maths a line */
};

struct ref_scene {
    int have_camera;  /* a camera statement was given (else eye 0 -10 0, look 0 0 0) */
    ref_vec eye, look;
    double fov;       /* degrees, full angle (default 40) */
    double exposure;  /* lux at full scale (default 1000) */
    double gamma;     /* default 1 */
    double ambient;   /* lux (default 0) */
    int background[3];
    int nlamps, nobjects, nfaces;
    struct ref_lamp *lamps;
    struct ref_object *objects;
};

/* ---- ref_scene.c: reader ----------------------------------------------- */

/* Parse the scene text (len bytes) named `file` (used in messages).  On
 * success fills *s and returns 0.  On bad input returns -1 with
 * "file:line:col: message" in err (size errsz); *s is then empty. */
int ref_scene_parse(const char *file, const char *text, size_t len, struct ref_scene *s,
                    char *err, size_t errsz);
/* The same from a file; -1 also when the file cannot be read. */
int ref_scene_load(const char *path, struct ref_scene *s, char *err, size_t errsz);
void ref_scene_free(struct ref_scene *s);

/* Round the decimal number in tok[0..n) (SPEC's number syntax) times 1000
 * to the nearest integer, ties away from zero, exactly on the decimal digits
 * (no binary rounding).  Returns 0 and *mm, or -1 if not a number or
 * |result| > 32767. */
int ref_round_mm(const char *tok, size_t n, long *mm);

/* Build object o from vertices (metres) and faces (vertex numbers 0-based,
 * clockwise seen from outside): planes, bounds.  Checks closure,
 * orientation, planarity, convexity; on failure returns -1 with a message
 * (no position) in err.  o->name/rgb are left to the caller.  Takes
 * ownership of nothing: copies.  *bad_face (may be NULL) gets the face the
 * message is about, or -1. */
int ref_object_build(struct ref_object *o, const ref_vec *verts, int nverts, const int *const *faces,
                     const int *face_nverts, int nfaces, int *bad_face, char *err, size_t errsz);
/* The 8 vertices and 6 faces of an axis-aligned box (already rounded). */
int ref_object_box(struct ref_object *o, ref_vec lo, ref_vec hi, char *err, size_t errsz);
void ref_object_free(struct ref_object *o);

/* ---- ref_geom.c: visibility and illuminance -------------------------------- */

/* Contact tolerance (metres): when testing occlusion every occluder is
 * shrunk by this much, so solids that only touch a receiving point or plane
 * (a box resting on a floor) do not count as occluding it.  1e-12 m: some
 * hundred times double's rounding of a point in the +-32.767 m cube, and
 * small enough that no shipped or test geometry magnifies it into the
 * readings (1e-9 did: 5.8 mm from random1's prism it moved a visible
 * part's end by 7.6 um of lamp, 2e-4 of the reading; docs/algorithm.md,
 * "The lux meter in penumbra"). */
#define REF_EPS_CONTACT 1e-12

/* Nearest entry of the ray o + t d (t > 0) into convex object ob by clipping
 * against its face half-spaces.  Returns 1 with *t and the local face number
 * that the ray enters through, else 0. */
int ref_ray_object(const struct ref_object *ob, ref_vec o, ref_vec d, double *t, int *face);
/* Nearest hit over the scene: returns 1 with *t, *obj, *face (global). */
int ref_ray_scene(const struct ref_scene *s, ref_vec o, ref_vec d, double *t, int *obj, int *face);

/* The picture's lamps (firmware/tube.h): the ray o + t d (t > 0) enters
 * the solid cylinder of lamp l's diameter around its segment, flat at the
 * ends; returns 1 with the entry's *t.  Diameter 0: never. */
int ref_ray_tube(const struct ref_lamp *l, ref_vec o, ref_vec d, double *t);
/* What the picture sees along the ray: ref_ray_scene, or lamp l's tube
 * when it is strictly nearer (then *obj = -1, *face = REF_FACE_LAMP - l). */
#define REF_FACE_LAMP (-2)
int ref_ray_view(const struct ref_scene *s, ref_vec o, ref_vec d, double *t, int *obj, int *face);

/* Closed form (PAPER.md 3.5.1) of E = I int sin(theta) cos(beta) / r^2 dl
 * over the segment a-b, for a receiving point p with unit normal n.  The
 * caller guarantees the segment is in front of p's plane.  Lux. */
double ref_lum_segment(ref_vec p, ref_vec n, ref_vec a, ref_vec b, double intensity);

/* The part of the lamp q1 + t (q2 - q1), t in [0,1], in front of the plane
 * through p with normal n: returns 1 with [*t0, *t1] (t0 < t1), or 0 when no
 * part is in front (class c). */
int ref_lit_range(ref_vec p, ref_vec n, ref_vec q1, ref_vec q2, double *t0, double *t1);

/* The lamp points q(t), t in [ta, tb], whose segment from p meets convex
 * object ob (shrunk by eps): a single interval.  Computed by clipping the
 * triangle (p, q(ta), q(tb)) against ob's half-spaces and projecting the
 * clipped polygon's vertices from p onto the lamp.  Returns 1 with
 * [*lo, *hi] (ta <= lo <= hi <= tb), 0 when nothing is hidden. */
int ref_occlusion(const struct ref_object *ob, ref_vec p, ref_vec q1, ref_vec q2, double ta, double tb,
                  double eps, double *lo, double *hi);

enum ref_state { REF_LIT = 0, REF_PENUMBRA = 1, REF_UMBRA = 2, REF_DARK = 3 };

/* Direct illuminance (lux, colour not applied) from lamp l at p with unit
 * normal n, shadows from every object except skip_obj (-1: none) when
 * shadows != 0.  *state (may be NULL) gets the lamp's state at p. */
double ref_lamp_lux(const struct ref_scene *s, const struct ref_lamp *l, ref_vec p, ref_vec n,
                    int skip_obj, int shadows, enum ref_state *state);

/* ---- ref_render.c: pictures ---------------------------------------------- */

#define REF_W 512
#define REF_H 512
#define REF_EDGE_PX 0.02 /* default edge-mask distance, pixels */

struct ref_camera {
    ref_vec eye, f, r, u;
    double s;         /* tan(fov/2) */
};
void ref_camera_init(const struct ref_scene *s, struct ref_camera *c);
/* Direction (not normalised; d.f = 1) of the ray through picture point
 * (px, py) in pixel units: pixel (i,j)'s centre is (i + 0.5, j + 0.5). */
ref_vec ref_camera_dir(const struct ref_camera *c, double px, double py);

struct ref_stats {
    long pixels_lit, pixels_penumbra, pixels_umbra, pixels_background, pixels_lamp;
};

/* Render the 512x512 picture into rgb (3 bytes a pixel, rows top to
 * bottom); edge (may be NULL) gets the edge mask (1 byte a pixel, 255/0)
 * for the distance edge_px (pixels; ref_render.c defines the mask). */
void ref_render(const struct ref_scene *s, int shadows, unsigned char *rgb, unsigned char *edge, double edge_px,
                struct ref_stats *st);
/* Shade one picture point: colour bytes and state of the pixel. */
void ref_shade_point(const struct ref_scene *s, int obj, int face, ref_vec p, int shadows,
                     unsigned char out[3], enum ref_state *pixstate);

/* ---- ref_fc.c: false colour ------------------------------------------------- */

/* The false-colour ramp at t = E / S (firmware/falsecolor.h's table). */
void ref_ramp(double t, unsigned char out[3]);
/* The false-colour picture (no legend) with n isolux lines (0..20) up to
 * scale lux; lux (may be NULL) gets each pixel's E (0 off faces), facemap
 * (may be NULL) the global face seen (-1 none, REF_FACE_LAMP - l a tube).
 * 0, or -1 out of memory. */
int ref_falsecolor(const struct ref_scene *s, int shadows, double scale, int n, unsigned char *rgb, double *lux,
                   int *facemap);

/* ---- ref_img.c: image files ------------------------------------------------- */

/* Write w x h pixels of ch channels (1 gray, 3 RGB) to path by its
 * extension: .png or .ppm through img.h (gray expanded to RGB), .pgm (P5)
 * here; written to a temporary name and renamed.  0 or -1 (message on
 * stderr). */
int ref_img_write(const char *path, int w, int h, int ch, const unsigned char *px);
/* Read a PNG or P6 PPM (img.h) or a P5 PGM (maxval 255) as ch channels
 * (1 or 3; gray<->RGB converted).  Returns 0 with *px malloc'ed, or -1
 * with a message in err. */
int ref_img_read(const char *path, int ch, int *w, int *h, unsigned char **px, char *err,
                 size_t errsz);

#endif
