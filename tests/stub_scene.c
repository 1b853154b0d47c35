/*
 * stub_scene.c -- the accessors of firmware/scene.h over the layout that
 * render_fix.c builds (lamps and faces contiguous as scene.h documents,
 * planes in a table of render_fix.c's), for the renderer's tests: they
 * build scenes without the reader.
 */
#include "scene.h"
#include "fw.h"

extern core_ix rf_plane_table;

struct scn_scene *scn_get(struct fw *fw)
{
    return core_ptr(&fw->core, fw->scene);
}

struct scn_lamp *scn_lamp(struct fw *fw, unsigned i)
{
    return (struct scn_lamp *)core_ptr(&fw->core, scn_get(fw)->lamps) + i;
}

struct scn_object *scn_object(struct fw *fw, unsigned i)
{
    return core_ptr(&fw->core, ((core_ix *)core_ptr(&fw->core, scn_get(fw)->objects))[i]);
}

struct scn_face *scn_face(struct fw *fw, unsigned i)
{
    return (struct scn_face *)core_ptr(&fw->core, scn_get(fw)->faces) + i;
}

struct scn_vtx *scn_vertex(struct fw *fw, const struct scn_object *o, unsigned v)
{
    return (struct scn_vtx *)core_ptr(&fw->core, o->verts) + v;
}

void scn_vertex_m(struct fw *fw, const struct scn_object *o, unsigned v, struct fx_vec *out)
{
    struct scn_vtx *p = scn_vertex(fw, o, v);
    out->x = (int32_t)(((int64_t)p->x * 65536 + (p->x >= 0 ? 500 : -500)) / 1000);
    out->y = (int32_t)(((int64_t)p->y * 65536 + (p->y >= 0 ? 500 : -500)) / 1000);
    out->z = (int32_t)(((int64_t)p->z * 65536 + (p->z >= 0 ? 500 : -500)) / 1000);
}

void scn_plane(struct fw *fw, unsigned f, struct scn_plane *out)
{
    *out = ((struct scn_plane *)core_ptr(&fw->core, rf_plane_table))[f];
}

void scn_plane_point(struct fw *fw, unsigned f, struct fx_vec *out)
{
    struct scn_face *fc = scn_face(fw, f);
    const struct scn_vtx *v = scn_vertex(fw, scn_object(fw, fc->object), scn_face_verts(fc)[0]);
    out->x = (int32_t)v->x * 65536;
    out->y = (int32_t)v->y * 65536;
    out->z = (int32_t)v->z * 65536;
}
