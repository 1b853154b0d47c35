/*
 * scene.h -- the scene as it lives in core, and the reader that puts it
 * there.  Everything here is made of 16- and 32-bit fields; records refer to
 * each other by word index (core_ix), never by native pointer.  Every record
 * with 32-bit fields starts on an even word (the 3-word face records need not).
 *
 * Layout: one block of lifetime CORE_SCENE, written front to back as the
 * tape is read (the tape cannot be rewound), then the tables:
 *   struct scn_scene          the header (its index is fw->scene)
 *   lamps         nlamps x struct scn_lamp, contiguous (lamps indexes the first)
 *   per object:   struct scn_object, then its vertices (nverts x struct
 *                 scn_vtx, whole millimetres in int16; padded to even); a
 *                 polyhedron's faces follow, each as its plane (struct
 *                 scn_plane), its vertex count and its vertex numbers
 *                 (padded to even).  A box stores no faces of its own.
 *   box faces     the 6 x 4 vertex numbers every box shares (when there are
 *                 boxes)
 *   object table  nobjects x core_ix -> struct scn_object
 *   face table    nfaces x struct scn_face, contiguous: object, vertex count
 *                 and where its vertex numbers are (uint16, 0-based, local
 *                 to the object, clockwise seen from outside).
 * A box is 57 words (object 14, vertices 24, 6 face records 18, table 1):
 * its planes are derived from its corners (exact: axis-aligned), so a
 * 256-box grid holds in about 14.7 kW.  A polyhedron face costs 3 (its
 * record) + 9 (plane, count) + its vertex count words, the last two rounded
 * up to even.
 *
 * Object vertices are held to the millimetre in one 16-bit word per
 * coordinate (+-32.767 m), as the 1982 machine would have: the reader rounds
 * each coordinate to the nearest millimetre (and says so once on the console
 * when that changed a value).  senko-ref applies the same rounding, so both
 * renderers see the same solids.  Lamp ends are held to 2^-16 mm (and, for
 * the shadows, to Q16.16 metres), the eye and probe points to Q16.16
 * metres; senko-ref reads them the same way.
 *
 * Planes are reached only through scn_plane(), so whether they are stored
 * or derived from the vertices is this module's business.
 * Face numbers are global, 0-based, in file order; the frame memory holds
 * face number + 1 (0 = background).
 */
#ifndef SENKO_SCENE_H
#define SENKO_SCENE_H

#include <stdint.h>
#include "core.h"
#include "fixed.h"

#define SCN_NAME_MAX 31
#define SCN_MAX_LAMPS 64
#define SCN_MAX_FACES 65534      /* face number + 1 must fit in 16 bits */
#define SCN_MAX_FACE_VERTS 64    /* vertices on one face */
#define SCN_MAX_OBJ_VERTS 1024   /* vertices of one polyhedron */
#define SCN_MAX_OBJ_FACES 2048   /* faces of one polyhedron */
#define SCN_MAX_OBJECTS 16384    /* objects in the scene */
#define SCN_TOL_UM 1500          /* planarity and convexity tolerance, micrometres:
                                    rounding to mm moves a vertex up to 0.87 mm */

/* Colour: reflectance or lamp colour per channel, Q4.12 (4096 = 1.0).
 * Object colours are limited to [0, 1]; lamp colours to [0, 15.99]. */
#define SCN_RGB_ONE 4096

#define SCN_LAMP_DIAM_MM 26 /* a T8 tube, when the scene gives no diameter */
#define SCN_LAMP_DIAM_MAX 1000

struct scn_lamp {
    struct fx_vec q1, q2;  /* ends, metres Q16.16 ("from", "to"): f1, f2
                              rounded, for shadows and the drawn tube */
    struct fx_vec f1, f2;  /* ends as read, Q16.16 millimetres (2^-16 mm =
                              15 nm; illum.h LUM_FINE_PER_MM): illuminance
                              and face classes, where a lamp near a plane
                              needs its height over it exactly */
    int32_t intensity;     /* candela per metre, Q16.16 (0 < I <= 30000) */
    uint16_t rgb[3];       /* colour, Q4.12 */
    uint16_t diam_mm;      /* the tube's diameter, whole millimetres (0: not
                              drawn); only the picture sees it (tube.h) */
    uint16_t rounded;      /* bit 3 e + k: coordinate k (x, y, z) of end e
                              (0 from, 1 to) had digits beyond 2^-16 mm */
    uint16_t pad;
    int32_t len;           /* |f2 - f1| in metres Q8.24 (fixed.h's lamp
                              parameter), rounded: the unit of lamp parts
                              (classify.h, shadow.h, illum.h); < 2^30.9 */
    int32_t lenr;          /* and the rest: |f2 - f1| = (len << 23) + lenr in
                              units of 2^-47 m (|lenr| <= 2^22), to 15 nm */
};

