/*
 * obj.h -- Wavefront OBJ and MTL, as Blender writes them, read into memory
 * for senko-obj2scn (host C).
 *
 * What is read: `v x y z [w]` (w ignored), `f` with vertex references in
 * the forms `a`, `a/b`, `a//c`, `a/b/c` (only a is used; negative numbers
 * count back from the last vertex so far), `o NAME` and `g NAME...` (each
 * starts a new object once the current one has faces; otherwise it renames
 * it), `usemtl NAME`, `mtllib FILE...`.  Ignored without a word: `vt`,
 * `vn`, `vp`, `s`, `l`, `p`, `cstype` and the other free-form statements,
 * comments.  Unknown statements are ignored with one warning.
 * MTL: `newmtl NAME` and `Kd r g b` (the rest is ignored).
 *
 * Errors are "FILE:LINE: message" (no column: OBJ is line-oriented).
 */
#ifndef SENKO_OBJ_H
#define SENKO_OBJ_H

#include <stddef.h>
#include <stdio.h>

#define OBJ_NAME_MAX 255

struct obj_face {
    int *v;          /* vertex numbers, 0-based, global, as listed */
    int n;
    int line;        /* where the f statement is */
    int mtl;         /* index into obj_model.mtl, -1 for none */
};

struct obj_object {
    char name[OBJ_NAME_MAX + 1]; /* as in the file ("" before any o/g) */
    int line;        /* the o/g line (0 for faces before any) */
    struct obj_face *f;
    int nf, fcap;
};

struct obj_mtl {
    char name[OBJ_NAME_MAX + 1];
    double kd[3];
    int has_kd;      /* a Kd line was read for it */
};

struct obj_model {
    double (*v)[3];  /* as in the file (no axis change) */
    int *vline;      /* the line of each v */
    int nv, vcap;
    struct obj_object *o;
    int no, ocap;
    struct obj_mtl *mtl; /* every usemtl name, with its Kd when a library had it */
    int nmtl, mcap;
    char (*lib)[OBJ_NAME_MAX + 1]; /* mtllib file names, as written */
    int nlib, libcap;
    int warned_unknown;
};

/* Parse OBJ text (len bytes) named `file`.  0, or -1 with "file:line:
 * message" in err; the model then holds nothing.  Warnings go to `warn`
 * (may be NULL). */
int obj_parse(const char *file, const char *text, size_t len, struct obj_model *m, char *err,
              size_t errsz, FILE *warn);

/* Parse MTL text into the model's materials: sets kd of every material the
 * OBJ used that the library defines (others are left).  0 or -1 with err. */
int obj_parse_mtl(const char *file, const char *text, size_t len, struct obj_model *m, char *err,
                  size_t errsz);

/* Read a whole file (NUL-terminated copy in *text).  0, or -1 with
 * "file: reason" in err. */
int obj_read_file(const char *path, char **text, size_t *len, char *err, size_t errsz);

void obj_free(struct obj_model *m);

#endif
