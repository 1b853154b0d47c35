/*
 * mesh.h -- one OBJ object made a senko polyhedron (senko-obj2scn; host C).
 *
 * msh_build takes an object's faces as the OBJ lists them and returns the
 * closed convex polyhedron SPEC asks for:
 *   1. axes: OBJ y-up (x, y, z) becomes senko z-up (x, -z, y); with zup the
 *      coordinates are kept;
 *   2. vertices at the same position are one vertex; repeated vertices in a
 *      face and faces with no area are dropped (with a warning);
 *   3. closed: every edge joins exactly two faces;
 *   4. winding: OBJ lists faces counter-clockwise seen from outside; a face
 *      listed the other way is turned round (with a warning);
 *   5. convex: every vertex on or behind every face's plane (within
 *      MSH_TOL_CONVEX); else an error naming the face's line;
 *   6. adjacent coplanar faces (a triangulated export) become one face;
 *      vertices left in the middle of an edge are dropped; faces of more
 *      than MSH_FACE_VERTS vertices are cut into fans;
 *   7. vertices rounded to whole millimetres, faces clockwise seen from
 *      outside, and the result checked by the reference reader's rules
 *      (ref_object_build), so the scene reader accepts it.
 * With hull, steps 3-5 are replaced by the convex hull of the vertices.
 * Errors are one line, "FILE:LINE: object 'NAME': message".
 */
#ifndef SENKO_MESH_H
#define SENKO_MESH_H

#include <stdio.h>
#include "obj.h"

#define MSH_TOL_CONVEX 1e-4 /* metres a vertex may stand in front of a face */
#define MSH_TOL_PLANE 2e-5  /* metres: faces this close to one plane merge */
#define MSH_FACE_VERTS 64   /* the machine's limit per face */
#define MSH_MAX_VERTS 1024
#define MSH_MAX_FACES 2048

struct msh_poly {
    int nv;
    double (*v)[3];   /* senko axes, metres, whole millimetres */
    int nf;
    int **f;          /* faces: vertex numbers, 0-based, clockwise seen from outside */
    int *fn;          /* their vertex counts */
    double lo[3], hi[3]; /* bounding box */
};

/* Build object o of model m (see above).  file, name: for messages (name
 * is the object's senko name).  0, or -1 with the message in err. */
int msh_build(const struct obj_model *m, const struct obj_object *o, int zup, int hull,
              const char *file, const char *name, struct msh_poly *out, char *err, size_t errsz,
              FILE *warn);

void msh_free(struct msh_poly *p);

#endif