struct scn_vtx {
    int16_t x, y, z;       /* millimetres */
};

/* A face's plane: n . X = d for X on the face; n . X > d in front. */
struct scn_plane {
    struct fx_vec n;       /* outward unit normal, Q2.30 */
    int32_t d;             /* metres Q16.16 */
};

/* A face: its plane is reached through scn_plane(). */
struct scn_face {
    uint16_t object;       /* object number */
    uint16_t nverts;       /* vertex count */
    uint16_t vback;        /* its vertex numbers begin this many words before
                              the record (they are always earlier in core) */
};

static inline uint16_t *scn_face_verts(struct scn_face *f)
{
    return (uint16_t *)f - f->vback;
}

/* Whether face fc runs along the directed edge a -> b (local vertex
 * numbers; faces are clockwise seen from outside, so a neighbour holds b -> a). */
static inline int scn_face_has_edge(struct scn_face *fc, uint16_t a, uint16_t b)
{
    const uint16_t *v = scn_face_verts(fc);
    unsigned n = fc->nverts;
    for (unsigned i = 0; i < n; i++)
        if (v[i] == a && v[i + 1 == n ? 0 : i + 1] == b)
            return 1;
    return 0;
}

#define SCN_OBJ_BOX 0x0001  /* a box: vertex b has x from bit 0 (max if set), y
                               bit 1, z bit 2; faces z max, z min, x max,
                               x min, y max, y min */

struct scn_object {
    core_ix verts;         /* nverts x struct scn_vtx */
    uint16_t nverts;
    uint16_t first_face;   /* global number of its first face */
    uint16_t nfaces;
    uint16_t rgb[3];       /* diffuse reflectance, Q4.12 in [0, 4096] */
    uint16_t flags;        /* SCN_OBJ_* */
    struct scn_vtx bmin, bmax; /* bounding box, millimetres */
};

struct scn_scene {
    /* camera, as read */
    struct fx_vec eye, look;  /* metres Q16.16 */
    int32_t fov;              /* degrees Q16.16, 0 < fov < 180 (default 40) */
    /* picture */
    int32_t exposure;         /* lux Q16.16, > 0 (default 1000) */
    int32_t gamma;            /* Q16.16, 0.1 <= gamma <= 10 (default 1) */
    int32_t ambient;          /* lux Q16.16, >= 0 (default 0) */
    uint16_t background[3];   /* 0..255 */
    uint16_t nlamps, nobjects, nfaces;
    core_ix lamps, objects, faces; /* as above (CORE_NIL when empty) */
    uint16_t flags;           /* SCN_F_* */
};

#define SCN_F_CAMERA 0x0001   /* a camera statement was given; else eye
                                 (0, -10, 0) m looking at the origin */

struct fw; /* firmware state, fw.h */

/* Read the scene from reader unit 0 into core (lifetime CORE_SCENE) and
 * check everything SPEC.md names.  On success returns the scene header's
 * index.  On bad input prints "FILE:LINE:COL: message" on the console and
 * halts with HW_HALT_SCENE; on exhaustion halts with HW_HALT_CORE.  */
core_ix scn_read(struct fw *fw);

/* Accessors (indices must be in range). */
struct scn_scene *scn_get(struct fw *fw);
struct scn_lamp *scn_lamp(struct fw *fw, unsigned i);
struct scn_object *scn_object(struct fw *fw, unsigned i);
struct scn_face *scn_face(struct fw *fw, unsigned i);
struct scn_vtx *scn_vertex(struct fw *fw, const struct scn_object *o, unsigned v);
/* Vertex v of object o in metres Q16.16 (exact: mm * 65536 / 1000 is not
 * exact, so this rounds to the nearest 2^-16 m; error <= 7.7 um). */
void scn_vertex_m(struct fw *fw, const struct scn_object *o, unsigned v, struct fx_vec *out);
/* The plane of face f. */
void scn_plane(struct fw *fw, unsigned f, struct scn_plane *out);
/* A point of face f's plane exactly: its first vertex in Q16.16 mm. */
void scn_plane_point(struct fw *fw, unsigned f, struct fx_vec *out);

#endif
